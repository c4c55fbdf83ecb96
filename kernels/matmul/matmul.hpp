// Attention matmul entry points: ref::MatMulABt / MatMulAB's arguments
// (matmul_ref.hpp) after a KernelContext. matmul_s8_s16_avx512.cpp runs when
// kAvx512Vnni is active (AVX-512 BW inside), matmul_s8_s16_neon.cpp when
// kNeonDot is, for int16 A only with zero point 0 and within the limits of
// matmul_job.hpp; otherwise (and on other variants) the reference.
// Instantiated for TA in {int8, uint8, int16} x TC in {int8, int16}.
#pragma once

#include <cstdint>

#include "kernels/context.hpp"
#include "kernels/matmul/matmul_ref.hpp"
#include "kernels/status.hpp"
#include "kernels/variant.hpp"

namespace sqhoi::kernels {

using ref::MatMulQuant;
using ref::MatMulShape;
using ref::MatrixSlices;

// Scratch bytes MatMulABt / MatMulAB need on `variant` (0: the reference runs).
int64_t MatMulABtScratchBytes(const MatMulShape& shape, KernelVariant variant);
int64_t MatMulABScratchBytes(const MatMulShape& shape, KernelVariant variant);

template <typename TA, typename TC>
Status MatMulABt(const KernelContext& context, const MatMulShape& shape, const MatMulQuant& quant,
                 const MatrixSlices<const TA>& a, const MatrixSlices<const int8_t>& b, const MatrixSlices<TC>& c);

template <typename TA, typename TC>
Status MatMulAB(const KernelContext& context, const MatMulShape& shape, const MatMulQuant& quant,
                const MatrixSlices<const TA>& a, const MatrixSlices<const int8_t>& b, const MatrixSlices<TC>& c);

}  // namespace sqhoi::kernels
