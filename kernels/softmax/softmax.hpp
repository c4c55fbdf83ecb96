// Softmax entry points: ref::Softmax's arguments (softmax_ref.hpp) after a
// KernelContext. softmax_s32_avx512.cpp runs when kAvx512Vnni is active,
// softmax_s32_neon.cpp when kNeonDot is, for keys <= 4096 (softmax_job.hpp);
// else the reference; same overloads.
#pragma once

#include <cstdint>

#include "kernels/context.hpp"
#include "kernels/quant.hpp"
#include "kernels/softmax/softmax_ref.hpp"
#include "kernels/status.hpp"
#include "kernels/variant.hpp"

namespace sqhoi::kernels {

// Scratch bytes Softmax needs on `variant` (0: the reference runs).
int64_t SoftmaxScratchBytes(const ref::SoftmaxDims& dims, KernelVariant variant);

#define SQHOI_SOFTMAX_DECLARE(In, Out)                                                                         \
  Status Softmax(const KernelContext& context, const ref::SoftmaxParams& params, const ref::SoftmaxMask& mask, \
                 const ref::SoftmaxDims& dims, const In* input, Out* output);
SQHOI_SOFTMAX_TYPES(SQHOI_SOFTMAX_DECLARE)
#undef SQHOI_SOFTMAX_DECLARE

// Test hook for the softmax variants: the exp of each logit difference
// (diff <= 0, |diff| <= 2^32) exactly as the active variant computes it;
// false (nothing written) if the active variant has no SIMD softmax (on
// Helium also for a diff below INT32_MIN: its softmax takes int8 / int16 rows).
bool SoftmaxExpOfDiffForTest(const int64_t* diff, int32_t count, const Requantizer& logit_scale, int32_t* out);

}  // namespace sqhoi::kernels
