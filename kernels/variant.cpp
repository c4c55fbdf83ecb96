#include "kernels/variant.hpp"

#include <atomic>
#include <cstdint>

#if defined(__x86_64__)
#include <cpuid.h>
#endif
#if defined(__aarch64__) && defined(__linux__)
#include <sys/auxv.h>
#endif

namespace sqhoi::kernels {
namespace {

#if defined(SQHOI_X86_KERNELS)
uint64_t ReadXcr0() {
  uint32_t lo = 0, hi = 0;
  __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
  return (uint64_t{hi} << 32) | lo;
}

// cpuid for the instructions, xgetbv for the OS saving the registers.
bool CpuHas(KernelVariant v) {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
  const bool osxsave = (c >> 27) & 1u, avx = (c >> 28) & 1u;
  if (!osxsave || !avx) return false;
  const uint64_t xcr0 = ReadXcr0();
  if (__get_cpuid_max(0, nullptr) < 7) return false;
  __cpuid_count(7, 0, a, b, c, d);
  const bool ymm_state = (xcr0 & 0x6) == 0x6;
  const bool zmm_state = (xcr0 & 0xE6) == 0xE6;  // SSE, AVX, opmask, ZMM_Hi256, Hi16_ZMM
  const bool avx2 = (b >> 5) & 1u;
  if (v == KernelVariant::kAvx2) return ymm_state && avx2;
  if (v == KernelVariant::kAvx512Vnni) {
    const bool f = (b >> 16) & 1u, dq = (b >> 17) & 1u, bw = (b >> 30) & 1u, vl = (b >> 31) & 1u;
    const bool vnni = (c >> 11) & 1u;
    return zmm_state && f && dq && bw && vl && vnni;
  }
  return false;
}
#endif

bool Detect(KernelVariant v) {
  switch (v) {
    case KernelVariant::kScalar: return true;
#if defined(SQHOI_X86_KERNELS)
    case KernelVariant::kAvx2:
    case KernelVariant::kAvx512Vnni: return CpuHas(v);
#endif
#if defined(SQHOI_NEON_KERNELS)
    case KernelVariant::kNeonDot:
#if defined(__linux__) && defined(HWCAP_ASIMDDP)
      return (getauxval(AT_HWCAP) & HWCAP_ASIMDDP) != 0;
#else
      return true;  // built with +dotprod for a target that has it
#endif
#endif
#if defined(SQHOI_HELIUM_KERNELS)
    case KernelVariant::kHelium: return true;  // -mcpu=cortex-m55: MVE is in every such core
#endif
    default: return false;
  }
}

KernelVariant DetectBest() {
  constexpr KernelVariant kPreference[] = {KernelVariant::kAvx512Vnni, KernelVariant::kNeonDot,
                                           KernelVariant::kHelium, KernelVariant::kAvx2};
  for (KernelVariant v : kPreference)
    if (Detect(v)) return v;
  return KernelVariant::kScalar;
}

// -1: not chosen yet. Constant-initialized, trivially destructible.
std::atomic<int32_t> g_best{-1};
std::atomic<int32_t> g_active{-1};
std::atomic<uint32_t> g_ran{0};

}  // namespace

const char* KernelVariantName(KernelVariant variant) {
  switch (variant) {
    case KernelVariant::kScalar: return "scalar";
    case KernelVariant::kAvx2: return "avx2";
    case KernelVariant::kAvx512Vnni: return "avx512vnni";
    case KernelVariant::kNeonDot: return "neon-dot";
    case KernelVariant::kHelium: return "helium";
  }
  return "unknown";
}

bool KernelVariantSupported(KernelVariant variant) { return Detect(variant); }

KernelVariant BestKernelVariant() {
  int32_t best = g_best.load(std::memory_order_relaxed);
  if (best < 0) {  // racing first calls compute the same value
    best = static_cast<int32_t>(DetectBest());
    g_best.store(best, std::memory_order_relaxed);
  }
  return static_cast<KernelVariant>(best);
}

KernelVariant ActiveKernelVariant() {
  const int32_t active = g_active.load(std::memory_order_relaxed);
  return active < 0 ? BestKernelVariant() : static_cast<KernelVariant>(active);
}

Status SetKernelVariant(KernelVariant variant) {
  if (!Detect(variant))
    return Status::Error(StatusCode::kUnsupported, "SetKernelVariant: variant not built in or not supported by this CPU",
                         static_cast<int64_t>(BestKernelVariant()), static_cast<int64_t>(variant));
  g_active.store(static_cast<int32_t>(variant), std::memory_order_relaxed);
  return Status::Ok();
}

void ResetKernelVariant() { g_active.store(-1, std::memory_order_relaxed); }

uint32_t RanVariants() { return g_ran.load(std::memory_order_relaxed); }
void ResetRanVariants() { g_ran.store(0, std::memory_order_relaxed); }
void NoteRan(KernelVariant variant) {
  g_ran.fetch_or(uint32_t{1} << static_cast<int32_t>(variant), std::memory_order_relaxed);
}

}  // namespace sqhoi::kernels
