// Which SIMD variant the kernel entry points run: the ISA choice of the
// whole library, in one place. On x86-64, cpuid + xgetbv at the first call
// (AVX-512 VNNI, else AVX2, else scalar); on aarch64, the dot-product build
// (HWCAP_ASIMDDP checked on Linux); on Armv8.1-M, the MVE build
// (__ARM_FEATURE_MVE: fixed by -mcpu, no run-time check); elsewhere scalar. The choice is cached in
// a constant-initialized atomic; SetKernelVariant overrides it (tests, bench).
// Every variant is bit-exact with the scalar reference (kernels/<op>/*_ref).
#pragma once

#include <cstdint>

#include "kernels/status.hpp"

namespace sqhoi::kernels {

enum class KernelVariant : int32_t {
  kScalar = 0,      // kernels/<op>/<op>_ref.cpp, always available
  kAvx2 = 1,        // kernels/<op>/<op>_*_avx2.cpp
  kAvx512Vnni = 2,  // kernels/<op>/<op>_*_avx512*.cpp
  kNeonDot = 3,     // kernels/<op>/<op>_*_neon*.cpp
  kHelium = 4,      // kernels/<op>/<op>_*_helium.cpp (Cortex-M55 MVE)
};
inline constexpr int32_t kKernelVariantCount = 5;

const char* KernelVariantName(KernelVariant variant);
// Compiled into this build and supported by this CPU (and its OS).
bool KernelVariantSupported(KernelVariant variant);
// The variant chosen by detection (the default).
KernelVariant BestKernelVariant();
// The variant the entry points use now.
KernelVariant ActiveKernelVariant();
// kUnsupported (nothing changed) if the variant is not supported here.
Status SetKernelVariant(KernelVariant variant);
// Back to BestKernelVariant().
void ResetKernelVariant();

// What the entry points actually computed with: each call sets bit v (bit
// kScalar: the reference ran) in one process-wide set, until
// ResetRanVariants(). The no-scalar-fallback test reads it around every op
// of a package (docs/performance.md); one relaxed atomic OR per kernel call.
uint32_t RanVariants();
void ResetRanVariants();
void NoteRan(KernelVariant variant);

}  // namespace sqhoi::kernels
