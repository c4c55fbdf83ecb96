// int8 2-D convolution, scalar reference (TFLite integer_ops::ConvPerChannel).
//
// Layouts: input NHWC int8 [N][H][W][C_in]; filter OHWI int8
// [C_out][K_h][K_w][C_in], symmetric per output channel (zero point 0, values
// in [-127, 127]); bias int32 [C_out] at scale s_in * s_w[c] (may be null =
// zero); output NHWC int8 [N][H_out][W_out][C_out] with
// H_out = (H + pad.top + pad.bottom - K_h) / stride_h + 1 (likewise W_out).
//
//   acc[c] = bias[c] + sum_{ky,kx,ci} (x(iy, ix, ci) - zp_in) * w[c][ky][kx][ci]
//   y[c]   = clamp(MultiplyByQuantizedMultiplier(acc, output_requant[c]) + zp_out)
// where x at a padded position is pad_values[ci] (nullptr: zp_in, i.e. zero).
// Without residual the clamp is `activation` (fused ReLU = {zp_out, 127}).
// With residual, y is clamped to [-128, 127] (the unfused conv output tensor)
// and then out = AddElement(residual.quant, activation, y, residual[...]):
// bit-identical to Conv2d followed by Add.
//
// Accumulator bound: K = K_h * K_w * C_in, |acc| <= K * 255 * 128 + max|bias|.
// The largest model shape, 3x3x512 (K = 4608), gives 150,405,120 < 2^31 - 1;
// the kernel checks K * MaxAbsOffset(zp_in) * 128 + max|bias| <= INT32_MAX on
// every call and returns kUnsupported otherwise.
//
// 16x8 (int16 activations, int8 weights; TFLite's int16x8 mode): the input
// and/or the output may be int16, symmetric (an int16 input must have zero
// point 0 and pads with 0; pad_values is int8-input only), the same
// arithmetic with the output type's clamp; a fused residual has the output's
// type (int16: AddQuant with left_shift 15, zero points 0). With an int16
// input the depth-wide bound (K * 32768 * 128) would stop at K = 511, so the
// bound is checked per output channel on the actual weights:
// 32768 * sum_k |w[c][k]| + |bias[c]| <= INT32_MAX (the model's largest
// sum |w| is about 57,000 of the 65,535 this allows).
#pragma once

#include <cstdint>

#include "kernels/quant.hpp"
#include "kernels/elementwise/elementwise_ref.hpp"
#include "kernels/params.hpp"
#include "kernels/status.hpp"
#include "kernels/tensor.hpp"

namespace sqhoi::ref {

struct Conv2dParams {
  int32_t stride_h = 1;
  int32_t stride_w = 1;
  Padding padding;
  ActivationRange activation;  // clamp of the final output
};

struct Conv2dQuant {
  int32_t input_zero_point = 0;
  int32_t output_zero_point = 0;        // of the conv result (add input1 when fused)
  const Requantizer* output_requant = nullptr;  // [C_out]: s_in * s_w[c] / s_out
  const int8_t* pad_values = nullptr;   // [C_in] value of padded pixels; nullptr = zp_in
};

// Optional fused residual: out = ADD(conv result, residual) with TFLite ADD
// semantics; quant.input1_zero_point must equal Conv2dQuant::output_zero_point.
template <typename T>
struct Conv2dResidualT {
  TensorView<const T> input;  // same shape as the output
  AddQuant quant;             // left_shift 20 (int8) or 15 (int16)
};
using Conv2dResidual = Conv2dResidualT<int8_t>;
using Conv2dResidual16 = Conv2dResidualT<int16_t>;

// The (input, output) element types every Conv2d overload comes in: int8 ->
// int8, and the 16x8 forms int8 -> int16 (a first layer reading an int8
// image), int16 -> int16 and int16 -> int8. The reference, the dispatch
// (conv2d.hpp) and the packed entry points stamp their overloads from it.
#define SQHOI_CONV2D_TYPES(X) X(int8_t, int8_t) X(int8_t, int16_t) X(int16_t, int16_t) X(int16_t, int8_t)

// ValidateConv2d: every shape, quantization and accumulator-bound check of
// Conv2d, without computing: the one validation all variants share.
#define SQHOI_CONV2D_REF_DECLARE(TIn, TOut)                                                                  \
  Status ValidateConv2d(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const TIn> input,   \
                        TensorView<const int8_t> filter, TensorView<const int32_t> bias,                    \
                        const Conv2dResidualT<TOut>* residual, TensorView<TOut> output);                    \
  Status Conv2d(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const TIn> input,           \
                TensorView<const int8_t> filter, TensorView<const int32_t> bias,                            \
                const Conv2dResidualT<TOut>* residual, TensorView<TOut> output);
SQHOI_CONV2D_TYPES(SQHOI_CONV2D_REF_DECLARE)
#undef SQHOI_CONV2D_REF_DECLARE

}  // namespace sqhoi::ref
