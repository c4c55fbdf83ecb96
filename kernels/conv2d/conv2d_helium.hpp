// Helium (MVE) pieces the Cortex-M55 convolutions (conv2d_helium_loop.hpp)
// and the Helium Add (elementwise/add_s8_helium.cpp) share: TFLite ADD on 4
// int32 lanes, on the primitives of fixedpoint_helium.hpp. All in an
// anonymous namespace.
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

}  // namespace
}  // namespace sqhoi::simd
