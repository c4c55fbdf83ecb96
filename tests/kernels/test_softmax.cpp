// Integer softmax vs double-precision softmax of the same (dequantized) scores.
// Error bound (docs/numerics.md (Softmax and LayerNorm)): every unclamped output is
// within 0.55 LSB of p * 2^B (B = 15 for int16, 8 for uint8): 0.5 from the final
// rounding plus < 0.05 from exp (relative error < 3e-7), Q5.26 logits and the
// row reciprocal. An output whose exact value exceeds the type maximum equals it.
//
// Every kernel variant against the reference, bit for bit: every type,
// scale and mask, the exp step on ties and boundaries, long rows, errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "kernels/kernels.hpp"
#include "kernels/fixedpoint/fixed_point_math.hpp"
#include "kernels/softmax/softmax_params.hpp"
#include "kernels/softmax/softmax_ref.hpp"
#include "tests/kernels/random_quant.hpp"
#include "tests/kernels/variant_test.hpp"

namespace sqhoi::ref {
namespace {

constexpr double kBoundLsb = 0.55;

SoftmaxParams Params(float input_scale) {
  SoftmaxParams p;
  const Status s = MakeSoftmaxParams(input_scale, 1.0f, &p);
  EXPECT_TRUE(s.ok()) << s.message;
  return p;
}

// Double softmax over the visible keys of one row; masked keys get 0.
template <typename In>
std::vector<double> FloatSoftmax(const In* row, int keys, const std::vector<bool>& visible,
                                 float scale) {
  std::vector<double> p(keys, 0.0);
  double max_v = -1e300;
  for (int k = 0; k < keys; ++k)
    if (visible[k]) max_v = std::max(max_v, static_cast<double>(row[k]));
  double sum = 0;
  for (int k = 0; k < keys; ++k)
    if (visible[k]) sum += p[k] = std::exp((row[k] - max_v) * static_cast<double>(scale));
  for (int k = 0; k < keys; ++k) p[k] = sum > 0 ? p[k] / sum : 0.0;
  return p;
}

// Checks the documented bound; returns the max error in LSB.
template <typename Out>
double CheckRow(const Out* out, const std::vector<double>& p, int frac_bits) {
  double max_err = 0;
  const double one = std::ldexp(1.0, frac_bits);
  const double out_max = std::numeric_limits<Out>::max();
  for (size_t k = 0; k < p.size(); ++k) {
    const double exact = p[k] * one;
    if (exact > out_max + kBoundLsb) {
      EXPECT_EQ(out[k], std::numeric_limits<Out>::max()) << "key " << k;
      continue;
    }
    const double err = std::abs(out[k] - std::min(exact, out_max + 0.0));
    max_err = std::max(max_err, err);
    EXPECT_LE(err, kBoundLsb) << "key " << k << " p=" << p[k];
  }
  return max_err;
}

template <typename In, typename Out>
void RandomRowsWithinBound(int frac_bits, In lo, In hi, float scale, uint32_t seed) {
  constexpr int kKeys = 129, kQueries = 9, kHeads = 2;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int64_t> dist(lo, hi);
  std::vector<In> in(kHeads * kQueries * kKeys);
  for (auto& v : in) v = static_cast<In>(dist(rng));
  std::vector<Out> out(in.size());
  const SoftmaxDims dims{kHeads, kQueries, kKeys};
  ASSERT_TRUE(Softmax(Params(scale), SoftmaxMask{}, dims, in.data(), out.data()).ok());
  const std::vector<bool> all(kKeys, true);
  double max_err = 0;
  for (int r = 0; r < kHeads * kQueries; ++r)
    max_err = std::max(max_err, CheckRow(out.data() + r * kKeys,
                                         FloatSoftmax(in.data() + r * kKeys, kKeys, all, scale),
                                         frac_bits));
  std::printf("max error %.4f LSB (bound %.2f)\n", max_err, kBoundLsb);
}

TEST(Softmax, Int32ScoresToInt16Within0p55LsbOfFloat) {
  // Accumulator scale 2^-12 per unit: logits spread over about +-8 (up to 16 apart).
  RandomRowsWithinBound<int32_t, int16_t>(15, -(1 << 15), 1 << 15, 1.0f / 4096, 11);
  // Wide spread (about 48 logits) and a scale that is not a power of two.
  RandomRowsWithinBound<int32_t, int16_t>(15, -300000, 300000, 8.0e-5f, 12);
  // Narrow: nearly uniform attention over 129 keys.
  RandomRowsWithinBound<int32_t, int16_t>(15, -500, 500, 3.3e-4f, 13);
}

TEST(Softmax, Int8ScoresToInt16Within0p55LsbOfFloat) {
  RandomRowsWithinBound<int8_t, int16_t>(15, -128, 127, 0.0625f, 21);
  RandomRowsWithinBound<int8_t, int16_t>(15, -128, 127, 0.17f, 22);
}

TEST(Softmax, Int16ScoresToInt16AndUint8Within0p55LsbOfFloat) {
  RandomRowsWithinBound<int16_t, int16_t>(15, -32768, 32767, 1.0f / 2048, 41);
  RandomRowsWithinBound<int16_t, uint8_t>(8, -32768, 32767, 1.0f / 2048, 42);
  // Extreme int16 scores: 65535 units apart at 15.9 logits per unit.
  RandomRowsWithinBound<int16_t, int16_t>(15, -32768, 32767, 15.9f, 43);
}

TEST(Softmax, Int32AndInt8ScoresToUint8Within0p55LsbOfFloat) {
  RandomRowsWithinBound<int32_t, uint8_t>(8, -(1 << 15), 1 << 15, 1.0f / 4096, 31);
  RandomRowsWithinBound<int8_t, uint8_t>(8, -128, 127, 0.0625f, 32);
}

TEST(Softmax, PeakedRowClampsToTypeMaximum) {
  std::vector<int32_t> in(129, 0);
  in[7] = 100000;  // 100000 / 4096 = 24 logits above every other key
  std::vector<int16_t> out16(129);
  std::vector<uint8_t> out8(129);
  ASSERT_TRUE(Softmax(Params(1.0f / 4096), SoftmaxMask{}, {1, 1, 129}, in.data(), out16.data()).ok());
  ASSERT_TRUE(Softmax(Params(1.0f / 4096), SoftmaxMask{}, {1, 1, 129}, in.data(), out8.data()).ok());
  EXPECT_EQ(out16[7], 32767);
  EXPECT_EQ(out8[7], 255);
  for (int k = 0; k < 129; ++k)
    if (k != 7) {
      EXPECT_EQ(out16[k] + out8[k], 0) << k;  // exp(-24) * 2^15 < 0.5
    }
}

TEST(Softmax, EqualScoresGiveUniformRoundedProbabilities) {
  for (int keys : {1, 2, 3, 129, 130, 2048}) {
    std::vector<int8_t> in(keys, -77);
    std::vector<int16_t> out(keys);
    ASSERT_TRUE(Softmax(Params(0.1f), SoftmaxMask{}, {1, 1, keys}, in.data(), out.data()).ok());
    const long expected = std::min(32767L, std::lround(32768.0 / keys));
    for (int k = 0; k < keys; ++k) ASSERT_EQ(out[k], expected) << "keys " << keys;
  }
}

// Masked keys: their scores are never read, so any value there changes nothing.
TEST(Softmax, MaskedKeysContributeExactlyNothingBitwise) {
  constexpr int kKeys = 129;
  std::mt19937 rng(5);
  std::uniform_int_distribution<int32_t> dist(-40000, 40000);
  std::vector<int32_t> in(kKeys);
  for (auto& v : in) v = dist(rng);
  uint8_t present[kKeys];
  for (int k = 0; k < kKeys; ++k) present[k] = (k % 3 != 0 && k < 120) ? 1 : 0;
  SoftmaxMask mask;
  mask.key_present = present;
  mask.valid_keys = 110;  // additionally pads keys >= 110
  std::vector<int16_t> ref_out(kKeys), out(kKeys);
  const SoftmaxParams p = Params(1.0f / 4096);
  ASSERT_TRUE(Softmax(p, mask, {1, 1, kKeys}, in.data(), ref_out.data()).ok());
  // Compacted row of only the visible keys gives the same probabilities.
  std::vector<int32_t> compact;
  std::vector<int> where;
  for (int k = 0; k < 110; ++k)
    if (present[k]) compact.push_back(in[k]), where.push_back(k);
  std::vector<int16_t> compact_out(compact.size());
  ASSERT_TRUE(Softmax(p, SoftmaxMask{}, {1, 1, static_cast<int32_t>(compact.size())},
                      compact.data(), compact_out.data()).ok());
  for (size_t i = 0; i < where.size(); ++i) EXPECT_EQ(ref_out[where[i]], compact_out[i]);
  for (int k = 0; k < kKeys; ++k)
    if (!present[k] || k >= 110) {
      EXPECT_EQ(ref_out[k], 0) << k;
    }
  // Extreme values at masked keys: bit-identical output.
  for (int32_t extreme : {std::numeric_limits<int32_t>::max(), std::numeric_limits<int32_t>::min(), 0}) {
    std::vector<int32_t> poked = in;
    for (int k = 0; k < kKeys; ++k)
      if (!present[k] || k >= 110) poked[k] = extreme;
    ASSERT_TRUE(Softmax(p, mask, {1, 1, kKeys}, poked.data(), out.data()).ok());
    EXPECT_EQ(out, ref_out);
  }
}

TEST(Softmax, FullyMaskedRowsAreAllZero) {
  constexpr int kKeys = 129;
  std::vector<int8_t> in(kKeys, 5);
  std::vector<int16_t> out(kKeys, 123);
  SoftmaxMask by_count;
  by_count.valid_keys = 0;
  ASSERT_TRUE(Softmax(Params(0.1f), by_count, {1, 1, kKeys}, in.data(), out.data()).ok());
  for (int16_t v : out) EXPECT_EQ(v, 0);
  uint8_t none[kKeys] = {};
  SoftmaxMask by_bytes;
  by_bytes.key_present = none;
  std::fill(out.begin(), out.end(), int16_t{9});
  ASSERT_TRUE(Softmax(Params(0.1f), by_bytes, {1, 1, kKeys}, in.data(), out.data()).ok());
  for (int16_t v : out) EXPECT_EQ(v, 0);
}

TEST(Softmax, SingleValidKeyGetsAllTheMass) {
  std::vector<int32_t> in = {-5, 900, 4, std::numeric_limits<int32_t>::max()};
  SoftmaxMask mask;
  mask.valid_keys = 1;
  std::vector<int16_t> out16(4);
  std::vector<uint8_t> out8(4);
  ASSERT_TRUE(Softmax(Params(0.01f), mask, {1, 1, 4}, in.data(), out16.data()).ok());
  ASSERT_TRUE(Softmax(Params(0.01f), mask, {1, 1, 4}, in.data(), out8.data()).ok());
  EXPECT_EQ(out16, (std::vector<int16_t>{32767, 0, 0, 0}));
  EXPECT_EQ(out8, (std::vector<uint8_t>{255, 0, 0, 0}));
}

TEST(Softmax, WindowAndKeyBytesCombine) {
  constexpr int kN = 3, kT = 5, kKeys = kN * kT;
  std::vector<int32_t> in(kN * kKeys);
  for (size_t i = 0; i < in.size(); ++i) in[i] = static_cast<int32_t>((i * 7919) % 4001) - 2000;
  uint8_t present[kKeys];
  for (int k = 0; k < kKeys; ++k) present[k] = k % 4 != 1;  // drop keys 1, 5, 9, 13
  SoftmaxMask mask;
  mask.window = kT;
  mask.key_present = present;
  const SoftmaxParams p = Params(1.0f / 512);
  std::vector<int16_t> out(in.size());
  ASSERT_TRUE(Softmax(p, mask, {1, kN, kKeys}, in.data(), out.data()).ok());
  for (int n = 0; n < kN; ++n) {
    std::vector<int32_t> compact;
    std::vector<int> where;
    for (int k = n * kT; k < (n + 1) * kT; ++k)
      if (present[k]) compact.push_back(in[n * kKeys + k]), where.push_back(k);
    std::vector<int16_t> part(compact.size());
    ASSERT_TRUE(Softmax(p, SoftmaxMask{}, {1, 1, static_cast<int32_t>(compact.size())},
                        compact.data(), part.data()).ok());
    std::vector<int16_t> expect(kKeys, 0);
    for (size_t i = 0; i < where.size(); ++i) expect[where[i]] = part[i];
    EXPECT_EQ(std::vector<int16_t>(out.begin() + n * kKeys, out.begin() + (n + 1) * kKeys), expect)
        << "query " << n;
  }
}

// Geometric decoder block mask: query n sees keys [n*t, (n+1)*t) that are < valid.
TEST(Softmax, BlockWindowMatchesPerQueryCompactedRows) {
  constexpr int kN = 4, kT = 4, kKeys = kN * kT, kValid = 10, kHeads = 2;
  std::mt19937 rng(6);
  std::uniform_int_distribution<int> dist(-128, 127);
  std::vector<int8_t> in(kHeads * kN * kKeys);
  for (auto& v : in) v = static_cast<int8_t>(dist(rng));
  SoftmaxMask mask;
  mask.window = kT;
  mask.valid_keys = kValid;
  std::vector<int16_t> out(in.size());
  const SoftmaxParams p = Params(0.08f);
  ASSERT_TRUE(Softmax(p, mask, {kHeads, kN, kKeys}, in.data(), out.data()).ok());
  for (int h = 0; h < kHeads; ++h) {
    for (int n = 0; n < kN; ++n) {
      const int row = (h * kN + n) * kKeys;
      const int begin = n * kT, end = std::min((n + 1) * kT, kValid);
      std::vector<int16_t> expect(kKeys, 0);
      if (end > begin) {
        std::vector<int16_t> part(end - begin);
        ASSERT_TRUE(Softmax(p, SoftmaxMask{}, {1, 1, end - begin}, in.data() + row + begin,
                            part.data()).ok());
        std::copy(part.begin(), part.end(), expect.begin() + begin);
      }
      EXPECT_EQ(std::vector<int16_t>(out.begin() + row, out.begin() + row + kKeys), expect)
          << "head " << h << " query " << n;
    }
  }
}

// Overflow worst cases: int32 scores 2^32 - 1 apart (the largest difference), and
// the most keys (sum of exps at its maximum 2^16 * (2^31 - 1)).
TEST(Softmax, ExtremeScoresAndMaxKeysDoNotOverflow) {
  std::vector<int32_t> in = {std::numeric_limits<int32_t>::min(), std::numeric_limits<int32_t>::max(),
                             std::numeric_limits<int32_t>::min(), std::numeric_limits<int32_t>::max()};
  std::vector<int16_t> out(4);
  // Largest allowed multiplier (just under 16 logits per unit) and smallest useful one.
  for (float scale : {15.99f, 1e-12f}) {
    ASSERT_TRUE(Softmax(Params(scale), SoftmaxMask{}, {1, 1, 4}, in.data(), out.data()).ok());
    const std::vector<double> p = FloatSoftmax(in.data(), 4, std::vector<bool>(4, true), scale);
    CheckRow(out.data(), p, 15);
  }
  const int keys = kSoftmaxMaxKeys;
  std::vector<int32_t> flat(keys, std::numeric_limits<int32_t>::max());
  std::vector<int16_t> flat_out(keys);
  ASSERT_TRUE(Softmax(Params(1.0f), SoftmaxMask{}, {1, 1, keys}, flat.data(), flat_out.data()).ok());
  // 2^15 / 2^16 = 0.5 LSB exactly: 0 (exp(0) is 1 - 2^-31) is within the bound.
  CheckRow(flat_out.data(), FloatSoftmax(flat.data(), keys, std::vector<bool>(keys, true), 1.0f), 15);
  flat[0] = std::numeric_limits<int32_t>::max() - 1000;  // one key lower: checked against float
  ASSERT_TRUE(Softmax(Params(1e-3f), SoftmaxMask{}, {1, 1, keys}, flat.data(), flat_out.data()).ok());
  CheckRow(flat_out.data(), FloatSoftmax(flat.data(), keys, std::vector<bool>(keys, true), 1e-3f), 15);
}

TEST(Softmax, ProbabilitiesSumToOneWithinRounding) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int32_t> dist(-20000, 20000);
  std::vector<int32_t> in(129);
  std::vector<int16_t> out(129);
  for (int trial = 0; trial < 50; ++trial) {
    for (auto& v : in) v = dist(rng);
    ASSERT_TRUE(Softmax(Params(1.0f / 2048), SoftmaxMask{}, {1, 1, 129}, in.data(), out.data()).ok());
    long sum = 0;
    for (int16_t v : out) sum += v;
    EXPECT_LE(std::abs(sum - 32768), 129 / 2 + 1);
  }
}

TEST(Softmax, RejectsBadArgumentsWithNamedErrors) {
  std::vector<int8_t> in(8, 0);
  std::vector<int16_t> out(8);
  const SoftmaxParams p = Params(0.1f);
  EXPECT_EQ(Softmax(p, {}, {1, 1, 8}, static_cast<const int8_t*>(nullptr), out.data()).code,
            StatusCode::kInvalidArgument);
  EXPECT_EQ(Softmax(p, {}, {1, 0, 8}, in.data(), out.data()).code, StatusCode::kInvalidArgument);
  EXPECT_EQ(Softmax(p, {}, {1, 1, kSoftmaxMaxKeys + 1}, in.data(), out.data()).code,
            StatusCode::kUnsupported);
  SoftmaxMask wide;
  wide.window = 3;
  const Status s = Softmax(p, wide, {1, 4, 8}, in.data(), out.data());
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  EXPECT_STREQ(s.message, "softmax: mask window * queries exceeds keys");
  EXPECT_EQ(s.found, 12);
  SoftmaxMask negative;
  negative.valid_keys = -1;
  EXPECT_FALSE(Softmax(p, negative, {1, 1, 8}, in.data(), out.data()).ok());
  SoftmaxParams zero;
  EXPECT_FALSE(Softmax(zero, {}, {1, 1, 8}, in.data(), out.data()).ok());
  SoftmaxParams made;
  EXPECT_FALSE(MakeSoftmaxParams(0.0f, 1.0f, &made).ok());
  EXPECT_FALSE(MakeSoftmaxParams(16.0f, 1.0f, &made).ok());
  EXPECT_FALSE(MakeSoftmaxParams(std::nanf(""), 1.0f, &made).ok());
  EXPECT_FALSE(MakeSoftmaxParams(1e-30f, 1.0f, &made).ok());
}

}  // namespace
}  // namespace sqhoi::ref

