// Cortex-M55 Helium (MVE) LayerNorm, bit-exact with ref::LayerNorm, in the
// steps of layernorm_neon.cpp: per row the sum and the sum of squares
// (VADDVA, VMLADAVA.S8 into int32 for int8 inputs: <= 4096 * 2^14; VMLALDAVA.S16
// into int64 for int16), the scalar V and its inverse square root (ref::InvSqrt
// through the job), then 4 channels at a time in int32 lanes:
//   - t = d*q - sum (|t| < 2^28);
//   - n = RoundingDivideByPOT64(t * m_inv, e), e = shift - 25 in [5, 36]:
//     MVE has no 64-bit lanes, so the product is its two words (VMUL low,
//     VMULH high), the rounding constant 2^(e-1) - [t*m < 0] is added with
//     the carry done by a compare, and the 64-bit shift is two 32-bit ones.
//     |n| <= sqrt(d - 1) * 2^25 * (1 + 2^-28) + 1 < 2^31 - 2^17 (|q - mean| <=
//     sqrt(d-1) * std for every row), so the ref's +-INT32_MAX clamp never
//     acts and n is exact in 32 bits;
//   - the per-channel TFLite requantization (VQRDMULH rounds as the scalar
//     for either sign of the multiplier, INT32_MIN included);
//   - RoundingDivideByPOT64(y + bias, 8) without the 33-bit sum: y and bias
//     split into a multiple of 256 and a low byte, the sign of the sum from
//     a saturating add; then the output clamp and a narrowing store.
// Built where __ARM_FEATURE_MVE is.
#include <arm_mve.h>

#include <cstdint>

#include "kernels/layernorm/layernorm_job.hpp"
#include "kernels/fixedpoint/fixedpoint_helium.hpp"

