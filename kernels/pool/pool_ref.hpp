// int8 pooling, scalar reference. No scratch.
//
// MaxPool2d (TFLite reference MaxPool): NHWC in/out, same quantization in and
// out; padded positions are excluded (not treated as values), so every
// padding must be smaller than the window; out = clamp(max over window).
// H_out = (H + pad.top + pad.bottom - K_h) / stride_h + 1 (likewise W_out).
//
// GlobalAveragePool (TFLite integer_ops::Mean over H and W, int8):
//   acc = sum_{h,w} (x - zp_in)                       |acc| <= H * W * 255
//   acc = MultiplyByQuantizedMultiplier(acc, s_in / s_out)
//   acc = round_half_away_from_zero(acc / (H * W))    (TFLite's +-n/2 then /)
//   out = clamp(acc + zp_out, -128, 127)
// input [N][H][W][C] -> output [N][C] (rank 2) or [N][1][1][C] (rank 4).
//
// 16x8: both also take int16 tensors (MaxPool2d int16 -> int16;
// GlobalAveragePool int16 -> int16 or int8, |acc| <= H * W * 65535), the
// same arithmetic with the type's clamp.
#pragma once

#include <cstdint>

#include "kernels/quant.hpp"
#include "kernels/params.hpp"
#include "kernels/status.hpp"
#include "kernels/tensor.hpp"

namespace sqhoi::ref {

struct MaxPool2dParams {
  int32_t filter_h = 3;
  int32_t filter_w = 3;
  int32_t stride_h = 2;
  int32_t stride_w = 2;
  Padding padding;
  ActivationRange activation;
};

// The element types each pooling overload comes in (the reference and the
// dispatch, pool.hpp, stamp their overloads from these lists).
#define SQHOI_MAX_POOL_TYPES(X) X(int8_t) X(int16_t)
#define SQHOI_GLOBAL_AVERAGE_POOL_TYPES(X) X(int8_t, int8_t) X(int16_t, int16_t) X(int16_t, int8_t)

// Validate*: every check of the op without computing (shared with the SIMD variants).
#define SQHOI_MAX_POOL_REF_DECLARE(T)                                                               \
  Status MaxPool2d(const MaxPool2dParams& params, TensorView<const T> input, TensorView<T> output); \
  Status ValidateMaxPool2d(const MaxPool2dParams& params, TensorView<const T> input, TensorView<T> output);
SQHOI_MAX_POOL_TYPES(SQHOI_MAX_POOL_REF_DECLARE)
#undef SQHOI_MAX_POOL_REF_DECLARE

struct MeanQuant {
  int32_t input_zero_point = 0;
  int32_t output_zero_point = 0;
  Requantizer scale;  // s_in / s_out
};

#define SQHOI_GLOBAL_AVERAGE_POOL_REF_DECLARE(TIn, TOut)                                                     \
  Status GlobalAveragePool(const MeanQuant& quant, TensorView<const TIn> input, TensorView<TOut> output); \
  Status ValidateGlobalAveragePool(const MeanQuant& quant, TensorView<const TIn> input, TensorView<TOut> output);
SQHOI_GLOBAL_AVERAGE_POOL_TYPES(SQHOI_GLOBAL_AVERAGE_POOL_REF_DECLARE)
#undef SQHOI_GLOBAL_AVERAGE_POOL_REF_DECLARE

}  // namespace sqhoi::ref
