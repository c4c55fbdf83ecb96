// The plain-data description of one validated LayerNorm (layernorm_ref.hpp)
// that layernorm.cpp hands to a SIMD variant. Only <cstdint>,
// as conv2d_job.hpp; the scalar inverse square root comes in as a pointer to
// generic code (ref::InvSqrt), so the SIMD file never instantiates it.
#pragma once

#include <cstdint>

namespace sqhoi::simd {

struct LayerNormJob {
  const void* input = nullptr;
  bool input_int16 = false;  // else int8
  void* output = nullptr;
  bool output_int16 = false;  // else int8
  int32_t rows = 1, channels = 1;
  int64_t eps_term = 0;
  const int32_t* channel_scale = nullptr;  // [channels] {multiplier, shift} pairs (Requantizer layout)
  const int32_t* channel_bias = nullptr;   // [channels]
  void (*inv_sqrt)(int64_t v, int32_t* multiplier, int32_t* shift) = nullptr;
};

// Computes exactly ref::LayerNorm on a validated job.
void LayerNormAvx512(const LayerNormJob& job);
void LayerNormNeon(const LayerNormJob& job);    // layernorm_neon.cpp, the same contract
void LayerNormHelium(const LayerNormJob& job);  // layernorm_helium.cpp (Cortex-M55 MVE), the same contract

}  // namespace sqhoi::simd
