// AVX-512 VNNI int8 convolution (vpdpbusd), bit-exact with ref::Conv2d.
// vpdpbusd multiplies unsigned by signed bytes, so activations are encoded
// as x + 128 (x ^ 0x80) and the constant (128 + zp_in) * sum(w) is taken out
// of the accumulator per channel. Compiled with -mavx512{f,bw,vl,dq,vnni};
// only reached after conv2d.cpp has checked the CPU (kernels/variant.cpp).
#include <immintrin.h>

#include "kernels/conv2d/conv2d_avx512.hpp"
#include "kernels/conv2d/conv2d_driver.hpp"

namespace sqhoi::simd {
namespace {

struct Avx512Vnni : Avx512Epilogue {
  using Elem = uint8_t;
  static constexpr ConvRowFormat kRows = kAvx512VnniS8Rows;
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

}  // namespace

void Conv2dS8Avx512Vnni(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch) {
  RunConv<Avx512Vnni>(job, pixel_begin, pixel_end, scratch);
}

}  // namespace sqhoi::simd
