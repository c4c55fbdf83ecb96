// The plain-data description of one validated softmax (softmax_ref.hpp) that
// softmax.cpp hands to a SIMD variant. Only <cstdint> (and the element type), as conv2d_job.hpp.
#pragma once

#include <cstdint>

#include "kernels/element_type.hpp"

namespace sqhoi::simd {

// Rows up to this many keys keep their exps in scratch (16 KiB); longer
// rows run the scalar reference.
inline constexpr int32_t kSoftmaxMaxBufferedKeys = 4096;

// SoftmaxAvx512's (and SoftmaxNeon's) scratch: one row's int32 exps and 16
// past the row (whole vector stores), rounded to 64 bytes.
constexpr int64_t SoftmaxAvx512ScratchBytes(int32_t keys) { return (int64_t{keys} + 16 + 15) / 16 * 64; }

struct SoftmaxJob {
  const void* input = nullptr;
  ElementType input_type = ElementType::kInt8;  // int8, int16 or int32
  void* output = nullptr;
  ElementType output_type = ElementType::kInt16;  // int16 or uint8
  int32_t batches = 1, queries = 1, keys = 1;
  int32_t multiplier = 0, shift = 0;      // logit_scale
  const uint8_t* key_present = nullptr;  // mask (ref::SoftmaxMask)
  int32_t valid_keys = 0, window = 0;
};

// Computes exactly ref::Softmax on a validated job with keys <= kSoftmaxMaxBufferedKeys.
void SoftmaxAvx512(const SoftmaxJob& job, uint8_t* scratch);

// Test hook: out[i] = exp of diff[i] <= 0 (|diff| <= 2^32) as ref's softmax
// computes it: ExpOnNegativeValues(RoundingDivideByPOT64(diff * multiplier,
// 31 - shift)), 0 below -32 logits. Lets tests hit rounding ties directly.
void SoftmaxExpOfDiffAvx512(const int64_t* diff, int32_t count, int32_t multiplier, int32_t shift, int32_t* out);

// The same two on AArch64 NEON (softmax_s32_neon.cpp), in the same scratch.
void SoftmaxNeon(const SoftmaxJob& job, uint8_t* scratch);
void SoftmaxExpOfDiffNeon(const int64_t* diff, int32_t count, int32_t multiplier, int32_t shift, int32_t* out);

// Cortex-M55 Helium (softmax_helium.cpp): the same contract for int8 / int16
// inputs, any keys, no scratch; its exp hook for diffs in [INT32_MIN, 0]
// (the only ones int8 / int16 rows have).
void SoftmaxHelium(const SoftmaxJob& job);
void SoftmaxExpOfDiffHelium(const int64_t* diff, int32_t count, int32_t multiplier, int32_t shift, int32_t* out);

}  // namespace sqhoi::simd
