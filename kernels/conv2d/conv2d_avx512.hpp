// AVX-512 pieces the VNNI convolutions (conv2d_s8/s16_avx512vnni*.cpp) and
// the int8 ADD share: the TFLite ADD of a conv result and a residual, the
// vpdpbusd / vpdpwssd wrappers, the 4-way horizontal sum and the unpacked
// variants' requantizing epilogue. Only for -mavx512{f,bw,vl,dq,vnni} units;
// all in an anonymous namespace (see fixedpoint_avx512.hpp).
#pragma once

#include <immintrin.h>

#include <cstdint>

#include "kernels/conv2d/conv2d_job.hpp"
#include "kernels/fixedpoint/fixedpoint_avx512.hpp"

namespace sqhoi::simd {
namespace {

// ref::AddElement on 16 lanes: TFLite ADD of x (input1) and r (input2), clamped.
inline __m512i AddElement(__m512i x, __m512i r, const ResidualAdd& ra) {
  const __m512i ls = Broadcast(ra.left_shift);
  const __m512i a = _mm512_sllv_epi32(_mm512_sub_epi32(x, Broadcast(ra.input1_zero_point)), ls);
  const __m512i b = _mm512_sllv_epi32(_mm512_sub_epi32(r, Broadcast(ra.input2_zero_point)), ls);
  const __m512i sum = _mm512_add_epi32(MultiplyByQuantizedMultiplier(a, ra.input1_multiplier, ra.input1_shift),
                                       MultiplyByQuantizedMultiplier(b, ra.input2_multiplier, ra.input2_shift));
  return ClampAddZeroPoint(MultiplyByQuantizedMultiplier(sum, ra.output_multiplier, ra.output_shift),
                           ra.output_zero_point, ra.min, ra.max);
}

// acc += u8 a x s8 w, 4-wide. Inline asm keeps GCC 12 from copying the
// accumulator around each intrinsic (measured: 2-3 extra moves per vpdpbusd).
inline __m512i Dpbusd(__m512i acc, __m512i a, __m512i w) {
  __asm__("vpdpbusd %2, %1, %0" : "+v"(acc) : "v"(a), "v"(w));
  return acc;
}

// acc += s16 a x s16 w, pairwise (16x8: int16 activations, widened weights).
inline __m512i Dpwssd(__m512i acc, __m512i a, __m512i w) {
  __asm__("vpdpwssd %2, %1, %0" : "+v"(acc) : "v"(a), "v"(w));
  return acc;
}

// [sum a, sum b, sum c, sum d] of four 16-lane accumulators.
inline __m128i Reduce4(__m512i a, __m512i b, __m512i c, __m512i d) {
  const __m512i ab = _mm512_add_epi32(_mm512_unpacklo_epi32(a, b), _mm512_unpackhi_epi32(a, b));
  const __m512i cd = _mm512_add_epi32(_mm512_unpacklo_epi32(c, d), _mm512_unpackhi_epi32(c, d));
  const __m512i abcd = _mm512_add_epi32(_mm512_unpacklo_epi64(ab, cd), _mm512_unpackhi_epi64(ab, cd));
  const __m256i half = _mm256_add_epi32(_mm512_castsi512_si256(abcd), _mm512_extracti64x4_epi64(abcd, 1));
  return _mm_add_epi32(_mm256_castsi256_si128(half), _mm256_extracti128_si256(half, 1));
}

// The unpacked variants' epilogue (RunConv's Isa::Epilogue): requantize,
// clamp, add the residual (int8 or int16), store int8 or int16.
struct Avx512Epilogue {
  template <class Block>
  static void Epilogue(const ConvJob& j, const Block& blk, const int32_t* acc, int32_t cb, const int8_t* residual,
                       const int16_t* residual16, int8_t* out, int16_t* out16) {
    for (int32_t c = 0; c < cb; c += 16) {
      const __mmask16 m = cb - c >= 16 ? __mmask16{0xFFFF} : static_cast<__mmask16>((1u << (cb - c)) - 1);
      __m512i x = _mm512_add_epi32(_mm512_load_si512(acc + c), _mm512_load_si512(blk.bias_corr + c));
      x = MultiplyByQuantizedMultiplier(x, _mm512_load_si512(blk.multiplier + c), _mm512_load_si512(blk.left_shift + c),
                                        _mm512_load_si512(blk.right_shift + c));
      x = ClampAddZeroPoint(x, j.output_zero_point, j.min, j.max);
      if (residual != nullptr)
        x = AddElement(x, _mm512_cvtepi8_epi32(_mm_maskz_loadu_epi8(m, residual + c)), j.residual);
      else if (residual16 != nullptr)
        x = AddElement(x, _mm512_cvtepi16_epi32(_mm256_maskz_loadu_epi16(m, residual16 + c)), j.residual);
      if (out16 != nullptr)  // min/max are within int16: the narrowing keeps every value
        _mm256_mask_storeu_epi16(out16 + c, m, _mm512_cvtepi32_epi16(x));
      else
        _mm_mask_storeu_epi8(out + c, m, _mm512_cvtepi32_epi8(x));
    }
  }
};

}  // namespace
}  // namespace sqhoi::simd
