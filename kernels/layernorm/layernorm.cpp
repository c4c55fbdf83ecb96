#include "kernels/layernorm/layernorm.hpp"

#include <cstdint>
#include <type_traits>

#include "kernels/fixedpoint/fixed_point_math.hpp"
#include "kernels/layernorm/layernorm_job.hpp"

namespace sqhoi::kernels {
namespace {

static_assert(sizeof(Requantizer) == 2 * sizeof(int32_t), "LayerNormJob reads Requantizers as int32 pairs");

#if defined(SQHOI_X86_KERNELS)
constexpr KernelVariant kSimd = KernelVariant::kAvx512Vnni;  // this build's SIMD LayerNorm
#elif defined(SQHOI_NEON_KERNELS)
constexpr KernelVariant kSimd = KernelVariant::kNeonDot;
#elif defined(SQHOI_HELIUM_KERNELS)
constexpr KernelVariant kSimd = KernelVariant::kHelium;
#endif

#if defined(SQHOI_X86_KERNELS) || defined(SQHOI_NEON_KERNELS) || defined(SQHOI_HELIUM_KERNELS)
// Generic code: the SIMD file calls ref::InvSqrt only through this pointer.
void InvSqrtForSimd(int64_t v, int32_t* multiplier, int32_t* shift) {
  const ref::InvSqrtResult r = ref::InvSqrt(v);
  *multiplier = r.multiplier;
  *shift = r.shift;
}
#endif

template <typename In, typename Out>
Status LayerNormDispatch(const ref::LayerNormParams& params, const ref::LayerNormDims& dims, const In* input,
                         Out* output) {
  SQHOI_RETURN_IF_ERROR(ref::ValidateLayerNorm(params, dims, input, output));
#if defined(SQHOI_X86_KERNELS) || defined(SQHOI_NEON_KERNELS) || defined(SQHOI_HELIUM_KERNELS)
  if (ActiveKernelVariant() == kSimd) {
    simd::LayerNormJob j;
    j.input = input, j.input_int16 = std::is_same_v<In, int16_t>;
    j.output = output, j.output_int16 = std::is_same_v<Out, int16_t>;
    j.rows = dims.rows, j.channels = dims.channels, j.eps_term = params.eps_term;
    j.channel_scale = &params.channel_scale[0].multiplier;
    j.channel_bias = params.channel_bias;
    j.inv_sqrt = InvSqrtForSimd;
    NoteRan(kSimd);
#if defined(SQHOI_X86_KERNELS)
    simd::LayerNormAvx512(j);
#elif defined(SQHOI_NEON_KERNELS)
    simd::LayerNormNeon(j);
#else
    simd::LayerNormHelium(j);
#endif
    return Status::Ok();
  }
#endif
  NoteRan(KernelVariant::kScalar);
  return ref::LayerNorm(params, dims, input, output);
}

}  // namespace

#define SQHOI_LAYERNORM_OVERLOAD(In, Out)                                                                       \
  Status LayerNorm(const KernelContext& /*context*/, const ref::LayerNormParams& params,                       \
                   const ref::LayerNormDims& dims, const In* input, Out* output) {                            \
    return LayerNormDispatch<In, Out>(params, dims, input, output);                                           \
  }
SQHOI_LAYERNORM_TYPES(SQHOI_LAYERNORM_OVERLOAD)
#undef SQHOI_LAYERNORM_OVERLOAD

}  // namespace sqhoi::kernels
