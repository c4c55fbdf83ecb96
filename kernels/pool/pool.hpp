// Pooling entry points after a KernelContext: the scalar reference
// (pool_ref.hpp) on every variant for now, so no scratch.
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

#define SQHOI_MAX_POOL_FORWARD(T)                                                                          \
  inline Status MaxPool2d(const KernelContext& /*context*/, const ref::MaxPool2dParams& params,            \
                          TensorView<const T> input, TensorView<T> output) {                               \
    return ref::MaxPool2d(params, input, output);                                                          \
  }
SQHOI_MAX_POOL_TYPES(SQHOI_MAX_POOL_FORWARD)
#undef SQHOI_MAX_POOL_FORWARD

#define SQHOI_GLOBAL_AVERAGE_POOL_FORWARD(TIn, TOut)                                                       \
  inline Status GlobalAveragePool(const KernelContext& /*context*/, const ref::MeanQuant& quant,           \
                                  TensorView<const TIn> input, TensorView<TOut> output) {                  \
    return ref::GlobalAveragePool(quant, input, output);                                                   \
  }
SQHOI_GLOBAL_AVERAGE_POOL_TYPES(SQHOI_GLOBAL_AVERAGE_POOL_FORWARD)
#undef SQHOI_GLOBAL_AVERAGE_POOL_FORWARD

}  // namespace sqhoi::kernels
