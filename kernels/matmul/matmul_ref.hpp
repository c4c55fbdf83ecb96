// Batched int matmul for attention, scalar reference. No scratch.
//
// Per head h, with every operand a strided slice of a larger buffer (so the
// heads of Q, K, V can be column blocks of one [tokens][d_model] tensor):
//   MatMulABt: C[h][m][n] = sum_k (A[h][m][k] - zp_a) * (B[h][n][k] - zp_b)
//              (B given as [N][K] rows: Q * K^T with B = K's token rows)
//   MatMulAB:  C[h][m][n] = sum_k (A[h][m][k] - zp_a) * (B[h][k][n] - zp_b)
//              (B given as [K][N] rows: P * V)
//   C = clamp(MultiplyByQuantizedMultiplier(acc, output) + zp_c, activation)
// Element (h, r, c) of an operand is data[h * head_stride + r * row_stride + c].
//
// Types: A is int8 (Q), uint8 (P at scale 1/256, zp 0) or int16 (P at scale
// 1/32768, zp 0); B is int8; C is int8 or int16.
// Accumulator bound: |acc| <= K * MaxAbsOffset<TA>(zp_a) * MaxAbsOffset<int8>(zp_b),
// checked on every call (kUnsupported if it exceeds INT32_MAX):
//   Q*K^T, int8, K = d_head = 64:        64 * 255 * 255   =     4,161,600
//   P*V uint8 P, K = 129 tokens:         129 * 255 * 255  =     8,388,225
//   P*V int16 P, K = 129 tokens:         129 * 32768 * 255 = 1,077,903,360
// (int16 P allows at most K = 257 keys; uint8 P allows K = 33,025.)
#pragma once

#include <cstdint>

#include "kernels/quant.hpp"
#include "kernels/params.hpp"
#include "kernels/status.hpp"

namespace sqhoi::ref {

template <typename T>
struct MatrixSlices {
  T* data = nullptr;
  int64_t size = 0;         // elements addressable from data (bounds check)
  int32_t row_stride = 0;   // elements between consecutive rows
  int32_t head_stride = 0;  // elements between consecutive heads
  int32_t zero_point = 0;
};

struct MatMulShape {
  int32_t heads = 1;
  int32_t m = 0;  // rows of A and C
  int32_t n = 0;  // columns of C
  int32_t k = 0;  // reduction depth
};

struct MatMulQuant {
  Requantizer output;  // s_a * s_b / s_c
  ActivationRange activation;
};

// The (A, C) element types MatMulABt / MatMulAB are instantiated for (B is
// always int8): int8, uint8 (softmax probabilities) or int16 A, each to int8
// or int16 C; the reference and the dispatch (matmul.hpp) instantiate this list.
#define SQHOI_MATMUL_TYPES(X) \
  X(int8_t, int8_t) X(int8_t, int16_t) X(uint8_t, int8_t) X(uint8_t, int16_t) X(int16_t, int8_t) X(int16_t, int16_t)

// Every check of MatMulABt (b_transposed) / MatMulAB without computing: the
// one validation the variants of kernels/kernels.hpp share.
template <typename TA, typename TC>
Status ValidateMatMul(bool b_transposed, const MatMulShape& shape, const MatMulQuant& quant,
                      const MatrixSlices<const TA>& a, const MatrixSlices<const int8_t>& b, const MatrixSlices<TC>& c);

template <typename TA, typename TC>
Status MatMulABt(const MatMulShape& shape, const MatMulQuant& quant, const MatrixSlices<const TA>& a,
                 const MatrixSlices<const int8_t>& b, const MatrixSlices<TC>& c);

template <typename TA, typename TC>
Status MatMulAB(const MatMulShape& shape, const MatMulQuant& quant, const MatrixSlices<const TA>& a,
                const MatrixSlices<const int8_t>& b, const MatrixSlices<TC>& c);

}  // namespace sqhoi::ref
