// Helium (MVE) pieces the Cortex-M55 convolutions (conv2d_s8_helium.cpp,
// conv2d_s16_helium.cpp) share: the requantizing epilogue of RunConv
// (conv2d_driver.hpp) on the primitives of fixedpoint_helium.hpp, 4 int32
// lanes at a time. All in an anonymous namespace.
#pragma once

#include <arm_mve.h>

#include <cstdint>

#include "kernels/conv2d/conv2d_job.hpp"
#include "kernels/fixedpoint/fixedpoint_helium.hpp"

namespace sqhoi::simd {
namespace {

// TFLite ADD of 4 lanes: a is input1 (the conv result), b input2, both raw
// values; clamped to ra's activation range. Also the Helium Add
// (elementwise/add_s8_helium.cpp).
inline int32x4_t ResidualAddLanes(const ResidualAdd& ra, int32x4_t a, int32x4_t b) {
  a = vshlq_r_s32(vsubq_n_s32(a, ra.input1_zero_point), ra.left_shift);
  b = vshlq_r_s32(vsubq_n_s32(b, ra.input2_zero_point), ra.left_shift);
  const int32x4_t sum = vaddq_s32(MultiplyByQuantizedMultiplier(a, ra.input1_multiplier, ra.input1_shift),
                                  MultiplyByQuantizedMultiplier(b, ra.input2_multiplier, ra.input2_shift));
  return ClampAddZeroPoint(MultiplyByQuantizedMultiplier(sum, ra.output_multiplier, ra.output_shift),
                           ra.output_zero_point, ra.min, ra.max);
}

// Requantize, clamp, add the residual (int8 or int16), store int8 or int16.
struct HeliumEpilogue {
  template <class Block>
  static void Epilogue(const ConvJob& j, const Block& blk, const int32_t* acc, int32_t cb,
                       const int8_t* residual, const int16_t* residual16, int8_t* out, int16_t* out16) {
    for (int32_t c = 0; c < cb; c += 4) {
      const int32_t n = cb - c < 4 ? cb - c : 4;
      int32x4_t x = vaddq_s32(vld1q_s32(acc + c), vld1q_s32(blk.bias_corr + c));
      x = MultiplyByQuantizedMultiplier(x, vld1q_s32(blk.multiplier + c), vld1q_s32(blk.left_shift + c),
                                        vnegq_s32(vld1q_s32(blk.right_shift + c)));
      x = ClampAddZeroPoint(x, j.output_zero_point, j.min, j.max);
      const mve_pred16_t lanes_n = vctp32q(static_cast<uint32_t>(n));
      if (residual != nullptr || residual16 != nullptr) {
        const int32x4_t res =
            residual != nullptr ? vldrbq_z_s32(residual + c, lanes_n) : vldrhq_z_s32(residual16 + c, lanes_n);
        x = ResidualAddLanes(j.residual, x, res);
      }
      // Narrowing stores of the n lanes left (values already in the output type's range).
      if (out16 != nullptr)
        vstrhq_p_s32(out16 + c, x, lanes_n);
      else
        vstrbq_p_s32(out + c, x, lanes_n);
    }
  }
};

}  // namespace
}  // namespace sqhoi::simd
