// Add entry points (TFLite ADD, elementwise_ref.hpp) after a KernelContext:
// with kNeonDot active every overload runs add_s8_s16_neon.cpp; with
// kAvx512Vnni int8 and AddMixed (int16 residual streams) run
// add_s8_avx512.cpp, int16 the reference; else the reference. Output may be
// an input (in place). No scratch.
#pragma once

#include <cstdint>

#include "kernels/context.hpp"
#include "kernels/elementwise/elementwise_ref.hpp"
#include "kernels/status.hpp"
#include "kernels/tensor.hpp"
#include "kernels/variant.hpp"

namespace sqhoi::kernels {

// Scratch bytes Add / AddMixed need on `variant`: none on any variant today.
constexpr int64_t AddScratchBytes(KernelVariant /*variant*/) { return 0; }

Status Add(const KernelContext& context, const ref::AddQuant& quant, ref::ActivationRange activation,
           TensorView<const int8_t> input1, TensorView<const int8_t> input2, TensorView<int8_t> output);
Status Add(const KernelContext& context, const ref::AddQuant& quant, ref::ActivationRange activation,
           TensorView<const int16_t> input1, TensorView<const int16_t> input2, TensorView<int16_t> output);

// Output may be input1 when it is int16 (in place).
Status AddMixed(const KernelContext& context, const ref::AddQuant& quant, ref::ActivationRange activation,
                TensorView<const int16_t> input1, TensorView<const int8_t> input2, TensorView<int16_t> output);
Status AddMixed(const KernelContext& context, const ref::AddQuant& quant, ref::ActivationRange activation,
                TensorView<const int8_t> input1, TensorView<const int8_t> input2, TensorView<int16_t> output);

}  // namespace sqhoi::kernels
