#include "kernels/elementwise/add.hpp"

#include <cstdint>

#include "kernels/elementwise/add_job.hpp"

namespace sqhoi::kernels {
namespace {

#if defined(SQHOI_X86_KERNELS) || defined(SQHOI_NEON_KERNELS) || defined(SQHOI_HELIUM_KERNELS)
// A validated ADD as the SIMD job's plain data (input2 is the job's `input`).
simd::ResidualAdd SimdAdd(const ref::AddQuant& quant, ref::ActivationRange activation, const int8_t* input2) {
  return {input2, quant.input1_zero_point, quant.input2_zero_point, quant.output_zero_point,
          quant.left_shift, quant.input1.multiplier, quant.input1.shift, quant.input2.multiplier,
          quant.input2.shift, quant.output.multiplier, quant.output.shift, activation.min, activation.max};
}
#endif

#if defined(SQHOI_NEON_KERNELS)
// Every ADD of the entry points on NEON (add_s8_s16_neon.cpp), once validated.
template <typename T1, typename T2, typename TOut>
Status AddOnNeon(const ref::AddQuant& quant, ref::ActivationRange activation, TensorView<const T1> input1,
                 TensorView<const T2> input2, TensorView<TOut> output) {
  SQHOI_RETURN_IF_ERROR((ref::ValidateAddMixed<T1, T2, TOut>(quant, activation, input1, input2, output)));
  simd::AddAnyJob j;
  j.input1 = input1.data, j.input1_type = simd::ElementTypeOf<T1>();
  j.input2 = input2.data, j.input2_type = simd::ElementTypeOf<T2>();
  j.add = SimdAdd(quant, activation, nullptr);
  j.output = output.data, j.output_type = simd::ElementTypeOf<TOut>();
  j.count = output.size();
  NoteRan(KernelVariant::kNeonDot);
  simd::AddNeon(j);
  return Status::Ok();
}
#endif

template <typename T1, typename T2, typename TOut>
Status AddDispatch(const ref::AddQuant& quant, ref::ActivationRange activation, TensorView<const T1> input1,
                   TensorView<const T2> input2, TensorView<TOut> output) {
#if defined(SQHOI_NEON_KERNELS)
  if (ActiveKernelVariant() == KernelVariant::kNeonDot) return AddOnNeon(quant, activation, input1, input2, output);
#endif
#if defined(SQHOI_X86_KERNELS) || defined(SQHOI_HELIUM_KERNELS)
  // AVX-512 / Helium: int8 -> int8 and the mixed int16 streams; int16 + int16 is the reference.
#if defined(SQHOI_X86_KERNELS)
  constexpr KernelVariant kSimd = KernelVariant::kAvx512Vnni;
#else
  constexpr KernelVariant kSimd = KernelVariant::kHelium;
#endif
  constexpr bool kInt8Add = sizeof(T1) == 1 && sizeof(TOut) == 1;
  constexpr bool kMixed = sizeof(T2) == 1 && sizeof(TOut) == 2;
  if constexpr (kInt8Add || kMixed) {
    if (ActiveKernelVariant() == kSimd) {
      SQHOI_RETURN_IF_ERROR((ref::ValidateAddMixed<T1, T2, TOut>(quant, activation, input1, input2, output)));
      NoteRan(kSimd);
      if constexpr (kInt8Add) {
        simd::AddJob j;
        j.input1 = input1.data;
        j.add = SimdAdd(quant, activation, input2.data);
        j.output = output.data;
        j.count = output.size();
#if defined(SQHOI_X86_KERNELS)
        simd::AddAvx512(j);
#else
        simd::AddHelium(j);
#endif
      } else {
        simd::AddMixedJob j;
        if constexpr (sizeof(T1) == 2)
          j.input1_int16 = input1.data;
        else
          j.input1_int8 = input1.data;
        j.add = SimdAdd(quant, activation, input2.data);
        j.output = output.data;
        j.count = output.size();
#if defined(SQHOI_X86_KERNELS)
        simd::AddMixedAvx512(j);
#else
        simd::AddMixedHelium(j);
#endif
      }
      return Status::Ok();
    }
  }
#endif
  NoteRan(KernelVariant::kScalar);
  if constexpr (sizeof(T1) == sizeof(T2) && sizeof(T1) == sizeof(TOut))
    return ref::Add<T1>(quant, activation, input1, input2, output);
  else
    return ref::AddMixed<T1, T2, TOut>(quant, activation, input1, input2, output);
}

}  // namespace

Status Add(const KernelContext& /*context*/, const ref::AddQuant& quant, ref::ActivationRange activation,
           TensorView<const int8_t> input1, TensorView<const int8_t> input2, TensorView<int8_t> output) {
  return AddDispatch<int8_t, int8_t, int8_t>(quant, activation, input1, input2, output);
}

Status Add(const KernelContext& /*context*/, const ref::AddQuant& quant, ref::ActivationRange activation,
           TensorView<const int16_t> input1, TensorView<const int16_t> input2, TensorView<int16_t> output) {
  return AddDispatch<int16_t, int16_t, int16_t>(quant, activation, input1, input2, output);
}

Status AddMixed(const KernelContext& /*context*/, const ref::AddQuant& quant, ref::ActivationRange activation,
                TensorView<const int16_t> input1, TensorView<const int8_t> input2, TensorView<int16_t> output) {
  return AddDispatch<int16_t, int8_t, int16_t>(quant, activation, input1, input2, output);
}

Status AddMixed(const KernelContext& /*context*/, const ref::AddQuant& quant, ref::ActivationRange activation,
                TensorView<const int8_t> input1, TensorView<const int8_t> input2, TensorView<int16_t> output) {
  return AddDispatch<int8_t, int8_t, int16_t>(quant, activation, input1, input2, output);
}

}  // namespace sqhoi::kernels
