// AVX-512 VNNI convolution (vpdpbusd), bit-exact with ref::Conv2d.
// vpdpbusd multiplies unsigned by signed bytes, so activations are encoded
// as x + 128 (x ^ 0x80) and the constant (128 + zp_in) * sum(w) is taken out
// of the accumulator per channel. int16 inputs (16x8) take vpdpwssd instead:
// int16 activations times sign-extended int8 weights, two per int32 lane,
// no encoding (zero point 0). Compiled with -mavx512{f,bw,vl,dq,vnni};
// only reached after dispatch.cpp has checked the CPU (cpuid + xgetbv).
#include <immintrin.h>

#include "kernels/simd/conv_driver.hpp"
#include "kernels/x86/avx512_common.hpp"

namespace sqhoi::simd {
namespace {

// [sum a, sum b, sum c, sum d] of four 16-lane accumulators.
inline __m128i Reduce4(__m512i a, __m512i b, __m512i c, __m512i d) {
  const __m512i ab = _mm512_add_epi32(_mm512_unpacklo_epi32(a, b), _mm512_unpackhi_epi32(a, b));
  const __m512i cd = _mm512_add_epi32(_mm512_unpacklo_epi32(c, d), _mm512_unpackhi_epi32(c, d));
  const __m512i abcd = _mm512_add_epi32(_mm512_unpacklo_epi64(ab, cd), _mm512_unpackhi_epi64(ab, cd));
  const __m256i half = _mm256_add_epi32(_mm512_castsi512_si256(abcd), _mm512_extracti64x4_epi64(abcd, 1));
  return _mm_add_epi32(_mm256_castsi256_si128(half), _mm256_extracti128_si256(half, 1));
}

// Both ISAs' epilogue: requantize, clamp, add the residual (int8 or int16),
// store int8 or int16.
struct Avx512Epilogue {
  static void Epilogue(const ConvJob& j, const ChannelBlock& blk, const int32_t* acc, int32_t cb,
                       const int8_t* residual, const int16_t* residual16, int8_t* out, int16_t* out16) {
    for (int32_t c = 0; c < cb; c += 16) {
      const __mmask16 m = cb - c >= 16 ? __mmask16{0xFFFF} : static_cast<__mmask16>((1u << (cb - c)) - 1);
      __m512i x = _mm512_add_epi32(_mm512_load_si512(acc + c), _mm512_load_si512(blk.bias_corr + c));
      x = MultiplyByQuantizedMultiplier16(x, _mm512_load_si512(blk.multiplier + c), _mm512_load_si512(blk.left_shift + c),
                                          _mm512_load_si512(blk.right_shift + c));
      x = ClampAddZeroPoint16(x, j.output_zero_point, j.min, j.max);
      if (residual != nullptr)
        x = ResidualAdd16(x, _mm512_cvtepi8_epi32(_mm_maskz_loadu_epi8(m, residual + c)), j.residual);
      else if (residual16 != nullptr)
        x = ResidualAdd16(x, _mm512_cvtepi16_epi32(_mm256_maskz_loadu_epi16(m, residual16 + c)), j.residual);
      if (out16 != nullptr)  // min/max are within int16: the narrowing keeps every value
        _mm256_mask_storeu_epi16(out16 + c, m, _mm512_cvtepi32_epi16(x));
      else
        _mm_mask_storeu_epi8(out + c, m, _mm512_cvtepi32_epi8(x));
    }
  }
};

struct Avx512Vnni : Avx512Epilogue {
  using Elem = uint8_t;
  static constexpr int32_t kDepthAlign = 64;
  static uint8_t Encode(int8_t x, int32_t /*zp*/) { return static_cast<uint8_t>(x ^ 0x80); }
  static int32_t CorrectionFactor(int32_t zp) { return 128 + zp; }

  // out[r][c] = sum_k a[r][k] * w[c][k]; a rows are padded to 64 with zeros.
  static void Tile4x4(const uint8_t* const a[4], const int8_t* const w[4], int32_t depth, int32_t out[4][4]) {
    __m512i acc[4][4];
    for (auto& row : acc)
      for (auto& v : row) v = _mm512_setzero_si512();
    const auto step = [&](int32_t k, __mmask64 m) {
      __m512i wv[4], av[4];
      for (int c = 0; c < 4; ++c) wv[c] = _mm512_maskz_loadu_epi8(m, w[c] + k);
      for (int r = 0; r < 4; ++r) av[r] = _mm512_loadu_si512(a[r] + k);
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) acc[r][c] = Dpbusd(acc[r][c], av[r], wv[c]);
    };
    int32_t k = 0;
    for (; k + 64 <= depth; k += 64) step(k, ~__mmask64{0});
    if (k < depth) step(k, (__mmask64{1} << (depth - k)) - 1);
    for (int r = 0; r < 4; ++r)
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out[r]), Reduce4(acc[r][0], acc[r][1], acc[r][2], acc[r][3]));
  }
};

// 16x8: rows of int16 activations, weights widened to int16 per load.
struct Avx512VnniInt16 : Avx512Epilogue {
  using Elem = int16_t;
  static constexpr int32_t kDepthAlign = 32;
  static int16_t Encode(int16_t x, int32_t /*zp*/) { return x; }
  static int32_t CorrectionFactor(int32_t /*zp*/) { return 0; }

  // out[r][c] = sum_k a[r][k] * w[c][k]; a rows are padded to 32 with zeros.
  static void Tile4x4(const int16_t* const a[4], const int8_t* const w[4], int32_t depth, int32_t out[4][4]) {
    __m512i acc[4][4];
    for (auto& row : acc)
      for (auto& v : row) v = _mm512_setzero_si512();
    const auto step = [&](int32_t k, __mmask32 m) {
      __m512i wv[4], av[4];
      for (int c = 0; c < 4; ++c) wv[c] = _mm512_cvtepi8_epi16(_mm256_maskz_loadu_epi8(m, w[c] + k));
      for (int r = 0; r < 4; ++r) av[r] = _mm512_loadu_si512(a[r] + k);
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) acc[r][c] = Dpwssd(acc[r][c], av[r], wv[c]);
    };
    int32_t k = 0;
    for (; k + 32 <= depth; k += 32) step(k, ~__mmask32{0});
    if (k < depth) step(k, (__mmask32{1} << (depth - k)) - 1);
    for (int r = 0; r < 4; ++r)
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out[r]), Reduce4(acc[r][0], acc[r][1], acc[r][2], acc[r][3]));
  }
};

}  // namespace

void Conv2dAvx512Vnni(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end) {
  RunConv<Avx512Vnni>(job, pixel_begin, pixel_end);
}

void Conv2dInt16Avx512Vnni(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end) {
  RunConv<Avx512VnniInt16, int16_t>(job, pixel_begin, pixel_end);
}

}  // namespace sqhoi::simd
