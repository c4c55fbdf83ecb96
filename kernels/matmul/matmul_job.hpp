// The plain-data description of one validated attention matmul
// (matmul_ref.hpp) that matmul.cpp hands to a SIMD variant, and its scratch
// layout. Only <cstdint>, for the same reason as conv2d_job.hpp.
#pragma once

#include <cstdint>

#include "kernels/element_type.hpp"

namespace sqhoi::simd {

// Limits of the SIMD matmul (larger shapes run the reference): one head's B,
// widened to int16 with the depth padded, at most kMatMulMaxBElements (64 KiB
// of scratch); K <= kMatMulMaxDepth, N <= kMatMulMaxColumns.
inline constexpr int32_t kMatMulMaxBElements = 32768;
inline constexpr int32_t kMatMulMaxDepth = 4096;
inline constexpr int32_t kMatMulMaxColumns = 2048;

namespace {

constexpr int64_t MatMulRoundUp(int64_t x, int64_t a) { return (x + a - 1) / a * a; }

// B's int16 elements of one head as MatMulAvx512 lays them out.
constexpr int64_t MatMulBElements(bool b_transposed, int32_t n, int32_t k) {
  return b_transposed ? int64_t{n} * MatMulRoundUp(k, 32) : MatMulRoundUp(k, 2) * MatMulRoundUp(n, 16);
}

// MatMulAvx512's (and MatMulNeon's) scratch, byte offsets from a 64-byte aligned base: one
// head's B as int16 offsets, one A row, one row of int32 sums.
struct MatMulScratchLayout {
  int64_t b16 = 0, a16 = 0, acc = 0, bytes = 0;
};

constexpr MatMulScratchLayout MatMulScratch(bool b_transposed, int32_t n, int32_t k) {
  MatMulScratchLayout l;
  l.b16 = 0;
  l.a16 = MatMulRoundUp(MatMulBElements(b_transposed, n, k) * 2, 64);
  l.acc = l.a16 + MatMulRoundUp((MatMulRoundUp(k, 32) + 32) * 2, 64);
  l.bytes = l.acc + MatMulRoundUp((MatMulRoundUp(n, 16) + 64) * 4, 64);
  return l;
}

}  // namespace

struct MatMulJob {
  bool b_transposed = true;  // B is [N][K] (A * B^T), else [K][N]
  int32_t heads = 1, m = 1, n = 1, k = 1;
  const void* a = nullptr;
  ElementType a_type = ElementType::kInt8;  // int8, uint8 or int16
  int32_t a_row = 0, a_head = 0, a_zero_point = 0;
  const int8_t* b = nullptr;
  int32_t b_row = 0, b_head = 0, b_zero_point = 0;
  void* c = nullptr;
  ElementType c_type = ElementType::kInt8;  // kInt8 or kInt16
  int32_t c_row = 0, c_head = 0, c_zero_point = 0;
  int32_t multiplier = 0, shift = 0, min = -128, max = 127;
};

// Computes exactly ref::MatMulABt / MatMulAB on a validated job whose A
// offsets (a - zp_a) fit int16 and that is within the limits above, with
// MatMulScratch(job.b_transposed, job.n, job.k).bytes of 64-byte aligned scratch.
void MatMulAvx512(const MatMulJob& job, uint8_t* scratch);
// The same contract in the same scratch layout on AArch64 NEON (sdot for int8 A * B^T).
void MatMulNeon(const MatMulJob& job, uint8_t* scratch);

// The same contract on Helium (MVE) without scratch, for K <= kMatMulMaxDepth
// (matmul_helium.cpp).
void MatMulHelium(const MatMulJob& job);

}  // namespace sqhoi::simd
