// The AVX2 convolution ISA policy of RunConv (conv2d_driver.hpp), shared by
// conv2d_s8_avx2.cpp and conv2d_s16_avx2.cpp. Without VNNI the exact
// product path is int16: windows are stored as x - zp_in (|.| <= 255),
// weights sign-extended, vpmaddwd sums pairs into int32 (no saturation, unlike
// vpmaddubsw). int16 inputs (16x8, zero point 0) are stored as they are:
// |x * w| <= 32768 * 128, so a pair sum stays below 2^31 as well.
// Only for -mavx2 units; all in an anonymous namespace.
#pragma once

#include <immintrin.h>

#include <cstdint>

#include "kernels/conv2d/conv2d_job.hpp"
#include "kernels/fixedpoint/fixedpoint_avx2.hpp"

namespace sqhoi::simd {
namespace {

// [p0c0, p0c1, p1c0, p1c1] from the 8-lane accumulators of two pixels.
inline __m128i Reduce2x2(__m256i p0c0, __m256i p0c1, __m256i p1c0, __m256i p1c1) {
  const __m256i h = _mm256_hadd_epi32(_mm256_hadd_epi32(p0c0, p0c1), _mm256_hadd_epi32(p1c0, p1c1));
  return _mm_add_epi32(_mm256_castsi256_si128(h), _mm256_extracti128_si256(h, 1));
}

inline __m256i LoadWeights16(const int8_t* w, int32_t left) {
  if (left >= 16) return _mm256_cvtepi8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(w)));
  alignas(16) int8_t tail[16] = {};  // zero weights beyond the depth
  for (int32_t i = 0; i < left; ++i) tail[i] = w[i];
  return _mm256_cvtepi8_epi16(_mm_load_si128(reinterpret_cast<const __m128i*>(tail)));
}

struct Avx2 {
  using Elem = int16_t;
  static constexpr ConvRowFormat kRows = kAvx2Rows;
  static int16_t Encode(int8_t x, int32_t zp) { return static_cast<int16_t>(x - zp); }
  static int16_t Encode(int16_t x, int32_t /*zp*/) { return x; }  // int16 inputs: zero point 0
  static int32_t CorrectionFactor(int32_t /*zp*/) { return 0; }

  // Channels c0, c0 + 1 of out[r][c] = sum_k a[r][k] * w[c][k] (16 ymm registers).
  static void Tile4x2(const int16_t* const a[4], const int8_t* w0, const int8_t* w1, int32_t depth,
                      int32_t out[4][4], int c0) {
    __m256i acc[4][2];
    for (auto& row : acc) row[0] = row[1] = _mm256_setzero_si256();
    for (int32_t k = 0; k < depth; k += 16) {
      const __m256i wa = LoadWeights16(w0 + k, depth - k), wb = LoadWeights16(w1 + k, depth - k);
      for (int r = 0; r < 4; ++r) {
        const __m256i av = _mm256_load_si256(reinterpret_cast<const __m256i*>(a[r] + k));
        acc[r][0] = _mm256_add_epi32(acc[r][0], _mm256_madd_epi16(av, wa));
        acc[r][1] = _mm256_add_epi32(acc[r][1], _mm256_madd_epi16(av, wb));
      }
    }
    alignas(16) int32_t s[4];
    for (int r = 0; r < 4; r += 2) {
      _mm_store_si128(reinterpret_cast<__m128i*>(s), Reduce2x2(acc[r][0], acc[r][1], acc[r + 1][0], acc[r + 1][1]));
      out[r][c0] = s[0], out[r][c0 + 1] = s[1], out[r + 1][c0] = s[2], out[r + 1][c0 + 1] = s[3];
    }
  }

  static void Tile4x4(const int16_t* const a[4], const int8_t* const w[4], int32_t depth, int32_t out[4][4]) {
    Tile4x2(a, w[0], w[1], depth, out, 0);
    Tile4x2(a, w[2], w[3], depth, out, 2);
  }

  template <class Block>
  static void Epilogue(const ConvJob& j, const Block& blk, const int32_t* acc, int32_t cb,
                       const int8_t* residual, const int16_t* residual16, int8_t* out, int16_t* out16) {
    const ResidualAdd& ra = j.residual;
    for (int32_t c = 0; c < cb; c += 8) {
      const int32_t n = cb - c < 8 ? cb - c : 8;
      const auto load = [c](const int32_t* p) { return _mm256_load_si256(reinterpret_cast<const __m256i*>(p + c)); };
      __m256i x = _mm256_add_epi32(load(acc), load(blk.bias_corr));
      x = MultiplyByQuantizedMultiplier(x, load(blk.multiplier), load(blk.left_shift), load(blk.right_shift));
      x = ClampAddZeroPoint(x, j.output_zero_point, j.min, j.max);
      if (residual != nullptr || residual16 != nullptr) {
        alignas(32) int32_t res[8] = {};
        for (int32_t i = 0; i < n; ++i) res[i] = residual != nullptr ? residual[c + i] : residual16[c + i];
        const __m256i r = _mm256_load_si256(reinterpret_cast<const __m256i*>(res));
        const __m128i ls = _mm_cvtsi32_si128(ra.left_shift);
        const __m256i a = _mm256_sll_epi32(_mm256_sub_epi32(x, Broadcast(ra.input1_zero_point)), ls);
        const __m256i b = _mm256_sll_epi32(_mm256_sub_epi32(r, Broadcast(ra.input2_zero_point)), ls);
        const __m256i sum = _mm256_add_epi32(MultiplyByQuantizedMultiplier(a, ra.input1_multiplier, ra.input1_shift),
                                             MultiplyByQuantizedMultiplier(b, ra.input2_multiplier, ra.input2_shift));
        x = ClampAddZeroPoint(MultiplyByQuantizedMultiplier(sum, ra.output_multiplier, ra.output_shift), ra.output_zero_point,
                               ra.min, ra.max);
      }
      alignas(32) int32_t lanes[8];
      _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), x);
      StoreClampedLanes(lanes, n, c, out, out16);
    }
  }
};

}  // namespace
}  // namespace sqhoi::simd
