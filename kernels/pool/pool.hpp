// Pooling entry points after a KernelContext: max pool has a Helium variant
// (pool_helium.cpp), global average pool runs the scalar reference
// (pool_ref.hpp) on every variant; neither needs scratch.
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

// MaxPool2d: Helium on the Cortex-M55 (pool_helium.cpp), else the reference.
#define SQHOI_MAX_POOL_DECLARE(T)                                                                   \
  Status MaxPool2d(const KernelContext& context, const ref::MaxPool2dParams& params, TensorView<const T> input, \
                   TensorView<T> output);
SQHOI_MAX_POOL_TYPES(SQHOI_MAX_POOL_DECLARE)
#undef SQHOI_MAX_POOL_DECLARE

#define SQHOI_GLOBAL_AVERAGE_POOL_FORWARD(TIn, TOut)                                                       \
  inline Status GlobalAveragePool(const KernelContext& /*context*/, const ref::MeanQuant& quant,           \
                                  TensorView<const TIn> input, TensorView<TOut> output) {                  \
    return ref::GlobalAveragePool(quant, input, output);                                                   \
  }
SQHOI_GLOBAL_AVERAGE_POOL_TYPES(SQHOI_GLOBAL_AVERAGE_POOL_FORWARD)
#undef SQHOI_GLOBAL_AVERAGE_POOL_FORWARD

}  // namespace sqhoi::kernels
