// AArch64 NEON TFLite ADD, bit-exact with ref::AddElement over two tensors
// of int8 or int16 elements (Add int8 and int16, AddMixed): 8 elements per
// step, widened to 2 x 4 int32 lanes, then the steps of ref::AddElement on
// the primitives of fixedpoint_neon.hpp: (q - zp) << left_shift (no
// overflow: the validated bound), each input's MultiplyByQuantizedMultiplier,
// their sum (validated <= INT32_MAX), the output's, zero point and clamp.
// The conv epilogue's residual add (conv2d_neon.hpp) is the same arithmetic.
#include <arm_neon.h>

#include <cstddef>
#include <cstdint>

#include "kernels/elementwise/add_job.hpp"
#include "kernels/fixedpoint/fixedpoint_neon.hpp"

namespace sqhoi::simd {
namespace {

struct AddLanes {
  int32x4_t zp1, zp2, ls;
  int32x4_t mult1, left1, right1, mult2, left2, right2, mult_out, left_out, right_out;
  int32_t zp_out, min, max;
};

AddLanes MakeAddLanes(const ResidualAdd& ra) {
  const auto left = [](int32_t shift) { return vdupq_n_s32(shift > 0 ? shift : 0); };
  const auto right_neg = [](int32_t shift) { return vdupq_n_s32(shift > 0 ? 0 : shift); };
  return {vdupq_n_s32(ra.input1_zero_point), vdupq_n_s32(ra.input2_zero_point), vdupq_n_s32(ra.left_shift),
          vdupq_n_s32(ra.input1_multiplier), left(ra.input1_shift), right_neg(ra.input1_shift),
          vdupq_n_s32(ra.input2_multiplier), left(ra.input2_shift), right_neg(ra.input2_shift),
          vdupq_n_s32(ra.output_multiplier), left(ra.output_shift), right_neg(ra.output_shift),
          ra.output_zero_point, ra.min, ra.max};
}

inline int32x4_t AddElement(int32x4_t a, int32x4_t b, const AddLanes& k) {
  const int32x4_t sa = MultiplyByQuantizedMultiplier(vshlq_s32(vsubq_s32(a, k.zp1), k.ls), k.mult1, k.left1, k.right1);
  const int32x4_t sb = MultiplyByQuantizedMultiplier(vshlq_s32(vsubq_s32(b, k.zp2), k.ls), k.mult2, k.left2, k.right2);
  const int32x4_t y = MultiplyByQuantizedMultiplier(vaddq_s32(sa, sb), k.mult_out, k.left_out, k.right_out);
  return ClampAddZeroPoint(y, k.zp_out, k.min, k.max);
}

// 8 elements of an int8 or int16 operand as int16 lanes.
inline int16x8_t Load8(const void* p, ElementType t, int64_t i) {
  if (t == ElementType::kInt16) return vld1q_s16(static_cast<const int16_t*>(p) + i);
  return vmovl_s8(vld1_s8(static_cast<const int8_t*>(p) + i));
}

// Elements [i, i + 8) of the operands into the output; all 8 are read before any is written (in place).
inline void AddStep(const AddAnyJob& j, const AddLanes& k, const void* in1, const void* in2, void* out, int64_t i) {
  const int16x8_t a = Load8(in1, j.input1_type, i), b = Load8(in2, j.input2_type, i);
  const int32x4_t lo = AddElement(vmovl_s16(vget_low_s16(a)), vmovl_s16(vget_low_s16(b)), k);
  const int32x4_t hi = AddElement(vmovl_high_s16(a), vmovl_high_s16(b), k);
  const int16x8_t y = vcombine_s16(vmovn_s32(lo), vmovn_s32(hi));  // clamped to the output type already
  if (j.output_type == ElementType::kInt16)
    vst1q_s16(static_cast<int16_t*>(out) + i, y);
  else
    vst1_s8(static_cast<int8_t*>(out) + i, vmovn_s16(y));
}

int32_t Bytes(ElementType t) { return t == ElementType::kInt16 ? 2 : 1; }

}  // namespace

void AddNeon(const AddAnyJob& j) {
  const AddLanes k = MakeAddLanes(j.add);  // once, not per vector
  const int64_t whole = j.count / 8 * 8;
  for (int64_t i = 0; i < whole; i += 8) AddStep(j, k, j.input1, j.input2, j.output, i);
  if (whole == j.count) return;
  // The tail through 8-element copies (never reading or writing past the tensors).
  const int64_t n = j.count - whole;
  alignas(16) uint8_t a[16] = {}, b[16] = {}, y[16] = {};
  const int32_t b1 = Bytes(j.input1_type), b2 = Bytes(j.input2_type), bo = Bytes(j.output_type);
  __builtin_memcpy(a, static_cast<const uint8_t*>(j.input1) + whole * b1, static_cast<size_t>(n * b1));
  __builtin_memcpy(b, static_cast<const uint8_t*>(j.input2) + whole * b2, static_cast<size_t>(n * b2));
  AddStep(j, k, a, b, y, 0);
  __builtin_memcpy(static_cast<uint8_t*>(j.output) + whole * bo, y, static_cast<size_t>(n * bo));
}

}  // namespace sqhoi::simd