namespace sqhoi::simd {
namespace {

template <typename T>
int32x4_t Load4(const T* p, mve_pred16_t lanes) {  // lanes past the predicate read as 0
  if constexpr (sizeof(T) == 1)
    return vldrbq_z_s32(p, lanes);
  else
    return vldrhq_z_s32(p, lanes);
}

// The row's sum (int32) and sum of squares (int64).
template <typename In>
void RowSums(const In* in, int32_t d, int32_t* sum, int64_t* sum_sq) {
  int32_t s = 0;
  if constexpr (sizeof(In) == 1) {
    int32_t sq = 0;  // <= 4096 * 2^14
    for (int32_t c = 0; c < d; c += 16) {
      const int8x16_t x = vldrbq_z_s8(in + c, vctp8q(static_cast<uint32_t>(d - c)));
      s = vaddvaq_s8(s, x);
      sq = vmladavaq_s8(sq, x, x);
    }
    *sum_sq = sq;
  } else {
    int64_t sq = 0;
    for (int32_t c = 0; c < d; c += 8) {
      const int16x8_t x = vldrhq_z_s16(in + c, vctp16q(static_cast<uint32_t>(d - c)));
      s = vaddvaq_s16(s, x);
      sq = vmlaldavaq_s16(sq, x, x);
    }
    *sum_sq = sq;
  }
  *sum = s;
}

template <typename In, typename Out>
void LayerNormRow(const LayerNormJob& j, const In* in, Out* out) {
  const int32_t d = j.channels;
  int32_t s = 0;
  int64_t sum_sq = 0;
  RowSums(in, d, &s, &sum_sq);
  const int64_t v = int64_t{d} * sum_sq - int64_t{s} * s + j.eps_term;
  int32_t inv_multiplier = 0, inv_shift = 0;
  j.inv_sqrt(v, &inv_multiplier, &inv_shift);
  // n = floor((t*m + k) / 2^e), k = 2^(e-1) - [t*m < 0] as 64-bit words
  // {k_hi, k_lo} = {c_hi + (neg & hi_neg), c_lo + neg}, neg = -[t*m < 0].
  const int32_t e = inv_shift - 25;  // shift in [30, 61] for v >= 1
  const uint32_t c_lo = e <= 32 ? uint32_t{1} << (e - 1) : 0u;
  const int32_t c_hi = e > 32 ? int32_t{1} << (e - 33) : 0;
  const int32_t hi_neg = e > 32 ? -1 : 0;
  const int32x4_t hi_shift = vdupq_n_s32(32 - e);  // the high word: left (e < 32) or arithmetic right (e >= 32)
  const int32x4_t lo_shift = vdupq_n_s32(-e);      // the low word: logical right (e < 32 only)
  constexpr int32_t kOutMin = sizeof(Out) == 1 ? INT8_MIN : INT16_MIN;
  constexpr int32_t kOutMax = sizeof(Out) == 1 ? INT8_MAX : INT16_MAX;
  const int32_t* scale = j.channel_scale;
  const uint32x4_t pair_offsets = {0, 2, 4, 6};  // {multiplier, shift} pairs, deinterleaved by the gathers
  for (int32_t c = 0; c < d; c += 4) {
    const mve_pred16_t lanes = vctp32q(static_cast<uint32_t>(d - c));
    int32x4_t n = vdupq_n_s32(0);
    if (inv_multiplier != 0) {
      const int32x4_t t = vsubq_n_s32(vmulq_n_s32(Load4(in + c, lanes), d), s);
      const int32x4_t m = vdupq_n_s32(inv_multiplier);
      const int32x4_t hi = vmulhq_s32(t, m);
      const uint32x4_t lo = vreinterpretq_u32_s32(vmulq_s32(t, m));
      const int32x4_t neg = vshrq_n_s32(hi, 31);
      const uint32x4_t k_lo = vaddq_n_u32(vreinterpretq_u32_s32(neg), c_lo);
      const int32x4_t k_hi = vaddq_n_s32(vandq_s32(neg, vdupq_n_s32(hi_neg)), c_hi);
      const uint32x4_t lo2 = vaddq_u32(lo, k_lo);
      int32x4_t hi2 = vaddq_s32(hi, k_hi);
      hi2 = vaddq_m_n_s32(hi2, hi2, 1, vcmphiq_u32(k_lo, lo2));  // the carry of the low words
      n = vshlq_s32(hi2, hi_shift);
      if (e < 32) n = vorrq_s32(n, vreinterpretq_s32_u32(vshlq_u32(lo2, lo_shift)));
    }
    const int32_t* pairs = scale + 2 * int64_t{c};
    const int32x4_t multiplier = vldrwq_gather_shifted_offset_z_s32(pairs, pair_offsets, lanes);
    const int32x4_t shift = vldrwq_gather_shifted_offset_z_s32(pairs + 1, pair_offsets, lanes);
    const int32x4_t zero = vdupq_n_s32(0);
    const int32x4_t y = MultiplyByQuantizedMultiplier(n, multiplier, vmaxq_s32(shift, zero), vminq_s32(shift, zero));
    const int32x4_t bias = vldrwq_z_s32(j.channel_bias + c, lanes);
    // y + bias = 256 * (y_hi + b_hi) + (y_lo + b_lo), y_lo + b_lo in [0, 510].
    const int32x4_t byte = vdupq_n_s32(255);
    const int32x4_t sum_neg = vshrq_n_s32(vqaddq_s32(y, bias), 31);  // -[y + bias < 0] (the sign survives saturation)
    const int32x4_t low = vaddq_s32(vaddq_s32(vandq_s32(y, byte), vandq_s32(bias, byte)), sum_neg);
    int32x4_t r = vaddq_s32(vaddq_s32(vshrq_n_s32(y, 8), vshrq_n_s32(bias, 8)), vshrq_n_s32(vaddq_n_s32(low, 128), 8));
    r = vminq_s32(vmaxq_s32(r, vdupq_n_s32(kOutMin)), vdupq_n_s32(kOutMax));
    if constexpr (sizeof(Out) == 1)
      vstrbq_p_s32(out + c, r, lanes);
    else
      vstrhq_p_s32(out + c, r, lanes);
  }
}

template <typename In, typename Out>
void LayerNormRows(const LayerNormJob& j) {
  const In* in = static_cast<const In*>(j.input);
  Out* out = static_cast<Out*>(j.output);
  for (int32_t r = 0; r < j.rows; ++r) LayerNormRow(j, in + int64_t{r} * j.channels, out + int64_t{r} * j.channels);
}

}  // namespace

void LayerNormHelium(const LayerNormJob& j) {
  if (j.input_int16)
    j.output_int16 ? LayerNormRows<int16_t, int16_t>(j) : LayerNormRows<int16_t, int8_t>(j);
  else
    j.output_int16 ? LayerNormRows<int8_t, int16_t>(j) : LayerNormRows<int8_t, int8_t>(j);
}

}  // namespace sqhoi::simd
