// Requantize and table lookup entry points (elementwise_ref.hpp) after a
// KernelContext: elementwise_s8_s16_neon.cpp runs when kNeonDot is active,
// else the reference. Output may be the input (in place). No scratch.
#pragma once

#include <cstdint>

#include "kernels/context.hpp"
#include "kernels/elementwise/elementwise_ref.hpp"
#include "kernels/status.hpp"
#include "kernels/tensor.hpp"
#include "kernels/variant.hpp"

namespace sqhoi::kernels {

// Instantiated for (TIn, TOut) in {int8, int16}^2.
template <typename TIn, typename TOut>
Status Requantize(const KernelContext& context, const ref::RequantizeQuant& quant, TensorView<const TIn> input,
                  TensorView<TOut> output);

Status TableLookup(const KernelContext& context, const int8_t* table, TensorView<const int8_t> input,
                   TensorView<int8_t> output);
Status TableLookup(const KernelContext& context, const int8_t* table, TensorView<const int16_t> input,
                   TensorView<int8_t> output);

// One 256-entry table per channel (tables[c * 256 ..], element i uses
// channel i % channels): the reference on every variant. A table per
// element is a gather, and its one use (the 11 theta decodes of a clip) is
// too small to vectorize; the no-scalar-fallback test names it.
template <typename TIn>
Status TableLookupPerChannel(const KernelContext& context, const int8_t* tables, int32_t channels,
                             TensorView<const TIn> input, TensorView<int8_t> output);

}  // namespace sqhoi::kernels
