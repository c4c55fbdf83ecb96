// AVX-512 LayerNorm, bit-exact with ref::LayerNorm: per row, the int32 sum
// and int64 sum of squares (vpmuldq on even/odd lanes), the scalar
// V = d*sum_sq - sum^2 + eps and its inverse square root (ref::InvSqrt, called
// through the job), then 16 channels at a time: t = d*q - sum (int32, < 2^28),
// n = RoundingDivideByPOT64(t * m_inv, shift - 25) clamped to +-INT32_MAX on
// 8 int64 lanes, the per-channel TFLite requantization on 16 lanes (its
// multiplier may be negative: gamma's sign), + bias, RoundingDivideByPOT64 by
// 2^8 and the output clamp.
#include <immintrin.h>

#include <cstdint>

#include "kernels/fixedpoint/fixedpoint_avx512.hpp"
#include "kernels/layernorm/layernorm_job.hpp"

namespace sqhoi::simd {
namespace {

inline __m512i Set32(int32_t v) { return Broadcast(v); }
inline __m512i Set64(int64_t v) { return Broadcast64(v); }

inline __m512i Load16(const LayerNormJob& j, int64_t index, __mmask16 m) {
  if (j.input_int16)
    return _mm512_cvtepi16_epi32(_mm256_maskz_loadu_epi16(m, static_cast<const int16_t*>(j.input) + index));
  return _mm512_cvtepi8_epi32(_mm_maskz_loadu_epi8(m, static_cast<const int8_t*>(j.input) + index));
}

// n (8 int64 lanes) -> requantized, + bias, / 2^8, clamped: 8 int32 lanes.
inline __m512i Finish8(__m512i y32x8_as64, __m512i bias64, __m512i lo, __m512i hi) {
  const __m512i acc = _mm512_add_epi64(y32x8_as64, bias64);
  return _mm512_min_epi64(_mm512_max_epi64(RoundingDivideByPOT64(acc, 8), lo), hi);
}

void LayerNormRow(const LayerNormJob& j, int64_t row) {
  const int32_t d = j.channels;
  const auto lane_mask = [&](int32_t c) {
    return d - c >= 16 ? __mmask16{0xFFFF} : static_cast<__mmask16>((1u << (d - c)) - 1);
  };
  __m512i sum = _mm512_setzero_si512(), sum_sq = _mm512_setzero_si512();
  for (int32_t c = 0; c < d; c += 16) {
    const __m512i q = Load16(j, row + c, lane_mask(c));  // masked lanes are 0
    sum = _mm512_add_epi32(sum, q);
    sum_sq = _mm512_add_epi64(sum_sq, _mm512_mul_epi32(q, q));
    const __m512i q_odd = _mm512_srli_epi64(q, 32);
    sum_sq = _mm512_add_epi64(sum_sq, _mm512_mul_epi32(q_odd, q_odd));
  }
  const int32_t s = _mm512_reduce_add_epi32(sum);
  const int64_t v = int64_t{d} * _mm512_reduce_add_epi64(sum_sq) - int64_t{s} * s + j.eps_term;
  int32_t inv_multiplier = 0, inv_shift = 0;
  j.inv_sqrt(v, &inv_multiplier, &inv_shift);
  const bool out16 = j.output_int16;
  const __m512i out_lo = Set64(out16 ? INT16_MIN : INT8_MIN), out_hi = Set64(out16 ? INT16_MAX : INT8_MAX);
  const __m512i even_idx = _mm512_set_epi32(30, 28, 26, 24, 22, 20, 18, 16, 14, 12, 10, 8, 6, 4, 2, 0);
  const __m512i odd_idx = _mm512_add_epi32(even_idx, Set32(1));
  for (int32_t c = 0; c < d; c += 16) {
    const __mmask16 m = lane_mask(c);
    const __m512i t = _mm512_sub_epi32(_mm512_mullo_epi32(Load16(j, row + c, m), Set32(d)), Set32(s));
    __m512i n32 = _mm512_setzero_si512();
    if (inv_multiplier != 0) {
      const auto norm8 = [&](__m256i t8) {
        __m512i n = RoundingDivideByPOT64(_mm512_mul_epi32(_mm512_cvtepi32_epi64(t8), Set64(inv_multiplier)),
                                          inv_shift - 25);
        n = _mm512_min_epi64(_mm512_max_epi64(n, Set64(-INT32_MAX)), Set64(INT32_MAX));
        return _mm512_cvtepi64_epi32(n);
      };
      n32 = _mm512_inserti64x4(_mm512_castsi256_si512(norm8(_mm512_castsi512_si256(t))),
                               norm8(_mm512_extracti64x4_epi64(t, 1)), 1);
    }
    // Channel constants: {multiplier, shift} pairs deinterleaved (lanes past d read as 0).
    const __mmask16 m_lo = static_cast<__mmask16>(d - c >= 8 ? 0xFFFF : (1u << (2 * (d - c))) - 1);
    const __mmask16 m_hi = static_cast<__mmask16>(d - c >= 16 ? 0xFFFF : (d - c > 8 ? (1u << (2 * (d - c - 8))) - 1 : 0));
    const __m512i pairs_lo = _mm512_maskz_loadu_epi32(m_lo, j.channel_scale + 2 * int64_t{c});
    const __m512i pairs_hi = _mm512_maskz_loadu_epi32(m_hi, j.channel_scale + 2 * int64_t{c} + 16);
    const __m512i mult = _mm512_permutex2var_epi32(pairs_lo, even_idx, pairs_hi);
    const __m512i shift = _mm512_permutex2var_epi32(pairs_lo, odd_idx, pairs_hi);
    const __m512i left = _mm512_max_epi32(shift, _mm512_setzero_si512());
    const __m512i right = _mm512_max_epi32(_mm512_sub_epi32(_mm512_setzero_si512(), shift), _mm512_setzero_si512());
    const __m512i y = MultiplyByQuantizedMultiplier(n32, mult, left, right);
    const __m512i bias = _mm512_maskz_loadu_epi32(m, j.channel_bias + c);
    const __m256i lo = _mm512_cvtepi64_epi32(Finish8(_mm512_cvtepi32_epi64(_mm512_castsi512_si256(y)),
                                                     _mm512_cvtepi32_epi64(_mm512_castsi512_si256(bias)), out_lo, out_hi));
    const __m256i hi = _mm512_cvtepi64_epi32(Finish8(_mm512_cvtepi32_epi64(_mm512_extracti64x4_epi64(y, 1)),
                                                     _mm512_cvtepi32_epi64(_mm512_extracti64x4_epi64(bias, 1)), out_lo,
                                                     out_hi));
    const __m512i out = _mm512_inserti64x4(_mm512_castsi256_si512(lo), hi, 1);
    if (out16)
      _mm256_mask_storeu_epi16(static_cast<int16_t*>(j.output) + row + c, m, _mm512_cvtepi32_epi16(out));
    else
      _mm_mask_storeu_epi8(static_cast<int8_t*>(j.output) + row + c, m, _mm512_cvtepi32_epi8(out));
  }
}

}  // namespace

void LayerNormAvx512(const LayerNormJob& j) {
  for (int32_t r = 0; r < j.rows; ++r) LayerNormRow(j, int64_t{r} * j.channels);
}

}  // namespace sqhoi::simd
