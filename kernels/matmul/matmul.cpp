#include "kernels/matmul/matmul.hpp"

#include <cstdint>
#include <type_traits>

#include "kernels/matmul/matmul_job.hpp"

namespace sqhoi::kernels {
namespace {

bool SimdFits(bool b_transposed, const MatMulShape& sh) {
  return sh.k >= 1 && sh.n >= 1 && sh.k <= simd::kMatMulMaxDepth && sh.n <= simd::kMatMulMaxColumns &&
         simd::MatMulBElements(b_transposed, sh.n, sh.k) <= simd::kMatMulMaxBElements;
}

// Both SIMD variants share MatMulScratch's layout.
int64_t ScratchBytes(bool b_transposed, const MatMulShape& sh, KernelVariant variant) {
  const bool simd = variant == KernelVariant::kAvx512Vnni || variant == KernelVariant::kNeonDot;
  if (!simd || !SimdFits(b_transposed, sh)) return 0;
  return simd::MatMulScratch(b_transposed, sh.n, sh.k).bytes;
}

template <typename TA, typename TC>
Status MatMulDispatch(const KernelContext& context, bool b_transposed, const MatMulShape& sh, const MatMulQuant& q,
                      const MatrixSlices<const TA>& a, const MatrixSlices<const int8_t>& b,
                      const MatrixSlices<TC>& c) {
  SQHOI_RETURN_IF_ERROR((ref::ValidateMatMul<TA, TC>(b_transposed, sh, q, a, b, c)));
  const bool fits = SimdFits(b_transposed, sh) && (!std::is_same_v<TA, int16_t> || a.zero_point == 0);
#if defined(SQHOI_X86_KERNELS) || defined(SQHOI_NEON_KERNELS)
#if defined(SQHOI_X86_KERNELS)
  constexpr KernelVariant variant = KernelVariant::kAvx512Vnni;  // this build's SIMD matmul
#else
  constexpr KernelVariant variant = KernelVariant::kNeonDot;
#endif
  if (fits && ActiveKernelVariant() == variant) {
    SQHOI_RETURN_IF_ERROR(CheckScratch(context, ScratchBytes(b_transposed, sh, variant),
                                       b_transposed ? "matmul ABt: scratch smaller than MatMulABtScratchBytes"
                                                    : "matmul AB: scratch smaller than MatMulABScratchBytes"));
    simd::MatMulJob j;
    j.b_transposed = b_transposed;
    j.heads = sh.heads, j.m = sh.m, j.n = sh.n, j.k = sh.k;
    j.a = a.data, j.a_type = simd::ElementTypeOf<TA>(), j.a_row = a.row_stride, j.a_head = a.head_stride, j.a_zero_point = a.zero_point;
    j.b = b.data, j.b_row = b.row_stride, j.b_head = b.head_stride, j.b_zero_point = b.zero_point;
    j.c = c.data, j.c_type = simd::ElementTypeOf<TC>(), j.c_row = c.row_stride, j.c_head = c.head_stride, j.c_zero_point = c.zero_point;
    j.multiplier = q.output.multiplier, j.shift = q.output.shift;
    j.min = q.activation.min, j.max = q.activation.max;
    NoteRan(variant);
#if defined(SQHOI_X86_KERNELS)
    simd::MatMulAvx512(j, static_cast<uint8_t*>(context.scratch));
#else
    simd::MatMulNeon(j, static_cast<uint8_t*>(context.scratch));
#endif
    return Status::Ok();
  }
#elif defined(SQHOI_HELIUM_KERNELS)
  if (fits && ActiveKernelVariant() == KernelVariant::kHelium) {  // no scratch
    simd::MatMulJob j;
    j.b_transposed = b_transposed;
    j.heads = sh.heads, j.m = sh.m, j.n = sh.n, j.k = sh.k;
    j.a = a.data, j.a_type = simd::ElementTypeOf<TA>(), j.a_row = a.row_stride, j.a_head = a.head_stride, j.a_zero_point = a.zero_point;
    j.b = b.data, j.b_row = b.row_stride, j.b_head = b.head_stride, j.b_zero_point = b.zero_point;
    j.c = c.data, j.c_type = simd::ElementTypeOf<TC>(), j.c_row = c.row_stride, j.c_head = c.head_stride, j.c_zero_point = c.zero_point;
    j.multiplier = q.output.multiplier, j.shift = q.output.shift;
    j.min = q.activation.min, j.max = q.activation.max;
    NoteRan(KernelVariant::kHelium);
    simd::MatMulHelium(j);
    return Status::Ok();
  }
  (void)context;
#else
  (void)fits, (void)context;
#endif
  NoteRan(KernelVariant::kScalar);
  return b_transposed ? ref::MatMulABt<TA, TC>(sh, q, a, b, c) : ref::MatMulAB<TA, TC>(sh, q, a, b, c);
}

}  // namespace

int64_t MatMulABtScratchBytes(const MatMulShape& shape, KernelVariant variant) {
  return ScratchBytes(true, shape, variant);
}
int64_t MatMulABScratchBytes(const MatMulShape& shape, KernelVariant variant) {
  return ScratchBytes(false, shape, variant);
}

template <typename TA, typename TC>
Status MatMulABt(const KernelContext& context, const MatMulShape& shape, const MatMulQuant& quant,
                 const MatrixSlices<const TA>& a, const MatrixSlices<const int8_t>& b, const MatrixSlices<TC>& c) {
  return MatMulDispatch<TA, TC>(context, true, shape, quant, a, b, c);
}

template <typename TA, typename TC>
Status MatMulAB(const KernelContext& context, const MatMulShape& shape, const MatMulQuant& quant,
                const MatrixSlices<const TA>& a, const MatrixSlices<const int8_t>& b, const MatrixSlices<TC>& c) {
  return MatMulDispatch<TA, TC>(context, false, shape, quant, a, b, c);
}

#define SQHOI_INSTANTIATE_MATMUL(TA, TC)                                                                  \
  template Status MatMulABt<TA, TC>(const KernelContext&, const MatMulShape&, const MatMulQuant&,         \
                                    const MatrixSlices<const TA>&, const MatrixSlices<const int8_t>&,      \
                                    const MatrixSlices<TC>&);                                              \
  template Status MatMulAB<TA, TC>(const KernelContext&, const MatMulShape&, const MatMulQuant&,          \
                                   const MatrixSlices<const TA>&, const MatrixSlices<const int8_t>&,       \
                                   const MatrixSlices<TC>&);
SQHOI_MATMUL_TYPES(SQHOI_INSTANTIATE_MATMUL)
#undef SQHOI_INSTANTIATE_MATMUL

}  // namespace sqhoi::kernels
