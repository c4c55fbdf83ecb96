// Pooling entry points after a KernelContext: pool_s8_s16_neon.cpp when
// kNeonDot is active, max pool in pool_helium.cpp when kHelium is, else the
// scalar reference (pool_ref.hpp). No scratch.
#pragma once

#include <cstdint>

#include "kernels/context.hpp"
#include "kernels/pool/pool_ref.hpp"
#include "kernels/status.hpp"
#include "kernels/tensor.hpp"
#include "kernels/variant.hpp"

namespace sqhoi::kernels {

// Scratch bytes MaxPool2d / GlobalAveragePool need on `variant`: none.
constexpr int64_t PoolScratchBytes(KernelVariant /*variant*/) { return 0; }

#define SQHOI_MAX_POOL_DECLARE(T)                                                                   \
  Status MaxPool2d(const KernelContext& context, const ref::MaxPool2dParams& params, TensorView<const T> input, \
                   TensorView<T> output);
SQHOI_MAX_POOL_TYPES(SQHOI_MAX_POOL_DECLARE)
#undef SQHOI_MAX_POOL_DECLARE

#define SQHOI_GLOBAL_AVERAGE_POOL_DECLARE(TIn, TOut)                                                     \
  Status GlobalAveragePool(const KernelContext& context, const ref::MeanQuant& quant, TensorView<const TIn> input, \
                           TensorView<TOut> output);
SQHOI_GLOBAL_AVERAGE_POOL_TYPES(SQHOI_GLOBAL_AVERAGE_POOL_DECLARE)
#undef SQHOI_GLOBAL_AVERAGE_POOL_DECLARE

}  // namespace sqhoi::kernels
