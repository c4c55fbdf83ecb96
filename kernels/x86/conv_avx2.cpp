// AVX2 convolution, bit-exact with ref::Conv2d. Without VNNI the exact
// product path is int16: windows are stored as x - zp_in (|.| <= 255),
// weights sign-extended, vpmaddwd sums pairs into int32 (no saturation, unlike
// vpmaddubsw). int16 inputs (16x8, zero point 0) are stored as they are:
// |x * w| <= 32768 * 128, so a pair sum stays below 2^31 as well.
// Compiled with -mavx2; reached only when cpuid reports AVX2.
#include <immintrin.h>

#include "kernels/simd/conv_driver.hpp"

namespace sqhoi::simd {
namespace {

// TFLite MultiplyByQuantizedMultiplier on 8 lanes (see conv_avx512vnni.cpp).
inline __m256i MultiplyByQuantizedMultiplier8(__m256i x, __m256i multiplier, __m256i left, __m256i right) {
  const __m256i one = _mm256_set1_epi32(1);
  __m256i v = _mm256_sllv_epi32(x, left);
  const __m256i overflow = _mm256_xor_si256(_mm256_cmpeq_epi32(_mm256_srav_epi32(v, left), x), _mm256_set1_epi32(-1));
  // x < 0 -> INT32_MIN, else INT32_MAX: INT32_MAX ^ (x >> 31).
  const __m256i saturated = _mm256_xor_si256(_mm256_set1_epi32(INT32_MAX), _mm256_srai_epi32(x, 31));
  v = _mm256_blendv_epi8(v, saturated, overflow);
  const __m256i nudge = _mm256_set1_epi64x(int64_t{1} << 30);
  const __m256i even = _mm256_srli_epi64(_mm256_add_epi64(_mm256_mul_epi32(v, multiplier), nudge), 31);
  const __m256i odd = _mm256_srli_epi64(
      _mm256_add_epi64(_mm256_mul_epi32(_mm256_srli_epi64(v, 32), _mm256_srli_epi64(multiplier, 32)), nudge), 31);
  const __m256i high = _mm256_blend_epi32(even, _mm256_slli_epi64(odd, 32), 0xAA);
  const __m256i mask = _mm256_sub_epi32(_mm256_sllv_epi32(one, right), one);
  const __m256i remainder = _mm256_and_si256(high, mask);
  const __m256i threshold = _mm256_add_epi32(_mm256_srai_epi32(mask, 1), _mm256_srli_epi32(high, 31));
  const __m256i quotient = _mm256_srav_epi32(high, right);
  return _mm256_sub_epi32(quotient, _mm256_cmpgt_epi32(remainder, threshold));  // true lanes are -1
}

inline __m256i ClampAddZeroPoint8(__m256i x, int32_t zp, int32_t lo, int32_t hi) {
  x = _mm256_max_epi32(x, _mm256_set1_epi32(lo - zp));
  x = _mm256_min_epi32(x, _mm256_set1_epi32(hi - zp));
  return _mm256_add_epi32(x, _mm256_set1_epi32(zp));
}

inline __m256i Broadcast(int32_t v) { return _mm256_set1_epi32(v); }

inline __m256i ApplyScalarRequant(__m256i v, int32_t mult, int32_t shift) {
  return MultiplyByQuantizedMultiplier8(v, Broadcast(mult), Broadcast(shift > 0 ? shift : 0),
                                        Broadcast(shift > 0 ? 0 : -shift));
}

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
  static constexpr int32_t kDepthAlign = 16;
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

  static void Epilogue(const ConvJob& j, const ChannelBlock& blk, const int32_t* acc, int32_t cb,
                       const int8_t* residual, const int16_t* residual16, int8_t* out, int16_t* out16) {
    const ResidualAdd& ra = j.residual;
    for (int32_t c = 0; c < cb; c += 8) {
      const int32_t n = cb - c < 8 ? cb - c : 8;
      const auto load = [c](const int32_t* p) { return _mm256_load_si256(reinterpret_cast<const __m256i*>(p + c)); };
      __m256i x = _mm256_add_epi32(load(acc), load(blk.bias_corr));
      x = MultiplyByQuantizedMultiplier8(x, load(blk.multiplier), load(blk.left_shift), load(blk.right_shift));
      x = ClampAddZeroPoint8(x, j.output_zero_point, j.min, j.max);
      if (residual != nullptr || residual16 != nullptr) {
        alignas(32) int32_t res[8] = {};
        for (int32_t i = 0; i < n; ++i) res[i] = residual != nullptr ? residual[c + i] : residual16[c + i];
        const __m256i r = _mm256_load_si256(reinterpret_cast<const __m256i*>(res));
        const __m128i ls = _mm_cvtsi32_si128(ra.left_shift);
        const __m256i a = _mm256_sll_epi32(_mm256_sub_epi32(x, Broadcast(ra.input1_zero_point)), ls);
        const __m256i b = _mm256_sll_epi32(_mm256_sub_epi32(r, Broadcast(ra.input2_zero_point)), ls);
        const __m256i sum = _mm256_add_epi32(ApplyScalarRequant(a, ra.input1_multiplier, ra.input1_shift),
                                             ApplyScalarRequant(b, ra.input2_multiplier, ra.input2_shift));
        x = ClampAddZeroPoint8(ApplyScalarRequant(sum, ra.output_multiplier, ra.output_shift), ra.output_zero_point,
                               ra.min, ra.max);
      }
      alignas(32) int32_t lanes[8];
      _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), x);
      if (out16 != nullptr)
        for (int32_t i = 0; i < n; ++i) out16[c + i] = static_cast<int16_t>(lanes[i]);
      else
        for (int32_t i = 0; i < n; ++i) out[c + i] = static_cast<int8_t>(lanes[i]);
    }
  }
};

}  // namespace

void Conv2dAvx2(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end) {
  RunConv<Avx2>(job, pixel_begin, pixel_end);
}

void Conv2dInt16Avx2(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end) {
  RunConv<Avx2, int16_t>(job, pixel_begin, pixel_end);
}

}  // namespace sqhoi::simd
