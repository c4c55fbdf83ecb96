// Attention matmuls (Q*K^T and P*V, per head, strided head slices) bit for bit
// against a straightforward int64 formula with TFLite requantization, for
// every supported type combination, plus the accumulator limits; every
// kernel variant against the reference (random and attention shapes,
// limits, errors) and in exactly its scratch (with softmax's twin).
// Variants this build or CPU lacks are skipped with the reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "kernels/kernels.hpp"
#include "kernels/matmul/matmul_ref.hpp"
#include "kernels/softmax/softmax_params.hpp"
#include "tests/kernels/random_quant.hpp"
#include "tests/kernels/tflite_oracle.hpp"
#include "tests/kernels/variant_test.hpp"

namespace sqhoi::ref {
namespace {

using testing_util::RandomZeroPoint;
using testing_util::Uniform;

template <typename T>
std::vector<T> RandomData(std::mt19937_64& rng, size_t n, int32_t lo, int32_t hi) {
  std::vector<T> v(n);
  for (auto& x : v) {
    const int32_t r = Uniform(rng, 0, 7);
    x = static_cast<T>(r == 0 ? lo : r == 1 ? hi : Uniform(rng, lo, hi));
  }
  return v;
}

struct Layout {
  int32_t row_stride, head_stride;
  int64_t size;
};

// Heads as column blocks of a [rows][heads * cols + extra] buffer (Q, K, V)
// or as stacked [heads][rows][cols + extra] blocks (P, scores), at random.
Layout RandomLayout(std::mt19937_64& rng, int32_t heads, int32_t rows, int32_t cols) {
  const int32_t extra = Uniform(rng, 0, 3);
  if (Uniform(rng, 0, 1)) {
    const int32_t stride = heads * cols + extra;
    return {stride, cols, int64_t{rows} * stride};
  }
  const int32_t stride = cols + extra;
  return {stride, rows * stride, int64_t{heads} * rows * stride};
}

template <typename TA, typename TC>
void CheckRandomMatMuls(bool transposed, uint64_t seed, int32_t a_lo, int32_t a_hi, bool a_has_zero_point) {
  std::mt19937_64 rng(seed);
  for (int rep = 0; rep < 300; ++rep) {
    const MatMulShape sh{Uniform(rng, 1, 4), Uniform(rng, 1, 9), Uniform(rng, 1, 9), Uniform(rng, 1, 40)};
    const Layout la = RandomLayout(rng, sh.heads, sh.m, sh.k);
    const Layout lb = transposed ? RandomLayout(rng, sh.heads, sh.n, sh.k) : RandomLayout(rng, sh.heads, sh.k, sh.n);
    const Layout lc = RandomLayout(rng, sh.heads, sh.m, sh.n);
    const std::vector<TA> a = RandomData<TA>(rng, static_cast<size_t>(la.size), a_lo, a_hi);
    const std::vector<int8_t> b = RandomData<int8_t>(rng, static_cast<size_t>(lb.size), -128, 127);
    std::vector<TC> c(static_cast<size_t>(lc.size), 0);
    const int32_t zp_a = a_has_zero_point ? RandomZeroPoint(rng) : 0;
    const int32_t zp_b = RandomZeroPoint(rng);
    const int32_t zp_c = RandomZeroPoint(rng, std::numeric_limits<TC>::min(), std::numeric_limits<TC>::max());
    const double typical = std::sqrt(static_cast<double>(sh.k)) * 0.6 * (a_hi - a_lo) * 100.0;
    const Requantizer r = testing_util::RandomRequantizer(rng, typical / (sizeof(TC) == 2 ? 256.0 : 1.0));
    const MatMulQuant q{r, FullRange<TC>()};
    const MatrixSlices<const TA> sa{a.data(), la.size, la.row_stride, la.head_stride, zp_a};
    const MatrixSlices<const int8_t> sb{b.data(), lb.size, lb.row_stride, lb.head_stride, zp_b};
    const MatrixSlices<TC> sc{c.data(), lc.size, lc.row_stride, lc.head_stride, zp_c};
    const Status s = transposed ? MatMulABt<TA, TC>(sh, q, sa, sb, sc) : MatMulAB<TA, TC>(sh, q, sa, sb, sc);
    ASSERT_TRUE(s.ok()) << s.message << " " << s.expected << " " << s.found;
    std::vector<TC> want(c.size(), 0);
    for (int h = 0; h < sh.heads; ++h)
      for (int i = 0; i < sh.m; ++i)
        for (int j = 0; j < sh.n; ++j) {
          int64_t acc = 0;
          for (int t = 0; t < sh.k; ++t) {
            const int64_t av = a[static_cast<size_t>(h * la.head_stride + i * la.row_stride + t)] - zp_a;
            const size_t bi = transposed ? static_cast<size_t>(h * lb.head_stride + j * lb.row_stride + t)
                                         : static_cast<size_t>(h * lb.head_stride + t * lb.row_stride + j);
            acc += av * (b[bi] - zp_b);
          }
          const int64_t y = int64_t{oracle::Apply(testing_util::ToOracle(r), acc)} + zp_c;
          want[static_cast<size_t>(h * lc.head_stride + i * lc.row_stride + j)] = static_cast<TC>(
              std::clamp<int64_t>(y, std::numeric_limits<TC>::min(), std::numeric_limits<TC>::max()));
        }
    ASSERT_EQ(c, want) << "heads " << sh.heads << " m " << sh.m << " n " << sh.n << " k " << sh.k;
  }
}

TEST(MatMulABt, QueryTimesKeyTransposedInt8MatchesFormula) { CheckRandomMatMuls<int8_t, int8_t>(true, 51, -128, 127, true); }
TEST(MatMulABt, QueryTimesKeyTransposedInt16LogitsMatchesFormula) { CheckRandomMatMuls<int8_t, int16_t>(true, 52, -128, 127, true); }
TEST(MatMulAB, Uint8ProbabilitiesTimesValueMatchesFormula) { CheckRandomMatMuls<uint8_t, int8_t>(false, 53, 0, 255, false); }
TEST(MatMulAB, Int16ProbabilitiesTimesValueMatchesFormula) { CheckRandomMatMuls<int16_t, int8_t>(false, 54, 0, 32767, false); }
TEST(MatMulAB, Int8TimesInt8MatchesFormula) { CheckRandomMatMuls<int8_t, int8_t>(false, 55, -128, 127, true); }

TEST(MatMulAB, ZeroProbabilitiesContributeExactlyNothing) {
  // Masked keys have P = 0: changing their V rows must not change the output.
  std::mt19937_64 rng(56);
  const MatMulShape sh{1, 3, 8, 16};
  std::vector<uint8_t> p = RandomData<uint8_t>(rng, 3 * 16, 0, 255);
  for (int i = 0; i < 3; ++i)
    for (int t = 10; t < 16; ++t) p[static_cast<size_t>(i * 16 + t)] = 0;
  std::vector<int8_t> v = RandomData<int8_t>(rng, 16 * 8, -128, 127);
  std::vector<int8_t> out1(3 * 8), out2(3 * 8);
  const MatMulQuant q{QuantizeMultiplier(1.0f / 256.0f), FullRange<int8_t>()};
  const int32_t zp_v = -7;
  ASSERT_TRUE((MatMulAB<uint8_t, int8_t>(sh, q, {p.data(), 48, 16, 0, 0}, {v.data(), 128, 8, 0, zp_v}, {out1.data(), 24, 8, 0, 0}).ok()));
  for (int t = 10; t < 16; ++t)
    for (int j = 0; j < 8; ++j) v[static_cast<size_t>(t * 8 + j)] = static_cast<int8_t>(Uniform(rng, -128, 127));
  ASSERT_TRUE((MatMulAB<uint8_t, int8_t>(sh, q, {p.data(), 48, 16, 0, 0}, {v.data(), 128, 8, 0, zp_v}, {out2.data(), 24, 8, 0, 0}).ok()));
  EXPECT_EQ(out1, out2);
}

// int16 P: |acc| <= K * 32768 * 255, which fits int32 up to K = 257 keys.
TEST(MatMulAB, Int16ProbabilityDepthLimitIs257AtTheExactBound) {
  for (int32_t k : {129, 257}) {
    const MatMulShape sh{1, 1, 2, k};
    const std::vector<int16_t> p(static_cast<size_t>(k), -32768);
    std::vector<int8_t> v(static_cast<size_t>(k) * 2, 127);
    const std::vector<int8_t> out_init(2, 0);
    std::vector<int8_t> out = out_init;
    const int64_t acc = int64_t{k} * -32768 * 255;
    const MatMulQuant q{QuantizeMultiplier(static_cast<float>(100.0 / 2147450880.0)), FullRange<int8_t>()};
    const Status s = MatMulAB<int16_t, int8_t>(sh, q, {p.data(), k, k, 0, 0}, {v.data(), 2 * k, 2, 0, -128}, {out.data(), 2, 2, 0, 0});
    ASSERT_TRUE(s.ok()) << s.message << " " << s.found;
    EXPECT_EQ(out[0], oracle::Apply(testing_util::ToOracle(q.output), acc));
    EXPECT_EQ(out[0], static_cast<int8_t>(std::lround(static_cast<double>(acc) * 100.0 / 2147450880.0)));
  }
  const int32_t k = 258;
  const std::vector<int16_t> p(k, 0);
  const std::vector<int8_t> v(static_cast<size_t>(k) * 2, 0);
  std::vector<int8_t> out(2);
  const Status s = MatMulAB<int16_t, int8_t>({1, 1, 2, k}, {{1 << 30, 0}, FullRange<int8_t>()}, {p.data(), k, k, 0, 0},
                                             {v.data(), 2 * k, 2, 0, -128}, {out.data(), 2, 2, 0, 0});
  EXPECT_EQ(s.code, StatusCode::kUnsupported);
  EXPECT_EQ(s.found, int64_t{258} * 32768 * 255);
}

TEST(MatMulABt, WorstCaseInt8AtHeadDim64AndSliceBoundsChecked) {
  const int32_t k = 64;
  const std::vector<int8_t> qv(k, -128), kv(k, 127);
  std::vector<int16_t> out(1);
  const MatMulQuant q{QuantizeMultiplier(1.0f / 256.0f), FullRange<int16_t>()};
  // zp_a = 127, zp_b = -128: every product is (-255) * 255.
  Status s = MatMulABt<int8_t, int16_t>({1, 1, 1, k}, q, {qv.data(), k, k, 0, 127}, {kv.data(), k, k, 0, -128}, {out.data(), 1, 1, 0, 0});
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(out[0], static_cast<int16_t>(std::lround(-64.0 * 255 * 255 / 256.0)));
  // A slice that reaches past the buffer is refused, not read.
  s = MatMulABt<int8_t, int16_t>({2, 1, 1, k}, q, {qv.data(), k, k, k, 127}, {kv.data(), k, k, 0, -128}, {out.data(), 1, 1, 0, 0});
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(s.expected, 2 * k);
  EXPECT_EQ(s.found, k);
}

}  // namespace
}  // namespace sqhoi::ref

