#include "kernels/fully_connected/fully_connected.hpp"

#include <cstdint>

#include "kernels/conv2d/conv2d_job.hpp"
#include "kernels/conv2d/conv2d_variants.hpp"

namespace sqhoi::kernels {
namespace {

using conv_detail::SetInput;
using conv_detail::SetOutput;

// Both output types: a 1x1 convolution over a [1][1][M][K] input on the active
// SIMD variant, or the reference.
template <typename TIn, typename TOut>
Status FullyConnectedOn(const KernelContext& context, const FullyConnectedParams& params,
                        const FullyConnectedQuant& quant, const TensorView<const TIn>& input,
                        const TensorView<const int8_t>& weights, const TensorView<const int32_t>& bias,
                        const TensorView<TOut>& output) {
  const KernelVariant variant = ActiveKernelVariant();
  const conv_detail::ConvFn fn = conv_detail::ConvFor(variant, ActivationTypeOf<TIn>());
  if (fn == nullptr || input.shape.rank != 2 || input.shape[1] > simd::kMaxDepth) {
    NoteRan(KernelVariant::kScalar);
    return ref::FullyConnected(params, quant, input, weights, bias, output);
  }
  SQHOI_RETURN_IF_ERROR(ref::ValidateFullyConnected(params, quant, input, weights, bias, output));
  NoteRan(variant);
  SQHOI_RETURN_IF_ERROR(CheckScratch(context, FullyConnectedScratchBytes(weights.shape, ActivationTypeOf<TIn>(), variant),
                                     "fully connected: scratch smaller than FullyConnectedScratchBytes"));
  simd::ConvJob job;
  SetInput(input.data, job);
  job.in_w = input.shape[0], job.in_c = input.shape[1];
  job.filter = weights.data;
  job.out_c = weights.shape[0];
  job.bias = bias.data;
  job.out_w = input.shape[0];
  job.input_zero_point = quant.input_zero_point, job.output_zero_point = quant.output_zero_point;
  job.requant = &quant.output_requant[0].multiplier;
  job.min = params.activation.min, job.max = params.activation.max;
  SetOutput(output.data, job);
  fn(job, 0, input.shape[0], static_cast<uint8_t*>(context.scratch));
  return Status::Ok();
}

}  // namespace

int64_t FullyConnectedScratchBytes(const Shape& weights, ActivationType input, KernelVariant variant) {
  if (weights.rank != 2 || weights[0] < 1 || weights[1] < 1) return 0;
  return conv_detail::ConvTaskScratchBytes(variant, input, weights[1], weights[1], weights[0]);
}

#define SQHOI_FULLY_CONNECTED_DEFINE(TIn, TOut)                                                          \
  Status FullyConnected(const KernelContext& context, const FullyConnectedParams& params,               \
                        const FullyConnectedQuant& quant, TensorView<const TIn> input,                  \
                        TensorView<const int8_t> weights, TensorView<const int32_t> bias,               \
                        TensorView<TOut> output) {                                                      \
    return FullyConnectedOn(context, params, quant, input, weights, bias, output);                      \
  }
SQHOI_FULLY_CONNECTED_TYPES(SQHOI_FULLY_CONNECTED_DEFINE)
#undef SQHOI_FULLY_CONNECTED_DEFINE

int64_t FullyConnectedPackedScratchBytes(const Shape& input, const Shape& weights, KernelVariant variant) {
  const int64_t unpacked = FullyConnectedScratchBytes(weights, ActivationType::kInt8, variant);
  if (input.rank != 2 || unpacked == 0) return unpacked;
  int64_t packed = 0;
  if (variant == KernelVariant::kAvx512Vnni)
    packed = simd::PackedConvScratch(weights[1], weights[1], weights[0], input[0]).bytes;
  else if (variant == KernelVariant::kNeonDot)
    packed = simd::NeonPackedConvScratch(1, 1, weights[1], weights[0]).bytes;
  else
    return unpacked;
  return packed > unpacked ? packed : unpacked;
}

namespace {

template <typename TOut>
Status FullyConnectedPackedOn(const KernelContext& context, const FullyConnectedParams& params,
                              const FullyConnectedQuant& quant, TensorView<const int8_t> input,
                              const PackedConv2dFilter& weights, TensorView<TOut> output) {
  const Shape& f = weights.filter.shape;
  if (f.rank != 4 || f[1] != 1 || f[2] != 1)
    return Status::Error(StatusCode::kInvalidArgument, "fully connected packed: weights must be packed as [N][1][1][K]",
                         4, f.rank);
  if (quant.input_zero_point != weights.input_zero_point)
    return Status::Error(StatusCode::kInvalidArgument,
                         "fully connected packed: input zero point differs from the packed one", weights.input_zero_point,
                         quant.input_zero_point);
  const TensorView<const int8_t> weights2d{weights.filter.data, MakeShape(f[0], f[3])};
#if defined(SQHOI_X86_KERNELS) || defined(SQHOI_NEON_KERNELS)
  if (PackedConv2dFilterRunsHere(weights)) {
    // Validation reads the weights' shape and only their data pointer's nullness.
    const TensorView<const int8_t> shape_only{weights.weights, weights2d.shape};
    SQHOI_RETURN_IF_ERROR(ref::ValidateFullyConnected(params, quant, input, shape_only, weights.bias, output));
#if defined(SQHOI_X86_KERNELS)
    const int64_t scratch = simd::PackedConvScratch(f[3], f[3], f[0], input.shape[0]).bytes;
#else
    const int64_t scratch = simd::NeonPackedConvScratch(1, 1, f[3], f[0]).bytes;
#endif
    SQHOI_RETURN_IF_ERROR(CheckScratch(context, scratch,
                                       "fully connected packed: scratch smaller than FullyConnectedPackedScratchBytes"));
    simd::PackedConvJob job;  // a 1x1 convolution over a [1][1][M][K] input
    job.conv.input = input.data;
    job.conv.in_w = input.shape[0], job.conv.in_c = input.shape[1];
    job.conv.out_c = f[0];
    job.conv.out_w = input.shape[0];
    job.conv.input_zero_point = quant.input_zero_point, job.conv.output_zero_point = quant.output_zero_point;
    job.conv.requant = &quant.output_requant[0].multiplier;
    job.conv.min = params.activation.min, job.conv.max = params.activation.max;
    if constexpr (sizeof(TOut) == 1)
      job.conv.output = output.data;
    else
      job.conv.output16 = output.data;  // an int16 head
    job.weights = weights.weights;
    job.bias_corr = weights.bias_corr;
    NoteRan(weights.variant);
#if defined(SQHOI_X86_KERNELS)
    simd::Conv2dAvx512VnniPacked(job, 0, input.shape[0], static_cast<uint8_t*>(context.scratch));
#else
    simd::Conv2dNeonDotPacked(job, 0, input.shape[0], static_cast<uint8_t*>(context.scratch));
#endif
    return Status::Ok();
  }
#endif
  if (weights.filter.data == nullptr)
    return Status::Error(StatusCode::kUnsupported,
                         "fully connected packed: this CPU cannot run the packed layout and there are no original weights");
  return kernels::FullyConnected(context, params, quant, input, weights2d, weights.bias, output);
}

}  // namespace

Status FullyConnectedPacked(const KernelContext& context, const FullyConnectedParams& params,
                            const FullyConnectedQuant& quant, TensorView<const int8_t> input,
                            const PackedConv2dFilter& weights, TensorView<int8_t> output) {
  return FullyConnectedPackedOn(context, params, quant, input, weights, output);
}
Status FullyConnectedPacked(const KernelContext& context, const FullyConnectedParams& params,
                            const FullyConnectedQuant& quant, TensorView<const int8_t> input,
                            const PackedConv2dFilter& weights, TensorView<int16_t> output) {
  return FullyConnectedPackedOn(context, params, quant, input, weights, output);
}

}  // namespace sqhoi::kernels
