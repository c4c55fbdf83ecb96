// Max pool and global average pool bit for bit against the TFLite reference
// formulas (MaxPool; integer_ops::Mean over H, W) written here.
//
// The same on int16 tensors (16x8): int16 extremes, padding, the mean formula.
//
// Every kernel variant of both against the reference, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "kernels/pool/pool.hpp"
#include "kernels/pool/pool_ref.hpp"
#include "tests/kernels/random_quant.hpp"
#include "tests/kernels/tflite_oracle.hpp"
#include "tests/kernels/variant_test.hpp"

namespace sqhoi::ref {
namespace {

using testing_util::RandomInt16;
using testing_util::RandomInt8;
using testing_util::RandomZeroPoint;
using testing_util::Uniform;

std::vector<int8_t> OracleMaxPool(const std::vector<int8_t>& x, int n, int h, int w, int c, const MaxPool2dParams& p,
                                  int oh, int ow) {
  std::vector<int8_t> out(static_cast<size_t>(n) * oh * ow * c);
  for (int b = 0; b < n; ++b)
    for (int oy = 0; oy < oh; ++oy)
      for (int ox = 0; ox < ow; ++ox)
        for (int ch = 0; ch < c; ++ch) {
          int32_t m = -1000;  // no element seen yet
          for (int fy = 0; fy < p.filter_h; ++fy)
            for (int fx = 0; fx < p.filter_w; ++fx) {
              const int iy = oy * p.stride_h - p.padding.top + fy, ix = ox * p.stride_w - p.padding.left + fx;
              if (iy < 0 || iy >= h || ix < 0 || ix >= w) continue;
              m = std::max<int32_t>(m, x[((static_cast<size_t>(b) * h + iy) * w + ix) * c + ch]);
            }
          EXPECT_NE(m, -1000) << "a window with no input element";
          out[((static_cast<size_t>(b) * oh + oy) * ow + ox) * c + ch] =
              static_cast<int8_t>(std::clamp(m, p.activation.min, p.activation.max));
        }
  return out;
}

TEST(MaxPool2d, MatchesTfliteFormulaOnRandomShapesAndPadding) {
  std::mt19937_64 rng(31);
  for (int i = 0; i < 500; ++i) {
    MaxPool2dParams p;
    p.filter_h = Uniform(rng, 1, 4), p.filter_w = Uniform(rng, 1, 4);
    p.stride_h = Uniform(rng, 1, 3), p.stride_w = Uniform(rng, 1, 3);
    p.padding = {Uniform(rng, 0, p.filter_h - 1), Uniform(rng, 0, p.filter_w - 1), Uniform(rng, 0, p.filter_h - 1),
                 Uniform(rng, 0, p.filter_w - 1)};
    if (i % 3 == 0) p = {3, 3, 2, 2, {1, 1, 1, 1}, {}};  // the ResNet stem pool
    const int n = Uniform(rng, 1, 2), h = Uniform(rng, p.filter_h, 12), w = Uniform(rng, p.filter_w, 12), c = Uniform(rng, 1, 6);
    if (Uniform(rng, 0, 3) == 0) p.activation = {RandomZeroPoint(rng), 127};
    const int oh = (h + p.padding.top + p.padding.bottom - p.filter_h) / p.stride_h + 1;
    const int ow = (w + p.padding.left + p.padding.right - p.filter_w) / p.stride_w + 1;
    const std::vector<int8_t> x = RandomInt8(rng, static_cast<size_t>(n) * h * w * c);
    std::vector<int8_t> got(static_cast<size_t>(n) * oh * ow * c);
    const Status s = MaxPool2d(p, {x.data(), MakeShape(n, h, w, c)}, {got.data(), MakeShape(n, oh, ow, c)});
    ASSERT_TRUE(s.ok()) << s.message << " " << s.expected << " " << s.found;
    ASSERT_EQ(got, OracleMaxPool(x, n, h, w, c, p, oh, ow));
  }
}

TEST(MaxPool2d, PaddingNeverWinsEvenWhenAllInputsAreMinimal) {
  const std::vector<int8_t> x(static_cast<size_t>(4 * 4), -128);
  std::vector<int8_t> out(4, 0);
  const MaxPool2dParams p{3, 3, 2, 2, {1, 1, 1, 1}, {}};
  ASSERT_TRUE(MaxPool2d(p, {x.data(), MakeShape(1, 4, 4, 1)}, {out.data(), MakeShape(1, 2, 2, 1)}).ok());
  EXPECT_EQ(out, std::vector<int8_t>(4, -128));
}

TEST(MaxPool2d, RejectsPaddingAsLargeAsTheWindowAndWrongOutput) {
  const std::vector<int8_t> x(16);
  std::vector<int8_t> out(16);
  Status s = MaxPool2d({3, 3, 2, 2, {3, 0, 0, 0}, {}}, {x.data(), MakeShape(1, 4, 4, 1)}, {out.data(), MakeShape(1, 3, 2, 1)});
  EXPECT_STREQ(s.message, "max pool: padding must be in [0, filter size)");
  s = MaxPool2d({3, 3, 2, 2, {1, 1, 1, 1}, {}}, {x.data(), MakeShape(1, 4, 4, 1)}, {out.data(), MakeShape(1, 3, 2, 1)});
  EXPECT_STREQ(s.message, "max pool: output height");
  EXPECT_EQ(s.expected, 2);
}

// TFLite reference_integer_ops::Mean over H and W.
std::vector<int8_t> OracleMean(const std::vector<int8_t>& x, int n, int h, int w, int c, const MeanQuant& q) {
  std::vector<int8_t> out(static_cast<size_t>(n) * c);
  const int32_t count = h * w;
  for (int b = 0; b < n; ++b)
    for (int ch = 0; ch < c; ++ch) {
      int64_t acc = 0;
      for (int i = 0; i < count; ++i) acc += x[(static_cast<size_t>(b) * count + i) * c + ch] - q.input_zero_point;
      int64_t v = oracle::Apply(testing_util::ToOracle(q.scale), acc);
      v = v > 0 ? (v + count / 2) / count : (v - count / 2) / count;
      out[static_cast<size_t>(b) * c + ch] = static_cast<int8_t>(std::clamp<int64_t>(v + q.output_zero_point, -128, 127));
    }
  return out;
}

TEST(GlobalAveragePool, MatchesTfliteMeanFormulaOnRandomShapesAndScales) {
  std::mt19937_64 rng(32);
  for (int i = 0; i < 1000; ++i) {
    const int n = Uniform(rng, 1, 2), h = Uniform(rng, 1, 9), w = Uniform(rng, 1, 9), c = Uniform(rng, 1, 16);
    // s_in / s_out spread over [1/4, 4], as codegen may give the pooled feature its own scale.
    const float ratio = static_cast<float>(std::exp2(std::uniform_real_distribution<double>(-2.0, 2.0)(rng)));
    const MeanQuant q{RandomZeroPoint(rng), RandomZeroPoint(rng), QuantizeMultiplier(ratio)};
    const std::vector<int8_t> x = RandomInt8(rng, static_cast<size_t>(n) * h * w * c);
    std::vector<int8_t> got(static_cast<size_t>(n) * c);
    const Shape out_shape = i % 2 ? MakeShape(n, c) : MakeShape(n, 1, 1, c);
    const Status s = GlobalAveragePool(q, {x.data(), MakeShape(n, h, w, c)}, {got.data(), out_shape});
    ASSERT_TRUE(s.ok()) << s.message;
    ASSERT_EQ(got, OracleMean(x, n, h, w, c, q));
  }
}

TEST(GlobalAveragePool, EqualsRoundedRealMeanWhenScalesAreEqual) {
  // Same scale in and out: out - zp_out = round_half_away(mean(x - zp_in)).
  std::mt19937_64 rng(33);
  for (int i = 0; i < 200; ++i) {
    const int h = Uniform(rng, 1, 8), w = Uniform(rng, 1, 8), c = 4;
    const MeanQuant q{RandomZeroPoint(rng), 0, QuantizeMultiplier(1.0f)};
    const std::vector<int8_t> x = RandomInt8(rng, static_cast<size_t>(h) * w * c);
    std::vector<int8_t> got(c);
    ASSERT_TRUE(GlobalAveragePool(q, {x.data(), MakeShape(1, h, w, c)}, {got.data(), MakeShape(1, c)}).ok());
    for (int ch = 0; ch < c; ++ch) {
      double sum = 0;
      for (int j = 0; j < h * w; ++j) sum += x[static_cast<size_t>(j) * c + ch] - q.input_zero_point;
      const double mean = sum / (h * w);
      ASSERT_EQ(got[ch], static_cast<int8_t>(std::clamp<double>(std::round(mean), -128, 127))) << "mean " << mean;
    }
  }
}

// Documented error vs the exact real mean, s_in / s_out * mean(x - zp_in):
// <= 3/4 LSB for one element, <= 1/2 + 3/(4n) for n > 1 (where not clamped).
TEST(GlobalAveragePool, ErrorVsExactMeanIsWithinTheDocumentedBound) {
  std::mt19937_64 rng(34);
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    const int h = Uniform(rng, 1, 8), w = Uniform(rng, 1, 8), c = 8, n = h * w;
    const float ratio = static_cast<float>(std::exp2(std::uniform_real_distribution<double>(-2.0, 2.0)(rng)));
    const MeanQuant q{RandomZeroPoint(rng), RandomZeroPoint(rng), QuantizeMultiplier(ratio)};
    const std::vector<int8_t> x = RandomInt8(rng, static_cast<size_t>(n) * c);
    std::vector<int8_t> got(c);
    ASSERT_TRUE(GlobalAveragePool(q, {x.data(), MakeShape(1, h, w, c)}, {got.data(), MakeShape(1, c)}).ok());
    const double bound = n == 1 ? 0.75 : 0.5 + 0.75 / n;
    for (int ch = 0; ch < c; ++ch) {
      double sum = 0;
      for (int j = 0; j < n; ++j) sum += x[static_cast<size_t>(j) * c + ch] - q.input_zero_point;
      const double exact = static_cast<double>(ratio) * sum / n + q.output_zero_point;
      if (exact < -128.0 || exact > 127.0) continue;
      const double err = std::fabs(got[ch] - exact);
      ASSERT_LE(err, bound) << "n " << n << " ratio " << ratio;
      worst = std::max(worst, err);
    }
  }
  EXPECT_GT(worst, 0.5);
}

TEST(GlobalAveragePool, RejectsWrongOutputShape) {
  const std::vector<int8_t> x(2 * 2 * 3);
  std::vector<int8_t> out(3);
  const Status s = GlobalAveragePool({0, 0, {1 << 30, 1}}, {x.data(), MakeShape(1, 2, 2, 3)}, {out.data(), MakeShape(1, 2)});
  EXPECT_STREQ(s.message, "global average pool: output must be [N][C] or [N][1][1][C]");
}

// ---- 16x8: int16 tensors ---------------------------------------------------

TEST(Pool16x8, MaxPoolKeepsInt16ExtremesAndPaddingNeverWins) {
  const std::vector<int16_t> x = {-32768, -32768, -32768, -32767, 32767, 5, -1, 0, 12};  // 3x3x1
  std::vector<int16_t> out(4, 0);
  ref::MaxPool2dParams p;  // 3x3, stride 2, pad 1
  p.padding = {1, 1, 1, 1};
  p.activation = ref::FullRange<int16_t>();
  ASSERT_TRUE(ref::MaxPool2d(p, {x.data(), MakeShape(1, 3, 3, 1)}, {out.data(), MakeShape(1, 2, 2, 1)}).ok());
  EXPECT_EQ(out, (std::vector<int16_t>{32767, 32767, 32767, 32767}));
  const std::vector<int16_t> low(9, -32768);
  ASSERT_TRUE(ref::MaxPool2d(p, {low.data(), MakeShape(1, 3, 3, 1)}, {out.data(), MakeShape(1, 2, 2, 1)}).ok());
  EXPECT_EQ(out, (std::vector<int16_t>(4, -32768)));  // padding (implicitly lower) never wins
  p.activation = {-100, 100};
  ASSERT_TRUE(ref::MaxPool2d(p, {x.data(), MakeShape(1, 3, 3, 1)}, {out.data(), MakeShape(1, 2, 2, 1)}).ok());
  EXPECT_EQ(out, (std::vector<int16_t>(4, 100)));
}

TEST(Pool16x8, GlobalAveragePoolMatchesTheTfliteMeanFormula) {
  std::mt19937_64 rng(1607);
  for (int i = 0; i < 40; ++i) {
    const int32_t h = Uniform(rng, 1, 9), w = Uniform(rng, 1, 9), c = Uniform(rng, 1, 40);
    const std::vector<int16_t> x = RandomInt16(rng, static_cast<size_t>(h) * w * c);
    const ref::MeanQuant q{0, 0, QuantizeMultiplier(std::exp2(Uniform(rng, -30, 10) / 10.0f))};
    std::vector<int16_t> got16(c);
    std::vector<int8_t> got8(c);
    ref::MeanQuant q8 = q;
    q8.output_zero_point = RandomZeroPoint(rng);
    q8.scale = QuantizeMultiplier(std::exp2(Uniform(rng, -100, -60) / 10.0f));
    ASSERT_TRUE(ref::GlobalAveragePool(q, {x.data(), MakeShape(1, h, w, c)}, {got16.data(), MakeShape(1, c)}).ok());
    ASSERT_TRUE(ref::GlobalAveragePool(q8, {x.data(), MakeShape(1, h, w, c)}, {got8.data(), MakeShape(1, c)}).ok());
    for (int32_t ch = 0; ch < c; ++ch) {
      int64_t sum = 0;
      for (int32_t p = 0; p < h * w; ++p) sum += x[static_cast<size_t>(p) * c + ch];
      const auto mean = [&](const Requantizer& r, int64_t lo, int64_t hi, int32_t zp) {
        const int64_t a = oracle::Apply(testing_util::ToOracle(r), sum), n = int64_t{h} * w;
        const int64_t rounded = a > 0 ? (a + n / 2) / n : (a - n / 2) / n;
        return std::clamp(rounded + zp, lo, hi);
      };
      ASSERT_EQ(got16[ch], mean(q.scale, -32768, 32767, 0)) << "channel " << ch;
      ASSERT_EQ(got8[ch], mean(q8.scale, -128, 127, q8.output_zero_point)) << "channel " << ch;
    }
  }
}

}  // namespace
}  // namespace sqhoi::ref

