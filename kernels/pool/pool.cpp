#include "kernels/pool/pool.hpp"

#include <cstdint>

#include "kernels/pool/pool_job.hpp"

namespace sqhoi::kernels {
namespace {

template <typename T>
Status MaxPoolDispatch(const ref::MaxPool2dParams& params, TensorView<const T> input, TensorView<T> output) {
#if defined(SQHOI_NEON_KERNELS)
  if (ActiveKernelVariant() == KernelVariant::kNeonDot) {
    SQHOI_RETURN_IF_ERROR(ref::ValidateMaxPool2d(params, input, output));
    simd::MaxPoolJob j;
    j.input = input.data, j.int16 = sizeof(T) == 2, j.output = output.data;
    j.batches = input.shape[0], j.in_h = input.shape[1], j.in_w = input.shape[2], j.channels = input.shape[3];
    j.out_h = output.shape[1], j.out_w = output.shape[2];
    j.filter_h = params.filter_h, j.filter_w = params.filter_w, j.stride_h = params.stride_h, j.stride_w = params.stride_w;
    j.pad_top = params.padding.top, j.pad_left = params.padding.left;
    j.min = params.activation.min, j.max = params.activation.max;
    NoteRan(KernelVariant::kNeonDot);
    simd::MaxPoolNeon(j);
    return Status::Ok();
  }
#elif defined(SQHOI_HELIUM_KERNELS)
  if (ActiveKernelVariant() == KernelVariant::kHelium) {
    SQHOI_RETURN_IF_ERROR(ref::ValidateMaxPool2d(params, input, output));
    simd::MaxPoolJob j;
    j.input = input.data, j.int16 = sizeof(T) == 2, j.output = output.data;
    j.batches = input.shape[0], j.in_h = input.shape[1], j.in_w = input.shape[2], j.channels = input.shape[3];
    j.out_h = output.shape[1], j.out_w = output.shape[2];
    j.filter_h = params.filter_h, j.filter_w = params.filter_w, j.stride_h = params.stride_h, j.stride_w = params.stride_w;
    j.pad_top = params.padding.top, j.pad_left = params.padding.left;
    j.min = params.activation.min, j.max = params.activation.max;
    NoteRan(KernelVariant::kHelium);
    simd::MaxPool2dHelium(j);
    return Status::Ok();
  }
#endif
  NoteRan(KernelVariant::kScalar);
  return ref::MaxPool2d(params, input, output);
}

template <typename TIn, typename TOut>
Status MeanDispatch(const ref::MeanQuant& quant, TensorView<const TIn> input, TensorView<TOut> output) {
#if defined(SQHOI_NEON_KERNELS)
  if (ActiveKernelVariant() == KernelVariant::kNeonDot) {
    SQHOI_RETURN_IF_ERROR(ref::ValidateGlobalAveragePool(quant, input, output));
    simd::MeanJob j;
    j.input = input.data, j.input_int16 = sizeof(TIn) == 2;
    j.output = output.data, j.output_int16 = sizeof(TOut) == 2;
    j.batches = input.shape[0], j.count = input.shape[1] * input.shape[2], j.channels = input.shape[3];
    j.input_zero_point = quant.input_zero_point, j.output_zero_point = quant.output_zero_point;
    j.multiplier = quant.scale.multiplier, j.shift = quant.scale.shift;
    NoteRan(KernelVariant::kNeonDot);
    simd::MeanNeon(j);
    return Status::Ok();
  }
#endif
  NoteRan(KernelVariant::kScalar);
  return ref::GlobalAveragePool(quant, input, output);
}

}  // namespace

#define SQHOI_MAX_POOL_DEFINE(T)                                                                         \
  Status MaxPool2d(const KernelContext& /*context*/, const ref::MaxPool2dParams& params,                 \
                   TensorView<const T> input, TensorView<T> output) {                                   \
    return MaxPoolDispatch(params, input, output);                                                       \
  }
SQHOI_MAX_POOL_TYPES(SQHOI_MAX_POOL_DEFINE)
#undef SQHOI_MAX_POOL_DEFINE

#define SQHOI_GLOBAL_AVERAGE_POOL_DEFINE(TIn, TOut)                                                      \
  Status GlobalAveragePool(const KernelContext& /*context*/, const ref::MeanQuant& quant,                \
                           TensorView<const TIn> input, TensorView<TOut> output) {                      \
    return MeanDispatch(quant, input, output);                                                           \
  }
SQHOI_GLOBAL_AVERAGE_POOL_TYPES(SQHOI_GLOBAL_AVERAGE_POOL_DEFINE)
#undef SQHOI_GLOBAL_AVERAGE_POOL_DEFINE

}  // namespace sqhoi::kernels
