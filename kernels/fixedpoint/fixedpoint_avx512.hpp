// The fixed-point primitives of kernels/quant.hpp and fixed_point_math.hpp on
// AVX-512 lanes, under the same names (gemmlowp's model: the scalar function
// is the contract, this header implements it per lane with the same bits).
// 32-bit primitives work on 16 int32 lanes, the *64 ones on 8 int64 lanes.
// Only for translation units compiled with -mavx512{f,bw,vl,dq}; everything
// is in an anonymous namespace so no copy can be linked into generic code.
#pragma once

#include <immintrin.h>

#include <cstdint>

namespace sqhoi::simd {
namespace {

inline __m512i Broadcast(int32_t v) { return _mm512_set1_epi32(v); }
inline __m512i Broadcast64(int64_t v) { return _mm512_set1_epi64(v); }

// round(a * b / 2^31), ties up, INT32_MIN * INT32_MIN -> INT32_MAX, as
// floor((a*b + 2^30) / 2^31) (equal to gemmlowp's truncating form for both
// signs) from two vpmuldq on the even and odd lanes.
inline __m512i SaturatingRoundingDoublingHighMul(__m512i a, __m512i b) {
  const __m512i nudge = Broadcast64(int64_t{1} << 30);
  const __m512i even = _mm512_srli_epi64(_mm512_add_epi64(_mm512_mul_epi32(a, b), nudge), 31);
  const __m512i odd = _mm512_srli_epi64(
      _mm512_add_epi64(_mm512_mul_epi32(_mm512_srli_epi64(a, 32), _mm512_srli_epi64(b, 32)), nudge), 31);
  const __m512i high = _mm512_mask_blend_epi32(0xAAAA, even, _mm512_slli_epi64(odd, 32));
  const __m512i min = Broadcast(INT32_MIN);
  const __mmask16 both_min = _mm512_cmpeq_epi32_mask(a, min) & _mm512_cmpeq_epi32_mask(b, min);
  return _mm512_mask_mov_epi32(high, both_min, Broadcast(INT32_MAX));
}

// SaturatingRoundingDoublingHighMul for b >= 0, as every requantizer's
// multiplier is (CheckRequantizer, kernels/params.hpp): b is never INT32_MIN,
// so the INT32_MIN * INT32_MIN saturation cannot occur and is not tested for
// (two compares and a masked move per call, measured 2-8% of the conv, linear
// and add kernels' time; docs/bench.md).
inline __m512i SaturatingRoundingDoublingHighMulNonNegative(__m512i a, __m512i b) {
  const __m512i nudge = Broadcast64(int64_t{1} << 30);
  const __m512i even = _mm512_srli_epi64(_mm512_add_epi64(_mm512_mul_epi32(a, b), nudge), 31);
  const __m512i odd = _mm512_srli_epi64(
      _mm512_add_epi64(_mm512_mul_epi32(_mm512_srli_epi64(a, 32), _mm512_srli_epi64(b, 32)), nudge), 31);
  return _mm512_mask_blend_epi32(0xAAAA, even, _mm512_slli_epi64(odd, 32));
}

// x / 2^exponent rounded to nearest, ties away from zero, per-lane exponent
// in [0, 31]; `mask` = 2^exponent - 1 (RightShiftMask) when precomputed.
inline __m512i RoundingDivideByPOT(__m512i x, __m512i exponent, __m512i mask) {
  const __m512i threshold = _mm512_add_epi32(_mm512_srai_epi32(mask, 1), _mm512_srli_epi32(x, 31));
  const __m512i q = _mm512_srav_epi32(x, exponent);
  return _mm512_mask_add_epi32(q, _mm512_cmpgt_epi32_mask(_mm512_and_si512(x, mask), threshold), q, Broadcast(1));
}

inline __m512i RightShiftMask(__m512i exponent) {
  const __m512i one = Broadcast(1);
  return _mm512_sub_epi32(_mm512_sllv_epi32(one, exponent), one);
}

inline __m512i RoundingDivideByPOT(__m512i x, __m512i exponent) {
  return RoundingDivideByPOT(x, exponent, RightShiftMask(exponent));
}

// The same with a compile-time exponent in [1, 31].
template <int kExponent>
inline __m512i RoundingDivideByPOT(__m512i x) {
  const __m512i mask = Broadcast((int32_t{1} << kExponent) - 1);
  const __m512i threshold = _mm512_add_epi32(Broadcast(((int32_t{1} << kExponent) - 1) >> 1), _mm512_srli_epi32(x, 31));
  const __m512i q = _mm512_srai_epi32(x, kExponent);
  return _mm512_mask_add_epi32(q, _mm512_cmpgt_epi32_mask(_mm512_and_si512(x, mask), threshold), q, Broadcast(1));
}

// ref::RoundingDivideByPOT64 on 8 int64 lanes, exponent in [1, 62].
inline __m512i RoundingDivideByPOT64(__m512i x, int exponent) {
  const int64_t m = (int64_t{1} << exponent) - 1;
  const __m512i threshold = _mm512_add_epi64(Broadcast64(m >> 1), _mm512_srli_epi64(x, 63));
  const __m512i q = _mm512_srav_epi64(x, Broadcast64(exponent));
  return _mm512_mask_add_epi64(q, _mm512_cmpgt_epi64_mask(_mm512_and_si512(x, Broadcast64(m)), threshold), q,
                               Broadcast64(1));
}

// x * 2^shift saturated to int32, per-lane shift in [0, 30]: overflow iff
// shifting back loses bits.
inline __m512i SaturatingLeftShift(__m512i x, __m512i shift) {
  const __m512i v = _mm512_sllv_epi32(x, shift);
  const __mmask16 overflow = _mm512_cmpneq_epi32_mask(_mm512_srav_epi32(v, shift), x);
  const __m512i saturated =
      _mm512_mask_blend_epi32(_mm512_movepi32_mask(x), Broadcast(INT32_MAX), Broadcast(INT32_MIN));
  return _mm512_mask_mov_epi32(v, overflow, saturated);
}

// TFLite MultiplyByQuantizedMultiplier with per-lane parameters: left shift
// (saturating) in [0, 30], rounding high mul, rounding right shift in [0, 31]
// (`mask` = RightShiftMask(right)). kLeftShift = false: every left shift is 0.
template <bool kLeftShift = true>
inline __m512i MultiplyByQuantizedMultiplier(__m512i x, __m512i multiplier, __m512i left, __m512i right,
                                             __m512i mask) {
  const __m512i v = kLeftShift ? SaturatingLeftShift(x, left) : x;
  return RoundingDivideByPOT(SaturatingRoundingDoublingHighMul(v, multiplier), right, mask);
}

// The same for multiplier >= 0 (a requantizer that passed CheckRequantizer:
// conv, fully connected, add, matmul), with the same bits.
template <bool kLeftShift = true>
inline __m512i MultiplyByQuantizedMultiplierNonNegative(__m512i x, __m512i multiplier, __m512i left, __m512i right,
                                                        __m512i mask) {
  const __m512i v = kLeftShift ? SaturatingLeftShift(x, left) : x;
  return RoundingDivideByPOT(SaturatingRoundingDoublingHighMulNonNegative(v, multiplier), right, mask);
}

inline __m512i MultiplyByQuantizedMultiplier(__m512i x, __m512i multiplier, __m512i left, __m512i right) {
  return MultiplyByQuantizedMultiplier<true>(x, multiplier, left, right, RightShiftMask(right));
}

// One (multiplier, shift) for every lane, shift in [-31, 30] as in quant.hpp.
inline __m512i MultiplyByQuantizedMultiplier(__m512i x, int32_t multiplier, int32_t shift) {
  return MultiplyByQuantizedMultiplier(x, Broadcast(multiplier), Broadcast(shift > 0 ? shift : 0),
                                       Broadcast(shift > 0 ? 0 : -shift));
}

// Clamp(x + zp, lo, hi) without overflow: clamp to [lo - zp, hi - zp] first.
inline __m512i ClampAddZeroPoint(__m512i x, int32_t zp, int32_t lo, int32_t hi) {
  x = _mm512_max_epi32(x, Broadcast(lo - zp));
  x = _mm512_min_epi32(x, Broadcast(hi - zp));
  return _mm512_add_epi32(x, Broadcast(zp));
}

}  // namespace
}  // namespace sqhoi::simd
