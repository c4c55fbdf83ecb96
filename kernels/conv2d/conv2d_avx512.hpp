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

// A ResidualAdd's per-op constants, split once per kernel call instead of
// per vector: each (multiplier, shift) as left / right shift and right-shift
// mask, the clamp bounds less the output zero point. All multipliers passed
// CheckRequantizer (CheckAddQuant), so they are >= 0.
struct AddConstants {
  int32_t zp1, zp2, left_shift;
  int32_t mult1, left1, right1, mask1;
  int32_t mult2, left2, right2, mask2;
  int32_t mult_out, left_out, right_out, mask_out;
  int32_t zp_out, lo, hi;  // lo, hi: the final clamp less zp_out
  bool any_left;           // some left shift > 0 (else the saturating left shifts are skipped: shift by 0)
};

inline AddConstants MakeAddConstants(const ResidualAdd& ra) {
  AddConstants k;
  const auto split = [](int32_t shift, int32_t& left, int32_t& right, int32_t& mask) {
    left = shift > 0 ? shift : 0;
    right = shift > 0 ? 0 : -shift;
    mask = static_cast<int32_t>((uint32_t{1} << right) - 1u);  // RightShiftMask
  };
  k.zp1 = ra.input1_zero_point, k.zp2 = ra.input2_zero_point, k.left_shift = ra.left_shift;
  k.mult1 = ra.input1_multiplier, k.mult2 = ra.input2_multiplier, k.mult_out = ra.output_multiplier;
  split(ra.input1_shift, k.left1, k.right1, k.mask1);
  split(ra.input2_shift, k.left2, k.right2, k.mask2);
  split(ra.output_shift, k.left_out, k.right_out, k.mask_out);
  k.zp_out = ra.output_zero_point, k.lo = ra.min - ra.output_zero_point, k.hi = ra.max - ra.output_zero_point;
  k.any_left = k.left1 > 0 || k.left2 > 0 || k.left_out > 0;
  return k;
}

// Always inlined into the epilogues' loops (out of line, the constants and
// vectors go through memory on every call).
template <bool kLeftShift>
inline __attribute__((always_inline)) __m512i AddElementT(__m512i x, __m512i r, const AddConstants& k) {
  const __m512i ls = Broadcast(k.left_shift);
  const __m512i a = _mm512_sllv_epi32(_mm512_sub_epi32(x, Broadcast(k.zp1)), ls);
  const __m512i b = _mm512_sllv_epi32(_mm512_sub_epi32(r, Broadcast(k.zp2)), ls);
  const __m512i sum = _mm512_add_epi32(
      MultiplyByQuantizedMultiplierNonNegative<kLeftShift>(a, Broadcast(k.mult1), Broadcast(k.left1),
                                                           Broadcast(k.right1), Broadcast(k.mask1)),
      MultiplyByQuantizedMultiplierNonNegative<kLeftShift>(b, Broadcast(k.mult2), Broadcast(k.left2),
                                                           Broadcast(k.right2), Broadcast(k.mask2)));
  __m512i y = MultiplyByQuantizedMultiplierNonNegative<kLeftShift>(sum, Broadcast(k.mult_out), Broadcast(k.left_out),
                                                                   Broadcast(k.right_out), Broadcast(k.mask_out));
  y = _mm512_min_epi32(_mm512_max_epi32(y, Broadcast(k.lo)), Broadcast(k.hi));
  return _mm512_add_epi32(y, Broadcast(k.zp_out));
}

// ref::AddElement on 16 lanes: TFLite ADD of x (input1) and r (input2), clamped.
inline __attribute__((always_inline)) __m512i AddElement(__m512i x, __m512i r, const AddConstants& k) {
  return k.any_left ? AddElementT<true>(x, r, k) : AddElementT<false>(x, r, k);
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
    AddConstants add{};  // split once per call, and only for a residual (no cost for the others)
    if (residual != nullptr || residual16 != nullptr) add = MakeAddConstants(j.residual);
    for (int32_t c = 0; c < cb; c += 16) {
      const __mmask16 m = cb - c >= 16 ? __mmask16{0xFFFF} : static_cast<__mmask16>((1u << (cb - c)) - 1);
      __m512i x = _mm512_add_epi32(_mm512_load_si512(acc + c), _mm512_load_si512(blk.bias_corr + c));
      const __m512i right = _mm512_load_si512(blk.right_shift + c);
      x = MultiplyByQuantizedMultiplierNonNegative(x, _mm512_load_si512(blk.multiplier + c),
                                                   _mm512_load_si512(blk.left_shift + c), right, RightShiftMask(right));
      x = ClampAddZeroPoint(x, j.output_zero_point, j.min, j.max);
      if (residual != nullptr)
        x = AddElement(x, _mm512_cvtepi8_epi32(_mm_maskz_loadu_epi8(m, residual + c)), add);
      else if (residual16 != nullptr)
        x = AddElement(x, _mm512_cvtepi16_epi32(_mm256_maskz_loadu_epi16(m, residual16 + c)), add);
      if (out16 != nullptr)  // min/max are within int16: the narrowing keeps every value
        _mm256_mask_storeu_epi16(out16 + c, m, _mm512_cvtepi32_epi16(x));
      else
        _mm_mask_storeu_epi8(out + c, m, _mm512_cvtepi32_epi8(x));
    }
  }
};

}  // namespace
}  // namespace sqhoi::simd
