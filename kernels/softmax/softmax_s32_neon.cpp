// AArch64 NEON softmax, bit-exact with ref::Softmax: the same three passes
// per row as softmax_s32_avx512.cpp (max over visible keys; exp of each
// difference, summed in int64; exp times the row's reciprocal), 4 keys at a
// time. The fixed-point exp is ref::ExpOnNegativeValues lane-wise (SQRDMULH
// is SaturatingRoundingDoublingHighMul); the int64 steps run on 2 lanes:
//   diff * multiplier: diff = hi * 2^32 + lo (lo unsigned), so the product is
//     (hi * m << 32) + lo * m from SMULL / UMULL, exact because the true
//     product is below 2^63 (|diff| <= 2^32, m < 2^31);
//   RoundingDivideByPOT64 (ties away from zero): SRSHL rounds ties up, so
//     negative values are first lowered by one (only a tie changes);
//   exp * reciprocal: both fit uint32 (reciprocal <= 2^31 + 1), UMULL.
// Exps are kept in the scratch (SoftmaxAvx512ScratchBytes, shared) between passes.
#include <arm_neon.h>

#include <cstdint>

#include "kernels/fixedpoint/fixedpoint_neon.hpp"
#include "kernels/softmax/softmax_job.hpp"

namespace sqhoi::simd {
namespace {

// ref ExpOnMinusQuarterToZero (a in [-1/4, 0), Q0.31).
inline int32x4_t ExpOnMinusQuarterToZero(int32x4_t a) {
  const int32x4_t exp_minus_eighth = vdupq_n_s32(1895147668);
  const int32x4_t x = vaddq_s32(a, vdupq_n_s32(int32_t{1} << 28));
  const int32x4_t x2 = SaturatingRoundingDoublingHighMul(x, x);
  const int32x4_t x3 = SaturatingRoundingDoublingHighMul(x2, x);
  const int32x4_t x4 = SaturatingRoundingDoublingHighMul(x2, x2);
  const int32x4_t x4_over_4 = RoundingDivideByPOT(x4, vdupq_n_s32(-2));
  const int32x4_t poly = RoundingDivideByPOT(
      vaddq_s32(SaturatingRoundingDoublingHighMul(vaddq_s32(x4_over_4, x3), vdupq_n_s32(715827883)), x2),
      vdupq_n_s32(-1));
  return vaddq_s32(exp_minus_eighth, SaturatingRoundingDoublingHighMul(exp_minus_eighth, vaddq_s32(x, poly)));
}

// ref ExpOnNegativeValues (a <= 0 in Q5.26, result Q0.31).
inline int32x4_t ExpOnNegativeValues(int32x4_t a) {
  constexpr int32_t kQuarter = int32_t{1} << 24;
  constexpr int32_t kExpMinusPow2Quarter[7] = {1672461947, 1302514674, 790015084, 290630308, 39332535, 720401, 242};
  const int32x4_t frac = vsubq_s32(vandq_s32(a, vdupq_n_s32(kQuarter - 1)), vdupq_n_s32(kQuarter));
  int32x4_t result = ExpOnMinusQuarterToZero(vshlq_n_s32(frac, 5));
  const int32x4_t remainder = vsubq_s32(frac, a);
  for (int j = 0; j < 7; ++j) {
    const uint32x4_t bit = vtstq_s32(remainder, vdupq_n_s32(kQuarter << j));
    result = vbslq_s32(bit, SaturatingRoundingDoublingHighMul(result, vdupq_n_s32(kExpMinusPow2Quarter[j])), result);
  }
  return vbslq_s32(vceqzq_s32(a), vdupq_n_s32(INT32_MAX), result);
}

// ref RoundingDivideByPOT64 on 2 lanes; exponent_neg = -exponent in [-62, -1].
inline int64x2_t RoundingDivideByPOT64(int64x2_t x, int64x2_t exponent_neg) {
  const int64x2_t fixup = vshrq_n_s64(x, 63);  // -1 iff x < 0
  return vrshlq_s64(vaddq_s64(x, fixup), exponent_neg);
}

// diff (|diff| <= 2^32) * m (0 < m < 2^31), exact in int64.
inline int64x2_t MulDiff(int64x2_t diff, uint32x2_t m) {
  const int32x2_t hi = vmovn_s64(vshrq_n_s64(diff, 32));
  const uint32x2_t lo = vmovn_u64(vreinterpretq_u64_s64(diff));
  const int64x2_t high = vshlq_n_s64(vmull_s32(hi, vreinterpret_s32_u32(m)), 32);
  return vaddq_s64(high, vreinterpretq_s64_u64(vmull_u32(lo, m)));
}

// 4 lanes of ref ExpOfDiff from two int64x2 differences; 0 below -32 logits.
inline int32x4_t ExpOfDiff4(int64x2_t d0, int64x2_t d1, int32_t multiplier, int32_t shift) {
  const uint32x2_t m = vdup_n_u32(static_cast<uint32_t>(multiplier));
  const int64x2_t e = vdupq_n_s64(shift - 31);
  const int64x2_t s0 = RoundingDivideByPOT64(MulDiff(d0, m), e), s1 = RoundingDivideByPOT64(MulDiff(d1, m), e);
  const int64x2_t lowest = vdupq_n_s64(INT32_MIN);
  const uint32x4_t tiny = vcombine_u32(vmovn_u64(vcltq_s64(s0, lowest)), vmovn_u64(vcltq_s64(s1, lowest)));
  const int32x4_t a = vbslq_s32(tiny, vdupq_n_s32(0), vcombine_s32(vmovn_s64(s0), vmovn_s64(s1)));
  return vbslq_s32(tiny, vdupq_n_s32(0), ExpOnNegativeValues(a));
}

// Keys [k0, k0 + n) of the row as int32 lanes (n < 4: zero-filled copy).
inline int32x4_t LoadInput(const SoftmaxJob& j, int64_t index, int32_t n) {
  int32_t lanes[4] = {0, 0, 0, 0};
  switch (j.input_type) {
    case ElementType::kInt8: {
      const int8_t* in = static_cast<const int8_t*>(j.input) + index;
      if (n == 4) {
        int32_t bytes;
        __builtin_memcpy(&bytes, in, 4);
        return vmovl_s16(vget_low_s16(vmovl_s8(vreinterpret_s8_s32(vdup_n_s32(bytes)))));
      }
      for (int32_t i = 0; i < n; ++i) lanes[i] = in[i];
      break;
    }
    case ElementType::kInt16: {
      const int16_t* in = static_cast<const int16_t*>(j.input) + index;
      if (n == 4) return vmovl_s16(vld1_s16(in));
      for (int32_t i = 0; i < n; ++i) lanes[i] = in[i];
      break;
    }
    default: {  // kInt32
      const int32_t* in = static_cast<const int32_t*>(j.input) + index;
      if (n == 4) return vld1q_s32(in);
      for (int32_t i = 0; i < n; ++i) lanes[i] = in[i];
    }
  }
  return vld1q_s32(lanes);
}

void SoftmaxRow(const SoftmaxJob& j, int32_t query, int64_t row, int32_t* exps) {
  int32_t begin = 0, end = j.valid_keys < j.keys ? j.valid_keys : j.keys;
  if (j.window > 0) {  // ref VisibleRange
    const int64_t w_begin = int64_t{query} * j.window, w_end = w_begin + j.window;
    begin = static_cast<int32_t>(w_begin);
    if (w_end < end) end = static_cast<int32_t>(w_end);
  }
  const int32x4_t iota = {0, 1, 2, 3};
  // Lanes k0 + i in [begin, end) (end <= keys, so never past the row) and present.
  const auto visible = [&](int32_t k0) {
    const int32x4_t k = vaddq_s32(iota, vdupq_n_s32(k0));
    uint32x4_t v = vandq_u32(vcgeq_s32(k, vdupq_n_s32(begin)), vcltq_s32(k, vdupq_n_s32(end)));
    if (j.key_present != nullptr) {
      uint32_t p[4] = {0, 0, 0, 0};
      for (int32_t i = 0; i < 4 && k0 + i < j.keys; ++i) p[i] = j.key_present[k0 + i];
      v = vandq_u32(v, vtstq_u32(vld1q_u32(p), vld1q_u32(p)));
    }
    return v;
  };
  // Only the 4-key groups [kb, ke) can hold visible keys; the rest are 0.
  const int32_t kb = begin / 4 * 4;
  const int32_t ke = end <= kb ? kb : (kb + (end - kb + 3) / 4 * 4 < j.keys ? kb + (end - kb + 3) / 4 * 4 : j.keys);
  // Pass 1: the max over visible keys.
  int32x4_t vmax = vdupq_n_s32(INT32_MIN);
  uint32x4_t any = vdupq_n_u32(0);
  for (int32_t k0 = kb; k0 < end; k0 += 4) {
    const uint32x4_t v = visible(k0);
    any = vorrq_u32(any, v);
    const int32x4_t x = LoadInput(j, row + k0, j.keys - k0 < 4 ? j.keys - k0 : 4);
    vmax = vbslq_s32(v, vmaxq_s32(vmax, x), vmax);
  }
  const bool u8 = j.output_type == ElementType::kUInt8;
  uint8_t* out8 = static_cast<uint8_t*>(j.output) + row;
  int16_t* out16 = static_cast<int16_t*>(j.output) + row;
  if (vmaxvq_u32(any) == 0) {  // fully masked row: all zeros
    for (int32_t k = 0; k < j.keys; ++k) {
      if (u8)
        out8[k] = 0;
      else
        out16[k] = 0;
    }
    return;
  }
  const int32x2_t max2 = vdup_n_s32(vmaxvq_s32(vmax));
  for (int32_t k = 0; k < j.keys; ++k) {  // outside [kb, ke)
    if (k == kb) k = ke;
    if (k >= j.keys) break;
    if (u8)
      out8[k] = 0;
    else
      out16[k] = 0;
  }
  // Pass 2: exps (0 where not visible) and their int64 sum.
  int64x2_t sum = vdupq_n_s64(0);
  for (int32_t k0 = kb; k0 < ke; k0 += 4) {
    const int32x4_t x = LoadInput(j, row + k0, j.keys - k0 < 4 ? j.keys - k0 : 4);
    const int64x2_t d0 = vsubl_s32(vget_low_s32(x), max2), d1 = vsubl_high_s32(x, vcombine_s32(max2, max2));
    // Invisible lanes may lie above the max: their diff is zeroed first (a
    // defined exp), their exp after.
    const uint32x4_t v = visible(k0);
    const int32x4_t vs = vreinterpretq_s32_u32(v);  // sign-extended: all-ones 64-bit lanes
    const uint64x2_t v0 = vreinterpretq_u64_s64(vmovl_s32(vget_low_s32(vs)));
    const uint64x2_t v1 = vreinterpretq_u64_s64(vmovl_high_s32(vs));
    const int64x2_t z = vdupq_n_s64(0);
    const int32x4_t e = vbslq_s32(v, ExpOfDiff4(vbslq_s64(v0, d0, z), vbslq_s64(v1, d1, z), j.multiplier, j.shift),
                                  vdupq_n_s32(0));
    vst1q_s32(exps + k0, e);
    sum = vpadalq_s32(sum, e);
  }
  const int64_t total = vaddvq_s64(sum);
  const uint32x2_t reciprocal = vdup_n_u32(static_cast<uint32_t>((int64_t{1} << 62) / total));  // total >= 2^31 - 1
  // Pass 3: p = RoundingDivideByPOT64(exp * reciprocal, 62 - frac bits) (p >= 0: round half up), clamped.
  const int64x2_t exponent_neg = vdupq_n_s64(-(62 - (u8 ? 8 : 15)));
  const uint32x4_t out_max = vdupq_n_u32(u8 ? 255 : 32767);
  for (int32_t k0 = kb; k0 < ke; k0 += 4) {
    const uint32x4_t e = vreinterpretq_u32_s32(vld1q_s32(exps + k0));
    const uint64x2_t p0 = vrshlq_u64(vmull_u32(vget_low_u32(e), reciprocal), exponent_neg);
    const uint64x2_t p1 = vrshlq_u64(vmull_high_u32(e, vcombine_u32(reciprocal, reciprocal)), exponent_neg);
    const uint32x4_t p = vminq_u32(vcombine_u32(vmovn_u64(p0), vmovn_u64(p1)), out_max);  // p < 2^32 before the min
    uint32_t lanes[4];
    vst1q_u32(lanes, p);
    const int32_t n = j.keys - k0 < 4 ? j.keys - k0 : 4;
    for (int32_t i = 0; i < n; ++i) {
      if (u8)
        out8[k0 + i] = static_cast<uint8_t>(lanes[i]);
      else
        out16[k0 + i] = static_cast<int16_t>(lanes[i]);
    }
  }
}

}  // namespace

void SoftmaxNeon(const SoftmaxJob& j, uint8_t* scratch) {
  int32_t* exps = reinterpret_cast<int32_t*>(scratch);
  for (int32_t b = 0; b < j.batches; ++b)
    for (int32_t q = 0; q < j.queries; ++q)
      SoftmaxRow(j, q, (int64_t{b} * j.queries + q) * j.keys, exps);
}

void SoftmaxExpOfDiffNeon(const int64_t* diff, int32_t count, int32_t multiplier, int32_t shift, int32_t* out) {
  for (int32_t i = 0; i < count; i += 4) {
    int64_t d[4] = {0, 0, 0, 0};
    const int32_t n = count - i < 4 ? count - i : 4;
    for (int32_t t = 0; t < n; ++t) d[t] = diff[i + t];
    int32_t e[4];
    vst1q_s32(e, ExpOfDiff4(vld1q_s64(d), vld1q_s64(d + 2), multiplier, shift));
    for (int32_t t = 0; t < n; ++t) out[i + t] = e[t];
  }
}

}  // namespace sqhoi::simd
