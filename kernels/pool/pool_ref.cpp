#include "kernels/pool/pool_ref.hpp"

#include <limits>

namespace sqhoi::ref {
namespace {

template <typename T>
Status ValidateMaxPool2dT(const MaxPool2dParams& p, const TensorView<const T>& input, const TensorView<T>& output) {
  if (input.shape.rank != 4 || output.shape.rank != 4)
    return Status::Error(StatusCode::kInvalidArgument, "max pool: input and output must be rank 4 (NHWC)", 4,
                         input.shape.rank != 4 ? input.shape.rank : output.shape.rank);
  if (input.data == nullptr || output.data == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "max pool: null data pointer");
  if (p.filter_h < 1 || p.filter_w < 1 || p.stride_h < 1 || p.stride_w < 1)
    return Status::Error(StatusCode::kInvalidArgument, "max pool: filter and stride must be >= 1");
  const Padding& pad = p.padding;
  if (pad.top < 0 || pad.left < 0 || pad.bottom < 0 || pad.right < 0 || pad.top >= p.filter_h ||
      pad.bottom >= p.filter_h || pad.left >= p.filter_w || pad.right >= p.filter_w)
    return Status::Error(StatusCode::kInvalidArgument, "max pool: padding must be in [0, filter size)");
  SQHOI_RETURN_IF_ERROR(CheckActivation<T>(p.activation, "max pool: activation range outside the tensor type"));
  const int32_t batches = input.shape[0], in_h = input.shape[1], in_w = input.shape[2], ch = input.shape[3];
  if (batches < 1 || in_h < 1 || in_w < 1 || ch < 1)
    return Status::Error(StatusCode::kInvalidArgument, "max pool: an input dimension is < 1");
  if (output.shape[0] != batches || output.shape[3] != ch)
    return Status::Error(StatusCode::kInvalidArgument, "max pool: output batch or channels differ from input");
  const int64_t padded_h = int64_t{in_h} + pad.top + pad.bottom, padded_w = int64_t{in_w} + pad.left + pad.right;
  if (padded_h < p.filter_h || padded_w < p.filter_w)
    return Status::Error(StatusCode::kInvalidArgument, "max pool: filter larger than padded input");
  const int64_t out_h = (padded_h - p.filter_h) / p.stride_h + 1, out_w = (padded_w - p.filter_w) / p.stride_w + 1;
  if (output.shape[1] != out_h) return Status::Error(StatusCode::kInvalidArgument, "max pool: output height", out_h, output.shape[1]);
  if (output.shape[2] != out_w) return Status::Error(StatusCode::kInvalidArgument, "max pool: output width", out_w, output.shape[2]);
  return Status::Ok();
}

template <typename T>
Status MaxPool2dT(const MaxPool2dParams& p, TensorView<const T> input, TensorView<T> output) {
  SQHOI_RETURN_IF_ERROR(ValidateMaxPool2dT(p, input, output));
  const Padding& pad = p.padding;
  const int32_t batches = input.shape[0], in_h = input.shape[1], in_w = input.shape[2], ch = input.shape[3];
  const int32_t out_h = output.shape[1], out_w = output.shape[2];
  for (int32_t b = 0; b < batches; ++b) {
    for (int32_t oy = 0; oy < out_h; ++oy) {
      for (int32_t ox = 0; ox < out_w; ++ox) {
        const int32_t iy0 = oy * p.stride_h - pad.top, ix0 = ox * p.stride_w - pad.left;
        // Window clipped to the input; padding never wins the max.
        const int32_t y_lo = iy0 < 0 ? 0 : iy0, y_hi = iy0 + p.filter_h < in_h ? iy0 + p.filter_h : in_h;
        const int32_t x_lo = ix0 < 0 ? 0 : ix0, x_hi = ix0 + p.filter_w < in_w ? ix0 + p.filter_w : in_w;
        for (int32_t c = 0; c < ch; ++c) {
          int32_t m = std::numeric_limits<T>::min();
          for (int32_t iy = y_lo; iy < y_hi; ++iy)
            for (int32_t ix = x_lo; ix < x_hi; ++ix) {
              const int32_t v = input.data[((int64_t{b} * in_h + iy) * in_w + ix) * ch + c];
              m = v > m ? v : m;
            }
          m = Clamp(m, p.activation.min, p.activation.max);
          output.data[((int64_t{b} * out_h + oy) * out_w + ox) * ch + c] = static_cast<T>(m);
        }
      }
    }
  }
  return Status::Ok();
}

template <typename TIn, typename TOut>
Status ValidateGlobalAveragePoolT(const MeanQuant& q, const TensorView<const TIn>& input,
                                  const TensorView<TOut>& output) {
  if (input.shape.rank != 4)
    return Status::Error(StatusCode::kInvalidArgument, "global average pool: input rank (NHWC)", 4, input.shape.rank);
  if (input.data == nullptr || output.data == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "global average pool: null data pointer");
  const int32_t batches = input.shape[0], h = input.shape[1], w = input.shape[2], ch = input.shape[3];
  if (batches < 1 || h < 1 || w < 1 || ch < 1)
    return Status::Error(StatusCode::kInvalidArgument, "global average pool: an input dimension is < 1");
  const bool rank2 = output.shape == MakeShape(batches, ch);
  const bool rank4 = output.shape == MakeShape(batches, 1, 1, ch);
  if (!rank2 && !rank4)
    return Status::Error(StatusCode::kInvalidArgument, "global average pool: output must be [N][C] or [N][1][1][C]",
                         int64_t{batches} * ch, output.size());
  SQHOI_RETURN_IF_ERROR(CheckZeroPoint<TIn>(q.input_zero_point, "global average pool: input zero point outside the input type"));
  SQHOI_RETURN_IF_ERROR(CheckZeroPoint<TOut>(q.output_zero_point, "global average pool: output zero point outside the output type"));
  SQHOI_RETURN_IF_ERROR(CheckRequantizer(q.scale, "global average pool: scale requantizer out of range"));
  const int64_t count = int64_t{h} * w;
  if (count * MaxAbsOffset<TIn>(q.input_zero_point) > kAccumulatorMax)
    return Status::Error(StatusCode::kUnsupported, "global average pool: H*W too large for the int32 sum", kAccumulatorMax,
                         count * MaxAbsOffset<TIn>(q.input_zero_point));
  return Status::Ok();
}

template <typename TIn, typename TOut>
Status GlobalAveragePoolT(const MeanQuant& q, TensorView<const TIn> input, TensorView<TOut> output) {
  SQHOI_RETURN_IF_ERROR((ValidateGlobalAveragePoolT<TIn, TOut>(q, input, output)));
  const int32_t batches = input.shape[0], ch = input.shape[3];
  const int64_t count = int64_t{input.shape[1]} * input.shape[2];
  const int32_t n = static_cast<int32_t>(count);

  for (int32_t b = 0; b < batches; ++b) {
    for (int32_t c = 0; c < ch; ++c) {
      int32_t acc = 0;
      for (int64_t i = 0; i < count; ++i) acc += input.data[(int64_t{b} * count + i) * ch + c] - q.input_zero_point;
      acc = q.scale.Apply(acc);
      // TFLite's rounding division: ties away from zero (n/2 added before truncation).
      acc = acc > 0 ? static_cast<int32_t>((int64_t{acc} + n / 2) / n) : static_cast<int32_t>((int64_t{acc} - n / 2) / n);
      const int64_t y = int64_t{acc} + q.output_zero_point;
      constexpr int64_t lo = std::numeric_limits<TOut>::min(), hi = std::numeric_limits<TOut>::max();
      output.data[int64_t{b} * ch + c] = static_cast<TOut>(y < lo ? lo : (y > hi ? hi : y));
    }
  }
  return Status::Ok();
}

}  // namespace

#define SQHOI_MAX_POOL_REF_DEFINE(T)                                                                         \
  Status MaxPool2d(const MaxPool2dParams& params, TensorView<const T> input, TensorView<T> output) {         \
    return MaxPool2dT(params, input, output);                                                                \
  }                                                                                                          \
  Status ValidateMaxPool2d(const MaxPool2dParams& params, TensorView<const T> input, TensorView<T> output) { \
    return ValidateMaxPool2dT(params, input, output);                                                        \
  }
SQHOI_MAX_POOL_TYPES(SQHOI_MAX_POOL_REF_DEFINE)
#undef SQHOI_MAX_POOL_REF_DEFINE

#define SQHOI_GLOBAL_AVERAGE_POOL_REF_DEFINE(TIn, TOut)                                                           \
  Status GlobalAveragePool(const MeanQuant& quant, TensorView<const TIn> input, TensorView<TOut> output) {    \
    return GlobalAveragePoolT(quant, input, output);                                                          \
  }                                                                                                           \
  Status ValidateGlobalAveragePool(const MeanQuant& quant, TensorView<const TIn> input,                       \
                                   TensorView<TOut> output) {                                                 \
    return ValidateGlobalAveragePoolT(quant, input, output);                                                  \
  }
SQHOI_GLOBAL_AVERAGE_POOL_TYPES(SQHOI_GLOBAL_AVERAGE_POOL_REF_DEFINE)
#undef SQHOI_GLOBAL_AVERAGE_POOL_REF_DEFINE

}  // namespace sqhoi::ref
