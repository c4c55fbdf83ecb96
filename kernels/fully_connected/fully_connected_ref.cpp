#include "kernels/fully_connected/fully_connected_ref.hpp"

namespace sqhoi::ref {
namespace {

template <typename TIn, typename TOut>
Status ValidateFullyConnectedT(const FullyConnectedParams& params, const FullyConnectedQuant& quant,
                               const TensorView<const TIn>& input, const TensorView<const int8_t>& weights,
                               const TensorView<const int32_t>& bias, const TensorView<TOut>& output) {
  if (input.shape.rank != 2 || weights.shape.rank != 2 || output.shape.rank != 2)
    return Status::Error(StatusCode::kInvalidArgument, "fully connected: input [M][K], weights [N][K], output [M][N] must be rank 2");
  if (input.data == nullptr || weights.data == nullptr || output.data == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "fully connected: null input, weights or output data");
  const int32_t m = input.shape[0], k = input.shape[1], n = weights.shape[0];
  if (m < 1 || k < 1 || n < 1) return Status::Error(StatusCode::kInvalidArgument, "fully connected: a dimension is < 1");
  if (weights.shape[1] != k)
    return Status::Error(StatusCode::kInvalidArgument, "fully connected: weights depth differs from input depth", k, weights.shape[1]);
  if (!(output.shape == MakeShape(m, n)))
    return Status::Error(StatusCode::kInvalidArgument, "fully connected: output shape must be [M][N]", int64_t{m} * n, output.size());
  if (bias.data != nullptr && !(bias.shape == MakeShape(n)))
    return Status::Error(StatusCode::kInvalidArgument, "fully connected: bias shape must be [N]", n, bias.shape[0]);
  if constexpr (sizeof(TIn) == 2) {
    if (quant.input_zero_point != 0)
      return Status::Error(StatusCode::kInvalidArgument, "fully connected: int16 input zero point must be 0", 0,
                           quant.input_zero_point);
  } else {
    SQHOI_RETURN_IF_ERROR(CheckZeroPoint<int8_t>(quant.input_zero_point, "fully connected: input zero point outside int8"));
  }
  SQHOI_RETURN_IF_ERROR(CheckZeroPoint<TOut>(quant.output_zero_point, "fully connected: output zero point outside the output type"));
  SQHOI_RETURN_IF_ERROR(CheckActivation<TOut>(params.activation, "fully connected: activation range outside the output type"));
  if (quant.output_requant == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "fully connected: null per-channel output requantizers");
  int64_t max_bias = 0;
  for (int32_t j = 0; j < n; ++j) {
    SQHOI_RETURN_IF_ERROR(CheckRequantizer(quant.output_requant[j], "fully connected: output requantizer of a channel out of range"));
    if (bias.data != nullptr) {
      const int64_t b = bias.data[j] < 0 ? -int64_t{bias.data[j]} : int64_t{bias.data[j]};
      max_bias = b > max_bias ? b : max_bias;
    }
  }
  if constexpr (sizeof(TIn) == 2) {
    return CheckInt16InputBound(weights.data, n, k, bias.data,
                                "fully connected: int16-input accumulator bound of an output channel exceeds int32 "
                                "(32768 * sum|w| + |bias|; found = the channel)");
  } else {
    const int64_t bound = int64_t{k} * MaxAbsOffset<int8_t>(quant.input_zero_point) * 128 + max_bias;
    if (bound > kAccumulatorMax)
      return Status::Error(StatusCode::kUnsupported, "fully connected: accumulator bound exceeds int32 (depth or bias too large)",
                           kAccumulatorMax, bound);
    return Status::Ok();
  }
}

template <typename TIn, typename TOut>
Status FullyConnectedT(const FullyConnectedParams& params, const FullyConnectedQuant& quant,
                       const TensorView<const TIn>& input, const TensorView<const int8_t>& weights,
                       const TensorView<const int32_t>& bias, const TensorView<TOut>& output) {
  SQHOI_RETURN_IF_ERROR((ValidateFullyConnectedT<TIn, TOut>(params, quant, input, weights, bias, output)));
  const int32_t m = input.shape[0], k = input.shape[1], n = weights.shape[0];
  for (int32_t i = 0; i < m; ++i) {
    const TIn* x = input.data + int64_t{i} * k;
    for (int32_t j = 0; j < n; ++j) {
      const int8_t* w = weights.data + int64_t{j} * k;
      int32_t acc = bias.data != nullptr ? bias.data[j] : 0;
      for (int32_t t = 0; t < k; ++t) acc += (x[t] - quant.input_zero_point) * w[t];
      const int64_t y = int64_t{quant.output_requant[j].Apply(acc)} + quant.output_zero_point;
      output.data[int64_t{i} * n + j] = static_cast<TOut>(
          y < params.activation.min ? params.activation.min : (y > params.activation.max ? params.activation.max : y));
    }
  }
  return Status::Ok();
}

}  // namespace

#define SQHOI_FULLY_CONNECTED_OVERLOADS(TIn, TOut)                                                                 \
  Status ValidateFullyConnected(const FullyConnectedParams& params, const FullyConnectedQuant& quant,              \
                                TensorView<const TIn> input, TensorView<const int8_t> weights,                     \
                                TensorView<const int32_t> bias, TensorView<TOut> output) {                         \
    return ValidateFullyConnectedT<TIn, TOut>(params, quant, input, weights, bias, output);                        \
  }                                                                                                                \
  Status FullyConnected(const FullyConnectedParams& params, const FullyConnectedQuant& quant,                      \
                        TensorView<const TIn> input, TensorView<const int8_t> weights, TensorView<const int32_t> bias, \
                        TensorView<TOut> output) {                                                                 \
    return FullyConnectedT<TIn, TOut>(params, quant, input, weights, bias, output);                                \
  }

SQHOI_FULLY_CONNECTED_TYPES(SQHOI_FULLY_CONNECTED_OVERLOADS)
#undef SQHOI_FULLY_CONNECTED_OVERLOADS

}  // namespace sqhoi::ref
