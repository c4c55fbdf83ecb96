// Cortex-M55 Helium (MVE) softmax for int8 / int16 scores, bit-exact with
// ref::Softmax: per row the max over visible keys, the int64 sum of exps
// (VADDLVA), then each exp again (no scratch: MVE has the registers to
// recompute, the M55 package plans none) times the row's reciprocal; 4 keys
// per step in int32 lanes. MVE has no 64-bit lanes, so the int64 steps run
// on two 32-bit words:
//   diff * multiplier (|diff| < 2^16 for these inputs): VMUL low and VMULH
//     high words; RoundingDivideByPOT64 by e = 31 - shift in [1, 62] adds
//     2^(e-1) - [product < 0] with its carry by a compare, then shifts the two
//     words; a result below INT32_MIN (-32 logits: exp 0) is seen as a high
//     word that is not the low word's sign;
//   exp * reciprocal (both < 2^32, product >= 0): VMULH.U32 high word, and
//     the rounding by 2^(62 - frac bits) (> 32) needs only that word.
// ExpOnNegativeValues lane-wise as softmax_s32_neon.cpp (VQRDMULH is
// SaturatingRoundingDoublingHighMul). int32 scores run the scalar reference.
// Built where __ARM_FEATURE_MVE is.
#include <arm_mve.h>

#include <cstdint>

#include "kernels/fixedpoint/fixedpoint_helium.hpp"
#include "kernels/softmax/softmax_job.hpp"