namespace sqhoi::kernels {
namespace {

using testing_util::RandomElem;
using testing_util::RandomZeroPoint;
using testing_util::Uniform;

SQHOI_KERNEL_VARIANT_SUITE(Variant);

// Random shapes with channels off the 16 / 8-lane widths, every padding the
// window allows, strides, clamps, inputs at the type's minimum (padding must
// still never win), against ref::MaxPool2d.
template <typename T>
void ExpectMaxPoolMatchesReference(uint64_t seed) {
  std::mt19937_64 rng(seed);
  const int32_t channels[] = {1, 3, 8, 15, 16, 17, 24, 33, 64};
  for (int i = 0; i < 150; ++i) {
    ref::MaxPool2dParams p;
    p.filter_h = Uniform(rng, 1, 3), p.filter_w = Uniform(rng, 1, 3);
    p.stride_h = Uniform(rng, 1, 2), p.stride_w = Uniform(rng, 1, 2);
    p.padding = {Uniform(rng, 0, p.filter_h - 1), Uniform(rng, 0, p.filter_w - 1), Uniform(rng, 0, p.filter_h - 1),
                 Uniform(rng, 0, p.filter_w - 1)};
    p.activation = ref::FullRange<T>();
    if (Uniform(rng, 0, 2) == 0) p.activation = {Uniform(rng, std::numeric_limits<T>::min(), 0), Uniform(rng, 0, std::numeric_limits<T>::max())};
    const int32_t n = Uniform(rng, 1, 2), h = Uniform(rng, 1, 9), w = Uniform(rng, 1, 9), c = channels[Uniform(rng, 0, 8)];
    const int32_t oh = (h + p.padding.top + p.padding.bottom - p.filter_h) / p.stride_h + 1;
    const int32_t ow = (w + p.padding.left + p.padding.right - p.filter_w) / p.stride_w + 1;
    if (h + p.padding.top + p.padding.bottom < p.filter_h || w + p.padding.left + p.padding.right < p.filter_w) continue;
    std::vector<T> x(static_cast<size_t>(n) * h * w * c);
    const bool minimal = i % 10 == 0;
    for (auto& v : x) v = minimal ? std::numeric_limits<T>::min() : RandomElem<T>(rng);
    std::vector<T> want(static_cast<size_t>(n) * oh * ow * c, T{3}), got(want.size(), T{5});
    const Shape in = MakeShape(n, h, w, c), out = MakeShape(n, oh, ow, c);
    const Status sw = ref::MaxPool2d(p, {x.data(), in}, {want.data(), out});
    ASSERT_TRUE(sw.ok()) << sw.message;
    ASSERT_TRUE(kernels::MaxPool2d(testing_util::TestContext(), p, {x.data(), in}, {got.data(), out}).ok());
    ASSERT_EQ(got, want) << "case " << i << " " << n << "x" << h << "x" << w << "x" << c;
  }
  std::vector<T> x(16), y(16);
  ref::MaxPool2dParams p;
  const Status sw = ref::MaxPool2d(p, {x.data(), MakeShape(1, 4, 4, 1)}, {y.data(), MakeShape(1, 2, 2, 1)});
  const Status sg = kernels::MaxPool2d(testing_util::TestContext(), p, {x.data(), MakeShape(1, 4, 4, 1)}, {y.data(), MakeShape(1, 2, 2, 1)});
  EXPECT_EQ(sg.code, sw.code);
  EXPECT_STREQ(sg.message, sw.message);
}

TEST_P(Variant, MaxPoolMatchesReferenceOnRandomShapesAndMinimalInputs) {
  ExpectMaxPoolMatchesReference<int8_t>(311);
  ExpectMaxPoolMatchesReference<int16_t>(312);
}

// Random H*W (the division's ties when the sum is a half multiple of H*W:
// equal inputs with scale ~1), zero points at the type's ends, channels off
// the 8-lane width, scales that clamp, against ref::GlobalAveragePool.
template <typename TIn, typename TOut>
void ExpectMeanMatchesReference(uint64_t seed) {
  std::mt19937_64 rng(seed);
  const int32_t channels[] = {1, 5, 8, 9, 16, 20, 64};
  for (int i = 0; i < 150; ++i) {
    const int32_t n = Uniform(rng, 1, 2), h = Uniform(rng, 1, 8), w = Uniform(rng, 1, 8), c = channels[Uniform(rng, 0, 6)];
    ref::MeanQuant q;
    q.input_zero_point = sizeof(TIn) == 1 ? RandomZeroPoint(rng) : (Uniform(rng, 0, 3) == 0 ? Uniform(rng, -200, 200) : 0);
    q.output_zero_point = sizeof(TOut) == 1 ? RandomZeroPoint(rng) : 0;
    q.scale = Uniform(rng, 0, 2) == 0 ? Requantizer{1 << 30, 1} : Requantizer{Uniform(rng, 1 << 30, INT32_MAX), Uniform(rng, -12, 4)};
    std::vector<TIn> x(static_cast<size_t>(n) * h * w * c);
    for (auto& v : x) v = RandomElem<TIn>(rng);
    if (i % 7 == 0)  // alternating extremes: sums of halves
      for (size_t e = 0; e < x.size(); ++e) x[e] = e % 2 ? std::numeric_limits<TIn>::min() : std::numeric_limits<TIn>::max();
    std::vector<TOut> want(static_cast<size_t>(n) * c, TOut{3}), got(want.size(), TOut{5});
    const Shape in = MakeShape(n, h, w, c), out = MakeShape(n, c);
    const Status sw = ref::GlobalAveragePool(q, {x.data(), in}, {want.data(), out});
    ASSERT_TRUE(sw.ok()) << sw.message;
    ASSERT_TRUE(kernels::GlobalAveragePool(testing_util::TestContext(), q, {x.data(), in}, {got.data(), out}).ok());
    ASSERT_EQ(got, want) << "case " << i << " " << n << "x" << h << "x" << w << "x" << c;
  }
  std::vector<TIn> x(16);
  std::vector<TOut> y(3);
  const Status sw = ref::GlobalAveragePool(ref::MeanQuant{}, {x.data(), MakeShape(1, 4, 4, 1)}, {y.data(), MakeShape(1, 3)});
  const Status sg = kernels::GlobalAveragePool(testing_util::TestContext(), ref::MeanQuant{}, {x.data(), MakeShape(1, 4, 4, 1)},
                                               {y.data(), MakeShape(1, 3)});
  EXPECT_EQ(sg.code, sw.code);
  EXPECT_STREQ(sg.message, sw.message);
}

TEST_P(Variant, GlobalAveragePoolMatchesReferenceOnRandomShapesAndTies) {
  ExpectMeanMatchesReference<int8_t, int8_t>(321);
  ExpectMeanMatchesReference<int16_t, int16_t>(322);
  ExpectMeanMatchesReference<int16_t, int8_t>(323);
}

}  // namespace
}  // namespace sqhoi::kernels
