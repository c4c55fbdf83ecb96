// int8 TFLite ADD on 16 lanes: the conv epilogue's AddElement over two
// tensors (same integer steps as ref::AddElement, so bit-exact).
#include "kernels/elementwise/add_job.hpp"
#include "kernels/conv2d/conv2d_avx512.hpp"

namespace sqhoi::simd {

void AddAvx512(const AddJob& j) {
  const AddConstants k = MakeAddConstants(j.add);  // once, not per vector
  for (int64_t i = 0; i < j.count; i += 16) {
    const int64_t left = j.count - i;
    const __mmask16 m = left >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << left) - 1u);
    const __m512i a = _mm512_cvtepi8_epi32(_mm_maskz_loadu_epi8(m, j.input1 + i));
    const __m512i b = _mm512_cvtepi8_epi32(_mm_maskz_loadu_epi8(m, j.add.input + i));
    _mm_mask_storeu_epi8(j.output + i, m, _mm512_cvtepi32_epi8(AddElement(a, b, k)));  // already clamped
  }
}

void AddMixedAvx512(const AddMixedJob& j) {
  const AddConstants k = MakeAddConstants(j.add);
  for (int64_t i = 0; i < j.count; i += 16) {
    const int64_t left = j.count - i;
    const __mmask16 m = left >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << left) - 1u);
    const __m512i a = j.input1_int16 != nullptr ? _mm512_cvtepi16_epi32(_mm256_maskz_loadu_epi16(m, j.input1_int16 + i))
                                                : _mm512_cvtepi8_epi32(_mm_maskz_loadu_epi8(m, j.input1_int8 + i));
    const __m512i b = _mm512_cvtepi8_epi32(_mm_maskz_loadu_epi8(m, j.add.input + i));
    _mm256_mask_storeu_epi16(j.output + i, m, _mm512_cvtepi32_epi16(AddElement(a, b, k)));  // already clamped
  }
}

}  // namespace sqhoi::simd
