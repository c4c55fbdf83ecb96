#include "kernels/softmax/softmax.hpp"

#include <cstdint>

#include "kernels/softmax/softmax_job.hpp"

namespace sqhoi::kernels {
namespace {

template <typename In, typename Out>
Status SoftmaxDispatch(const KernelContext& context, const ref::SoftmaxParams& params, const ref::SoftmaxMask& mask,
                       const ref::SoftmaxDims& dims, const In* input, Out* output) {
  SQHOI_RETURN_IF_ERROR(ref::ValidateSoftmax(params, mask, dims, input, output));
#if defined(SQHOI_X86_KERNELS)
  if (dims.keys <= simd::kSoftmaxMaxBufferedKeys && ActiveKernelVariant() == KernelVariant::kAvx512Vnni) {
    SQHOI_RETURN_IF_ERROR(CheckScratch(context, SoftmaxScratchBytes(dims, KernelVariant::kAvx512Vnni),
                                       "softmax: scratch smaller than SoftmaxScratchBytes"));
    simd::SoftmaxJob j;
    j.input = input, j.input_type = simd::ElementTypeOf<In>();
    j.output = output;
    j.output_type = simd::ElementTypeOf<Out>();
    j.batches = dims.batches, j.queries = dims.queries, j.keys = dims.keys;
    j.multiplier = params.logit_scale.multiplier, j.shift = params.logit_scale.shift;
    j.key_present = mask.key_present, j.valid_keys = mask.valid_keys, j.window = mask.window;
    simd::SoftmaxAvx512(j, static_cast<uint8_t*>(context.scratch));
    return Status::Ok();
  }
#else
  (void)context;
#endif
  return ref::Softmax(params, mask, dims, input, output);
}

}  // namespace

int64_t SoftmaxScratchBytes(const ref::SoftmaxDims& dims, KernelVariant variant) {
  if (variant != KernelVariant::kAvx512Vnni || dims.keys < 1 || dims.keys > simd::kSoftmaxMaxBufferedKeys) return 0;
  return simd::SoftmaxAvx512ScratchBytes(dims.keys);
}

bool SoftmaxExpOfDiffForTest(const int64_t* diff, int32_t count, const Requantizer& logit_scale, int32_t* out) {
#if defined(SQHOI_X86_KERNELS)
  if (ActiveKernelVariant() == KernelVariant::kAvx512Vnni) {
    simd::SoftmaxExpOfDiffAvx512(diff, count, logit_scale.multiplier, logit_scale.shift, out);
    return true;
  }
#endif
  (void)diff, (void)count, (void)logit_scale, (void)out;
  return false;
}

#define SQHOI_SOFTMAX_OVERLOAD(In, Out)                                                                          \
  Status Softmax(const KernelContext& context, const ref::SoftmaxParams& params, const ref::SoftmaxMask& mask, \
                 const ref::SoftmaxDims& dims, const In* input, Out* output) {                               \
    return SoftmaxDispatch<In, Out>(context, params, mask, dims, input, output);                             \
  }
SQHOI_SOFTMAX_TYPES(SQHOI_SOFTMAX_OVERLOAD)
#undef SQHOI_SOFTMAX_OVERLOAD

}  // namespace sqhoi::kernels
