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

inline Status MaxPool2d(const KernelContext& /*context*/, const ref::MaxPool2dParams& params,
                        TensorView<const int8_t> input, TensorView<int8_t> output) {
  return ref::MaxPool2d(params, input, output);
}
inline Status MaxPool2d(const KernelContext& /*context*/, const ref::MaxPool2dParams& params,
                        TensorView<const int16_t> input, TensorView<int16_t> output) {
  return ref::MaxPool2d(params, input, output);
}

inline Status GlobalAveragePool(const KernelContext& /*context*/, const ref::MeanQuant& quant,
                                TensorView<const int8_t> input, TensorView<int8_t> output) {
  return ref::GlobalAveragePool(quant, input, output);
}
inline Status GlobalAveragePool(const KernelContext& /*context*/, const ref::MeanQuant& quant,
                                TensorView<const int16_t> input, TensorView<int16_t> output) {
  return ref::GlobalAveragePool(quant, input, output);
}
inline Status GlobalAveragePool(const KernelContext& /*context*/, const ref::MeanQuant& quant,
                                TensorView<const int16_t> input, TensorView<int8_t> output) {
  return ref::GlobalAveragePool(quant, input, output);
}

}  // namespace sqhoi::kernels