namespace sqhoi::simd {
namespace {

// ref ExpOnMinusQuarterToZero (a in [-1/4, 0), Q0.31).
inline int32x4_t ExpOnMinusQuarterToZero(int32x4_t a) {
  constexpr int32_t kExpMinusEighth = 1895147668;
  const int32x4_t x = vaddq_n_s32(a, int32_t{1} << 28);
  const int32x4_t x2 = SaturatingRoundingDoublingHighMul(x, x);
  const int32x4_t x3 = SaturatingRoundingDoublingHighMul(x2, x);
  const int32x4_t x4 = SaturatingRoundingDoublingHighMul(x2, x2);
  const int32x4_t x4_over_4 = RoundingDivideByPOT(x4, vdupq_n_s32(-2));
  const int32x4_t poly = RoundingDivideByPOT(
      vaddq_s32(vqrdmulhq_n_s32(vaddq_s32(x4_over_4, x3), 715827883), x2), vdupq_n_s32(-1));
  return vaddq_n_s32(vqrdmulhq_n_s32(vaddq_s32(x, poly), kExpMinusEighth), kExpMinusEighth);
}

// ref ExpOnNegativeValues (a <= 0 in Q5.26, result Q0.31).
inline int32x4_t ExpOnNegativeValues(int32x4_t a) {
  constexpr int32_t kQuarter = int32_t{1} << 24;
  constexpr int32_t kExpMinusPow2Quarter[7] = {1672461947, 1302514674, 790015084, 290630308, 39332535, 720401, 242};
  const int32x4_t frac = vsubq_s32(vandq_s32(a, vdupq_n_s32(kQuarter - 1)), vdupq_n_s32(kQuarter));
  int32x4_t result = ExpOnMinusQuarterToZero(vshlq_n_s32(frac, 5));
  const int32x4_t remainder = vsubq_s32(frac, a);  // k/4 >= 0: bits 24..30
  for (int j = 0; j < 7; ++j) {
    // All ones iff bit 24 + j of remainder is set (a predicate here crashes GCC 12's combine pass).
    const int32x4_t bit = vshrq_n_s32(vshlq_s32(remainder, vdupq_n_s32(7 - j)), 31);
    result = vorrq_s32(vandq_s32(vqrdmulhq_n_s32(result, kExpMinusPow2Quarter[j]), bit), vbicq_s32(result, bit));
  }
  return vpselq_s32(vdupq_n_s32(INT32_MAX), result, vcmpeqq_n_s32(a, 0));
}

// The row's constants of ExpOfDiff4: RoundingDivideByPOT64(p, e) = floor((p +
// k) / 2^e), k = 2^(e-1) - [p < 0] as words {c_hi + (neg & hi_neg), c_lo + neg}.
struct ExpScale {
  int32_t multiplier;
  int32_t e;
  uint32_t c_lo;
  int32_t c_hi, hi_neg;
};

ExpScale MakeExpScale(int32_t multiplier, int32_t shift) {
  const int32_t e = 31 - shift;  // [1, 62]
  return {multiplier, e, e <= 32 ? uint32_t{1} << (e - 1) : 0u, e > 32 ? int32_t{1} << (e - 33) : 0, e > 32 ? -1 : 0};
}

// ref ExpOfDiff on 4 lanes of diff in [INT32_MIN, 0]: exp in Q0.31, 0
// below -32 logits (|diff * m| < 2^62, so for e >= 32 the result fits int32).
inline int32x4_t ExpOfDiff4(int32x4_t diff, const ExpScale& s) {
  const int32x4_t hi = vmulhq_s32(diff, vdupq_n_s32(s.multiplier));
  const uint32x4_t lo = vreinterpretq_u32_s32(vmulq_n_s32(diff, s.multiplier));
  const int32x4_t neg = vshrq_n_s32(hi, 31);
  const uint32x4_t k_lo = vaddq_n_u32(vreinterpretq_u32_s32(neg), s.c_lo);
  const uint32x4_t lo2 = vaddq_u32(lo, k_lo);
  int32x4_t hi2 = vaddq_s32(hi, vaddq_n_s32(vandq_s32(neg, vdupq_n_s32(s.hi_neg)), s.c_hi));
  hi2 = vaddq_m_n_s32(hi2, hi2, 1, vcmphiq_u32(k_lo, lo2));  // the carry of the low words
  if (s.e >= 32) return ExpOnNegativeValues(vshlq_s32(hi2, vdupq_n_s32(32 - s.e)));
  const int32x4_t scaled = vorrq_s32(vshlq_s32(hi2, vdupq_n_s32(32 - s.e)),
                                     vreinterpretq_s32_u32(vshlq_u32(lo2, vdupq_n_s32(-s.e))));
  const int32x4_t scaled_hi = vshlq_s32(hi2, vdupq_n_s32(-s.e));          // arithmetic
  const mve_pred16_t tiny = vcmpneq_s32(scaled_hi, vshrq_n_s32(scaled, 31));  // not a sign extension: < INT32_MIN
  const int32x4_t zero = vdupq_n_s32(0);
  return vpselq_s32(zero, ExpOnNegativeValues(vpselq_s32(zero, scaled, tiny)), tiny);
}

template <typename In>
int32x4_t Load4(const In* p, mve_pred16_t lanes) {
  if constexpr (sizeof(In) == 1)
    return vldrbq_z_s32(p, lanes);
  else
    return vldrhq_z_s32(p, lanes);
}

template <typename Out>
void Store4(Out* p, int32x4_t v, mve_pred16_t lanes) {
  if constexpr (sizeof(Out) == 1)
    vstrbq_p_u32(reinterpret_cast<uint8_t*>(p), vreinterpretq_u32_s32(v), lanes);
  else
    vstrhq_p_s32(p, v, lanes);
}

template <typename In, typename Out>
void SoftmaxRow(const SoftmaxJob& j, int32_t query, const In* in, Out* out, const ExpScale& scale) {
  const int32_t keys = j.keys;
  int32_t begin = 0, end = j.valid_keys < keys ? j.valid_keys : keys;
  if (j.window > 0) {  // ref VisibleRange
    const int64_t w_begin = int64_t{query} * j.window, w_end = w_begin + j.window;
    begin = static_cast<int32_t>(w_begin);
    if (w_end < end) end = static_cast<int32_t>(w_end);
  }
  // Only the 4-key groups [kb, ke) can hold visible keys; the rest are 0.
  const int32_t kb = begin / 4 * 4, ke = end > kb ? end : kb;
  const int32x4_t iota = {0, 1, 2, 3};
  // Lanes k0 + i in [begin, end) (end <= keys: never past the row) and present.
  const auto visible = [&](int32_t k0) {
    const int32x4_t k = vaddq_n_s32(iota, k0);
    mve_pred16_t v = vcmpltq_m_n_s32(k, end, vcmpgeq_n_s32(k, begin));
    if (j.key_present != nullptr) v = vcmpneq_m_n_u32(vldrbq_z_u32(j.key_present + k0, v), 0, v);
    return v;
  };
  int32x4_t vmax = vdupq_n_s32(INT32_MIN);
  for (int32_t k0 = kb; k0 < ke; k0 += 4) {
    const mve_pred16_t v = visible(k0);
    vmax = vmaxq_m_s32(vmax, vmax, Load4(in + k0, v), v);
  }
  const int32_t max_value = vmaxvq_s32(INT32_MIN, vmax);
  const bool any = max_value != INT32_MIN;  // int8 / int16 inputs never are INT32_MIN
  const int32x4_t zero = vdupq_n_s32(0);
  const auto zeros = [&](int32_t from, int32_t to) {
    for (int32_t k0 = from; k0 < to; k0 += 4) Store4(out + k0, zero, vctp32q(static_cast<uint32_t>(to - k0)));
  };
  if (!any) {  // fully masked row: all zeros
    zeros(0, keys);
    return;
  }
  const int32_t groups_end = kb + (ke - kb + 3) / 4 * 4;  // the last group's stores below end here (or at keys)
  zeros(0, kb);
  zeros(groups_end < keys ? groups_end : keys, keys);
  constexpr int32_t kOutFracBits = sizeof(Out) == 1 ? 8 : 15;  // ref's kSoftmax{U8,S16}OutputFracBits
  int64_t sum = 0;  // at most keys * (2^31 - 1) < 2^47
  for (int32_t k0 = kb; k0 < ke; k0 += 4) {
    const mve_pred16_t v = visible(k0);
    const int32x4_t diff = vsubq_n_s32(Load4(in + k0, v), max_value);  // invisible lanes: defined, dropped
    sum = vaddlvaq_p_s32(sum, ExpOfDiff4(diff, scale), v);
  }
  const uint32_t reciprocal = static_cast<uint32_t>((int64_t{1} << 62) / sum);  // sum >= 2^31 - 1: <= 2^31 + 1
  // p = floor((exp * reciprocal + 2^(f-1)) / 2^f), f = 62 - frac bits > 32: the high word + 2^(f-33), >> (f - 32).
  constexpr int32_t kF = 62 - kOutFracBits;
  const uint32x4_t out_max = vdupq_n_u32(sizeof(Out) == 1 ? 255u : 32767u);
  for (int32_t k0 = kb; k0 < ke; k0 += 4) {
    const mve_pred16_t v = visible(k0);
    const int32x4_t diff = vsubq_n_s32(Load4(in + k0, v), max_value);
    const uint32x4_t e = vreinterpretq_u32_s32(vpselq_s32(ExpOfDiff4(diff, scale), zero, v));
    const uint32x4_t high = vaddq_n_u32(vmulhq_u32(e, vdupq_n_u32(reciprocal)), uint32_t{1} << (kF - 33));
    const uint32x4_t p = vminq_u32(vshrq_n_u32(high, kF - 32), out_max);
    const int32_t n = keys - k0 < 4 ? keys - k0 : 4;
    Store4(out + k0, vreinterpretq_s32_u32(p), vctp32q(static_cast<uint32_t>(n)));
  }
}

template <typename In, typename Out>
void SoftmaxRows(const SoftmaxJob& j) {
  const ExpScale scale = MakeExpScale(j.multiplier, j.shift);
  const In* in = static_cast<const In*>(j.input);
  Out* out = static_cast<Out*>(j.output);
  for (int32_t b = 0; b < j.batches; ++b)
    for (int32_t q = 0; q < j.queries; ++q) {
      const int64_t row = (int64_t{b} * j.queries + q) * j.keys;
      SoftmaxRow<In, Out>(j, q, in + row, out + row, scale);
    }
}

}  // namespace

void SoftmaxHelium(const SoftmaxJob& j) {
  const bool u8 = j.output_type == ElementType::kUInt8;
  if (j.input_type == ElementType::kInt8)
    u8 ? SoftmaxRows<int8_t, uint8_t>(j) : SoftmaxRows<int8_t, int16_t>(j);
  else
    u8 ? SoftmaxRows<int16_t, uint8_t>(j) : SoftmaxRows<int16_t, int16_t>(j);
}

void SoftmaxExpOfDiffHelium(const int64_t* diff, int32_t count, int32_t multiplier, int32_t shift, int32_t* out) {
  const ExpScale scale = MakeExpScale(multiplier, shift);
  for (int32_t i = 0; i < count; i += 4) {
    int32_t d[4] = {0, 0, 0, 0};
    const int32_t n = count - i < 4 ? count - i : 4;
    for (int32_t t = 0; t < n; ++t) d[t] = static_cast<int32_t>(diff[i + t]);
    vstrwq_p_s32(out + i, ExpOfDiff4(vld1q_s32(d), scale), vctp32q(static_cast<uint32_t>(n)));
  }
}

}  // namespace sqhoi::simd
