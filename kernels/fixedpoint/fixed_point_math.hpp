// Fixed-point exp and inverse square root used by softmax and LayerNorm.
// Scalar reference: every optimized variant must reproduce these bits.
// Formats: Qm.n = int32 with n fractional bits (Q5.26: value = raw / 2^26).
#pragma once

#include <cstdint>
#include <limits>

#include "kernels/quant.hpp"

namespace sqhoi::ref {

// x / 2^exponent rounded to nearest, ties away from zero (RoundingDivideByPOT
// widened to int64). exponent in [0, 62].
constexpr int64_t RoundingDivideByPOT64(int64_t x, int exponent) {
  if (exponent == 0) return x;
  const int64_t mask = (int64_t{1} << exponent) - 1;
  const int64_t remainder = x & mask;
  const int64_t threshold = (mask >> 1) + (x < 0 ? 1 : 0);
  return (x >> exponent) + (remainder > threshold ? 1 : 0);
}

inline constexpr int kExpInputFracBits = 26;  // exp input is Q5.26: [-32, 0]
inline constexpr int32_t kQ31One = std::numeric_limits<int32_t>::max();  // 1.0 in Q0.31, saturated

// exp(a) for a in [-1/4, 0), a and result in Q0.31. Taylor series to x^4 around
// -1/8 (|x| <= 1/8): the dropped x^5/120 term bounds the error by 2.5e-7
// absolute (measured 2.28e-7 over [-32, 0] in test_fixed_point_math).
constexpr int32_t ExpOnMinusQuarterToZero(int32_t a_q31) {
  constexpr int32_t kExpMinusEighth = 1895147668;  // round(exp(-1/8) * 2^31)
  constexpr int32_t kOneThird = 715827883;         // round(2^31 / 3)
  const int32_t x = a_q31 + (int32_t{1} << 28);    // a + 1/8, in [-1/8, 1/8)
  const int32_t x2 = SaturatingRoundingDoublingHighMul(x, x);
  const int32_t x3 = SaturatingRoundingDoublingHighMul(x2, x);
  const int32_t x4 = SaturatingRoundingDoublingHighMul(x2, x2);
  // x^2/2 + x^3/6 + x^4/24 = ((x^4/4 + x^3) / 3 + x^2) / 2
  const int32_t x4_over_4 = RoundingDivideByPOT(x4, 2);
  const int32_t poly = RoundingDivideByPOT(
      SaturatingRoundingDoublingHighMul(x4_over_4 + x3, kOneThird) + x2, 1);
  return kExpMinusEighth + SaturatingRoundingDoublingHighMul(kExpMinusEighth, x + poly);
}

// exp(a) for a <= 0: a in Q5.26 (so a >= -32), result in Q0.31 (exp(0) gives
// kQ31One). a = f + (-k/4) with f in [-1/4, 0): exp(f) times one constant
// exp(-2^j/4) per set bit of k. Same algorithm as gemmlowp's
// exp_on_negative_values<int32, 5>; test_fixed_point_math checks it bit for bit.
constexpr int32_t ExpOnNegativeValues(int32_t a_q5_26) {
  if (a_q5_26 == 0) return kQ31One;
  constexpr int32_t kQuarter = int32_t{1} << (kExpInputFracBits - 2);
  const int32_t frac_minus_quarter = (a_q5_26 & (kQuarter - 1)) - kQuarter;  // in [-1/4, 0)
  // Q5.26 -> Q0.31 is an exact shift by 5 for values in [-1/4, 0).
  int32_t result = ExpOnMinusQuarterToZero(frac_minus_quarter * 32);
  const int32_t remainder = frac_minus_quarter - a_q5_26;  // k/4 >= 0, in Q5.26
  // round(exp(-2^j / 4) * 2^31) for j = 0..6 (exp(-1/4) .. exp(-16)).
  constexpr int32_t kExpMinusPow2Quarter[7] = {1672461947, 1302514674, 790015084, 290630308,
                                                39332535,   720401,     242};
  for (int j = 0; j < 7; ++j) {
    if (remainder & (kQuarter << j))
      result = SaturatingRoundingDoublingHighMul(result, kExpMinusPow2Quarter[j]);
  }
  return result;
}

// 1/sqrt(v) for v >= 1 as a normalized fixed-point value:
// 1/sqrt(v) ~= multiplier * 2^-shift with multiplier in [2^29, 2^30] (Q1.30 of a
// value in [1/2, 1]). Relative error <= 2^-28 over all v >= 1 (measured 3.0e-9
// in test_fixed_point_math).
struct InvSqrtResult {
  int32_t multiplier = 0;
  int32_t shift = 0;
};

// Normalize v = x * 4^e with x in [1, 4) (Q2.30), then four Newton steps
// y <- y * (3 - x*y^2) / 2 from the chord y0 = 1 - (x-1)/6 (always above
// 1/sqrt(x), so x*y0^2 < 3 and the iteration converges monotonically from above).
constexpr InvSqrtResult InvSqrt(int64_t v) {
  if (v <= 0) return {0, 0};
  // Bit length of v; e = floor((bits-1)/2) so that v / 4^e lies in [1, 4).
  int bits = 0;
  for (uint64_t t = static_cast<uint64_t>(v); t != 0; t >>= 1) ++bits;
  const int e = (bits - 1) / 2;
  // x = v / 4^e in Q2.30 (uint64, < 2^32); right shifts drop bits only for v >= 2^32.
  const int rescale = 30 - 2 * e;
  const uint64_t x = rescale >= 0 ? static_cast<uint64_t>(v) << rescale
                                  : static_cast<uint64_t>(v) >> -rescale;
  constexpr uint64_t kOne = uint64_t{1} << 30;
  uint64_t y = kOne - (x - kOne) / 6;  // Q1.30, in [1/2, 1]
  for (int i = 0; i < 4; ++i) {
    const uint64_t y2 = (y * y) >> 30;    // Q2.30, <= 2^30
    const uint64_t xy2 = (x * y2) >> 30;  // Q2.30, in [1, 3)
    y = (y * (3 * kOne - xy2)) >> 31;
  }
  if (y > kOne) y = kOne;
  // 1/sqrt(v) = y * 2^-30 * 2^-e
  return {static_cast<int32_t>(y), 30 + e};
}

}  // namespace sqhoi::ref
