// The plain-data description of one validated attention matmul (kernels/ref/
// matmul.hpp) that dispatch.cpp hands to a SIMD variant. Only <cstdint>, for
// the same reason as conv_job.hpp.
#pragma once

#include <cstdint>

namespace sqhoi::simd {

enum class MatElem : int32_t { kInt8 = 0, kUInt8 = 1, kInt16 = 2 };

// Stack limit of the SIMD matmul: one head's B, widened to int16 with the
// depth padded, must fit in kMatMulMaxBElements (64 KiB); K <= kMatMulMaxDepth,
// N <= kMatMulMaxColumns (about 80 KiB of stack in all).
inline constexpr int32_t kMatMulMaxBElements = 32768;
inline constexpr int32_t kMatMulMaxDepth = 4096;
inline constexpr int32_t kMatMulMaxColumns = 2048;

struct MatMulJob {
  bool b_transposed = true;  // B is [N][K] (A * B^T), else [K][N]
  int32_t heads = 1, m = 1, n = 1, k = 1;
  const void* a = nullptr;
  MatElem a_type = MatElem::kInt8;
  int32_t a_row = 0, a_head = 0, a_zero_point = 0;
  const int8_t* b = nullptr;
  int32_t b_row = 0, b_head = 0, b_zero_point = 0;
  void* c = nullptr;
  MatElem c_type = MatElem::kInt8;  // kInt8 or kInt16
  int32_t c_row = 0, c_head = 0, c_zero_point = 0;
  int32_t multiplier = 0, shift = 0, min = -128, max = 127;
};

// Computes exactly ref::MatMulABt / MatMulAB on a validated job whose A
// offsets (a - zp_a) fit int16 and that is within the stack limits above.
void MatMulAvx512(const MatMulJob& job);

}  // namespace sqhoi::simd
