#include "kernels/softmax/softmax.hpp"

#include <cstdint>

#include "kernels/softmax/softmax_job.hpp"

namespace sqhoi::kernels {
namespace {

#if defined(SQHOI_X86_KERNELS)
constexpr KernelVariant kSimd = KernelVariant::kAvx512Vnni;  // this build's SIMD softmax
#elif defined(SQHOI_NEON_KERNELS)
constexpr KernelVariant kSimd = KernelVariant::kNeonDot;
#endif

template <typename In, typename Out>
Status SoftmaxDispatch(const KernelContext& context, const ref::SoftmaxParams& params, const ref::SoftmaxMask& mask,
                       const ref::SoftmaxDims& dims, const In* input, Out* output) {
  SQHOI_RETURN_IF_ERROR(ref::ValidateSoftmax(params, mask, dims, input, output));
#if defined(SQHOI_X86_KERNELS) || defined(SQHOI_NEON_KERNELS)
  if (dims.keys <= simd::kSoftmaxMaxBufferedKeys && ActiveKernelVariant() == kSimd) {
    SQHOI_RETURN_IF_ERROR(CheckScratch(context, SoftmaxScratchBytes(dims, kSimd),
                                       "softmax: scratch smaller than SoftmaxScratchBytes"));
    simd::SoftmaxJob j;
    j.input = input, j.input_type = simd::ElementTypeOf<In>();
    j.output = output;
    j.output_type = simd::ElementTypeOf<Out>();
    j.batches = dims.batches, j.queries = dims.queries, j.keys = dims.keys;
    j.multiplier = params.logit_scale.multiplier, j.shift = params.logit_scale.shift;
    j.key_present = mask.key_present, j.valid_keys = mask.valid_keys, j.window = mask.window;
    NoteRan(kSimd);
#if defined(SQHOI_X86_KERNELS)
    simd::SoftmaxAvx512(j, static_cast<uint8_t*>(context.scratch));
#else
    simd::SoftmaxNeon(j, static_cast<uint8_t*>(context.scratch));
#endif
    return Status::Ok();
  }
#elif defined(SQHOI_HELIUM_KERNELS)
  (void)context;  // no scratch: the Helium softmax recomputes its exps
  if constexpr (sizeof(In) <= 2) {  // int8 / int16 scores (the model's); int32 ones run the reference
    if (ActiveKernelVariant() == KernelVariant::kHelium) {
      simd::SoftmaxJob j;
      j.input = input, j.input_type = simd::ElementTypeOf<In>();
      j.output = output, j.output_type = simd::ElementTypeOf<Out>();
      j.batches = dims.batches, j.queries = dims.queries, j.keys = dims.keys;
      j.multiplier = params.logit_scale.multiplier, j.shift = params.logit_scale.shift;
      j.key_present = mask.key_present, j.valid_keys = mask.valid_keys, j.window = mask.window;
      NoteRan(KernelVariant::kHelium);
      simd::SoftmaxHelium(j);
      return Status::Ok();
    }
  }
#else
  (void)context;
#endif
  NoteRan(KernelVariant::kScalar);
  return ref::Softmax(params, mask, dims, input, output);
}

}  // namespace

int64_t SoftmaxScratchBytes(const ref::SoftmaxDims& dims, KernelVariant variant) {
  const bool simd = variant == KernelVariant::kAvx512Vnni || variant == KernelVariant::kNeonDot;  // one layout
  if (!simd || dims.keys < 1 || dims.keys > simd::kSoftmaxMaxBufferedKeys) return 0;
  return simd::SoftmaxAvx512ScratchBytes(dims.keys);
}

bool SoftmaxExpOfDiffForTest(const int64_t* diff, int32_t count, const Requantizer& logit_scale, int32_t* out) {
#if defined(SQHOI_X86_KERNELS) || defined(SQHOI_NEON_KERNELS)
  if (ActiveKernelVariant() == kSimd) {
#if defined(SQHOI_X86_KERNELS)
    simd::SoftmaxExpOfDiffAvx512(diff, count, logit_scale.multiplier, logit_scale.shift, out);
#else
    simd::SoftmaxExpOfDiffNeon(diff, count, logit_scale.multiplier, logit_scale.shift, out);
#endif
    return true;
  }
#elif defined(SQHOI_HELIUM_KERNELS)
  bool int32_diffs = true;  // the Helium softmax's own range (int8 / int16 rows)
  for (int32_t i = 0; i < count; ++i) int32_diffs = int32_diffs && diff[i] >= INT32_MIN;
  if (ActiveKernelVariant() == KernelVariant::kHelium && int32_diffs) {
    simd::SoftmaxExpOfDiffHelium(diff, count, logit_scale.multiplier, logit_scale.shift, out);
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
