// The one dispatch point of the int8 kernels: the same entry points and
// argument types as kernels/ref/, forwarding to the best variant this CPU
// runs. Every variant is bit-exact with the scalar reference (proof:
// tests/kernels/test_variants.cpp); validation is ref's own, so errors are
// the same Status values whichever variant runs.
//
// Variant choice: on x86-64, cpuid + xgetbv at the first call (AVX-512 VNNI,
// else AVX2, else scalar); on aarch64, the dot-product build (HWCAP_ASIMDDP
// checked on Linux); elsewhere scalar. The choice is cached in a
// constant-initialized atomic; SetKernelVariant overrides it (tests, bench).
//
// Conv2d and FullyConnected have SIMD variants for K = K_h*K_w*C_in <= 4608
// (larger depths run the scalar reference), int8 or int16 (16x8) inputs; Conv2dPacked (filters packed
// ahead of time, AVX-512 VNNI) is the fast conv path. The attention matmuls,
// softmax, LayerNorm, int8 Add and AddMixed have AVX-512 variants (active with
// kAvx512Vnni); pooling forwards to ref. Stack: conv ~45 KiB, packed conv ~106 KiB,
// matmul ~80 KiB, softmax 16 KiB; no other memory.
#pragma once

#include <cstdint>

#include "kernels/ref/conv2d.hpp"
#include "kernels/ref/elementwise.hpp"
#include "kernels/ref/fully_connected.hpp"
#include "kernels/ref/layernorm.hpp"
#include "kernels/ref/matmul.hpp"
#include "kernels/ref/pool.hpp"
#include "kernels/ref/softmax.hpp"
#include "kernels/parallel.hpp"
#include "kernels/status.hpp"
#include "kernels/tensor.hpp"

