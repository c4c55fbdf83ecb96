// Elementwise int8 / int16 kernels: TFLite ADD with two input requantizations
// (same-type, and mixed int8/int16 for the int16 residual streams), int8 <->
// int16 requantize, and the 256-entry int8 -> int8 table lookup.
// No scratch. Shapes of all operands must be equal (no broadcasting).
//
// Accumulator bounds (checked at call time, see docs/numerics.md):
//   Add:        |(q - zp) << left_shift| <= 255 * 2^20 < 2^28 (int8),
//               <= 2^15 * 2^15 = 2^30 (int16, zp 0, left_shift 15), and
//               per operand type for AddMixed (left_shift 15); input
//               requantizers must have shift <= 0 (real < 1), so each scaled
//               input keeps that bound and their sum is checked <= INT32_MAX.
//   Requantize: |q - zp| <= 65535, one MultiplyByQuantizedMultiplier
//               (saturating), the zero point is added in int64 before clamping.
#pragma once

#include <cstdint>

#include "kernels/quant.hpp"
#include "kernels/params.hpp"
#include "kernels/status.hpp"
#include "kernels/tensor.hpp"

namespace sqhoi::ref {

// TFLite ADD quantization (integer_ops/add.h): with s = 2 * max(s1, s2),
//   input1 = QuantizeMultiplier(s1 / s), input2 = QuantizeMultiplier(s2 / s),
//   output = QuantizeMultiplier(s / (2^left_shift * s_out)),
// left_shift = 20 for int8 and 15 for int16 (int16 tensors are symmetric).
struct AddQuant {
  int32_t input1_zero_point = 0;
  int32_t input2_zero_point = 0;
  int32_t output_zero_point = 0;
  int32_t left_shift = 20;
  Requantizer input1;
  Requantizer input2;
  Requantizer output;
};

// Validates an AddQuant for operands of type T and proves its int32 sum bound.
template <typename T>
Status CheckAddQuant(const AddQuant& q, const char* where_message);

// One element of TFLite ADD; q must have passed CheckAddQuant<T>.
constexpr int32_t AddElement(const AddQuant& q, ActivationRange act, int32_t a, int32_t b) {
  const int32_t sa = q.input1.Apply((a - q.input1_zero_point) * (int32_t{1} << q.left_shift));
  const int32_t sb = q.input2.Apply((b - q.input2_zero_point) * (int32_t{1} << q.left_shift));
  const int64_t out = int64_t{q.output.Apply(sa + sb)} + q.output_zero_point;
  return static_cast<int32_t>(out < act.min ? act.min : (out > act.max ? act.max : out));
}

// Every check of Add without computing (shared with the SIMD variant).
template <typename T>
Status ValidateAdd(const AddQuant& quant, ActivationRange activation, TensorView<const T> input1,
                   TensorView<const T> input2, TensorView<T> output);

// out = clamp(ADD(in1, in2)); T is int8_t (left_shift 20) or int16_t (15).
template <typename T>
Status Add(const AddQuant& quant, ActivationRange activation, TensorView<const T> input1,
           TensorView<const T> input2, TensorView<T> output);

// ADD with operands of different types: the same element arithmetic
// (AddElement), zero points and the int32 sum bound checked per operand type.
// Instantiated for the int16 residual streams of the temporal modules:
// (int16, int8) -> int16 (stream + sublayer output) and (int8, int8) -> int16
// (a stream that starts from an int8 tensor); codegen uses left_shift 15.
template <typename T1, typename T2, typename TOut>
Status CheckAddMixedQuant(const AddQuant& q, const char* where_message);
template <typename T1, typename T2, typename TOut>
Status ValidateAddMixed(const AddQuant& quant, ActivationRange activation, const TensorView<const T1>& input1,
                        const TensorView<const T2>& input2, const TensorView<TOut>& output);
template <typename T1, typename T2, typename TOut>
Status AddMixed(const AddQuant& quant, ActivationRange activation, TensorView<const T1> input1,
                TensorView<const T2> input2, TensorView<TOut> output);

// out = clamp(MultiplyByQuantizedMultiplier(q - zp_in, s_in / s_out) + zp_out)
// to the range of TOut (TFLite REQUANTIZE / QUANTIZE int8 <-> int16).
struct RequantizeQuant {
  int32_t input_zero_point = 0;
  int32_t output_zero_point = 0;
  Requantizer scale;
};

// Every check of Requantize without computing (shared with the SIMD variant).
template <typename TIn, typename TOut>
Status ValidateRequantize(const RequantizeQuant& quant, TensorView<const TIn> input, TensorView<TOut> output);
template <typename TIn, typename TOut>
Status Requantize(const RequantizeQuant& quant, TensorView<const TIn> input, TensorView<TOut> output);

// out[i] = table[in[i] + 128]: any int8 -> int8 function, table built by codegen.
inline constexpr int kLutEntries = 256;
Status TableLookup(const int8_t* table, TensorView<const int8_t> input, TensorView<int8_t> output);
// Every check of TableLookup without computing (shared with the SIMD variant).
Status ValidateTableLookup(const int8_t* table, TensorView<const int8_t> input, TensorView<int8_t> output);
Status ValidateTableLookup(const int8_t* table, TensorView<const int16_t> input, TensorView<int8_t> output);

// int16 input (symmetric, scale s): the table is indexed by the input rounded
// to 1/256 of its resolution, i.e. by the int8 value at scale 256 s:
// k = clamp((q + 128) >> 8, -128, 127) (round half up), out = table[k + 128].
// The int16 value stays exact for other readers (the runtime's float decode).
Status TableLookup(const int8_t* table, TensorView<const int16_t> input, TensorView<int8_t> output);
constexpr int32_t LutIndexOfInt16(int32_t q) {
  const int32_t k = (q + 128) >> 8;  // arithmetic shift: floor((q + 128) / 256)
  return k > 127 ? 127 : k;
}

}  // namespace sqhoi::ref
