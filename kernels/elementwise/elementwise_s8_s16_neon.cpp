// AArch64 NEON requantize and table lookup, bit-exact with ref::Requantize
// and ref::TableLookup.
//   Requantize: 8 elements per step as 2 x 4 int32 lanes: q - zp (|.| <= 65535),
//     MultiplyByQuantizedMultiplier (SQSHL saturates like SaturatingLeftShift,
//     the shift may be positive), then zero point and the output clamp without
//     overflow (ClampAddZeroPoint equals clamping x + zp in int64).
//   Table lookup: the 256-byte table in 16 registers; TBL of 64 entries
//     at a time, TBX for the next three quarters (an index past a quarter
//     leaves the lane as it is), 16 elements per step. int16 inputs index by
//     ref::LutIndexOfInt16: SRSHR by 8 is floor((q + 128) / 256) computed wide,
//     then min 127.
#include <arm_neon.h>

#include <cstddef>
#include <cstdint>

#include "kernels/elementwise/elementwise_job.hpp"
#include "kernels/fixedpoint/fixedpoint_neon.hpp"

namespace sqhoi::simd {
namespace {

int32_t Bytes(ElementType t) { return t == ElementType::kInt16 ? 2 : 1; }

inline void RequantizeStep(const RequantizeJob& j, const void* in, void* out, int64_t i, int32x4_t mult,
                           int32x4_t left, int32x4_t right_neg) {
  const int16x8_t q = j.input_type == ElementType::kInt16 ? vld1q_s16(static_cast<const int16_t*>(in) + i)
                                                          : vmovl_s8(vld1_s8(static_cast<const int8_t*>(in) + i));
  const int32x4_t zp = vdupq_n_s32(j.input_zero_point);
  int32x4_t lo = MultiplyByQuantizedMultiplier(vsubq_s32(vmovl_s16(vget_low_s16(q)), zp), mult, left, right_neg);
  int32x4_t hi = MultiplyByQuantizedMultiplier(vsubq_s32(vmovl_high_s16(q), zp), mult, left, right_neg);
  lo = ClampAddZeroPoint(lo, j.output_zero_point, j.min, j.max);
  hi = ClampAddZeroPoint(hi, j.output_zero_point, j.min, j.max);
  const int16x8_t y = vcombine_s16(vmovn_s32(lo), vmovn_s32(hi));  // within the output type
  if (j.output_type == ElementType::kInt16)
    vst1q_s16(static_cast<int16_t*>(out) + i, y);
  else
    vst1_s8(static_cast<int8_t*>(out) + i, vmovn_s16(y));
}

inline int8x16_t Lookup(const uint8x16x4_t t[4], uint8x16_t index) {
  uint8x16_t r = vqtbl4q_u8(t[0], index);
  r = vqtbx4q_u8(r, t[1], vsubq_u8(index, vdupq_n_u8(64)));
  r = vqtbx4q_u8(r, t[2], vsubq_u8(index, vdupq_n_u8(128)));
  r = vqtbx4q_u8(r, t[3], vsubq_u8(index, vdupq_n_u8(192)));
  return vreinterpretq_s8_u8(r);
}

// 16 elements' table indices (q + 128 as uint8).
inline uint8x16_t Index16(const TableLookupJob& j, const void* in, int64_t i) {
  const uint8x16_t bias = vdupq_n_u8(128);
  if (!j.input_int16) return vaddq_u8(vreinterpretq_u8_s8(vld1q_s8(static_cast<const int8_t*>(in) + i)), bias);
  const int16_t* p = static_cast<const int16_t*>(in) + i;
  const int16x8_t k0 = vminq_s16(vrshrq_n_s16(vld1q_s16(p), 8), vdupq_n_s16(127));  // in [-128, 127]
  const int16x8_t k1 = vminq_s16(vrshrq_n_s16(vld1q_s16(p + 8), 8), vdupq_n_s16(127));
  return vaddq_u8(vreinterpretq_u8_s8(vcombine_s8(vmovn_s16(k0), vmovn_s16(k1))), bias);
}

}  // namespace

void RequantizeNeon(const RequantizeJob& j) {
  const int32x4_t mult = vdupq_n_s32(j.multiplier);
  const int32x4_t left = vdupq_n_s32(j.shift > 0 ? j.shift : 0), right_neg = vdupq_n_s32(j.shift > 0 ? 0 : j.shift);
  const int64_t whole = j.count / 8 * 8;
  for (int64_t i = 0; i < whole; i += 8) RequantizeStep(j, j.input, j.output, i, mult, left, right_neg);
  if (whole == j.count) return;
  const int64_t n = j.count - whole;  // the tail through 8-element copies
  alignas(16) uint8_t x[16] = {}, y[16] = {};
  const int32_t bi = Bytes(j.input_type), bo = Bytes(j.output_type);
  __builtin_memcpy(x, static_cast<const uint8_t*>(j.input) + whole * bi, static_cast<size_t>(n * bi));
  RequantizeStep(j, x, y, 0, mult, left, right_neg);
  __builtin_memcpy(static_cast<uint8_t*>(j.output) + whole * bo, y, static_cast<size_t>(n * bo));
}

void TableLookupNeon(const TableLookupJob& j) {
  uint8x16x4_t t[4];
  for (int q = 0; q < 4; ++q) t[q] = vld1q_u8_x4(reinterpret_cast<const uint8_t*>(j.table) + 64 * q);
  const int64_t whole = j.count / 16 * 16;
  for (int64_t i = 0; i < whole; i += 16) vst1q_s8(j.output + i, Lookup(t, Index16(j, j.input, i)));
  if (whole == j.count) return;
  const int64_t n = j.count - whole;  // the tail through a 16-element copy
  alignas(16) uint8_t x[32] = {};
  int8_t y[16];
  const int32_t bi = j.input_int16 ? 2 : 1;
  __builtin_memcpy(x, static_cast<const uint8_t*>(j.input) + whole * bi, static_cast<size_t>(n * bi));
  vst1q_s8(y, Lookup(t, Index16(j, x, 0)));
  for (int64_t i = 0; i < n; ++i) j.output[whole + i] = y[i];
}

}  // namespace sqhoi::simd
