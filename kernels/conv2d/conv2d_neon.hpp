// NEON pieces the AArch64 convolutions (conv2d_s8_neondot.cpp,
// conv2d_s16_neon.cpp) share: weight loads with a zeroed tail and the
// requantizing epilogue of RunConv (conv2d_driver.hpp) on the primitives of
// fixedpoint_neon.hpp. All in an anonymous namespace.
#pragma once

#include <arm_neon.h>

#include <cstdint>

#include "kernels/conv2d/conv2d_job.hpp"
#include "kernels/fixedpoint/fixedpoint_neon.hpp"

namespace sqhoi::simd {
namespace {

// 8 weights widened to int16, zero beyond the depth.
inline int16x8_t LoadWeights8Wide(const int8_t* w, int32_t left) {
  if (left >= 8) return vmovl_s8(vld1_s8(w));
  int8_t tail[8] = {};
  for (int32_t i = 0; i < left; ++i) tail[i] = w[i];
  return vmovl_s8(vld1_s8(tail));
}

inline int8x16_t LoadWeights16(const int8_t* w, int32_t left) {
  if (left >= 16) return vld1q_s8(w);
  int8_t tail[16] = {};  // zero weights beyond the depth
  for (int32_t i = 0; i < left; ++i) tail[i] = w[i];
  return vld1q_s8(tail);
}

// Both variants' epilogue: requantize, clamp, add the residual (int8 or
// int16), store int8 or int16.
struct NeonEpilogue {
  template <class Block>
  static void Epilogue(const ConvJob& j, const Block& blk, const int32_t* acc, int32_t cb,
                       const int8_t* residual, const int16_t* residual16, int8_t* out, int16_t* out16) {
    const ResidualAdd& ra = j.residual;
    for (int32_t c = 0; c < cb; c += 4) {
      const int32_t n = cb - c < 4 ? cb - c : 4;
      int32x4_t x = vaddq_s32(vld1q_s32(acc + c), vld1q_s32(blk.bias_corr + c));
      x = MultiplyByQuantizedMultiplier(x, vld1q_s32(blk.multiplier + c), vld1q_s32(blk.left_shift + c),
                                         vnegq_s32(vld1q_s32(blk.right_shift + c)));
      x = ClampAddZeroPoint(x, j.output_zero_point, j.min, j.max);
      if (residual != nullptr || residual16 != nullptr) {
        int32_t res[4] = {};
        for (int32_t i = 0; i < n; ++i) res[i] = residual != nullptr ? residual[c + i] : residual16[c + i];
        const int32x4_t ls = vdupq_n_s32(ra.left_shift);
        const int32x4_t a = vshlq_s32(vsubq_s32(x, vdupq_n_s32(ra.input1_zero_point)), ls);
        const int32x4_t b = vshlq_s32(vsubq_s32(vld1q_s32(res), vdupq_n_s32(ra.input2_zero_point)), ls);
        const int32x4_t sum = vaddq_s32(MultiplyByQuantizedMultiplier(a, ra.input1_multiplier, ra.input1_shift),
                                        MultiplyByQuantizedMultiplier(b, ra.input2_multiplier, ra.input2_shift));
        x = ClampAddZeroPoint(MultiplyByQuantizedMultiplier(sum, ra.output_multiplier, ra.output_shift), ra.output_zero_point,
                               ra.min, ra.max);
      }
      int32_t lanes[4];
      vst1q_s32(lanes, x);
      StoreClampedLanes(lanes, n, c, out, out16);
    }
  }
};

}  // namespace
}  // namespace sqhoi::simd