namespace sqhoi::kernels {

enum class KernelVariant : int32_t {
  kScalar = 0,      // kernels/ref, always available
  kAvx2 = 1,        // kernels/x86/conv_avx2.cpp
  kAvx512Vnni = 2,  // kernels/x86/conv_avx512vnni.cpp
  kNeonDot = 3,     // kernels/neon/conv_neon_dot.cpp
};
inline constexpr int32_t kKernelVariantCount = 4;

const char* KernelVariantName(KernelVariant variant);
// Compiled into this build and supported by this CPU (and its OS).
bool KernelVariantSupported(KernelVariant variant);
// The variant chosen by detection (the default).
KernelVariant BestKernelVariant();
// The variant the entry points below use now.
KernelVariant ActiveKernelVariant();
// kUnsupported (nothing changed) if the variant is not supported here.
Status SetKernelVariant(KernelVariant variant);
// Back to BestKernelVariant().
void ResetKernelVariant();

using ref::Conv2dParams;
using ref::Conv2dQuant;
using ref::Conv2dResidual;
using ref::Conv2dResidual16;
using ref::FullyConnectedParams;
using ref::FullyConnectedQuant;
using ref::MatMulQuant;
using ref::MatMulShape;
using ref::MatrixSlices;

// `parallel` (optional) splits the output pixels of the SIMD variants into
// tasks (the scalar reference runs on the calling thread); same bits.
Status Conv2d(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const int8_t> input,
              TensorView<const int8_t> filter, TensorView<const int32_t> bias, const Conv2dResidual* residual,
              TensorView<int8_t> output, const ParallelFor* parallel = nullptr);
// 16x8 (ref::Conv2d's int16 overloads): an int16 input runs the int16-input
// variants (AVX-512 VNNI vpdpwssd, AVX2 vpmaddwd, NEON SMLAL); an int8 input
// with an int16 output runs the int8 variants.
Status Conv2d(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const int8_t> input,
              TensorView<const int8_t> filter, TensorView<const int32_t> bias, const Conv2dResidual16* residual,
              TensorView<int16_t> output, const ParallelFor* parallel = nullptr);
Status Conv2d(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const int16_t> input,
              TensorView<const int8_t> filter, TensorView<const int32_t> bias, const Conv2dResidual16* residual,
              TensorView<int16_t> output, const ParallelFor* parallel = nullptr);
Status Conv2d(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const int16_t> input,
              TensorView<const int8_t> filter, TensorView<const int32_t> bias, const Conv2dResidual* residual,
              TensorView<int8_t> output, const ParallelFor* parallel = nullptr);

Status FullyConnected(const FullyConnectedParams& params, const FullyConnectedQuant& quant,
                      TensorView<const int8_t> input, TensorView<const int8_t> weights,
                      TensorView<const int32_t> bias, TensorView<int8_t> output);
// int16 output (heads whose values need more than 8 bits): the same SIMD
// variants, bit-identical to the int16 overload of ref::FullyConnected.
Status FullyConnected(const FullyConnectedParams& params, const FullyConnectedQuant& quant,
                      TensorView<const int8_t> input, TensorView<const int8_t> weights,
                      TensorView<const int32_t> bias, TensorView<int16_t> output);
// int16 input (16x8): the int16-input variants, as Conv2d.
Status FullyConnected(const FullyConnectedParams& params, const FullyConnectedQuant& quant,
                      TensorView<const int16_t> input, TensorView<const int8_t> weights,
                      TensorView<const int32_t> bias, TensorView<int16_t> output);
Status FullyConnected(const FullyConnectedParams& params, const FullyConnectedQuant& quant,
                      TensorView<const int16_t> input, TensorView<const int8_t> weights,
                      TensorView<const int32_t> bias, TensorView<int8_t> output);

// ---- Packed convolution filters --------------------------------------------
// A Conv2d filter laid out ahead of time for one variant's microkernel, with
// the input zero point and bias folded in. Today only kAvx512Vnni has a
// packed layout: [ceil(C_out/16)][ceil(K/4)][16][4] int8 (16 output channels
// x 4 depth bytes per 64-byte vector, zero-padded) followed by int32
// bias_corr[ceil(C_out/16)*16] = bias - (128 + zp_in) * sum w. The layout
// fixes the variant: a packed filter runs its microkernel wherever the CPU
// has it, whatever ActiveKernelVariant() says; elsewhere the original filter
// it points to (if any) runs on the active variant.
struct PackedConv2dFilter {
  KernelVariant variant = KernelVariant::kScalar;  // whose layout `weights` is in
  TensorView<const int8_t> filter;                 // the OHWI original (data null: packed bytes only)
  TensorView<const int32_t> bias;                  // the original bias (data may be null)
  int32_t input_zero_point = 0;                    // folded into bias_corr
  const int8_t* weights = nullptr;                 // nullptr: no packed layout, the original is used
  const int32_t* bias_corr = nullptr;
};

// Bytes PackConv2dFilter needs for `variant` (0: that variant has no packed
// layout for this shape: no layout at all, or K above the microkernel's 4608).
// Constant for a shape, so codegen sizes a package's packed weights with it.
int64_t PackedConv2dFilterBytes(KernelVariant variant, const Shape& filter);

// Packs `filter` (OHWI) and `bias` for `variant` into `buffer` (64-byte
// aligned, >= PackedConv2dFilterBytes). Filter and bias must outlive `packed`,
// which points at them and at `buffer`. For a variant without a packed
// layout, buffer may be null and `packed` just points at the original.
Status PackConv2dFilter(KernelVariant variant, TensorView<const int8_t> filter, TensorView<const int32_t> bias,
                        int32_t input_zero_point, void* buffer, int64_t buffer_bytes, PackedConv2dFilter* packed);

// Bytes PackConv2dFilter wrote earlier (e.g. sqhoi-codegen into a package's
// weights blob), read in place: `packed` (64-byte aligned) holds exactly
// PackedConv2dFilterBytes(variant, filter) bytes. *out has no original filter
// (filter.data null); `bias` (may be null) is the one folded in, for validation.
Status PackedConv2dFilterAt(KernelVariant variant, const Shape& filter, TensorView<const int32_t> bias,
                            int32_t input_zero_point, const void* packed, int64_t bytes, PackedConv2dFilter* out);

// Conv2d over a packed filter: the packed microkernel wherever this CPU runs
// `filter.variant`, else Conv2d on the original filter (none: kUnsupported);
// bit-identical to ref::Conv2d either way. quant.input_zero_point must be the packed one.
// `parallel` (optional) splits the output pixels into tasks.
Status Conv2dPacked(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const int8_t> input,
                    const PackedConv2dFilter& filter, const Conv2dResidual* residual, TensorView<int8_t> output,
                    const ParallelFor* parallel = nullptr);
// 16x8: an int8 input with an int16 output (the stem) runs the packed
// microkernel too; an int16 input has no packed layout yet (Conv2d on the
// original filter).
Status Conv2dPacked(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const int8_t> input,
                    const PackedConv2dFilter& filter, const Conv2dResidual16* residual, TensorView<int16_t> output,
                    const ParallelFor* parallel = nullptr);
Status Conv2dPacked(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const int16_t> input,
                    const PackedConv2dFilter& filter, const Conv2dResidual16* residual, TensorView<int16_t> output,
                    const ParallelFor* parallel = nullptr);
Status Conv2dPacked(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const int16_t> input,
                    const PackedConv2dFilter& filter, const Conv2dResidual* residual, TensorView<int8_t> output,
                    const ParallelFor* parallel = nullptr);

// FullyConnected over weights [N][K] packed as a [N][1][1][K] conv filter
// (PackConv2dFilter with quant.input_zero_point): the packed microkernel
// over the M input rows wherever this CPU runs weights.variant, else
// FullyConnected on the original weights (none: kUnsupported);
// bit-identical to ref::FullyConnected either way. int8 or int16 output.
Status FullyConnectedPacked(const FullyConnectedParams& params, const FullyConnectedQuant& quant,
                            TensorView<const int8_t> input, const PackedConv2dFilter& weights,
                            TensorView<int8_t> output);
Status FullyConnectedPacked(const FullyConnectedParams& params, const FullyConnectedQuant& quant,
                            TensorView<const int8_t> input, const PackedConv2dFilter& weights,
                            TensorView<int16_t> output);

// Attention matmuls: AVX-512 when kAvx512Vnni is active (AVX-512 BW inside),
// for int16 A only with zero point 0 and within the stack limits of
// kernels/simd/matmul_job.hpp; otherwise (and on other variants) ref.
// Instantiated for TA in {int8, uint8, int16} x TC in {int8, int16}.
template <typename TA, typename TC>
Status MatMulABt(const MatMulShape& shape, const MatMulQuant& quant, const MatrixSlices<const TA>& a,
                 const MatrixSlices<const int8_t>& b, const MatrixSlices<TC>& c);

template <typename TA, typename TC>
Status MatMulAB(const MatMulShape& shape, const MatMulQuant& quant, const MatrixSlices<const TA>& a,
                const MatrixSlices<const int8_t>& b, const MatrixSlices<TC>& c);

// Softmax: AVX-512 when kAvx512Vnni is active and keys <= 4096
// (kernels/simd/softmax_job.hpp), else ref; same overloads as ref::Softmax.
Status Softmax(const ref::SoftmaxParams& params, const ref::SoftmaxMask& mask, const ref::SoftmaxDims& dims,
               const int8_t* input, int16_t* output);
Status Softmax(const ref::SoftmaxParams& params, const ref::SoftmaxMask& mask, const ref::SoftmaxDims& dims,
               const int16_t* input, int16_t* output);
Status Softmax(const ref::SoftmaxParams& params, const ref::SoftmaxMask& mask, const ref::SoftmaxDims& dims,
               const int32_t* input, int16_t* output);
Status Softmax(const ref::SoftmaxParams& params, const ref::SoftmaxMask& mask, const ref::SoftmaxDims& dims,
               const int8_t* input, uint8_t* output);
Status Softmax(const ref::SoftmaxParams& params, const ref::SoftmaxMask& mask, const ref::SoftmaxDims& dims,
               const int16_t* input, uint8_t* output);
Status Softmax(const ref::SoftmaxParams& params, const ref::SoftmaxMask& mask, const ref::SoftmaxDims& dims,
               const int32_t* input, uint8_t* output);

// Test hook for the softmax variants: the exp of each logit difference
// (diff <= 0, |diff| <= 2^32) exactly as the active variant computes it;
// false (nothing written) if the active variant has no SIMD softmax.
bool SoftmaxExpOfDiffForTest(const int64_t* diff, int32_t count, const Requantizer& logit_scale, int32_t* out);

// LayerNorm: AVX-512 when kAvx512Vnni is active, else ref; same overloads.
Status LayerNorm(const ref::LayerNormParams& params, const ref::LayerNormDims& dims, const int8_t* input,
                 int8_t* output);
Status LayerNorm(const ref::LayerNormParams& params, const ref::LayerNormDims& dims, const int16_t* input,
                 int8_t* output);
Status LayerNorm(const ref::LayerNormParams& params, const ref::LayerNormDims& dims, const int8_t* input,
                 int16_t* output);
Status LayerNorm(const ref::LayerNormParams& params, const ref::LayerNormDims& dims, const int16_t* input,
                 int16_t* output);

// Pooling: scalar reference for now.
inline Status MaxPool2d(const ref::MaxPool2dParams& params, TensorView<const int8_t> input,
                        TensorView<int8_t> output) {
  return ref::MaxPool2d(params, input, output);
}

inline Status MaxPool2d(const ref::MaxPool2dParams& params, TensorView<const int16_t> input,
                        TensorView<int16_t> output) {
  return ref::MaxPool2d(params, input, output);
}

inline Status GlobalAveragePool(const ref::MeanQuant& quant, TensorView<const int8_t> input,
                                TensorView<int8_t> output) {
  return ref::GlobalAveragePool(quant, input, output);
}
inline Status GlobalAveragePool(const ref::MeanQuant& quant, TensorView<const int16_t> input,
                                TensorView<int16_t> output) {
  return ref::GlobalAveragePool(quant, input, output);
}
inline Status GlobalAveragePool(const ref::MeanQuant& quant, TensorView<const int16_t> input,
                                TensorView<int8_t> output) {
  return ref::GlobalAveragePool(quant, input, output);
}

// Add (TFLite ADD): int8 runs AVX-512 when kAvx512Vnni is active, else ref;
// int16 is ref. Output may be input1 or input2 (in place).
Status Add(const ref::AddQuant& quant, ref::ActivationRange activation, TensorView<const int8_t> input1,
           TensorView<const int8_t> input2, TensorView<int8_t> output);
inline Status Add(const ref::AddQuant& quant, ref::ActivationRange activation, TensorView<const int16_t> input1,
                  TensorView<const int16_t> input2, TensorView<int16_t> output) {
  return ref::Add<int16_t>(quant, activation, input1, input2, output);
}

// ref::AddMixed (int16 residual streams): AVX-512 when kAvx512Vnni is active,
// else ref. Output may be input1 when it is int16 (in place).
Status AddMixed(const ref::AddQuant& quant, ref::ActivationRange activation, TensorView<const int16_t> input1,
                TensorView<const int8_t> input2, TensorView<int16_t> output);
Status AddMixed(const ref::AddQuant& quant, ref::ActivationRange activation, TensorView<const int8_t> input1,
                TensorView<const int8_t> input2, TensorView<int16_t> output);

}  // namespace sqhoi::kernels
