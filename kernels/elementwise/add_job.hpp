// The plain-data description of one validated TFLite ADD that add.cpp
// hands to a SIMD variant. Only plain headers: see
// conv2d_job.hpp for why a SIMD translation unit must not share inline code.
#pragma once

#include <cstdint>

#include "kernels/conv2d/conv2d_job.hpp"
#include "kernels/element_type.hpp"

namespace sqhoi::simd {

struct AddJob {
  const int8_t* input1 = nullptr;
  ResidualAdd add;  // add.input is input2; quantization and the final clamp
  int8_t* output = nullptr;  // may equal input1 or input2 (element i is read before it is written)
  int64_t count = 0;
};

// add_s8_avx512.cpp (-mavx512f/bw/vl/dq), add_s8_helium.cpp (MVE): bit-exact with ref::Add<int8_t>.
void AddAvx512(const AddJob& job);
void AddHelium(const AddJob& job);

// An int16 residual stream's ADD: input1 int16 (or int8), input2 int8, int16 output.
struct AddMixedJob {
  const int16_t* input1_int16 = nullptr;  // exactly one of the two input1 pointers is set
  const int8_t* input1_int8 = nullptr;
  ResidualAdd add;  // add.input is input2 (int8); left shift 15, final clamp in int16
  int16_t* output = nullptr;  // may equal input1_int16 (element i is read before it is written)
  int64_t count = 0;
};

// Bit-exact with ref::AddMixed<int16_t or int8_t, int8_t, int16_t>.
void AddMixedAvx512(const AddMixedJob& job);
void AddMixedHelium(const AddMixedJob& job);

// Any ADD of the entry points (int8 + int8 -> int8, int16 + int16 -> int16,
// int16 or int8 + int8 -> int16) for add_s8_s16_neon.cpp.
struct AddAnyJob {
  const void* input1 = nullptr;
  ElementType input1_type = ElementType::kInt8;  // kInt8 or kInt16, as the others
  const void* input2 = nullptr;
  ElementType input2_type = ElementType::kInt8;
  ResidualAdd add;  // quantization and the final clamp (add.input is not read)
  void* output = nullptr;  // may equal an input of its type (element i is read before it is written)
  ElementType output_type = ElementType::kInt8;
  int64_t count = 0;
};

// Bit-exact with ref::Add<int8_t or int16_t> and ref::AddMixed.
void AddNeon(const AddAnyJob& job);

}  // namespace sqhoi::simd