namespace sqhoi::kernels {
namespace {

using testing_util::RandomElem;
using testing_util::Uniform;

// ---- Every variant of kernels::Softmax against the reference ----------------

SQHOI_KERNEL_VARIANT_SUITE(Variant);

// Random rows of every input/output type: scales from 2^-12 to 16 logits per
// input unit (exps flushing to zero, single-key saturation at the output
// maximum), ties, extremes of the input type, and every mask rule.
template <typename In, typename Out>
void ExpectSoftmaxMatchesReference(uint64_t seed, int cases) {
  std::mt19937_64 rng(seed);
  for (int i = 0; i < cases; ++i) {
    ref::SoftmaxDims dims{Uniform(rng, 1, 3), Uniform(rng, 1, 9), Uniform(rng, 1, 140)};
    if (i % 17 == 0) dims.keys = 16 * Uniform(rng, 1, 4);  // whole vectors
    const size_t n = static_cast<size_t>(dims.batches) * dims.queries * dims.keys;
    std::vector<In> in(n);
    const int32_t spread = Uniform(rng, 0, 3) == 0 ? 3 : std::numeric_limits<In>::max();  // small spread: many ties
    for (auto& x : in) {
      if constexpr (std::is_same_v<In, int32_t>)
        x = Uniform(rng, 0, 7) == 0 ? (Uniform(rng, 0, 1) ? INT32_MAX : INT32_MIN) : Uniform(rng, -spread, spread);
      else
        x = Uniform(rng, 0, 7) == 0 ? RandomElem<In>(rng) : static_cast<In>(Uniform(rng, -spread, spread));
    }
    ref::SoftmaxParams params;
    ASSERT_TRUE(ref::MakeSoftmaxParams(std::exp2(static_cast<float>(Uniform(rng, -120, 35)) / 10.0f) /
                                           (std::is_same_v<In, int32_t> ? 65536.0f : 1.0f),
                                       1.0f, &params).ok());
    std::vector<uint8_t> present(static_cast<size_t>(dims.keys));
    for (auto& p : present) p = static_cast<uint8_t>(Uniform(rng, 0, 3) != 0);
    ref::SoftmaxMask mask;
    if (Uniform(rng, 0, 2) == 0) mask.key_present = present.data();
    if (Uniform(rng, 0, 2) == 0) mask.valid_keys = Uniform(rng, 0, dims.keys + 2);
    if (Uniform(rng, 0, 3) == 0) mask.window = Uniform(rng, 0, dims.keys / dims.queries);
    std::vector<Out> want(n, Out{3}), got(n, Out{5});
    const Status sw = ref::Softmax(params, mask, dims, in.data(), want.data());
    const Status sg = kernels::Softmax(testing_util::TestContext(), params, mask, dims, in.data(), got.data());
    ASSERT_EQ(sw.code, sg.code);
    ASSERT_TRUE(sw.ok()) << sw.message;
    for (size_t e = 0; e < n; ++e)
      ASSERT_EQ(int64_t{got[e]}, int64_t{want[e]}) << "softmax element " << e << " of " << dims.batches << "x"
                                                   << dims.queries << "x" << dims.keys << " case " << i;
  }
}

TEST_P(Variant, SoftmaxMatchesReferenceForEveryTypeScaleAndMask) {
  ExpectSoftmaxMatchesReference<int8_t, int16_t>(91, 150);
  ExpectSoftmaxMatchesReference<int16_t, int16_t>(92, 100);
  ExpectSoftmaxMatchesReference<int32_t, int16_t>(93, 100);
  ExpectSoftmaxMatchesReference<int8_t, uint8_t>(94, 100);
  ExpectSoftmaxMatchesReference<int16_t, uint8_t>(95, 60);
  ExpectSoftmaxMatchesReference<int32_t, uint8_t>(96, 60);
}

// The exp step on its own: exact rounding ties of RoundingDivideByPOT64
// (multiplier 2^30, so diff * m / 2^(31 - shift) lands on halves), the -32
// logit cut-off, every bit of k/4, and |diff| up to 2^32.
TEST_P(Variant, SoftmaxExpOfDiffMatchesReferenceOnTiesAndBoundaries) {
  std::vector<int64_t> diffs;
  for (int64_t t = 0; t < 300; ++t) diffs.push_back(-t);
  for (int64_t t = 0; t < 200; ++t) diffs.push_back(-32 - 64 * t), diffs.push_back(-(int64_t{1} << 32) + t);
  std::mt19937_64 rng(98);
  for (int t = 0; t < 2000; ++t) diffs.push_back(-static_cast<int64_t>(rng() % (uint64_t{1} << Uniform(rng, 1, 32))));
  std::vector<Requantizer> scales = {{1 << 30, -5}, {1 << 30, 0}, {1 << 30, -20}, {1 << 30, 30}, {1 << 30, -31}};
  for (int t = 0; t < 20; ++t) scales.push_back({Uniform(rng, 1 << 30, INT32_MAX), Uniform(rng, -31, 30)});
  std::vector<int32_t> got(diffs.size());
  for (const Requantizer& s : scales) {
    if (!SoftmaxExpOfDiffForTest(diffs.data(), static_cast<int32_t>(diffs.size()), s, got.data()))
      GTEST_SKIP() << "no SIMD softmax in this variant";
    for (size_t i = 0; i < diffs.size(); ++i) {
      const int64_t scaled = ref::RoundingDivideByPOT64(diffs[i] * s.multiplier, 31 - s.shift);
      const int32_t want = scaled < INT32_MIN ? 0 : ref::ExpOnNegativeValues(static_cast<int32_t>(scaled));
      ASSERT_EQ(got[i], want) << "diff " << diffs[i] << " multiplier " << s.multiplier << " shift " << s.shift;
    }
  }
}

TEST_P(Variant, SoftmaxErrorsAndLongRowsMatchReference) {
  ref::SoftmaxParams params;
  ASSERT_TRUE(ref::MakeSoftmaxParams(1.0f / 64, 1.0f, &params).ok());
  std::vector<int8_t> in(5000);
  std::mt19937_64 rng(97);
  for (auto& x : in) x = RandomElem<int8_t>(rng);
  std::vector<int16_t> want(5000), got(5000);
  ASSERT_TRUE(ref::Softmax(params, {}, {1, 1, 5000}, in.data(), want.data()).ok());  // past the SIMD buffer
  ASSERT_TRUE(kernels::Softmax(testing_util::TestContext(), params, {}, {1, 1, 5000}, in.data(), got.data()).ok());
  EXPECT_EQ(got, want);
  ref::SoftmaxMask bad;
  bad.window = 3;
  const Status sw = ref::Softmax(params, bad, {1, 4, 10}, in.data(), want.data());
  const Status sg = kernels::Softmax(testing_util::TestContext(), params, bad, {1, 4, 10}, in.data(), got.data());
  EXPECT_EQ(sg.code, StatusCode::kInvalidArgument);
  EXPECT_STREQ(sg.message, sw.message);
  EXPECT_EQ(sg.found, sw.found);
}

}  // namespace
}  // namespace sqhoi::kernels
