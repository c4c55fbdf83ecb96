#include "kernels/conv2d/conv2d_ref.hpp"

namespace sqhoi::ref {
namespace {

constexpr int64_t kMaxAbsWeight = 128;  // bound holds even if a weight is -128

template <typename TIn, typename TOut>
Status CheckShapes(const Conv2dParams& p, TensorView<const TIn> input, TensorView<const int8_t> filter,
                   TensorView<const int32_t> bias, TensorView<TOut> output) {
  if (input.shape.rank != 4)
    return Status::Error(StatusCode::kInvalidArgument, "conv2d: input rank (NHWC)", 4, input.shape.rank);
  if (filter.shape.rank != 4)
    return Status::Error(StatusCode::kInvalidArgument, "conv2d: filter rank (OHWI)", 4, filter.shape.rank);
  if (output.shape.rank != 4)
    return Status::Error(StatusCode::kInvalidArgument, "conv2d: output rank (NHWC)", 4, output.shape.rank);
  if (input.data == nullptr || filter.data == nullptr || output.data == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "conv2d: null input, filter or output data");
  if (p.stride_h < 1 || p.stride_w < 1)
    return Status::Error(StatusCode::kInvalidArgument, "conv2d: stride must be >= 1", 1, p.stride_h < 1 ? p.stride_h : p.stride_w);
  const Padding& pad = p.padding;
  if (pad.top < 0 || pad.left < 0 || pad.bottom < 0 || pad.right < 0)
    return Status::Error(StatusCode::kInvalidArgument, "conv2d: negative padding");
  for (int i = 0; i < 4; ++i)
    if (input.shape[i] < 1 || filter.shape[i] < 1 || output.shape[i] < 1)
      return Status::Error(StatusCode::kInvalidArgument, "conv2d: a dimension is < 1", i);
  if (filter.shape[3] != input.shape[3])
    return Status::Error(StatusCode::kInvalidArgument, "conv2d: filter input channels differ from input channels",
                         input.shape[3], filter.shape[3]);
  if (output.shape[0] != input.shape[0])
    return Status::Error(StatusCode::kInvalidArgument, "conv2d: output batch differs from input batch", input.shape[0], output.shape[0]);
  if (output.shape[3] != filter.shape[0])
    return Status::Error(StatusCode::kInvalidArgument, "conv2d: output channels differ from filter output channels",
                         filter.shape[0], output.shape[3]);
  const int64_t padded_h = int64_t{input.shape[1]} + pad.top + pad.bottom;
  const int64_t padded_w = int64_t{input.shape[2]} + pad.left + pad.right;
  if (padded_h < filter.shape[1] || padded_w < filter.shape[2])
    return Status::Error(StatusCode::kInvalidArgument, "conv2d: filter larger than padded input");
  const int64_t out_h = (padded_h - filter.shape[1]) / p.stride_h + 1;
  const int64_t out_w = (padded_w - filter.shape[2]) / p.stride_w + 1;
  if (output.shape[1] != out_h)
    return Status::Error(StatusCode::kInvalidArgument, "conv2d: output height", out_h, output.shape[1]);
  if (output.shape[2] != out_w)
    return Status::Error(StatusCode::kInvalidArgument, "conv2d: output width", out_w, output.shape[2]);
  if (bias.data != nullptr && !(bias.shape == MakeShape(filter.shape[0])))
    return Status::Error(StatusCode::kInvalidArgument, "conv2d: bias shape must be [C_out]", filter.shape[0], bias.shape[0]);
  return Status::Ok();
}

template <typename TIn, typename TOut>
Status CheckQuant(const Conv2dParams& p, const Conv2dQuant& q, TensorView<const int8_t> filter,
                  TensorView<const int32_t> bias) {
  const int32_t c_out = filter.shape[0];
  const int64_t depth = int64_t{filter.shape[1]} * filter.shape[2] * filter.shape[3];
  constexpr bool kInt16Input = sizeof(TIn) == 2;
  if constexpr (kInt16Input) {
    if (q.input_zero_point != 0)
      return Status::Error(StatusCode::kInvalidArgument, "conv2d: int16 input zero point must be 0", 0, q.input_zero_point);
    if (q.pad_values != nullptr)
      return Status::Error(StatusCode::kInvalidArgument, "conv2d: pad values are for int8 inputs only");
  } else {
    SQHOI_RETURN_IF_ERROR(CheckZeroPoint<int8_t>(q.input_zero_point, "conv2d: input zero point outside int8"));
  }
  constexpr bool kInt16Output = sizeof(TOut) == 2;
  SQHOI_RETURN_IF_ERROR(CheckZeroPoint<TOut>(q.output_zero_point, kInt16Output ? "conv2d: output zero point outside int16"
                                                                               : "conv2d: output zero point outside int8"));
  SQHOI_RETURN_IF_ERROR(CheckActivation<TOut>(p.activation, kInt16Output ? "conv2d: activation range outside int16"
                                                                         : "conv2d: activation range outside int8"));
  if (q.output_requant == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "conv2d: null per-channel output requantizers");
  int64_t max_bias = 0;
  for (int32_t c = 0; c < c_out; ++c) {
    SQHOI_RETURN_IF_ERROR(CheckRequantizer(q.output_requant[c], "conv2d: output requantizer of a channel out of range"));
    if (bias.data != nullptr) {
      const int64_t b = bias.data[c] < 0 ? -int64_t{bias.data[c]} : int64_t{bias.data[c]};
      if (b > max_bias) max_bias = b;
    }
  }
  if constexpr (kInt16Input) {
    return CheckInt16InputBound(filter.data, c_out, depth, bias.data,
                                "conv2d: int16-input accumulator bound of an output channel exceeds int32 "
                                "(32768 * sum|w| + |bias|; found = the channel)");
  } else {
    const int64_t bound = depth * MaxAbsOffset<int8_t>(q.input_zero_point) * kMaxAbsWeight + max_bias;
    if (bound > kAccumulatorMax)
      return Status::Error(StatusCode::kUnsupported, "conv2d: accumulator bound exceeds int32 (depth or bias too large)",
                           kAccumulatorMax, bound);
    return Status::Ok();
  }
}

template <typename TIn, typename TOut>
Status ValidateConv2dT(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const TIn> input,
                       TensorView<const int8_t> filter, TensorView<const int32_t> bias,
                       const Conv2dResidualT<TOut>* residual, TensorView<TOut> output) {
  SQHOI_RETURN_IF_ERROR(CheckShapes(params, input, filter, bias, output));
  SQHOI_RETURN_IF_ERROR((CheckQuant<TIn, TOut>(params, quant, filter, bias)));
  if (residual != nullptr) {
    if (!(residual->input.shape == output.shape))
      return Status::Error(StatusCode::kInvalidArgument, "conv2d: residual shape differs from output",
                           output.size(), residual->input.size());
    if (residual->input.data == nullptr) return Status::Error(StatusCode::kInvalidArgument, "conv2d: null residual data");
    if (residual->quant.input1_zero_point != quant.output_zero_point)
      return Status::Error(StatusCode::kInvalidArgument, "conv2d: residual add input1 zero point differs from conv output zero point",
                           quant.output_zero_point, residual->quant.input1_zero_point);
    SQHOI_RETURN_IF_ERROR(CheckAddQuant<TOut>(residual->quant, "conv2d: residual add quantization invalid"));
  }
  return Status::Ok();
}

template <typename TIn, typename TOut>
Status Conv2dT(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const TIn> input,
               TensorView<const int8_t> filter, TensorView<const int32_t> bias, const Conv2dResidualT<TOut>* residual,
               TensorView<TOut> output) {
  SQHOI_RETURN_IF_ERROR(ValidateConv2dT(params, quant, input, filter, bias, residual, output));
  const int32_t batches = input.shape[0], in_h = input.shape[1], in_w = input.shape[2], in_c = input.shape[3];
  const int32_t out_h = output.shape[1], out_w = output.shape[2], out_c = output.shape[3];
  const int32_t k_h = filter.shape[1], k_w = filter.shape[2];
  const ActivationRange conv_range = residual != nullptr ? FullRange<TOut>() : params.activation;

  for (int32_t b = 0; b < batches; ++b) {
    for (int32_t oy = 0; oy < out_h; ++oy) {
      for (int32_t ox = 0; ox < out_w; ++ox) {
        const int32_t iy0 = oy * params.stride_h - params.padding.top;
        const int32_t ix0 = ox * params.stride_w - params.padding.left;
        const int64_t out_index = ((int64_t{b} * out_h + oy) * out_w + ox) * out_c;
        for (int32_t co = 0; co < out_c; ++co) {
          int32_t acc = bias.data != nullptr ? bias.data[co] : 0;
          for (int32_t ky = 0; ky < k_h; ++ky) {
            const int32_t iy = iy0 + ky;
            for (int32_t kx = 0; kx < k_w; ++kx) {
              const int32_t ix = ix0 + kx;
              const int8_t* w = filter.data + ((int64_t{co} * k_h + ky) * k_w + kx) * in_c;
              if (iy >= 0 && iy < in_h && ix >= 0 && ix < in_w) {
                const TIn* x = input.data + ((int64_t{b} * in_h + iy) * in_w + ix) * in_c;
                for (int32_t ci = 0; ci < in_c; ++ci) acc += (x[ci] - quant.input_zero_point) * w[ci];
              } else if (quant.pad_values != nullptr) {  // int8 inputs only (validated)
                for (int32_t ci = 0; ci < in_c; ++ci) acc += (quant.pad_values[ci] - quant.input_zero_point) * w[ci];
              }  // else: padding is zp_in, which contributes zero
            }
          }
          const int64_t y = int64_t{quant.output_requant[co].Apply(acc)} + quant.output_zero_point;
          int32_t out = static_cast<int32_t>(y < conv_range.min ? conv_range.min : (y > conv_range.max ? conv_range.max : y));
          if (residual != nullptr)
            out = AddElement(residual->quant, params.activation, out, residual->input.data[out_index + co]);
          output.data[out_index + co] = static_cast<TOut>(out);
        }
      }
    }
  }
  return Status::Ok();
}

}  // namespace

#define SQHOI_CONV2D_OVERLOADS(TIn, TOut)                                                                    \
  Status ValidateConv2d(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const TIn> input,     \
                        TensorView<const int8_t> filter, TensorView<const int32_t> bias,                      \
                        const Conv2dResidualT<TOut>* residual, TensorView<TOut> output) {                     \
    return ValidateConv2dT<TIn, TOut>(params, quant, input, filter, bias, residual, output);                   \
  }                                                                                                            \
  Status Conv2d(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const TIn> input,             \
                TensorView<const int8_t> filter, TensorView<const int32_t> bias,                              \
                const Conv2dResidualT<TOut>* residual, TensorView<TOut> output) {                             \
    return Conv2dT<TIn, TOut>(params, quant, input, filter, bias, residual, output);                           \
  }

SQHOI_CONV2D_TYPES(SQHOI_CONV2D_OVERLOADS)
#undef SQHOI_CONV2D_OVERLOADS

}  // namespace sqhoi::ref
