// FullyConnected entry points: ref::FullyConnected's arguments
// (fully_connected_ref.hpp) after a KernelContext. A fully connected layer
// runs as a 1x1 convolution over a [1][1][M][K] input on the conv2d variants
// (kernels/conv2d/), bit-identical to the reference; K > 4608 runs the reference.
#pragma once

#include <cstdint>

#include "kernels/context.hpp"
#include "kernels/conv2d/conv2d.hpp"
#include "kernels/fully_connected/fully_connected_ref.hpp"
#include "kernels/status.hpp"
#include "kernels/tensor.hpp"
#include "kernels/variant.hpp"

namespace sqhoi::kernels {

using ref::FullyConnectedParams;
using ref::FullyConnectedQuant;

// Scratch bytes FullyConnected needs on `variant` for weights [N][K] (0: the reference runs).
int64_t FullyConnectedScratchBytes(const Shape& weights, ActivationType input, KernelVariant variant);

// An int16 output (heads whose values need more than 8 bits) runs the same
// SIMD variants; an int16 input (16x8) the conv2d_s16_* ones.
#define SQHOI_FULLY_CONNECTED_DECLARE(TIn, TOut)                                                         \
  Status FullyConnected(const KernelContext& context, const FullyConnectedParams& params,               \
                        const FullyConnectedQuant& quant, TensorView<const TIn> input,                  \
                        TensorView<const int8_t> weights, TensorView<const int32_t> bias, TensorView<TOut> output);
SQHOI_FULLY_CONNECTED_TYPES(SQHOI_FULLY_CONNECTED_DECLARE)
#undef SQHOI_FULLY_CONNECTED_DECLARE

// Scratch bytes FullyConnectedPacked needs on `variant` for an input [M][K]
// and weights [N][K]: the packed microkernel's or FullyConnected's.
int64_t FullyConnectedPackedScratchBytes(const Shape& input, const Shape& weights, KernelVariant variant);

// FullyConnected over weights [N][K] packed as a [N][1][1][K] conv filter
// (PackConv2dFilter with quant.input_zero_point): the packed microkernel
// over the M input rows wherever this CPU runs weights.variant, else
// FullyConnected on the original weights (none: kUnsupported); bit-identical
// to ref::FullyConnected either way. int8 or int16 output.
Status FullyConnectedPacked(const KernelContext& context, const FullyConnectedParams& params,
                            const FullyConnectedQuant& quant, TensorView<const int8_t> input,
                            const PackedConv2dFilter& weights, TensorView<int8_t> output);
Status FullyConnectedPacked(const KernelContext& context, const FullyConnectedParams& params,
                            const FullyConnectedQuant& quant, TensorView<const int8_t> input,
                            const PackedConv2dFilter& weights, TensorView<int16_t> output);

}  // namespace sqhoi::kernels
