// Inside the conv2d folder and fully_connected.cpp (a fully connected layer
// is a 1x1 conv): which SIMD conv function runs for a variant and input type,
// how a validated call becomes a simd::ConvJob, and how its pixels split
// into tasks that each own a slice of the scratch. Generic code only.
#pragma once

#include <cstdint>

#include "kernels/context.hpp"
#include "kernels/conv2d/conv2d_job.hpp"
#include "kernels/conv2d/conv2d_ref.hpp"
#include "kernels/variant.hpp"

namespace sqhoi::kernels::conv_detail {

using ConvFn = void (*)(const simd::ConvJob&, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch);
using PackedConvFn = void (*)(const simd::PackedConvJob&, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch);

// The unpacked variant built into this library for (variant, input), or nullptr: the reference.
ConvFn ConvFor(KernelVariant variant, ActivationType input);

// One task's scratch of that variant for depth K, C_in and C_out channels on
// any host (0 for the reference or K > simd::kMaxDepth).
int64_t ConvTaskScratchBytes(KernelVariant variant, ActivationType input, int64_t depth, int32_t in_c, int32_t out_c);

template <typename T>
void SetInput(const T* input, simd::ConvJob& job) {
  if constexpr (sizeof(T) == 1)
    job.input = input;
  else
    job.input16 = input;
}

template <typename T>
void SetOutput(T* output, simd::ConvJob& job) {
  if constexpr (sizeof(T) == 1)
    job.output = output;
  else
    job.output16 = output;
}

}  // namespace sqhoi::kernels::conv_detail
