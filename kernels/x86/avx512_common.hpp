// AVX-512 helpers shared by the VNNI convolution files: TFLite requantization
// on 16 lanes, the clamp, the fused residual ADD and the vpdpbusd / vpdpwssd
// wrappers.
// Only for translation units compiled with -mavx512{f,bw,vl,dq,vnni}; all in
// an anonymous namespace so no copy can be linked into generic code.
#pragma once

#include <immintrin.h>

#include <cstdint>

#include "kernels/simd/conv_job.hpp"

namespace sqhoi::simd {
namespace {

inline __m512i Broadcast(int32_t v) { return _mm512_set1_epi32(v); }

// TFLite MultiplyByQuantizedMultiplier on 16 lanes, per-lane parameters
// (multiplier >= 0, left shift in [0, 30], right shift in [0, 31]);
// `mask` = 2^right - 1. kLeftShift = false: every left shift is 0.
template <bool kLeftShift = true>
inline __m512i MultiplyByQuantizedMultiplier16(__m512i x, __m512i multiplier, __m512i left, __m512i right,
                                               __m512i mask) {
  __m512i v = x;
  if (kLeftShift) {  // saturating left shift: overflow iff shifting back loses bits
    v = _mm512_sllv_epi32(x, left);
    const __mmask16 overflow = _mm512_cmpneq_epi32_mask(_mm512_srav_epi32(v, left), x);
    const __mmask16 negative = _mm512_movepi32_mask(x);
    const __m512i saturated =
        _mm512_mask_blend_epi32(negative, _mm512_set1_epi32(INT32_MAX), _mm512_set1_epi32(INT32_MIN));
    v = _mm512_mask_mov_epi32(v, overflow, saturated);
  }
  // Rounding doubling high mul = floor((v*m + 2^30) / 2^31); m >= 0 excludes
  // the INT32_MIN^2 saturation. Low 32 bits of a 64-bit >> 31 = bits 31..62.
  const __m512i nudge = _mm512_set1_epi64(int64_t{1} << 30);
  const __m512i even = _mm512_srli_epi64(_mm512_add_epi64(_mm512_mul_epi32(v, multiplier), nudge), 31);
  const __m512i odd = _mm512_srli_epi64(
      _mm512_add_epi64(_mm512_mul_epi32(_mm512_srli_epi64(v, 32), _mm512_srli_epi64(multiplier, 32)), nudge), 31);
  const __m512i high = _mm512_mask_blend_epi32(0xAAAA, even, _mm512_slli_epi64(odd, 32));
  // Rounding divide by 2^right, ties away from zero (mask / threshold form).
  const __m512i remainder = _mm512_and_si512(high, mask);
  const __m512i threshold = _mm512_add_epi32(_mm512_srai_epi32(mask, 1), _mm512_srli_epi32(high, 31));
  const __m512i quotient = _mm512_srav_epi32(high, right);
  return _mm512_mask_add_epi32(quotient, _mm512_cmpgt_epi32_mask(remainder, threshold), quotient,
                               _mm512_set1_epi32(1));
}

inline __m512i RightShiftMask(__m512i right) {
  const __m512i one = _mm512_set1_epi32(1);
  return _mm512_sub_epi32(_mm512_sllv_epi32(one, right), one);
}

inline __m512i MultiplyByQuantizedMultiplier16(__m512i x, __m512i multiplier, __m512i left, __m512i right) {
  return MultiplyByQuantizedMultiplier16<true>(x, multiplier, left, right, RightShiftMask(right));
}

// clamp(x + zp, lo, hi) without overflow: clamp to [lo - zp, hi - zp] first.
inline __m512i ClampAddZeroPoint16(__m512i x, int32_t zp, int32_t lo, int32_t hi) {
  x = _mm512_max_epi32(x, _mm512_set1_epi32(lo - zp));
  x = _mm512_min_epi32(x, _mm512_set1_epi32(hi - zp));
  return _mm512_add_epi32(x, _mm512_set1_epi32(zp));
}

// TFLite ADD of the conv result x (input1) and the residual r (input2), clamped.
inline __m512i ResidualAdd16(__m512i x, __m512i r, const ResidualAdd& ra) {
  const __m512i ls = Broadcast(ra.left_shift);
  const __m512i a = _mm512_sllv_epi32(_mm512_sub_epi32(x, Broadcast(ra.input1_zero_point)), ls);
  const __m512i b = _mm512_sllv_epi32(_mm512_sub_epi32(r, Broadcast(ra.input2_zero_point)), ls);
  const auto apply = [](__m512i v, int32_t mult, int32_t shift) {
    return MultiplyByQuantizedMultiplier16(v, Broadcast(mult), Broadcast(shift > 0 ? shift : 0),
                                           Broadcast(shift > 0 ? 0 : -shift));
  };
  const __m512i sum = _mm512_add_epi32(apply(a, ra.input1_multiplier, ra.input1_shift),
                                       apply(b, ra.input2_multiplier, ra.input2_shift));
  return ClampAddZeroPoint16(apply(sum, ra.output_multiplier, ra.output_shift), ra.output_zero_point, ra.min, ra.max);
}

// acc += u8 a x s8 w, 4-wide. Inline asm keeps GCC 12 from copying the
// accumulator around each intrinsic (measured: 2-3 extra moves per vpdpbusd).
inline __m512i Dpbusd(__m512i acc, __m512i a, __m512i w) {
  __asm__("vpdpbusd %2, %1, %0" : "+v"(acc) : "v"(a), "v"(w));
  return acc;
}

// acc += s16 a x s16 w, pairwise (16x8: int16 activations, widened weights).
inline __m512i Dpwssd(__m512i acc, __m512i a, __m512i w) {
  __asm__("vpdpwssd %2, %1, %0" : "+v"(acc) : "v"(a), "v"(w));
  return acc;
}

}  // namespace
}  // namespace sqhoi::simd
