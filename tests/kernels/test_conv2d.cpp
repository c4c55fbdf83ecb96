// conv2d int8 bit for bit against a straightforward TFLite ConvPerChannel
// written here (int64 accumulator, gemmlowp rounding), on random shapes with
// padding edges, stride-2 partial windows, extreme zero points and weights,
// saturating requantizers, fused ReLU, pad values and the fused residual add.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "kernels/conv2d/conv2d_ref.hpp"
#include "tests/kernels/random_quant.hpp"
#include "tests/kernels/tflite_oracle.hpp"

namespace sqhoi::ref {
namespace {

using testing_util::RandomInt8;
using testing_util::RandomZeroPoint;
using testing_util::Uniform;

struct ConvCase {
  int32_t n, h, w, cin, cout, kh, kw, stride_h, stride_w;
  Padding pad;
  int32_t zp_in, zp_out;
  ActivationRange act;
  std::vector<int8_t> input, filter, pad_values;
  std::vector<int32_t> bias;
  std::vector<Requantizer> requant;
  bool use_pad_values = false, use_bias = true;
  int32_t OutH() const { return (h + pad.top + pad.bottom - kh) / stride_h + 1; }
  int32_t OutW() const { return (w + pad.left + pad.right - kw) / stride_w + 1; }
};

// TFLite reference_integer_ops::ConvPerChannel, plus the pad-value extension.
std::vector<int8_t> OracleConv(const ConvCase& c, ActivationRange act) {
  const int32_t oh = c.OutH(), ow = c.OutW();
  std::vector<int8_t> out(static_cast<size_t>(c.n) * oh * ow * c.cout);
  for (int b = 0; b < c.n; ++b)
    for (int oy = 0; oy < oh; ++oy)
      for (int ox = 0; ox < ow; ++ox)
        for (int oc = 0; oc < c.cout; ++oc) {
          int64_t acc = 0;
          for (int fy = 0; fy < c.kh; ++fy)
            for (int fx = 0; fx < c.kw; ++fx)
              for (int ic = 0; ic < c.cin; ++ic) {
                const int iy = oy * c.stride_h - c.pad.top + fy, ix = ox * c.stride_w - c.pad.left + fx;
                int32_t v;
                if (iy >= 0 && iy < c.h && ix >= 0 && ix < c.w)
                  v = c.input[((static_cast<size_t>(b) * c.h + iy) * c.w + ix) * c.cin + ic];
                else if (c.use_pad_values)
                  v = c.pad_values[ic];
                else
                  continue;
                acc += int64_t{v - c.zp_in} * c.filter[((static_cast<size_t>(oc) * c.kh + fy) * c.kw + fx) * c.cin + ic];
              }
          if (c.use_bias) acc += c.bias[oc];
          const int64_t y = int64_t{oracle::Apply(testing_util::ToOracle(c.requant[oc]), acc)} + c.zp_out;
          out[((static_cast<size_t>(b) * oh + oy) * ow + ox) * c.cout + oc] =
              static_cast<int8_t>(std::clamp<int64_t>(y, act.min, act.max));
        }
  return out;
}

ConvCase RandomCase(std::mt19937_64& rng) {
  ConvCase c;
  c.n = Uniform(rng, 1, 2);
  c.kh = Uniform(rng, 1, 7);
  c.kw = Uniform(rng, 1, 7);
  c.stride_h = Uniform(rng, 1, 3);
  c.stride_w = Uniform(rng, 1, 3);
  c.pad = {Uniform(rng, 0, 3), Uniform(rng, 0, 3), Uniform(rng, 0, 3), Uniform(rng, 0, 3)};
  c.h = std::max(Uniform(rng, 1, 11), c.kh - c.pad.top - c.pad.bottom);
  c.w = std::max(Uniform(rng, 1, 11), c.kw - c.pad.left - c.pad.right);
  c.cin = Uniform(rng, 1, 9);
  c.cout = Uniform(rng, 1, 9);
  return c;
}

void FillData(std::mt19937_64& rng, ConvCase& c) {
  c.zp_in = RandomZeroPoint(rng);
  c.zp_out = RandomZeroPoint(rng);
  c.input = RandomInt8(rng, static_cast<size_t>(c.n) * c.h * c.w * c.cin);
  c.filter = RandomInt8(rng, static_cast<size_t>(c.cout) * c.kh * c.kw * c.cin, -127, 127);
  c.use_pad_values = Uniform(rng, 0, 2) == 0;
  c.pad_values = RandomInt8(rng, static_cast<size_t>(c.cin));
  c.use_bias = Uniform(rng, 0, 4) != 0;
  const int32_t depth = c.kh * c.kw * c.cin;
  const double typical = std::sqrt(static_cast<double>(depth)) * 100.0 * 70.0;
  for (int oc = 0; oc < c.cout; ++oc) {
    c.bias.push_back(Uniform(rng, -static_cast<int32_t>(typical), static_cast<int32_t>(typical)));
    c.requant.push_back(testing_util::RandomRequantizer(rng, typical));
  }
  switch (Uniform(rng, 0, 2)) {
    case 0: c.act = FullRange<int8_t>(); break;
    case 1: c.act = {c.zp_out, 127}; break;  // fused ReLU
    default: {
      const int32_t a = Uniform(rng, -128, 127), b = Uniform(rng, -128, 127);
      c.act = {std::min(a, b), std::max(a, b)};
    }
  }
}

Status RunConv(const ConvCase& c, const Conv2dResidual* residual, std::vector<int8_t>& out) {
  out.assign(static_cast<size_t>(c.n) * c.OutH() * c.OutW() * c.cout, 0);
  const Conv2dParams params{c.stride_h, c.stride_w, c.pad, c.act};
  const Conv2dQuant quant{c.zp_in, c.zp_out, c.requant.data(), c.use_pad_values ? c.pad_values.data() : nullptr};
  return Conv2d(params, quant, {c.input.data(), MakeShape(c.n, c.h, c.w, c.cin)},
                {c.filter.data(), MakeShape(c.cout, c.kh, c.kw, c.cin)},
                {c.use_bias ? c.bias.data() : nullptr, MakeShape(c.cout)}, residual,
                {out.data(), MakeShape(c.n, c.OutH(), c.OutW(), c.cout)});
}

void ExpectConvMatchesOracle(const ConvCase& c) {
  std::vector<int8_t> got;
  const Status s = RunConv(c, nullptr, got);
  ASSERT_TRUE(s.ok()) << s.message << " expected " << s.expected << " found " << s.found;
  const std::vector<int8_t> want = OracleConv(c, c.act);
  ASSERT_EQ(got, want) << "in " << c.n << "x" << c.h << "x" << c.w << "x" << c.cin << " k " << c.kh << "x" << c.kw
                       << " s " << c.stride_h << "," << c.stride_w << " pad " << c.pad.top << c.pad.left
                       << c.pad.bottom << c.pad.right << " zp " << c.zp_in << "," << c.zp_out;
}

TEST(Conv2d, MatchesTfliteFormulaOnRandomShapesPaddingStridesAndEdgeQuantization) {
  std::mt19937_64 rng(11);
  int saturated = 0, outputs = 0;
  for (int i = 0; i < 1000; ++i) {
    ConvCase c = RandomCase(rng);
    FillData(rng, c);
    ExpectConvMatchesOracle(c);
    for (int8_t v : OracleConv(c, FullRange<int8_t>())) saturated += (v == -128 || v == 127), ++outputs;
  }
  // The requantizer spread must exercise saturation without making it the rule.
  EXPECT_GT(saturated, outputs / 50);
  EXPECT_LT(saturated, outputs / 2);
}

TEST(Conv2d, MatchesTfliteFormulaOnResNet18LayerGeometries) {
  struct Geometry { int32_t h, cin, cout, k, stride, pad; };
  // conv1 7x7/2 pad 3, 3x3/1 pad 1, 3x3/2 pad 1 (partial last window), 1x1/2 downsample.
  const Geometry geometries[] = {{19, 3, 8, 7, 2, 3}, {9, 16, 8, 3, 1, 1}, {9, 16, 8, 3, 2, 1}, {10, 16, 8, 3, 2, 1},
                                 {9, 16, 8, 1, 2, 0}, {8, 16, 8, 1, 2, 0}};
  std::mt19937_64 rng(12);
  for (const Geometry& g : geometries) {
    for (int rep = 0; rep < 6; ++rep) {
      ConvCase c{};
      c.n = 1, c.h = g.h, c.w = g.h + 1, c.cin = g.cin, c.cout = g.cout, c.kh = g.k, c.kw = g.k;
      c.stride_h = c.stride_w = g.stride;
      c.pad = {g.pad, g.pad, g.pad, g.pad};
      FillData(rng, c);
      ExpectConvMatchesOracle(c);
    }
  }
}

TEST(Conv2d, PadValuesEnterPaddedPositionsOnly) {
  // With pad_values == zp_in everywhere, the result must equal the no-pad-values run.
  std::mt19937_64 rng(13);
  for (int i = 0; i < 100; ++i) {
    ConvCase c = RandomCase(rng);
    FillData(rng, c);
    c.use_pad_values = false;
    std::vector<int8_t> plain, padded;
    ASSERT_TRUE(RunConv(c, nullptr, plain).ok());
    c.use_pad_values = true;
    c.pad_values.assign(static_cast<size_t>(c.cin), static_cast<int8_t>(c.zp_in));
    ASSERT_TRUE(RunConv(c, nullptr, padded).ok());
    ASSERT_EQ(plain, padded);
  }
}

TEST(Conv2d, FusedResidualEqualsConvThenTfliteAdd) {
  std::mt19937_64 rng(14);
  for (int i = 0; i < 300; ++i) {
    ConvCase c = RandomCase(rng);
    FillData(rng, c);
    const int32_t zp_res = RandomZeroPoint(rng), zp_sum = RandomZeroPoint(rng);
    const double s_conv = std::exp2(Uniform(rng, -80, -20) / 10.0), s_res = std::exp2(Uniform(rng, -80, -20) / 10.0);
    const double s_sum = std::max(s_conv, s_res) * std::exp2(Uniform(rng, -10, 20) / 10.0);
    const oracle::AddParams ap = oracle::MakeAddParams(s_conv, c.zp_out, s_res, zp_res, s_sum, zp_sum, 20);
    const std::vector<int8_t> res = RandomInt8(rng, static_cast<size_t>(c.n) * c.OutH() * c.OutW() * c.cout);
    Conv2dResidual residual{{res.data(), MakeShape(c.n, c.OutH(), c.OutW(), c.cout)},
                            {c.zp_out, zp_res, zp_sum, 20, {ap.m1.multiplier, ap.m1.shift},
                             {ap.m2.multiplier, ap.m2.shift}, {ap.m_out.multiplier, ap.m_out.shift}}};
    // The add's ReLU is on the sum's zero point.
    c.act = Uniform(rng, 0, 1) ? ActivationRange{zp_sum, 127} : FullRange<int8_t>();
    std::vector<int8_t> got;
    const Status s = RunConv(c, &residual, got);
    ASSERT_TRUE(s.ok()) << s.message << " " << s.expected << " " << s.found;
    const std::vector<int8_t> conv = OracleConv(c, FullRange<int8_t>());
    for (size_t j = 0; j < got.size(); ++j)
      ASSERT_EQ(got[j], oracle::Add(ap, conv[j], res[j], c.act.min, c.act.max)) << "element " << j;
  }
}

// Worst case of the documented bound at the model's largest conv (3x3x512,
// K = 4608): every product at 255 * 128 with the bias filling the rest of
// int32, so |acc| = 2^31 - 1 exactly; one more unit of bias is refused.
TEST(Conv2d, AccumulatorBoundAtK4608IsExactAndEnforced) {
  const int32_t cin = 512, depth = 3 * 3 * cin;
  const int64_t products = int64_t{depth} * 255 * 128;
  ASSERT_EQ(products, 150405120);
  struct Extreme { int8_t x; int32_t zp; int8_t w; int32_t sign; };
  for (const Extreme e : {Extreme{127, -128, -128, -1}, Extreme{-128, 127, -128, 1}, Extreme{127, -128, 127, 1}}) {
    ConvCase c{};
    c.n = 1, c.h = 3, c.w = 3, c.cin = cin, c.cout = 2, c.kh = 3, c.kw = 3, c.stride_h = c.stride_w = 1;
    c.zp_in = e.zp, c.zp_out = 0, c.act = FullRange<int8_t>();
    c.input.assign(static_cast<size_t>(3 * 3 * cin), e.x);
    c.filter.assign(static_cast<size_t>(2 * depth), e.w);
    const int64_t prod = int64_t{depth} * (e.x - e.zp) * e.w;
    const int64_t headroom = INT32_MAX - int64_t{depth} * 255 * 128;
    c.bias = {static_cast<int32_t>(e.sign * headroom), static_cast<int32_t>(-e.sign * headroom)};
    // Map +-(2^31 - 1) onto about +-100 so the exact accumulator is visible in the output.
    c.requant.assign(2, QuantizeMultiplier(100.0f / 2147483647.0f));
    std::vector<int8_t> got;
    const Status s = RunConv(c, nullptr, got);
    ASSERT_TRUE(s.ok()) << s.message << " " << s.expected << " " << s.found;
    const int64_t acc0 = prod + c.bias[0];
    if (e.w == -128) {
      EXPECT_EQ(std::abs(prod) + headroom, INT32_MAX);  // the bound is attained
    }
    EXPECT_EQ(got, OracleConv(c, c.act));
    EXPECT_EQ(got[0], static_cast<int8_t>(std::lround(static_cast<double>(acc0) * 100.0 / 2147483647.0)));
    c.bias[0] += c.bias[0] > 0 ? 1 : -1;
    const Status over = RunConv(c, nullptr, got);
    EXPECT_EQ(over.code, StatusCode::kUnsupported);
    EXPECT_EQ(over.found, int64_t{INT32_MAX} + 1);
  }
}

TEST(Conv2d, RejectsBadShapesAndQuantizationWithSpecificErrors) {
  std::mt19937_64 rng(15);
  ConvCase c{};
  c.n = 1, c.h = 5, c.w = 5, c.cin = 3, c.cout = 2, c.kh = 3, c.kw = 3, c.stride_h = c.stride_w = 2;
  c.pad = {1, 1, 1, 1};
  FillData(rng, c);
  std::vector<int8_t> out(static_cast<size_t>(3 * 3 * 2));
  const Conv2dParams params{2, 2, c.pad, c.act};
  const Conv2dQuant quant{c.zp_in, c.zp_out, c.requant.data(), nullptr};
  const TensorView<const int8_t> in{c.input.data(), MakeShape(1, 5, 5, 3)};
  const TensorView<const int8_t> f{c.filter.data(), MakeShape(2, 3, 3, 3)};
  const TensorView<const int32_t> bias{c.bias.data(), MakeShape(2)};
  ASSERT_TRUE(Conv2d(params, quant, in, f, bias, nullptr, {out.data(), MakeShape(1, 3, 3, 2)}).ok());

  Status s = Conv2d(params, quant, in, f, bias, nullptr, {out.data(), MakeShape(1, 2, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: output height");
  EXPECT_EQ(s.expected, 3);
  EXPECT_EQ(s.found, 2);
  s = Conv2d(params, quant, in, {c.filter.data(), MakeShape(2, 3, 3, 2)}, bias, nullptr, {out.data(), MakeShape(1, 3, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: filter input channels differ from input channels");
  s = Conv2d(params, quant, {c.input.data(), MakeShape(5, 5, 3)}, f, bias, nullptr, {out.data(), MakeShape(1, 3, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: input rank (NHWC)");
  s = Conv2d({0, 2, c.pad, c.act}, quant, in, f, bias, nullptr, {out.data(), MakeShape(1, 3, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: stride must be >= 1");
  s = Conv2d(params, {c.zp_in, c.zp_out, nullptr, nullptr}, in, f, bias, nullptr, {out.data(), MakeShape(1, 3, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: null per-channel output requantizers");
  s = Conv2d(params, {200, c.zp_out, c.requant.data(), nullptr}, in, f, bias, nullptr, {out.data(), MakeShape(1, 3, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: input zero point outside int8");
  std::vector<Requantizer> bad = c.requant;
  bad[1].shift = 31;
  s = Conv2d(params, {c.zp_in, c.zp_out, bad.data(), nullptr}, in, f, bias, nullptr, {out.data(), MakeShape(1, 3, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: output requantizer of a channel out of range");
  s = Conv2d({2, 2, c.pad, {10, -10}}, quant, in, f, bias, nullptr, {out.data(), MakeShape(1, 3, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: activation range outside int8");
  const std::vector<int8_t> res(out.size());
  Conv2dResidual r{{res.data(), MakeShape(1, 3, 3, 2)}, {c.zp_out + 1 > 127 ? 0 : c.zp_out + 1, 0, 0, 20, {1 << 30, 0}, {1 << 30, 0}, {1 << 30, -5}}};
  s = Conv2d(params, quant, in, f, bias, &r, {out.data(), MakeShape(1, 3, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: residual add input1 zero point differs from conv output zero point");
}

}  // namespace
}  // namespace sqhoi::ref
