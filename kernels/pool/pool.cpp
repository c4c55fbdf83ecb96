#include "kernels/pool/pool.hpp"

#include <cstdint>

#include "kernels/pool/pool_job.hpp"

namespace sqhoi::kernels {
namespace {

template <typename T>
Status MaxPool2dDispatch(const ref::MaxPool2dParams& params, TensorView<const T> input, TensorView<T> output) {
#if defined(SQHOI_HELIUM_KERNELS)
  if (ActiveKernelVariant() == KernelVariant::kHelium) {
    SQHOI_RETURN_IF_ERROR(ref::ValidateMaxPool2d(params, input, output));
    simd::MaxPoolJob j;
    j.input = input.data, j.output = output.data, j.int16 = sizeof(T) == 2;
    j.batches = input.shape[0], j.in_h = input.shape[1], j.in_w = input.shape[2], j.channels = input.shape[3];
    j.out_h = output.shape[1], j.out_w = output.shape[2];
    j.filter_h = params.filter_h, j.filter_w = params.filter_w;
    j.stride_h = params.stride_h, j.stride_w = params.stride_w;
    j.pad_top = params.padding.top, j.pad_left = params.padding.left;
    j.min = params.activation.min, j.max = params.activation.max;
    simd::MaxPool2dHelium(j);
    return Status::Ok();
  }
#endif
  return ref::MaxPool2d(params, input, output);
}

}  // namespace

#define SQHOI_MAX_POOL_DEFINE(T)                                                                              \
  Status MaxPool2d(const KernelContext& /*context*/, const ref::MaxPool2dParams& params, TensorView<const T> input, \
                   TensorView<T> output) {                                                                    \
    return MaxPool2dDispatch<T>(params, input, output);                                                       \
  }
SQHOI_MAX_POOL_TYPES(SQHOI_MAX_POOL_DEFINE)
#undef SQHOI_MAX_POOL_DEFINE

}  // namespace sqhoi::kernels
