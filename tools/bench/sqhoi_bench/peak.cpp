#include "tools/bench/sqhoi_bench/peak.hpp"

#include <ctime>

namespace sqhoi::bench {
namespace {

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// Each loop runs `n` iterations and returns the MACs it did.
using PeakLoop = int64_t (*)(int64_t n);

// Plain int32 multiply-adds: 8 distinct products into 8 independent
// accumulators; the empty asm makes the operands opaque every iteration so
// the compiler can neither hoist, fold nor vectorize them.
__attribute__((noinline)) int64_t ScalarLoop(int64_t n) {
  int32_t a0 = 3, a1 = 5, a2 = 7, a3 = 9, a4 = 11, a5 = 13, a6 = 15, a7 = 17, x = 2, y = -3, z = 5, w = 7;
  for (int64_t i = 0; i < n; ++i) {
    __asm__ volatile("" : "+r"(x), "+r"(y), "+r"(z), "+r"(w));
    a0 += x * y, a1 += x * z, a2 += x * w, a3 += y * z;
    a4 += y * w, a5 += z * w, a6 += x * x, a7 += y * y;
    __asm__ volatile("" : "+r"(a0), "+r"(a1), "+r"(a2), "+r"(a3), "+r"(a4), "+r"(a5), "+r"(a6), "+r"(a7));
  }
  __asm__ volatile("" ::"r"(a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7));
  return n * 8;
}

#if defined(__x86_64__)
// 24 independent vpdpbusd accumulators (zmm0..23): 64 u8 x s8 MACs each.
__attribute__((target("avx512f,avx512vnni"), noinline)) int64_t VnniLoop(int64_t n) {
  int64_t k = n;
  __asm__ volatile(
      "vpternlogd $0xff, %%zmm31, %%zmm31, %%zmm31\n"
      "vpabsb %%zmm31, %%zmm30\n"
      ".irp r,0,1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17,18,19,20,21,22,23\n"
      "vpxord %%zmm\\r, %%zmm\\r, %%zmm\\r\n"
      ".endr\n"
      "1:\n"
      ".irp r,0,1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17,18,19,20,21,22,23\n"
      "vpdpbusd %%zmm31, %%zmm30, %%zmm\\r\n"
      ".endr\n"
      "dec %0\n"
      "jnz 1b\n"
      : "+r"(k)
      :
      : "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7", "xmm8", "xmm9", "xmm10", "xmm11", "xmm12",
        "xmm13", "xmm14", "xmm15", "xmm16", "xmm17", "xmm18", "xmm19", "xmm20", "xmm21", "xmm22", "xmm23", "xmm30",
        "xmm31", "cc");
  return n * 24 * 64;
}

// 6 independent chains of vpmaddubsw (u8 x s8 pairs) + vpmaddwd by ones +
// vpaddd, the AVX2 int8 dot-product idiom: 32 MACs per chain step.
__attribute__((target("avx2"), noinline)) int64_t Avx2Loop(int64_t n) {
  int64_t k = n;
  __asm__ volatile(
      "vpcmpeqd %%ymm15, %%ymm15, %%ymm15\n"
      "vpabsb %%ymm15, %%ymm14\n"
      "vpsrlw $15, %%ymm15, %%ymm13\n"  // int16 ones
      ".irp r,0,1,2,3,4,5\n"
      "vpxor %%ymm\\r, %%ymm\\r, %%ymm\\r\n"
      ".endr\n"
      "1:\n"
      ".irp r,6,7,8,9,10,11\n"
      "vpmaddubsw %%ymm15, %%ymm14, %%ymm\\r\n"
      ".endr\n"
      ".irp r,6,7,8,9,10,11\n"
      "vpmaddwd %%ymm13, %%ymm\\r, %%ymm\\r\n"
      ".endr\n"
      "vpaddd %%ymm6, %%ymm0, %%ymm0\n"
      "vpaddd %%ymm7, %%ymm1, %%ymm1\n"
      "vpaddd %%ymm8, %%ymm2, %%ymm2\n"
      "vpaddd %%ymm9, %%ymm3, %%ymm3\n"
      "vpaddd %%ymm10, %%ymm4, %%ymm4\n"
      "vpaddd %%ymm11, %%ymm5, %%ymm5\n"
      "dec %0\n"
      "jnz 1b\n"
      "vzeroupper\n"
      : "+r"(k)
      :
      : "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7", "xmm8", "xmm9", "xmm10", "xmm11", "xmm13",
        "xmm14", "xmm15", "cc");
  return n * 6 * 32;
}
#endif

#if defined(__aarch64__)
// 24 independent sdot accumulators (v0..v23): 16 s8 x s8 MACs each.
__attribute__((noinline)) int64_t SdotLoop(int64_t n) {
  int64_t k = n;
  __asm__ volatile(
      ".arch_extension dotprod\n"
      "movi v30.16b, #3\n"
      "movi v31.16b, #5\n"
      ".irp r,0,1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17,18,19,20,21,22,23\n"
      "movi v\\r\\().4s, #0\n"
      ".endr\n"
      "1:\n"
      ".irp r,0,1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17,18,19,20,21,22,23\n"
      "sdot v\\r\\().4s, v30.16b, v31.16b\n"
      ".endr\n"
      "subs %0, %0, #1\n"
      "b.ne 1b\n"
      : "+r"(k)
      :
      : "v0", "v1", "v2", "v3", "v4", "v5", "v6", "v7", "v8", "v9", "v10", "v11", "v12", "v13", "v14", "v15", "v16",
        "v17", "v18", "v19", "v20", "v21", "v22", "v23", "v30", "v31", "cc");
  return n * 24 * 16;
}
#endif

struct LoopInfo {
  PeakLoop loop = nullptr;
  const char* kernel = "";
};

LoopInfo LoopFor(kernels::KernelVariant variant) {
  switch (variant) {
    case kernels::KernelVariant::kScalar: return {ScalarLoop, "8 independent int32 multiply-adds"};
#if defined(__x86_64__)
    case kernels::KernelVariant::kAvx512Vnni: return {VnniLoop, "24 independent vpdpbusd zmm"};
    case kernels::KernelVariant::kAvx2: return {Avx2Loop, "6 independent vpmaddubsw+vpmaddwd+vpaddd ymm"};
#endif
#if defined(__aarch64__)
    case kernels::KernelVariant::kNeonDot: return {SdotLoop, "24 independent sdot v.4s"};
#endif
    default: return {};
  }
}

}  // namespace

int64_t RunPeakLoop(kernels::KernelVariant variant, int64_t iterations) {
  const LoopInfo info = LoopFor(variant);
  return info.loop == nullptr ? 0 : info.loop(iterations);
}

Peak MeasurePeak(kernels::KernelVariant variant, double seconds) {
  const LoopInfo info = LoopFor(variant);
  Peak peak;
  peak.kernel = info.kernel;
  if (info.loop == nullptr) return peak;
  // Grow the iteration count to ~1/8 of the budget, then keep the best of the runs.
  int64_t n = 1000;
  for (;;) {
    const double t0 = ThreadCpuSeconds();
    info.loop(n);
    if (ThreadCpuSeconds() - t0 > seconds / 8 || n > (int64_t{1} << 40)) break;
    n *= 2;
  }
  const double end = ThreadCpuSeconds() + seconds * 0.75;
  do {
    const double t0 = ThreadCpuSeconds();
    const int64_t macs = info.loop(n);
    const double dt = ThreadCpuSeconds() - t0;
    if (dt > 0 && macs / dt * 1e-9 > peak.gmacs_per_s) peak.gmacs_per_s = static_cast<double>(macs) / dt * 1e-9;
  } while (ThreadCpuSeconds() < end);
  return peak;
}

}  // namespace sqhoi::bench
