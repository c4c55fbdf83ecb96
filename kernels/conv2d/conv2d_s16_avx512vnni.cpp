// AVX-512 VNNI int16-input (16x8) convolution (vpdpwssd), bit-exact with
// ref::Conv2d: int16 activations times sign-extended int8 weights, two per
// int32 lane, no encoding (zero point 0). Compiled with
// -mavx512{f,bw,vl,dq,vnni}; reached only after the CPU check.
#include <immintrin.h>

#include "kernels/conv2d/conv2d_avx512.hpp"
#include "kernels/conv2d/conv2d_driver.hpp"

namespace sqhoi::simd {
namespace {

// 16x8: rows of int16 activations, weights widened to int16 per load.
struct Avx512VnniInt16 : Avx512Epilogue {
  using Elem = int16_t;
  static constexpr ConvRowFormat kRows = kAvx512VnniS16Rows;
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

void Conv2dS16Avx512Vnni(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch) {
  RunConv<Avx512VnniInt16, int16_t>(job, pixel_begin, pixel_end, scratch);
}

}  // namespace sqhoi::simd
