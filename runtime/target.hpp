// Package targets (sqhoi-codegen --target NAME): the kernels a package needs
// and the layout its conv / linear weights are emitted in. One table: codegen
// reads it to pack and to size kernel scratch, ValidatePlan to check layouts,
// the Runtime to refuse a CPU without the ISA or a variant the package has no
// scratch for. A new target (aarch64-i8mm) is one Target value and one row
// here, plus its packed layout in kernels/.
#pragma once

#include <cstdint>

#include "kernels/variant.hpp"
#include "runtime/plan.hpp"

namespace sqhoi {

// A set of kernel variants, one bit each (bit v for KernelVariant v).
using KernelVariantSet = uint32_t;
constexpr KernelVariantSet VariantBit(kernels::KernelVariant v) { return KernelVariantSet{1} << static_cast<int32_t>(v); }
inline constexpr KernelVariantSet kEveryVariant = (KernelVariantSet{1} << kernels::kKernelVariantCount) - 1;

struct TargetInfo {
  Target target;
  const char* enumerator;           // "kX86Avx512Vnni": how generated code names `target`
  const char* name;                 // --target NAME, the generated header's kTargetName
  kernels::KernelVariant isa;       // what the CPU must run (kScalar: every CPU)
  KernelVariantSet runs;            // the variants a package may run: codegen plans scratch for each
  WeightLayout int8_input_layout;   // weights of every conv / linear with an int8 input
  const char* unsupported_message;  // Init's kUnsupported where the CPU lacks `isa`
};

// A portable package runs wherever the build's best variant lands, so its
// scratch covers every variant; an ISA target's covers that ISA and what a
// test or bench may select below it on the same CPU (SetKernelVariant);
// cortex-m55 runs Helium (MVE, in every Cortex-M55 build) or the reference.
inline constexpr KernelVariantSet kX86Variants = VariantBit(kernels::KernelVariant::kScalar) |
                                                VariantBit(kernels::KernelVariant::kAvx2) |
                                                VariantBit(kernels::KernelVariant::kAvx512Vnni);
inline constexpr TargetInfo kTargets[] = {
    {Target::kPortable, "kPortable", "portable", kernels::KernelVariant::kScalar, kEveryVariant, WeightLayout::kPlain,
     nullptr},
    {Target::kX86Avx2, "kX86Avx2", "x86-avx2", kernels::KernelVariant::kAvx2,
     VariantBit(kernels::KernelVariant::kScalar) | VariantBit(kernels::KernelVariant::kAvx2), WeightLayout::kPlain,
     "runtime: package target x86-avx2 needs AVX2, which this CPU or build lacks"},
    {Target::kX86Avx512Vnni, "kX86Avx512Vnni", "x86-avx512vnni", kernels::KernelVariant::kAvx512Vnni, kX86Variants,
     WeightLayout::kVnni16x4,
     "runtime: package target x86-avx512vnni needs AVX-512 VNNI (F, DQ, BW, VL, VNNI), which this CPU or build lacks"},
    {Target::kAarch64DotProd, "kAarch64DotProd", "aarch64-dotprod", kernels::KernelVariant::kNeonDot,
     VariantBit(kernels::KernelVariant::kScalar) | VariantBit(kernels::KernelVariant::kNeonDot),
     WeightLayout::kNeonDot16x4,
     "runtime: package target aarch64-dotprod needs the Armv8.2 dot product (ASIMDDP), which this CPU or build lacks"},
    {Target::kCortexM55, "kCortexM55", "cortex-m55", kernels::KernelVariant::kHelium,
     VariantBit(kernels::KernelVariant::kScalar) | VariantBit(kernels::KernelVariant::kHelium), WeightLayout::kPlain,
     "runtime: package target cortex-m55 needs Helium (MVE), which this CPU or build lacks"},
};

// The row of `target`; nullptr for a value outside the table.
constexpr const TargetInfo* FindTarget(Target target) {
  for (const TargetInfo& t : kTargets)
    if (t.target == target) return &t;
  return nullptr;
}

// How generated code and reports name a layout: "kPlain", "kVnni16x4", "kNeonDot16x4".
constexpr const char* WeightLayoutEnumerator(WeightLayout layout) {
  switch (layout) {
    case WeightLayout::kPlain: return "kPlain";
    case WeightLayout::kVnni16x4: return "kVnni16x4";
    case WeightLayout::kNeonDot16x4: return "kNeonDot16x4";
  }
  return "?";
}

// The kernel variant whose packed layout `layout` is (kScalar for kPlain).
kernels::KernelVariant LayoutVariant(WeightLayout layout);

// Weights [O, KH, KW, C] as they are, a linear's [N, K] as the 1x1 filter [N, 1, 1, K].
Shape WeightsAsFilter(const Shape& weights);

// Bytes of int8 weights of `shape` in `layout`: elements for kPlain, else
// kernels::PackedConv2dFilterBytes of the layout's variant (0: the layout
// has no form for that shape, e.g. a depth its microkernel does not take).
int64_t WeightLayoutBytes(WeightLayout layout, const Shape& weights);

// The layout `target` gives the weights of a conv / linear reading `input`:
// its int8_input_layout for an int8 input when that layout takes the shape,
// else kPlain (int16-input 16x8 ops have no packed layout yet).
WeightLayout WeightLayoutFor(const TargetInfo& target, DType input, const Shape& weights);

}  // namespace sqhoi
