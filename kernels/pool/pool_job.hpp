// The plain data of one validated max pool or global average pool
// (pool_ref.hpp) that pool.cpp hands to a SIMD variant. Only plain headers,
// as conv2d_job.hpp.
#pragma once

#include <cstdint>

namespace sqhoi::simd {

struct MaxPoolJob {
  const void* input = nullptr;  // NHWC
  bool int16 = false;           // else int8 (input and output)
  void* output = nullptr;
  int32_t batches = 1, in_h = 1, in_w = 1, channels = 1, out_h = 1, out_w = 1;
  int32_t filter_h = 1, filter_w = 1, stride_h = 1, stride_w = 1, pad_top = 0, pad_left = 0;
  int32_t min = -128, max = 127;
};

struct MeanJob {
  const void* input = nullptr;  // [N][H*W][C]
  bool input_int16 = false;     // else int8
  void* output = nullptr;       // [N][C]
  bool output_int16 = false;    // else int8
  int32_t batches = 1, count = 1, channels = 1;
  int32_t input_zero_point = 0, output_zero_point = 0, multiplier = 0, shift = 0;
};

// pool_s8_s16_neon.cpp: bit-exact with ref::MaxPool2d and ref::GlobalAveragePool.
void MaxPoolNeon(const MaxPoolJob& job);
void MeanNeon(const MeanJob& job);
// pool_helium.cpp: bit-exact with ref::MaxPool2d.
void MaxPool2dHelium(const MaxPoolJob& job);

}  // namespace sqhoi::simd
