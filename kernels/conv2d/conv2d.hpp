// Conv2d entry points: the same arguments as ref::Conv2d (conv2d_ref.hpp)
// after a KernelContext, forwarding to the best variant this CPU runs
// (kernels/variant.hpp). Every variant is bit-exact with the scalar reference
// (tests/kernels/test_conv2d.cpp); validation is the reference's own, so
// errors are the same Status values whichever variant runs.
//
// Variants (this folder): conv2d_s8_{avx512vnni,avx2,neondot}.cpp for int8
// inputs, conv2d_s16_{avx512vnni,avx2,neon}.cpp for int16 inputs (16x8),
// conv2d_s8_{avx512vnni,neondot}_packed.cpp over a PackedConv2dFilter; all for
// K = K_h*K_w*C_in <= 4608 (larger depths run the reference). Their working
// buffers are the context's scratch: Conv2dScratchBytes per task.
#pragma once

#include <cstdint>

#include "kernels/context.hpp"
#include "kernels/conv2d/conv2d_ref.hpp"
#include "kernels/status.hpp"
#include "kernels/tensor.hpp"
#include "kernels/variant.hpp"

namespace sqhoi::kernels {

using ref::Conv2dParams;
using ref::Conv2dQuant;
using ref::Conv2dResidual;
using ref::Conv2dResidual16;

// Scratch bytes one task of Conv2d needs on `variant` (0: the reference
// runs, e.g. kScalar or K > 4608): filter OHWI, input element type. Pure
// arithmetic, the same on every host (codegen sizes aarch64 packages on x86).
// With context.parallel, the pixels split into at most scratch_bytes / this
// many tasks (bit-identical for any count).
int64_t Conv2dScratchBytes(const Shape& filter, ActivationType input, KernelVariant variant);

// `context.parallel` (optional) splits the output pixels of the SIMD
// variants into tasks (the scalar reference runs on the calling thread).
// 16x8 (ref::Conv2d's int16 overloads): an int16 input runs the conv2d_s16_*
// variants; an int8 input with an int16 output runs the conv2d_s8_* ones.
#define SQHOI_CONV2D_DECLARE(TIn, TOut)                                                                      \
  Status Conv2d(const KernelContext& context, const Conv2dParams& params, const Conv2dQuant& quant,          \
                TensorView<const TIn> input, TensorView<const int8_t> filter, TensorView<const int32_t> bias, \
                const ref::Conv2dResidualT<TOut>* residual, TensorView<TOut> output);
SQHOI_CONV2D_TYPES(SQHOI_CONV2D_DECLARE)
#undef SQHOI_CONV2D_DECLARE

// ---- Packed convolution filters --------------------------------------------
// A Conv2d filter laid out ahead of time for one variant's microkernel, with
// the input zero point and bias folded in. kAvx512Vnni and kNeonDot have
// one, the same bytes: [ceil(C_out/16)][ceil(K/4)][16][4] int8 (16 output
// channels x 4 depth bytes, zero-padded: one 64-byte VNNI vector, four
// 16-byte NEON vectors for lane-indexed sdot) followed by int32
// bias_corr[ceil(C_out/16)*16] = bias - f * sum w, f = 128 + zp_in for VNNI
// (it runs x + 128) and zp_in for NEON (sdot takes the raw x). The layout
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

// Bytes PackConv2dFilter wrote earlier (e.g. sqhoi-codegen into a package's
// weights blob), read in place: `packed` (64-byte aligned) holds exactly
// PackedConv2dFilterBytes(variant, filter) bytes. *out has no original filter
// (filter.data null); `bias` (may be null) is the one folded in, for validation.
Status PackedConv2dFilterAt(KernelVariant variant, const Shape& filter, TensorView<const int32_t> bias,
                            int32_t input_zero_point, const void* packed, int64_t bytes, PackedConv2dFilter* out);

// Whether this CPU runs `filter`'s packed microkernel (the layout fixes the
// variant; ActiveKernelVariant() plays no part).
bool PackedConv2dFilterRunsHere(const PackedConv2dFilter& filter);

// Packs `filter` (OHWI) and `bias` for `variant` into `buffer` (64-byte
// aligned, >= PackedConv2dFilterBytes). Filter and bias must outlive `packed`,
// which points at them and at `buffer`. For a variant without a packed
// layout, buffer may be null and `packed` just points at the original.
Status PackConv2dFilter(KernelVariant variant, TensorView<const int8_t> filter, TensorView<const int32_t> bias,
                        int32_t input_zero_point, void* buffer, int64_t buffer_bytes, PackedConv2dFilter* packed);

// Scratch bytes one task of Conv2dPacked needs on `variant` over an output
// of `output` (NHWC) pixels: for kAvx512Vnni (int8 input) the larger of
// the packed microkernel's and Conv2d's, as the call may run either; for
// kNeonDot (int8 input) the packed one's (active, it is on this CPU, so a
// filter in its layout runs packed); else Conv2d's.
int64_t Conv2dPackedScratchBytes(const Shape& filter, const Shape& output, ActivationType input,
                                 KernelVariant variant);

// Conv2d over a packed filter: the packed microkernel wherever this CPU runs
// `filter.variant`, else Conv2d on the original filter (none: kUnsupported);
// bit-identical to ref::Conv2d either way. quant.input_zero_point must be the
// packed one. 16x8: an int8 input with an int16 output (the stem) runs the
// packed microkernel too; an int16 input has no packed layout yet (Conv2d on
// the original filter).
#define SQHOI_CONV2D_PACKED_DECLARE(TIn, TOut)                                                                \
  Status Conv2dPacked(const KernelContext& context, const Conv2dParams& params, const Conv2dQuant& quant,     \
                      TensorView<const TIn> input, const PackedConv2dFilter& filter,                         \
                      const ref::Conv2dResidualT<TOut>* residual, TensorView<TOut> output);
SQHOI_CONV2D_TYPES(SQHOI_CONV2D_PACKED_DECLARE)
#undef SQHOI_CONV2D_PACKED_DECLARE

}  // namespace sqhoi::kernels
