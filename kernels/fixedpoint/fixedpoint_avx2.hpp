// The fixed-point primitives of kernels/quant.hpp on 8 AVX2 int32 lanes,
// under the scalar names (see fixedpoint_avx512.hpp). Only for translation
// units compiled with -mavx2; all in an anonymous namespace.
#pragma once

#include <immintrin.h>

#include <cstdint>

namespace sqhoi::simd {
namespace {

inline __m256i Broadcast(int32_t v) { return _mm256_set1_epi32(v); }

// round(a * b / 2^31), ties up, INT32_MIN * INT32_MIN -> INT32_MAX (see fixedpoint_avx512.hpp).
inline __m256i SaturatingRoundingDoublingHighMul(__m256i a, __m256i b) {
  const __m256i nudge = _mm256_set1_epi64x(int64_t{1} << 30);
  const __m256i even = _mm256_srli_epi64(_mm256_add_epi64(_mm256_mul_epi32(a, b), nudge), 31);
  const __m256i odd = _mm256_srli_epi64(
      _mm256_add_epi64(_mm256_mul_epi32(_mm256_srli_epi64(a, 32), _mm256_srli_epi64(b, 32)), nudge), 31);
  const __m256i high = _mm256_blend_epi32(even, _mm256_slli_epi64(odd, 32), 0xAA);
  const __m256i min = Broadcast(INT32_MIN);
  const __m256i both_min = _mm256_and_si256(_mm256_cmpeq_epi32(a, min), _mm256_cmpeq_epi32(b, min));
  return _mm256_blendv_epi8(high, Broadcast(INT32_MAX), both_min);
}

// x / 2^exponent rounded to nearest, ties away from zero, per-lane exponent in [0, 31].
inline __m256i RoundingDivideByPOT(__m256i x, __m256i exponent) {
  const __m256i one = Broadcast(1);
  const __m256i mask = _mm256_sub_epi32(_mm256_sllv_epi32(one, exponent), one);
  const __m256i remainder = _mm256_and_si256(x, mask);
  const __m256i threshold = _mm256_add_epi32(_mm256_srai_epi32(mask, 1), _mm256_srli_epi32(x, 31));
  const __m256i quotient = _mm256_srav_epi32(x, exponent);
  return _mm256_sub_epi32(quotient, _mm256_cmpgt_epi32(remainder, threshold));  // true lanes are -1
}

// x * 2^shift saturated to int32, per-lane shift in [0, 30].
inline __m256i SaturatingLeftShift(__m256i x, __m256i shift) {
  const __m256i v = _mm256_sllv_epi32(x, shift);
  const __m256i overflow = _mm256_xor_si256(_mm256_cmpeq_epi32(_mm256_srav_epi32(v, shift), x), Broadcast(-1));
  // x < 0 -> INT32_MIN, else INT32_MAX: INT32_MAX ^ (x >> 31).
  const __m256i saturated = _mm256_xor_si256(Broadcast(INT32_MAX), _mm256_srai_epi32(x, 31));
  return _mm256_blendv_epi8(v, saturated, overflow);
}

// TFLite MultiplyByQuantizedMultiplier with per-lane left shift [0, 30] and right shift [0, 31].
inline __m256i MultiplyByQuantizedMultiplier(__m256i x, __m256i multiplier, __m256i left, __m256i right) {
  return RoundingDivideByPOT(SaturatingRoundingDoublingHighMul(SaturatingLeftShift(x, left), multiplier), right);
}

// One (multiplier, shift) for every lane, shift in [-31, 30] as in quant.hpp.
inline __m256i MultiplyByQuantizedMultiplier(__m256i x, int32_t multiplier, int32_t shift) {
  return MultiplyByQuantizedMultiplier(x, Broadcast(multiplier), Broadcast(shift > 0 ? shift : 0),
                                       Broadcast(shift > 0 ? 0 : -shift));
}

// Clamp(x + zp, lo, hi) without overflow.
inline __m256i ClampAddZeroPoint(__m256i x, int32_t zp, int32_t lo, int32_t hi) {
  x = _mm256_max_epi32(x, Broadcast(lo - zp));
  x = _mm256_min_epi32(x, Broadcast(hi - zp));
  return _mm256_add_epi32(x, Broadcast(zp));
}

}  // namespace
}  // namespace sqhoi::simd
