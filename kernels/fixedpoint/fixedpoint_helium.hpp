// The fixed-point primitives of kernels/quant.hpp on 4 MVE (Helium) int32
// lanes, under the scalar names (see fixedpoint_avx512.hpp). MVE has the
// NEON instructions whose rounding is the contract, under the same names:
// VQRDMULH is SaturatingRoundingDoublingHighMul, VQSHL the saturating left
// shift, VRSHL after gemmlowp's negative-value fixup RoundingDivideByPOT.
// Right shifts are passed negated (VRSHL's convention). All in an anonymous
// namespace (see fixedpoint_avx512.hpp).
#pragma once

#include <arm_mve.h>

#include <cstdint>

namespace sqhoi::simd {
namespace {

inline int32x4_t SaturatingRoundingDoublingHighMul(int32x4_t a, int32x4_t b) { return vqrdmulhq_s32(a, b); }

// x / 2^-exponent_neg rounded to nearest, ties away from zero; exponent_neg in [-31, 0].
inline int32x4_t RoundingDivideByPOT(int32x4_t x, int32x4_t exponent_neg) {
  const int32x4_t fixup = vshrq_n_s32(vandq_s32(x, exponent_neg), 31);  // -1 iff x < 0 and a shift happens
  return vrshlq_s32(vqaddq_s32(x, fixup), exponent_neg);
}

inline int32x4_t SaturatingLeftShift(int32x4_t x, int32x4_t shift) { return vqshlq_s32(x, shift); }

// TFLite MultiplyByQuantizedMultiplier: left shift in [0, 30], right_neg = -right shift in [-31, 0].
inline int32x4_t MultiplyByQuantizedMultiplier(int32x4_t x, int32x4_t multiplier, int32x4_t left, int32x4_t right_neg) {
  return RoundingDivideByPOT(SaturatingRoundingDoublingHighMul(SaturatingLeftShift(x, left), multiplier), right_neg);
}

// One (multiplier, shift) for every lane, shift in [-31, 30] as in quant.hpp:
// the general-register operand forms (VQSHL, VQRDMULH, VRSHL by Rm), so the
// constants take no q register; the fixup is -1 for x < 0 only if a right
// shift happens (times 0 or 1).
inline int32x4_t MultiplyByQuantizedMultiplier(int32x4_t x, int32_t multiplier, int32_t shift) {
  const int32_t left = shift > 0 ? shift : 0, right = shift > 0 ? 0 : -shift;
  x = vqrdmulhq_n_s32(vqshlq_r_s32(x, left), multiplier);
  const int32x4_t fixup = vmulq_n_s32(vshrq_n_s32(x, 31), right != 0 ? 1 : 0);
  return vrshlq_n_s32(vqaddq_s32(x, fixup), -right);
}

// Clamp(x + zp, lo, hi) without overflow.
inline int32x4_t ClampAddZeroPoint(int32x4_t x, int32_t zp, int32_t lo, int32_t hi) {
  x = vmaxq_s32(x, vdupq_n_s32(lo - zp));
  x = vminq_s32(x, vdupq_n_s32(hi - zp));
  return vaddq_s32(x, vdupq_n_s32(zp));
}

}  // namespace
}  // namespace sqhoi::simd
