// AArch64 NEON LayerNorm, bit-exact with ref::LayerNorm, in the steps of
// layernorm_avx512.cpp: per row the int32 sum and the int64 sum of squares
// (SMLAL), the scalar V = d*sum_sq - sum^2 + eps and its inverse square root
// (ref::InvSqrt through the job), then 4 channels at a time:
// t = d*q - sum (int32, < 2^28); n = RoundingDivideByPOT64(t * m_inv, shift - 25)
// on 2 int64 lanes (SMULL exact), clamped to +-INT32_MAX (SQXTN saturates to
// [INT32_MIN, INT32_MAX], then max with -INT32_MAX); the per-channel TFLite
// requantization (its multiplier may be negative: gamma's sign; SQRDMULH
// rounds as the scalar does for either sign); + bias in int64,
// RoundingDivideByPOT64 by 2^8 and the output clamp.
#include <arm_neon.h>

#include <cstdint>

#include "kernels/fixedpoint/fixedpoint_neon.hpp"
#include "kernels/layernorm/layernorm_job.hpp"

namespace sqhoi::simd {
namespace {

// ref RoundingDivideByPOT64 on 2 lanes, exponent_neg = -exponent with exponent >= 1:
// SRSHL rounds ties up, so negative values are lowered by one first (only a tie changes).
inline int64x2_t RoundingDivideByPOT64(int64x2_t x, int64x2_t exponent_neg) {
  return vrshlq_s64(vaddq_s64(x, vshrq_n_s64(x, 63)), exponent_neg);
}

// Channels [c, c + n) of the row as int32 lanes (n < 4: zero-filled copy).
inline int32x4_t Load4(const LayerNormJob& j, int64_t index, int32_t n) {
  int32_t lanes[4] = {0, 0, 0, 0};
  if (j.input_int16) {
    const int16_t* in = static_cast<const int16_t*>(j.input) + index;
    if (n == 4) return vmovl_s16(vld1_s16(in));
    for (int32_t i = 0; i < n; ++i) lanes[i] = in[i];
  } else {
    const int8_t* in = static_cast<const int8_t*>(j.input) + index;
    for (int32_t i = 0; i < n; ++i) lanes[i] = in[i];
  }
  return vld1q_s32(lanes);
}

void LayerNormRow(const LayerNormJob& j, int64_t row) {
  const int32_t d = j.channels;
  int32x4_t sum = vdupq_n_s32(0);
  int64x2_t sum_sq = vdupq_n_s64(0);
  int32_t c = 0;
  if (!j.input_int16) {  // int8: 16 channels per step
    const int8_t* in = static_cast<const int8_t*>(j.input) + row;
    for (; c + 16 <= d; c += 16) {
      const int8x16_t q8 = vld1q_s8(in + c);
      const int16x8_t lo = vmovl_s8(vget_low_s8(q8)), hi = vmovl_high_s8(q8);
      sum = vpadalq_s16(vpadalq_s16(sum, lo), hi);
      const int32x4_t sq = vpaddq_s32(vpaddq_s32(vmull_s16(vget_low_s16(lo), vget_low_s16(lo)), vmull_high_s16(lo, lo)),
                                      vpaddq_s32(vmull_s16(vget_low_s16(hi), vget_low_s16(hi)), vmull_high_s16(hi, hi)));
      sum_sq = vpadalq_s32(sum_sq, sq);  // 4 squares of int8 per lane: <= 2^16
    }
  }
  for (; c < d; c += 4) {
    const int32x4_t q = Load4(j, row + c, d - c < 4 ? d - c : 4);  // lanes past d are 0
    sum = vaddq_s32(sum, q);
    sum_sq = vmlal_high_s32(vmlal_s32(sum_sq, vget_low_s32(q), vget_low_s32(q)), q, q);
  }
  const int32_t s = vaddvq_s32(sum);
  const int64_t v = int64_t{d} * vaddvq_s64(sum_sq) - int64_t{s} * s + j.eps_term;
  int32_t inv_multiplier = 0, inv_shift = 0;
  j.inv_sqrt(v, &inv_multiplier, &inv_shift);
  const bool out16 = j.output_int16;
  const int32x4_t out_lo = vdupq_n_s32(out16 ? INT16_MIN : INT8_MIN), out_hi = vdupq_n_s32(out16 ? INT16_MAX : INT8_MAX);
  const int32x2_t m_inv = vdup_n_s32(inv_multiplier);
  const int64x2_t norm_exp = vdupq_n_s64(-(inv_shift - 25));  // shift >= 30: exponent >= 5
  const int64x2_t out_exp = vdupq_n_s64(-8);
  for (c = 0; c < d; c += 4) {
    const int32_t n = d - c < 4 ? d - c : 4;
    const int32x4_t t = vsubq_s32(vmulq_n_s32(Load4(j, row + c, n), d), vdupq_n_s32(s));
    int32x4_t n32 = vdupq_n_s32(0);
    if (inv_multiplier != 0) {
      const int64x2_t n0 = RoundingDivideByPOT64(vmull_s32(vget_low_s32(t), m_inv), norm_exp);
      const int64x2_t n1 = RoundingDivideByPOT64(vmull_high_s32(t, vcombine_s32(m_inv, m_inv)), norm_exp);
      n32 = vmaxq_s32(vcombine_s32(vqmovn_s64(n0), vqmovn_s64(n1)), vdupq_n_s32(-INT32_MAX));
    }
    int32x4x2_t scale;  // {multiplier, shift} pairs deinterleaved
    int32_t bias_lanes[4] = {0, 0, 0, 0};
    if (n == 4) {
      scale = vld2q_s32(j.channel_scale + 2 * int64_t{c});
    } else {
      int32_t pairs[8] = {0, 0, 0, 0, 0, 0, 0, 0};
      for (int32_t i = 0; i < 2 * n; ++i) pairs[i] = j.channel_scale[2 * int64_t{c} + i];
      scale = vld2q_s32(pairs);
    }
    for (int32_t i = 0; i < n; ++i) bias_lanes[i] = j.channel_bias[c + i];
    const int32x4_t left = vmaxq_s32(scale.val[1], vdupq_n_s32(0)), right_neg = vminq_s32(scale.val[1], vdupq_n_s32(0));
    const int32x4_t y = MultiplyByQuantizedMultiplier(n32, scale.val[0], left, right_neg);
    const int32x4_t bias = vld1q_s32(bias_lanes);
    const int64x2_t a0 = RoundingDivideByPOT64(vaddl_s32(vget_low_s32(y), vget_low_s32(bias)), out_exp);
    const int64x2_t a1 = RoundingDivideByPOT64(vaddl_high_s32(y, bias), out_exp);
    // |acc| < 2^32, so acc / 2^8 fits int32.
    const int32x4_t out = vminq_s32(vmaxq_s32(vcombine_s32(vmovn_s64(a0), vmovn_s64(a1)), out_lo), out_hi);
    int32_t lanes[4];
    vst1q_s32(lanes, out);
    if (out16) {
      int16_t* o = static_cast<int16_t*>(j.output) + row + c;
      for (int32_t i = 0; i < n; ++i) o[i] = static_cast<int16_t>(lanes[i]);
    } else {
      int8_t* o = static_cast<int8_t*>(j.output) + row + c;
      for (int32_t i = 0; i < n; ++i) o[i] = static_cast<int8_t>(lanes[i]);
    }
  }
}

}  // namespace

void LayerNormNeon(const LayerNormJob& j) {
  for (int32_t r = 0; r < j.rows; ++r) LayerNormRow(j, int64_t{r} * j.channels);
}

}  // namespace sqhoi::simd
