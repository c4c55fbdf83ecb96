// int8 fully connected / GEMM, scalar reference (TFLite integer_ops
// FullyConnected, per-channel).
//
// Layouts: input int8 [M][K] (rows = batch or tokens); weights int8
// [N][K] row-major ([out][in], as torch.nn.Linear.weight), symmetric per
// output row (zero point 0, values in [-127, 127]); bias int32 [N] at scale
// s_in * s_w[n] (may be null = zero); output int8 [M][N], or int16 [M][N]
// for a head whose output needs more than 8 bits (hand parameters: metres
// next to radians); the same arithmetic with the int16 clamp.
//
//   acc[m][n] = bias[n] + sum_k (x[m][k] - zp_in) * w[n][k]
//   y[m][n]   = clamp(MultiplyByQuantizedMultiplier(acc, output_requant[n]) + zp_out)
// fused ReLU = activation {zp_out, 127}.
//
// Accumulator bound: |acc| <= K * 255 * 128 + max|bias|; the FFN's
// K = 2048 gives 66,846,720 and the superquadric head's K = 4096 gives
// 133,693,440, both far below 2^31 - 1; checked on every call.
//
// 16x8: the input may be int16 (symmetric, zero point 0); the bound is then
// checked per output channel on the actual weights (CheckInt16InputBound in
// kernels/params.hpp), as for Conv2d.
#pragma once

#include <cstdint>

#include "kernels/quant.hpp"
#include "kernels/params.hpp"
#include "kernels/status.hpp"
#include "kernels/tensor.hpp"

namespace sqhoi::ref {

struct FullyConnectedParams {
  ActivationRange activation;
};

struct FullyConnectedQuant {
  int32_t input_zero_point = 0;
  int32_t output_zero_point = 0;
  const Requantizer* output_requant = nullptr;  // [N]: s_in * s_w[n] / s_out
};

// The (input, output) element types every FullyConnected overload comes in:
// int8 -> int8, int8 -> int16 (a head whose values need more than 8 bits),
// and the 16x8 forms int16 -> int16 and int16 -> int8. The reference and the
// dispatch (fully_connected.hpp) stamp their overloads from it.
#define SQHOI_FULLY_CONNECTED_TYPES(X) X(int8_t, int8_t) X(int8_t, int16_t) X(int16_t, int16_t) X(int16_t, int8_t)

// ValidateFullyConnected: every shape, quantization and accumulator-bound
// check of FullyConnected, without computing: shared by all variants.
#define SQHOI_FULLY_CONNECTED_REF_DECLARE(TIn, TOut)                                                   \
  Status ValidateFullyConnected(const FullyConnectedParams& params, const FullyConnectedQuant& quant, \
                                TensorView<const TIn> input, TensorView<const int8_t> weights,        \
                                TensorView<const int32_t> bias, TensorView<TOut> output);             \
  Status FullyConnected(const FullyConnectedParams& params, const FullyConnectedQuant& quant,         \
                        TensorView<const TIn> input, TensorView<const int8_t> weights,                \
                        TensorView<const int32_t> bias, TensorView<TOut> output);
SQHOI_FULLY_CONNECTED_TYPES(SQHOI_FULLY_CONNECTED_REF_DECLARE)
#undef SQHOI_FULLY_CONNECTED_REF_DECLARE

}  // namespace sqhoi::ref
