// AVX-512 softmax, bit-exact with ref::Softmax: the same three passes per
// row (max over visible keys; exp of each difference, summed in int64; exp
// times the row's reciprocal), 16 keys at a time. The fixed-point exp is
// ref::ExpOnNegativeValues lane-wise (SaturatingRoundingDoublingHighMul as
// floor((a*b + 2^30) / 2^31) from two vpmuldq, which equals gemmlowp's
// truncating form for both signs), and the int64 steps (difference times
// logit_scale, RoundingDivideByPOT64) run on 8 lanes with vpmullq / vpsravq.
// Exps are kept in the scratch (SoftmaxAvx512ScratchBytes) between passes.
#include <immintrin.h>

#include <cstdint>

#include "kernels/fixedpoint/fixedpoint_avx512.hpp"
#include "kernels/softmax/softmax_job.hpp"

namespace sqhoi::simd {
namespace {

inline __m512i Set32(int32_t v) { return Broadcast(v); }
inline __m512i Set64(int64_t v) { return Broadcast64(v); }

// ref ExpOnMinusQuarterToZero (a in [-1/4, 0), Q0.31).
inline __m512i ExpOnMinusQuarterToZero(__m512i a) {
  const __m512i exp_minus_eighth = Set32(1895147668), one_third = Set32(715827883);
  const __m512i x = _mm512_add_epi32(a, Set32(int32_t{1} << 28));
  const __m512i x2 = SaturatingRoundingDoublingHighMul(x, x), x3 = SaturatingRoundingDoublingHighMul(x2, x), x4 = SaturatingRoundingDoublingHighMul(x2, x2);
  const __m512i x4_over_4 = RoundingDivideByPOT<2>(x4);
  const __m512i poly = RoundingDivideByPOT<1>(_mm512_add_epi32(SaturatingRoundingDoublingHighMul(_mm512_add_epi32(x4_over_4, x3), one_third), x2));
  return _mm512_add_epi32(exp_minus_eighth, SaturatingRoundingDoublingHighMul(exp_minus_eighth, _mm512_add_epi32(x, poly)));
}

// ref ExpOnNegativeValues (a <= 0 in Q5.26, result Q0.31).
inline __m512i ExpOnNegativeValues(__m512i a) {
  constexpr int32_t kQuarter = int32_t{1} << 24;
  constexpr int32_t kExpMinusPow2Quarter[7] = {1672461947, 1302514674, 790015084, 290630308, 39332535, 720401, 242};
  const __m512i frac = _mm512_sub_epi32(_mm512_and_si512(a, Set32(kQuarter - 1)), Set32(kQuarter));
  __m512i result = ExpOnMinusQuarterToZero(_mm512_slli_epi32(frac, 5));
  const __m512i remainder = _mm512_sub_epi32(frac, a);
  for (int j = 0; j < 7; ++j) {
    const __mmask16 bit = _mm512_test_epi32_mask(remainder, Set32(kQuarter << j));
    result = _mm512_mask_mov_epi32(result, bit, SaturatingRoundingDoublingHighMul(result, Set32(kExpMinusPow2Quarter[j])));
  }
  return _mm512_mask_mov_epi32(result, _mm512_cmpeq_epi32_mask(a, _mm512_setzero_si512()), Set32(INT32_MAX));
}

// 8 lanes of ref ExpOfDiff: diff (int64) * multiplier, / 2^(31 - shift), exp; 0 below -32 logits.
inline __m256i ExpOfDiff8(__m512i diff, int32_t multiplier, int32_t shift) {
  const __m512i scaled = RoundingDivideByPOT64(_mm512_mullo_epi64(diff, Set64(multiplier)), 31 - shift);
  const __mmask8 tiny = _mm512_cmplt_epi64_mask(scaled, Set64(INT32_MIN));
  const __m256i a = _mm512_cvtepi64_epi32(_mm512_mask_mov_epi64(scaled, tiny, _mm512_setzero_si512()));
  const __m512i e = ExpOnNegativeValues(_mm512_castsi256_si512(a));
  return _mm256_mask_mov_epi32(_mm512_castsi512_si256(e), tiny, _mm256_setzero_si256());
}

inline __m512i LoadInput(const SoftmaxJob& j, int64_t index, __mmask16 m) {
  switch (j.input_type) {
    case ElementType::kInt8:
      return _mm512_cvtepi8_epi32(_mm_maskz_loadu_epi8(m, static_cast<const int8_t*>(j.input) + index));
    case ElementType::kInt16:
      return _mm512_cvtepi16_epi32(_mm256_maskz_loadu_epi16(m, static_cast<const int16_t*>(j.input) + index));
    default: break;  // kInt32
  }
  return _mm512_maskz_loadu_epi32(m, static_cast<const int32_t*>(j.input) + index);
}

void SoftmaxRow(const SoftmaxJob& j, int32_t query, int64_t row, int32_t* exps) {
  int32_t begin = 0, end = j.valid_keys < j.keys ? j.valid_keys : j.keys;
  if (j.window > 0) {  // ref VisibleRange
    const int64_t w_begin = int64_t{query} * j.window, w_end = w_begin + j.window;
    begin = static_cast<int32_t>(w_begin);
    if (w_end < end) end = static_cast<int32_t>(w_end);
  }
  const __m512i iota = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  const auto visible = [&](int32_t k0, __mmask16 in_row) {
    const __m512i k = _mm512_add_epi32(iota, Set32(k0));
    __mmask16 v = in_row & _mm512_cmpge_epi32_mask(k, Set32(begin)) & _mm512_cmplt_epi32_mask(k, Set32(end));
    if (j.key_present != nullptr) v &= _mm_cmpneq_epi8_mask(_mm_maskz_loadu_epi8(in_row, j.key_present + k0), _mm_setzero_si128());
    return v;
  };
  const auto row_mask = [&](int32_t k0) {
    return j.keys - k0 >= 16 ? __mmask16{0xFFFF} : static_cast<__mmask16>((1u << (j.keys - k0)) - 1);
  };
  // Pass 1: the max over visible keys.
  __m512i vmax = Set32(INT32_MIN);
  bool any = false;
  for (int32_t k0 = 0; k0 < j.keys; k0 += 16) {
    const __mmask16 m = row_mask(k0), v = visible(k0, m);
    any = any || v != 0;
    vmax = _mm512_mask_max_epi32(vmax, v, vmax, LoadInput(j, row + k0, m));
  }
  const bool u8 = j.output_type == ElementType::kUInt8;
  if (!any) {  // fully masked row: all zeros
    for (int32_t k0 = 0; k0 < j.keys; k0 += 16) {
      if (u8)
        _mm_mask_storeu_epi8(static_cast<uint8_t*>(j.output) + row + k0, row_mask(k0), _mm_setzero_si128());
      else
        _mm256_mask_storeu_epi16(static_cast<int16_t*>(j.output) + row + k0, row_mask(k0), _mm256_setzero_si256());
    }
    return;
  }
  const __m512i max64 = Set64(_mm512_reduce_max_epi32(vmax));
  // Pass 2: exps (0 where not visible) and their int64 sum.
  __m512i sum = _mm512_setzero_si512();
  for (int32_t k0 = 0; k0 < j.keys; k0 += 16) {
    const __mmask16 m = row_mask(k0), v = visible(k0, m);
    const __m512i x = LoadInput(j, row + k0, m);
    const __m256i lo = ExpOfDiff8(_mm512_sub_epi64(_mm512_cvtepi32_epi64(_mm512_castsi512_si256(x)), max64), j.multiplier, j.shift);
    const __m256i hi = ExpOfDiff8(_mm512_sub_epi64(_mm512_cvtepi32_epi64(_mm512_extracti64x4_epi64(x, 1)), max64), j.multiplier, j.shift);
    const __m512i e = _mm512_maskz_mov_epi32(v, _mm512_inserti64x4(_mm512_castsi256_si512(lo), hi, 1));
    _mm512_storeu_si512(exps + k0, e);
    sum = _mm512_add_epi64(sum, _mm512_cvtepi32_epi64(_mm512_castsi512_si256(e)));
    sum = _mm512_add_epi64(sum, _mm512_cvtepi32_epi64(_mm512_extracti64x4_epi64(e, 1)));
  }
  const int64_t total = _mm512_reduce_add_epi64(sum);
  const __m512i reciprocal = Set64((int64_t{1} << 62) / total);  // total >= 2^31 - 1
  // Pass 3: p = RoundingDivideByPOT64(exp * reciprocal, 62 - frac bits), clamped.
  const int exponent = 62 - (u8 ? 8 : 15);
  const __m512i out_max = Set64(u8 ? 255 : 32767);
  for (int32_t k0 = 0; k0 < j.keys; k0 += 16) {
    const __mmask16 m = row_mask(k0);
    const __m512i e = _mm512_loadu_si512(exps + k0);
    const auto prob = [&](__m256i e8) {
      const __m512i p = RoundingDivideByPOT64(_mm512_mullo_epi64(_mm512_cvtepi32_epi64(e8), reciprocal), exponent);
      return _mm512_cvtepi64_epi32(_mm512_min_epi64(p, out_max));
    };
    const __m512i p = _mm512_inserti64x4(_mm512_castsi256_si512(prob(_mm512_castsi512_si256(e))),
                                         prob(_mm512_extracti64x4_epi64(e, 1)), 1);  // 0 where exp is 0
    if (u8)
      _mm_mask_storeu_epi8(static_cast<uint8_t*>(j.output) + row + k0, m, _mm512_cvtepi32_epi8(p));
    else
      _mm256_mask_storeu_epi16(static_cast<int16_t*>(j.output) + row + k0, m, _mm512_cvtepi32_epi16(p));
  }
}

}  // namespace

void SoftmaxAvx512(const SoftmaxJob& j, uint8_t* scratch) {
  int32_t* exps = reinterpret_cast<int32_t*>(scratch);
  for (int32_t b = 0; b < j.batches; ++b)
    for (int32_t q = 0; q < j.queries; ++q)
      SoftmaxRow(j, q, (int64_t{b} * j.queries + q) * j.keys, exps);
}

void SoftmaxExpOfDiffAvx512(const int64_t* diff, int32_t count, int32_t multiplier, int32_t shift, int32_t* out) {
  for (int32_t i = 0; i < count; i += 8) {
    const __mmask8 m = count - i >= 8 ? __mmask8{0xFF} : static_cast<__mmask8>((1u << (count - i)) - 1);
    _mm256_mask_storeu_epi32(out + i, m, ExpOfDiff8(_mm512_maskz_loadu_epi64(m, diff + i), multiplier, shift));
  }
}

}  // namespace sqhoi::simd
