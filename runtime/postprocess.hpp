// Edge of the int8 path: dequantize the clip plan's outputs into a Result,
// argmax, superquadric decode and hand forward kinematics (float32).
#pragma once

#include "kernels/status.hpp"
#include "runtime/plan.hpp"
#include "runtime/runtime.hpp"

namespace sqhoi {

// Reads the output tensors of a clip plan that just ran with `valid` frames.
Status WriteResult(const Plan& plan, const uint8_t* arena, int32_t valid, Result* result);

// real = scale * (q - zero_point) for n values.
void Dequantize(const int8_t* q, int64_t n, const QuantParams& params, float* out);
void Dequantize(const int16_t* q, int64_t n, const QuantParams& params, float* out);

// Every element of an int8 or int16 plan tensor, dequantized (observers and
// parity tools read op outputs of either dtype through this); false for any
// other dtype.
bool DequantizeTensor(const Plan& plan, const uint8_t* arena, int16_t index, float* out);

// Index of the largest value, lowest index on ties; -1 for n < 1.
int32_t ArgMax(const float* values, int32_t n);

}  // namespace sqhoi
