// Fixed-point exp and inverse square root: bit-exact against gemmlowp's
// fixedpoint.h (an independent implementation) and within stated error of
// double-precision math.
#include <gemmlowp/fixedpoint/fixedpoint.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <random>

#include "kernels/fixedpoint/fixed_point_math.hpp"

namespace sqhoi::ref {
namespace {

int32_t GemmlowpExp(int32_t a_q5_26) {
  using F5 = gemmlowp::FixedPoint<int32_t, 5>;
  return gemmlowp::exp_on_negative_values(F5::FromRaw(a_q5_26)).raw();
}

TEST(ExpOnNegativeValues, BitExactWithGemmlowpOnEveryQuarterEdgeAndRandomInputs) {
  // Every multiple of 1/4 (the barrel-shifter branch points) and its neighbours.
  for (int64_t k = 0; k <= 128; ++k) {
    for (int64_t delta = -2; delta <= 2; ++delta) {
      const int64_t a = -k * (int64_t{1} << 24) + delta;
      if (a > 0 || a < std::numeric_limits<int32_t>::min()) continue;
      ASSERT_EQ(ExpOnNegativeValues(static_cast<int32_t>(a)), GemmlowpExp(static_cast<int32_t>(a)))
          << "a=" << a;
    }
  }
  std::mt19937 rng(1);
  std::uniform_int_distribution<int32_t> any(std::numeric_limits<int32_t>::min(), 0);
  std::uniform_int_distribution<int32_t> near(-(int32_t{1} << 28), 0);  // [-4, 0]: most mass
  for (int i = 0; i < 1000000; ++i) {
    const int32_t a = (i & 1) ? any(rng) : near(rng);
    ASSERT_EQ(ExpOnNegativeValues(a), GemmlowpExp(a)) << "a=" << a;
  }
}

// Error bound (documented): |exp_fixed - exp(a)| <= 2.5e-7 absolute: the Taylor
// series stops at x^4 on |x| <= 1/8, so the next term (1/8)^5/5! = 2.5e-7 dominates.
TEST(ExpOnNegativeValues, Within2p5eMinus7OfDoubleExpOverDenseSweep) {
  double max_err = 0;
  for (int64_t a = 0; a >= std::numeric_limits<int32_t>::min(); a -= 4093) {
    const double got = ExpOnNegativeValues(static_cast<int32_t>(a)) / 2147483648.0;
    const double want = std::exp(static_cast<double>(a) / 67108864.0);
    max_err = std::max(max_err, std::abs(got - want));
  }
  EXPECT_LE(max_err, 2.5e-7);
  RecordProperty("max_abs_error", std::to_string(max_err));
  std::printf("exp max abs error %.3g\n", max_err);
  EXPECT_EQ(ExpOnNegativeValues(0), kQ31One);
  EXPECT_EQ(ExpOnNegativeValues(std::numeric_limits<int32_t>::min()), 0);  // exp(-32) < 2^-31
}

TEST(RoundingDivideByPOT64, TiesAwayFromZeroAndMatches32BitVersion) {
  EXPECT_EQ(RoundingDivideByPOT64(5, 1), 3);
  EXPECT_EQ(RoundingDivideByPOT64(-5, 1), -3);
  EXPECT_EQ(RoundingDivideByPOT64(4, 1), 2);
  EXPECT_EQ(RoundingDivideByPOT64(-7, 2), -2);
  EXPECT_EQ(RoundingDivideByPOT64(-6, 2), -2);  // -1.5 -> -2
  EXPECT_EQ(RoundingDivideByPOT64(-5, 2), -1);
  EXPECT_EQ(RoundingDivideByPOT64(int64_t{3} << 60, 62), 1);   // 0.75 -> 1
  EXPECT_EQ(RoundingDivideByPOT64(int64_t{3} << 61, 62), 2);   // 1.5 -> 2
  EXPECT_EQ(RoundingDivideByPOT64(int64_t{1} << 61, 62), 1);   // 0.5 tie -> 1
  EXPECT_EQ(RoundingDivideByPOT64(-(int64_t{1} << 61), 62), -1);
  std::mt19937 rng(2);
  std::uniform_int_distribution<int32_t> any(std::numeric_limits<int32_t>::min(),
                                             std::numeric_limits<int32_t>::max());
  for (int i = 0; i < 200000; ++i) {
    const int32_t x = any(rng);
    const int e = i % 32;
    ASSERT_EQ(RoundingDivideByPOT64(x, e), RoundingDivideByPOT(x, e)) << x << " " << e;
  }
}

double InvSqrtValue(const InvSqrtResult& r) { return std::ldexp(static_cast<double>(r.multiplier), -r.shift); }

// Error bound (documented): relative error of InvSqrt <= 2^-28, multiplier in [2^29, 2^30].
void CheckInvSqrt(int64_t v, double* max_rel) {
  const InvSqrtResult r = InvSqrt(v);
  ASSERT_GE(r.multiplier, int32_t{1} << 29) << v;
  ASSERT_LE(r.multiplier, int32_t{1} << 30) << v;
  const double want = 1.0 / std::sqrt(static_cast<long double>(v));
  const double rel = std::abs(InvSqrtValue(r) - want) / want;
  *max_rel = std::max(*max_rel, rel);
  ASSERT_LE(rel, std::ldexp(1.0, -28)) << "v=" << v;
}

TEST(InvSqrt, RelativeErrorBelowTwoToMinus28OverSweep) {
  double max_rel = 0;
  for (int64_t v = 1; v <= 1 << 20; ++v) CheckInvSqrt(v, &max_rel);  // every small value
  for (int e = 20; e < 63; ++e) {  // each power of two and its neighbours
    const int64_t p = int64_t{1} << e;
    for (int64_t dv = -3; dv <= 3; ++dv)
      CheckInvSqrt(p + dv, &max_rel);
  }
  CheckInvSqrt(std::numeric_limits<int64_t>::max(), &max_rel);
  std::mt19937_64 rng(3);
  for (int i = 0; i < 1000000; ++i) {
    const int bits = 1 + static_cast<int>(rng() % 62);
    const int64_t v = static_cast<int64_t>(rng() >> (64 - bits)) | 1;
    CheckInvSqrt(v, &max_rel);
  }
  RecordProperty("max_relative_error", std::to_string(max_rel));
  std::printf("inv sqrt max relative error %.3g\n", max_rel);
  EXPECT_EQ(InvSqrt(0).multiplier, 0);
  EXPECT_EQ(InvSqrt(-5).multiplier, 0);
  EXPECT_EQ(InvSqrt(1).multiplier, int32_t{1} << 30);  // exactly 1.0
  EXPECT_EQ(InvSqrt(4).multiplier, int32_t{1} << 30);
  EXPECT_EQ(InvSqrt(4).shift, 31);  // 0.5 = 2^30 * 2^-31
}

}  // namespace
}  // namespace sqhoi::ref