namespace sqhoi::kernels {
namespace {

using testing_util::RandomElem;
using testing_util::RandomInt8;
using testing_util::RandomZeroPoint;
using testing_util::Scratch;
using testing_util::Uniform;

// ---- Every variant of kernels::MatMulAB(t) against the reference ------------

SQHOI_KERNEL_VARIANT_SUITE(Variant);

struct MatMulCase {
  MatMulShape shape;
  MatMulQuant quant;
  int32_t a_row = 0, a_head = 0, b_row = 0, b_head = 0, c_row = 0, c_head = 0;
  int32_t zp_a = 0, zp_b = 0, zp_c = 0;
};

// Strided heads (row stride past the columns, heads interleaved or apart),
// edge zero points, random or tie-making requantization, sub-range clamps.
template <typename TA, typename TC>
MatMulCase RandomMatMul(std::mt19937_64& rng, bool b_transposed, int32_t m, int32_t n, int32_t k) {
  MatMulCase c;
  c.shape = {Uniform(rng, 1, 3), m, n, k};
  const int32_t b_rows = b_transposed ? n : k, b_cols = b_transposed ? k : n;
  c.a_row = k + Uniform(rng, 0, 5), c.a_head = c.a_row * m + Uniform(rng, 0, 3);
  c.b_row = b_cols + Uniform(rng, 0, 5), c.b_head = c.b_row * b_rows + Uniform(rng, 0, 3);
  c.c_row = n + Uniform(rng, 0, 5), c.c_head = c.c_row * m + Uniform(rng, 0, 3);
  if constexpr (std::is_same_v<TA, int16_t>)
    c.zp_a = Uniform(rng, 0, 5) == 0 ? Uniform(rng, -300, 300) : 0;  // non-zero: the ref fallback
  else
    c.zp_a = RandomZeroPoint(rng, std::numeric_limits<TA>::min(), std::numeric_limits<TA>::max());
  c.zp_b = RandomZeroPoint(rng);
  c.zp_c = RandomZeroPoint(rng, std::numeric_limits<TC>::min(), std::numeric_limits<TC>::max());
  const double typical = std::sqrt(static_cast<double>(k)) * (std::is_same_v<TA, int16_t> ? 9000.0 : 90.0) * 90.0;
  c.quant.output = Uniform(rng, 0, 3) == 0 ? Requantizer{1 << 30, -Uniform(rng, 0, 12)}  // exact halves: ties
                                           : testing_util::RandomRequantizer(rng, typical);
  const int32_t lo = std::numeric_limits<TC>::min(), hi = std::numeric_limits<TC>::max();
  switch (Uniform(rng, 0, 2)) {
    case 0: c.quant.activation = {lo, hi}; break;
    case 1: c.quant.activation = {c.zp_c, hi}; break;
    default: {
      const int32_t x = Uniform(rng, lo, hi), y = Uniform(rng, lo, hi);
      c.quant.activation = {std::min(x, y), std::max(x, y)};
    }
  }
  return c;
}

template <typename TA, typename TC>
void ExpectMatMulMatchesReference(std::mt19937_64& rng, bool b_transposed, const MatMulCase& mc) {
  const MatMulShape& sh = mc.shape;
  std::vector<TA> a(static_cast<size_t>(mc.a_head) * sh.heads);
  for (auto& x : a) x = RandomElem<TA>(rng);
  const std::vector<int8_t> b = RandomInt8(rng, static_cast<size_t>(mc.b_head) * sh.heads);
  std::vector<TC> want(static_cast<size_t>(mc.c_head) * sh.heads, TC{7}), got(want);
  const MatrixSlices<const TA> as{a.data(), static_cast<int64_t>(a.size()), mc.a_row, mc.a_head, mc.zp_a};
  const MatrixSlices<const int8_t> bs{b.data(), static_cast<int64_t>(b.size()), mc.b_row, mc.b_head, mc.zp_b};
  const MatrixSlices<TC> cw{want.data(), static_cast<int64_t>(want.size()), mc.c_row, mc.c_head, mc.zp_c};
  const MatrixSlices<TC> cg{got.data(), static_cast<int64_t>(got.size()), mc.c_row, mc.c_head, mc.zp_c};
  const Status sw = b_transposed ? ref::MatMulABt<TA, TC>(sh, mc.quant, as, bs, cw) : ref::MatMulAB<TA, TC>(sh, mc.quant, as, bs, cw);
  const Status sg = b_transposed ? kernels::MatMulABt<TA, TC>(testing_util::TestContext(), sh, mc.quant, as, bs, cg)
                                 : kernels::MatMulAB<TA, TC>(testing_util::TestContext(), sh, mc.quant, as, bs, cg);
  ASSERT_EQ(sw.code, sg.code) << sw.message << " / " << sg.message;
  ASSERT_STREQ(sw.message, sg.message);
  for (size_t i = 0; i < want.size(); ++i)  // untouched gaps between rows and heads must stay 7 too
    ASSERT_EQ(int{got[i]}, int{want[i]}) << (b_transposed ? "ABt" : "AB") << " element " << i << " of heads "
                                         << sh.heads << " m " << sh.m << " n " << sh.n << " k " << sh.k << " zp "
                                         << mc.zp_a << "," << mc.zp_b << "," << mc.zp_c;
}

template <typename TA, typename TC>
void MatMulRandomSuite(uint64_t seed, int cases) {
  std::mt19937_64 rng(seed);
  for (int i = 0; i < cases; ++i) {
    const bool bt = i % 2 == 0;
    const int32_t m = Uniform(rng, 1, 20), n = Uniform(rng, 1, 70), k = Uniform(rng, 1, bt ? 130 : 150);
    ExpectMatMulMatchesReference<TA, TC>(rng, bt, RandomMatMul<TA, TC>(rng, bt, m, n, k));
  }
}

TEST_P(Variant, MatMulInt8AMatchesReference) {
  MatMulRandomSuite<int8_t, int8_t>(81, 120);
  MatMulRandomSuite<int8_t, int16_t>(82, 60);
}
TEST_P(Variant, MatMulUInt8AMatchesReference) {
  MatMulRandomSuite<uint8_t, int8_t>(83, 80);
  MatMulRandomSuite<uint8_t, int16_t>(84, 40);
}
TEST_P(Variant, MatMulInt16AMatchesReference) {
  MatMulRandomSuite<int16_t, int8_t>(85, 80);
  MatMulRandomSuite<int16_t, int16_t>(86, 40);
}

// P * V as the attention op runs it: uint8 probabilities at zero point 0
// (NEON's udot path), depths and widths off the 4 / 16 / 64 blocks, 0 / 255
// one element in four, and the model's shapes.
TEST_P(Variant, MatMulUint8ProbabilitiesAtZeroPointZeroMatchReference) {
  std::mt19937_64 rng(88);
  const int32_t shapes[][3] = {{1, 1, 1}, {3, 5, 3}, {7, 17, 9}, {9, 64, 9}, {20, 65, 130}, {129, 64, 129}, {2, 130, 257}};
  for (const auto& s : shapes)
    for (int rep = 0; rep < 3; ++rep) {
      MatMulCase mc = RandomMatMul<uint8_t, int8_t>(rng, false, s[0], s[1], s[2]);
      mc.zp_a = 0;
      ExpectMatMulMatchesReference<uint8_t, int8_t>(rng, false, mc);
      MatMulCase wide = RandomMatMul<uint8_t, int16_t>(rng, false, s[0], s[1], s[2]);
      wide.zp_a = 0;
      ExpectMatMulMatchesReference<uint8_t, int16_t>(rng, false, wide);
    }
}

// The model's attention shapes (d_head 64, up to 257 tokens), shapes past
// the stack limits (reference fallback), and identical errors.
TEST_P(Variant, MatMulModelShapesLimitsAndErrorsMatchReference) {
  std::mt19937_64 rng(87);
  const int32_t shapes[][3] = {{129, 129, 64}, {9, 9, 64}, {257, 257, 64}, {5, 1100, 40}, {3, 2100, 8}, {2, 4, 5000}};
  for (const auto& s : shapes) {
    ExpectMatMulMatchesReference<int8_t, int8_t>(rng, true, RandomMatMul<int8_t, int8_t>(rng, true, s[0], s[1], s[2]));
    ExpectMatMulMatchesReference<int16_t, int8_t>(rng, false, RandomMatMul<int16_t, int8_t>(rng, false, s[0], s[2], s[1] < 257 ? s[1] : 257));
    ExpectMatMulMatchesReference<uint8_t, int8_t>(rng, false, RandomMatMul<uint8_t, int8_t>(rng, false, s[0], s[2], s[1]));
  }
  MatMulCase bad = RandomMatMul<int8_t, int8_t>(rng, true, 3, 4, 5);
  bad.c_row = 2;  // row stride below n
  ExpectMatMulMatchesReference<int8_t, int8_t>(rng, true, bad);
  MatMulCase too_deep = RandomMatMul<int16_t, int8_t>(rng, false, 1, 2, 300);  // bound: 300 * 32768 * 255 > 2^31
  ExpectMatMulMatchesReference<int16_t, int8_t>(rng, false, too_deep);
}

// ---- Scratch: the *ScratchBytes twins are exact -------------------------------

// The twins of the attention kernels size what the variants use: exactly
// enough runs, a line less is kBufferTooSmall naming the op.
TEST_P(Variant, MatMulAndSoftmaxRunInExactlyTheirScratchBytes) {
  std::mt19937_64 rng(503);
  const MatMulShape sh{2, 5, 37, 70};
  const std::vector<int8_t> a = RandomInt8(rng, 2 * 5 * 70), b = RandomInt8(rng, 2 * 37 * 70);
  std::vector<int8_t> c(2 * 5 * 37);
  const MatMulQuant q{testing_util::RandomRequantizer(rng, 3000.0), ref::FullRange<int8_t>()};
  const MatrixSlices<const int8_t> as{a.data(), static_cast<int64_t>(a.size()), 70, 5 * 70, 3};
  const MatrixSlices<const int8_t> bs{b.data(), static_cast<int64_t>(b.size()), 70, 37 * 70, -2};
  const MatrixSlices<int8_t> cs{c.data(), static_cast<int64_t>(c.size()), 37, 5 * 37, 1};
  const int64_t need = MatMulABtScratchBytes(sh, ActiveKernelVariant());
  Scratch exact(need);
  ASSERT_TRUE((kernels::MatMulABt<int8_t, int8_t>({need > 0 ? exact.data : nullptr, need, nullptr}, sh, q, as, bs, cs).ok()));
  if (need > 0) {
    const Status s = kernels::MatMulABt<int8_t, int8_t>({exact.data, need - 64, nullptr}, sh, q, as, bs, cs);
    EXPECT_EQ(s.code, StatusCode::kBufferTooSmall);
    EXPECT_NE(std::string(s.message).find("matmul"), std::string::npos) << s.message;
  }
  ref::SoftmaxParams params;
  ASSERT_TRUE(ref::MakeSoftmaxParams(0.05f, 1.0f, &params).ok());
  const ref::SoftmaxDims dims{1, 3, 300};
  const std::vector<int8_t> in = RandomInt8(rng, 3 * 300);
  std::vector<int16_t> out(3 * 300);
  const int64_t sneed = SoftmaxScratchBytes(dims, ActiveKernelVariant());
  Scratch sexact(sneed);
  ASSERT_TRUE(kernels::Softmax({sneed > 0 ? sexact.data : nullptr, sneed, nullptr}, params, {}, dims, in.data(), out.data()).ok());
  if (sneed > 0) {
    const Status s = kernels::Softmax({sexact.data, sneed - 64, nullptr}, params, {}, dims, in.data(), out.data());
    EXPECT_EQ(s.code, StatusCode::kBufferTooSmall);
    EXPECT_NE(std::string(s.message).find("softmax"), std::string::npos) << s.message;
  }
}

}  // namespace
}  // namespace sqhoi::kernels
