// Attention matmuls (Q*K^T and P*V, per head, strided head slices) bit for bit
// against a straightforward int64 formula with TFLite requantization, for
// every supported type combination, plus the accumulator limits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "kernels/matmul/matmul_ref.hpp"
#include "tests/kernels/random_quant.hpp"
#include "tests/kernels/tflite_oracle.hpp"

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
