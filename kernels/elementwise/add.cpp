#include "kernels/elementwise/add.hpp"

#include <cstdint>

#include "kernels/elementwise/add_job.hpp"

namespace sqhoi::kernels {

// The one SIMD ADD of this build: AVX-512 on x86-64, Helium on the Cortex-M55.
#if defined(SQHOI_X86_KERNELS)
#define SQHOI_SIMD_ADD 1
namespace {
constexpr KernelVariant kSimdAddVariant = KernelVariant::kAvx512Vnni;
constexpr auto* kSimdAdd = simd::AddAvx512;
constexpr auto* kSimdAddMixed = simd::AddMixedAvx512;
}  // namespace
#elif defined(SQHOI_HELIUM_KERNELS)
#define SQHOI_SIMD_ADD 1
namespace {
constexpr KernelVariant kSimdAddVariant = KernelVariant::kHelium;
constexpr auto* kSimdAdd = simd::AddHelium;
constexpr auto* kSimdAddMixed = simd::AddMixedHelium;
}  // namespace
#endif

#if defined(SQHOI_SIMD_ADD)
namespace {

// A validated ADD as the SIMD job's plain data (input2 is the job's `input`).
simd::ResidualAdd SimdAdd(const ref::AddQuant& quant, ref::ActivationRange activation, const int8_t* input2) {
  return {input2, quant.input1_zero_point, quant.input2_zero_point, quant.output_zero_point,
          quant.left_shift, quant.input1.multiplier, quant.input1.shift, quant.input2.multiplier,
          quant.input2.shift, quant.output.multiplier, quant.output.shift, activation.min, activation.max};
}

}  // namespace
#endif

Status Add(const KernelContext& /*context*/, const ref::AddQuant& quant, ref::ActivationRange activation,
           TensorView<const int8_t> input1, TensorView<const int8_t> input2, TensorView<int8_t> output) {
#if defined(SQHOI_SIMD_ADD)
  if (ActiveKernelVariant() == kSimdAddVariant) {
    SQHOI_RETURN_IF_ERROR(ref::ValidateAdd<int8_t>(quant, activation, input1, input2, output));
    simd::AddJob j;
    j.input1 = input1.data;
    j.add = SimdAdd(quant, activation, input2.data);
    j.output = output.data;
    j.count = output.size();
    kSimdAdd(j);
    return Status::Ok();
  }
#endif
  return ref::Add<int8_t>(quant, activation, input1, input2, output);
}

namespace {

template <typename T1>
Status AddMixedDispatch(const ref::AddQuant& quant, ref::ActivationRange activation, TensorView<const T1> input1,
                        TensorView<const int8_t> input2, TensorView<int16_t> output) {
#if defined(SQHOI_SIMD_ADD)
  if (ActiveKernelVariant() == kSimdAddVariant) {
    SQHOI_RETURN_IF_ERROR((ref::ValidateAddMixed<T1, int8_t, int16_t>(quant, activation, input1, input2, output)));
    simd::AddMixedJob j;
    if constexpr (sizeof(T1) == 2)
      j.input1_int16 = input1.data;
    else
      j.input1_int8 = input1.data;
    j.add = SimdAdd(quant, activation, input2.data);
    j.output = output.data;
    j.count = output.size();
    kSimdAddMixed(j);
    return Status::Ok();
  }
#endif
  return ref::AddMixed<T1, int8_t, int16_t>(quant, activation, input1, input2, output);
}

}  // namespace

Status AddMixed(const KernelContext& /*context*/, const ref::AddQuant& quant, ref::ActivationRange activation,
                TensorView<const int16_t> input1, TensorView<const int8_t> input2, TensorView<int16_t> output) {
  return AddMixedDispatch<int16_t>(quant, activation, input1, input2, output);
}

Status AddMixed(const KernelContext& /*context*/, const ref::AddQuant& quant, ref::ActivationRange activation,
                TensorView<const int8_t> input1, TensorView<const int8_t> input2, TensorView<int16_t> output) {
  return AddMixedDispatch<int8_t>(quant, activation, input1, input2, output);
}

}  // namespace sqhoi::kernels
