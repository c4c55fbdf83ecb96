// The plain-data description of one validated max pool (pool_ref.hpp) that
// pool.cpp hands to a SIMD variant. Only <cstdint>, as conv2d_job.hpp.
#pragma once

#include <cstdint>

namespace sqhoi::simd {

struct MaxPoolJob {
  const void* input = nullptr;  // NHWC, int8 or int16
  void* output = nullptr;
  bool int16 = false;
  int32_t batches = 1, in_h = 1, in_w = 1, channels = 1, out_h = 1, out_w = 1;
  int32_t filter_h = 1, filter_w = 1, stride_h = 1, stride_w = 1, pad_top = 0, pad_left = 0;
  int32_t min = -128, max = 127;
};

// pool_helium.cpp: bit-exact with ref::MaxPool2d on a validated job.
void MaxPool2dHelium(const MaxPoolJob& job);

}  // namespace sqhoi::simd
