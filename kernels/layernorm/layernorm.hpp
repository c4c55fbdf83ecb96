// LayerNorm entry points: ref::LayerNorm's arguments (layernorm_ref.hpp)
// after a KernelContext. layernorm_avx512.cpp runs when kAvx512Vnni is
// active, layernorm_neon.cpp when kNeonDot is, else the reference; same
// overloads. No variant needs scratch.
#pragma once

#include <cstdint>

#include "kernels/context.hpp"
#include "kernels/layernorm/layernorm_ref.hpp"
#include "kernels/status.hpp"
#include "kernels/variant.hpp"

namespace sqhoi::kernels {

// Scratch bytes LayerNorm needs on `variant`: none on any variant today.
constexpr int64_t LayerNormScratchBytes(const ref::LayerNormDims& /*dims*/, KernelVariant /*variant*/) { return 0; }

#define SQHOI_LAYERNORM_DECLARE(In, Out)                                                                       \
  Status LayerNorm(const KernelContext& context, const ref::LayerNormParams& params,                           \
                   const ref::LayerNormDims& dims, const In* input, Out* output);
SQHOI_LAYERNORM_TYPES(SQHOI_LAYERNORM_DECLARE)
#undef SQHOI_LAYERNORM_DECLARE

}  // namespace sqhoi::kernels
