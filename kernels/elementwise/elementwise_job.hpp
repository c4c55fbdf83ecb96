// The plain data of one validated requantize or table lookup
// (elementwise_ref.hpp) that elementwise.cpp hands to a SIMD variant. Only
// plain headers, as conv2d_job.hpp.
#pragma once

#include <cstdint>

#include "kernels/element_type.hpp"

namespace sqhoi::simd {

struct RequantizeJob {
  const void* input = nullptr;
  ElementType input_type = ElementType::kInt8;  // kInt8 or kInt16, as output_type
  void* output = nullptr;  // may equal input when the types match
  ElementType output_type = ElementType::kInt8;
  int64_t count = 0;
  int32_t input_zero_point = 0, output_zero_point = 0;
  int32_t multiplier = 0, shift = 0;
  int32_t min = -128, max = 127;  // the output type's range
};

struct TableLookupJob {
  const int8_t* table = nullptr;  // 256 entries, index q + 128
  const void* input = nullptr;
  bool input_int16 = false;  // else int8; int16 indexes by ref::LutIndexOfInt16
  int8_t* output = nullptr;  // may equal an int8 input
  int64_t count = 0;
};

// elementwise_s8_s16_neon.cpp: bit-exact with ref::Requantize and ref::TableLookup.
void RequantizeNeon(const RequantizeJob& job);
void TableLookupNeon(const TableLookupJob& job);

}  // namespace sqhoi::simd
