// AVX-512 attention matmuls (A * B^T and A * B), bit-exact with ref::MatMul*.
// Operands are widened to int16 offsets (a - zp_a, b - zp_b; both fit: the
// dispatcher sends int16 A only with zp_a = 0) and multiplied with vpmaddwd
// (exact int32 pair sums: |offset_b| <= 255). Per head, B is converted once
// into the scratch (MatMulScratch, <= 64 KiB):
//   A * B^T: B rows [N][K_pad]; 4 outputs at a time share each A chunk, then
//            a 4-way horizontal sum;
//   A * B:   B as [K_pad/2][N_pad][2] pairs, so a broadcast pair of A meets
//            16 columns per vpmaddwd, no horizontal sums.
// Then TFLite requantization on 16 lanes, zero point, clamp, masked store.
#include <immintrin.h>

#include <cstring>

#include "kernels/conv2d/conv2d_avx512.hpp"  // Reduce4
#include "kernels/fixedpoint/fixedpoint_avx512.hpp"
#include "kernels/matmul/matmul_job.hpp"

namespace sqhoi::simd {
namespace {

constexpr int32_t RoundUpTo(int32_t x, int32_t a) { return (x + a - 1) / a * a; }

// Row `r` of head `h` of A as int16 offsets a - zp, zero-padded to `padded`.
void LoadARow(const MatMulJob& j, int32_t h, int32_t r, int32_t padded, int16_t* dst) {
  const int64_t base = int64_t{h} * j.a_head + int64_t{r} * j.a_row;
  const int32_t zp = j.a_zero_point;
  switch (j.a_type) {
    case ElementType::kInt8: {
      const int8_t* a = static_cast<const int8_t*>(j.a) + base;
      for (int32_t t = 0; t < j.k; ++t) dst[t] = static_cast<int16_t>(a[t] - zp);
      break;
    }
    case ElementType::kUInt8: {
      const uint8_t* a = static_cast<const uint8_t*>(j.a) + base;
      for (int32_t t = 0; t < j.k; ++t) dst[t] = static_cast<int16_t>(a[t] - zp);
      break;
    }
    case ElementType::kInt16: {
      const int16_t* a = static_cast<const int16_t*>(j.a) + base;
      for (int32_t t = 0; t < j.k; ++t) dst[t] = static_cast<int16_t>(a[t] - zp);
      break;
    }
    case ElementType::kInt32: break;  // not an A type (MatMulABt / MatMulAB take int8, uint8, int16)
  }
  for (int32_t t = j.k; t < padded; ++t) dst[t] = 0;
}

// Requantizes n int32 sums of row r of head h and stores them.
void StoreRow(const MatMulJob& j, int32_t h, int32_t r, const int32_t* acc) {
  const __m512i mult = Broadcast(j.multiplier);
  const int32_t right_shift = j.shift > 0 ? 0 : -j.shift;
  const __m512i left = Broadcast(j.shift > 0 ? j.shift : 0), right = Broadcast(right_shift);
  const __m512i mask = Broadcast(static_cast<int32_t>((uint32_t{1} << right_shift) - 1u));  // RightShiftMask
  const int64_t base = int64_t{h} * j.c_head + int64_t{r} * j.c_row;
  for (int32_t c = 0; c < j.n; c += 16) {
    const __mmask16 m = j.n - c >= 16 ? __mmask16{0xFFFF} : static_cast<__mmask16>((1u << (j.n - c)) - 1);
    // CheckRequantizer (ValidateMatMul): multiplier >= 0.
    __m512i x = MultiplyByQuantizedMultiplierNonNegative<true>(_mm512_maskz_loadu_epi32(m, acc + c), mult, left, right,
                                                               mask);
    x = ClampAddZeroPoint(x, j.c_zero_point, j.min, j.max);
    if (j.c_type == ElementType::kInt16)
      _mm256_mask_storeu_epi16(static_cast<int16_t*>(j.c) + base + c, m, _mm512_cvtepi32_epi16(x));
    else
      _mm_mask_storeu_epi8(static_cast<int8_t*>(j.c) + base + c, m, _mm512_cvtepi32_epi8(x));
  }
}

void MatMulABtHead(const MatMulJob& j, int32_t h, int16_t* b16, int16_t* a16, int32_t* acc) {
  const int32_t kp = RoundUpTo(j.k, 32);
  for (int32_t col = 0; col < j.n; ++col) {  // B rows as int16 offsets
    const int8_t* b = j.b + int64_t{h} * j.b_head + int64_t{col} * j.b_row;
    int16_t* d = b16 + int64_t{col} * kp;
    for (int32_t t = 0; t < j.k; ++t) d[t] = static_cast<int16_t>(b[t] - j.b_zero_point);
    for (int32_t t = j.k; t < kp; ++t) d[t] = 0;
  }
  for (int32_t r = 0; r < j.m; ++r) {
    LoadARow(j, h, r, kp, a16);
    for (int32_t c0 = 0; c0 < j.n; c0 += 4) {
      const int16_t* bc[4];
      for (int i = 0; i < 4; ++i) bc[i] = b16 + int64_t{c0 + i < j.n ? c0 + i : j.n - 1} * kp;
      __m512i s[4] = {_mm512_setzero_si512(), _mm512_setzero_si512(), _mm512_setzero_si512(), _mm512_setzero_si512()};
      for (int32_t t = 0; t < kp; t += 32) {
        const __m512i av = _mm512_loadu_si512(a16 + t);
        for (int i = 0; i < 4; ++i) s[i] = _mm512_add_epi32(s[i], _mm512_madd_epi16(av, _mm512_loadu_si512(bc[i] + t)));
      }
      alignas(16) int32_t four[4];
      _mm_store_si128(reinterpret_cast<__m128i*>(four), Reduce4(s[0], s[1], s[2], s[3]));
      for (int i = 0; i < 4 && c0 + i < j.n; ++i) acc[c0 + i] = four[i];
    }
    StoreRow(j, h, r, acc);
  }
}

void MatMulABHead(const MatMulJob& j, int32_t h, int16_t* b16, int16_t* a16, int32_t* acc) {
  const int32_t kp = RoundUpTo(j.k, 2), np = RoundUpTo(j.n, 16);
  // b16[(t / 2) * np * 2 + col * 2 + t % 2] = B[t][col] - zp_b (zero-padded).
  for (int32_t t = 0; t < kp; ++t) {
    int16_t* d = b16 + int64_t{t / 2} * np * 2 + t % 2;
    for (int32_t col = 0; col < np; ++col) d[2 * col] = 0;
    if (t >= j.k) continue;
    const int8_t* b = j.b + int64_t{h} * j.b_head + int64_t{t} * j.b_row;
    for (int32_t col = 0; col < j.n; ++col) d[2 * col] = static_cast<int16_t>(b[col] - j.b_zero_point);
  }
  for (int32_t r = 0; r < j.m; ++r) {
    LoadARow(j, h, r, kp, a16);
    for (int32_t c0 = 0; c0 < np; c0 += 64) {  // up to 4 accumulators of 16 columns
      const int blocks = (np - c0) / 16 < 4 ? (np - c0) / 16 : 4;
      __m512i s[4] = {_mm512_setzero_si512(), _mm512_setzero_si512(), _mm512_setzero_si512(), _mm512_setzero_si512()};
      for (int32_t t = 0; t < kp; t += 2) {
        int32_t pair;
        std::memcpy(&pair, a16 + t, sizeof(pair));
        const __m512i av = Broadcast(pair);
        const int16_t* brow = b16 + int64_t{t / 2} * np * 2 + int64_t{c0} * 2;
        for (int i = 0; i < blocks; ++i)
          s[i] = _mm512_add_epi32(s[i], _mm512_madd_epi16(av, _mm512_loadu_si512(brow + 32 * i)));
      }
      for (int i = 0; i < blocks; ++i) _mm512_storeu_si512(acc + c0 + 16 * i, s[i]);
    }
    StoreRow(j, h, r, acc);
  }
}

}  // namespace

void MatMulAvx512(const MatMulJob& j, uint8_t* scratch) {
  const MatMulScratchLayout layout = MatMulScratch(j.b_transposed, j.n, j.k);
  int16_t* b16 = reinterpret_cast<int16_t*>(scratch + layout.b16);
  int16_t* a16 = reinterpret_cast<int16_t*>(scratch + layout.a16);
  int32_t* acc = reinterpret_cast<int32_t*>(scratch + layout.acc);
  for (int32_t h = 0; h < j.heads; ++h) {
    if (j.b_transposed)
      MatMulABtHead(j, h, b16, a16, acc);
    else
      MatMulABHead(j, h, b16, a16, acc);
  }
}

}  // namespace sqhoi::simd
