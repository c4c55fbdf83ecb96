#include "kernels/elementwise/elementwise_ref.hpp"

#include <limits>

namespace sqhoi::ref {
namespace {

// Upper bound of |r.Apply(x)| for |x| <= bound when r.shift <= 0 (real < 1).
constexpr int64_t ScaledBound(int64_t bound, const Requantizer& r) {
  return ((bound * r.multiplier) >> 31) + 1;
}

template <typename T>
int64_t Clamp64(int64_t v) {
  return v < std::numeric_limits<T>::min() ? std::numeric_limits<T>::min()
                                           : (v > std::numeric_limits<T>::max() ? std::numeric_limits<T>::max() : v);
}

}  // namespace

template <typename T1, typename T2, typename TOut>
Status CheckAddMixedQuant(const AddQuant& q, const char* message) {
  SQHOI_RETURN_IF_ERROR(CheckZeroPoint<T1>(q.input1_zero_point, message));
  SQHOI_RETURN_IF_ERROR(CheckZeroPoint<T2>(q.input2_zero_point, message));
  SQHOI_RETURN_IF_ERROR(CheckZeroPoint<TOut>(q.output_zero_point, message));
  SQHOI_RETURN_IF_ERROR(CheckRequantizer(q.input1, message));
  SQHOI_RETURN_IF_ERROR(CheckRequantizer(q.input2, message));
  SQHOI_RETURN_IF_ERROR(CheckRequantizer(q.output, message));
  if (q.left_shift < 0 || q.left_shift > 30)
    return Status::Error(StatusCode::kInvalidArgument, message, 20, q.left_shift);
  if (q.input1.shift > 0 || q.input2.shift > 0)
    return Status::Error(StatusCode::kInvalidArgument, message, 0,
                         q.input1.shift > 0 ? q.input1.shift : q.input2.shift);
  const int64_t b1 = MaxAbsOffset<T1>(q.input1_zero_point) << q.left_shift;
  const int64_t b2 = MaxAbsOffset<T2>(q.input2_zero_point) << q.left_shift;
  if (b1 > kAccumulatorMax || b2 > kAccumulatorMax)
    return Status::Error(StatusCode::kUnsupported, message, kAccumulatorMax, b1 > b2 ? b1 : b2);
  const int64_t sum = ScaledBound(b1, q.input1) + ScaledBound(b2, q.input2);
  if (sum > kAccumulatorMax) return Status::Error(StatusCode::kUnsupported, message, kAccumulatorMax, sum);
  return Status::Ok();
}

template <typename T>
Status CheckAddQuant(const AddQuant& q, const char* message) {
  return CheckAddMixedQuant<T, T, T>(q, message);
}

template <typename T1, typename T2, typename TOut>
Status ValidateAddMixed(const AddQuant& quant, ActivationRange activation, const TensorView<const T1>& input1,
                        const TensorView<const T2>& input2, const TensorView<TOut>& output) {
  SQHOI_RETURN_IF_ERROR((CheckAddMixedQuant<T1, T2, TOut>(
      quant, "add: quantization (zero point, requantizer, left shift or sum bound) invalid")));
  SQHOI_RETURN_IF_ERROR(CheckActivation<TOut>(activation, "add: activation range outside the output type"));
  if (!(input1.shape == output.shape))
    return Status::Error(StatusCode::kInvalidArgument, "add: input1 shape differs from output", output.size(), input1.size());
  if (!(input2.shape == output.shape))
    return Status::Error(StatusCode::kInvalidArgument, "add: input2 shape differs from output", output.size(), input2.size());
  if (input1.data == nullptr || input2.data == nullptr || output.data == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "add: null data pointer");
  return Status::Ok();
}

template <typename T>
Status ValidateAdd(const AddQuant& quant, ActivationRange activation, TensorView<const T> input1,
                   TensorView<const T> input2, TensorView<T> output) {
  return ValidateAddMixed<T, T, T>(quant, activation, input1, input2, output);
}

template <typename T1, typename T2, typename TOut>
Status AddMixed(const AddQuant& quant, ActivationRange activation, TensorView<const T1> input1,
                TensorView<const T2> input2, TensorView<TOut> output) {
  SQHOI_RETURN_IF_ERROR((ValidateAddMixed<T1, T2, TOut>(quant, activation, input1, input2, output)));
  const int64_t n = output.size();
  for (int64_t i = 0; i < n; ++i)
    output.data[i] = static_cast<TOut>(AddElement(quant, activation, input1.data[i], input2.data[i]));
  return Status::Ok();
}

template <typename T>
Status Add(const AddQuant& quant, ActivationRange activation, TensorView<const T> input1,
           TensorView<const T> input2, TensorView<T> output) {
  SQHOI_RETURN_IF_ERROR(ValidateAdd<T>(quant, activation, input1, input2, output));
  const int64_t n = output.size();
  for (int64_t i = 0; i < n; ++i)
    output.data[i] = static_cast<T>(AddElement(quant, activation, input1.data[i], input2.data[i]));
  return Status::Ok();
}

template <typename TIn, typename TOut>
Status ValidateRequantize(const RequantizeQuant& quant, TensorView<const TIn> input, TensorView<TOut> output) {
  SQHOI_RETURN_IF_ERROR(CheckZeroPoint<TIn>(quant.input_zero_point, "requantize: input zero point outside the input type"));
  SQHOI_RETURN_IF_ERROR(CheckZeroPoint<TOut>(quant.output_zero_point, "requantize: output zero point outside the output type"));
  SQHOI_RETURN_IF_ERROR(CheckRequantizer(quant.scale, "requantize: scale requantizer out of range"));
  if (!(input.shape == output.shape))
    return Status::Error(StatusCode::kInvalidArgument, "requantize: input shape differs from output", output.size(), input.size());
  if (input.data == nullptr || output.data == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "requantize: null data pointer");
  return Status::Ok();
}

template <typename TIn, typename TOut>
Status Requantize(const RequantizeQuant& quant, TensorView<const TIn> input, TensorView<TOut> output) {
  SQHOI_RETURN_IF_ERROR((ValidateRequantize<TIn, TOut>(quant, input, output)));
  const int64_t n = output.size();
  for (int64_t i = 0; i < n; ++i) {
    const int32_t scaled = quant.scale.Apply(int32_t{input.data[i]} - quant.input_zero_point);
    output.data[i] = static_cast<TOut>(Clamp64<TOut>(int64_t{scaled} + quant.output_zero_point));
  }
  return Status::Ok();
}

namespace {

constexpr int32_t LutIndex(int8_t q) { return q; }
constexpr int32_t LutIndex(int16_t q) { return LutIndexOfInt16(q); }

template <typename TIn>
Status ValidateTableLookupOf(const int8_t* table, const TensorView<const TIn>& input, const TensorView<int8_t>& output) {
  if (table == nullptr) return Status::Error(StatusCode::kInvalidArgument, "table lookup: null table");
  if (!(input.shape == output.shape))
    return Status::Error(StatusCode::kInvalidArgument, "table lookup: input shape differs from output", output.size(), input.size());
  if (input.data == nullptr || output.data == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "table lookup: null data pointer");
  return Status::Ok();
}

template <typename TIn>
Status TableLookupOf(const int8_t* table, const TensorView<const TIn>& input, const TensorView<int8_t>& output) {
  SQHOI_RETURN_IF_ERROR(ValidateTableLookupOf(table, input, output));
  const int64_t n = output.size();
  for (int64_t i = 0; i < n; ++i) output.data[i] = table[LutIndex(input.data[i]) + 128];
  return Status::Ok();
}

}  // namespace

Status ValidateTableLookup(const int8_t* table, TensorView<const int8_t> input, TensorView<int8_t> output) {
  return ValidateTableLookupOf(table, input, output);
}

Status ValidateTableLookup(const int8_t* table, TensorView<const int16_t> input, TensorView<int8_t> output) {
  return ValidateTableLookupOf(table, input, output);
}

Status TableLookup(const int8_t* table, TensorView<const int8_t> input, TensorView<int8_t> output) {
  return TableLookupOf(table, input, output);
}

Status TableLookup(const int8_t* table, TensorView<const int16_t> input, TensorView<int8_t> output) {
  return TableLookupOf(table, input, output);
}

template Status CheckAddQuant<int8_t>(const AddQuant&, const char*);
template Status CheckAddQuant<int16_t>(const AddQuant&, const char*);
template Status ValidateAdd<int8_t>(const AddQuant&, ActivationRange, TensorView<const int8_t>,
                                    TensorView<const int8_t>, TensorView<int8_t>);
template Status ValidateAdd<int16_t>(const AddQuant&, ActivationRange, TensorView<const int16_t>,
                                     TensorView<const int16_t>, TensorView<int16_t>);
template Status Add<int8_t>(const AddQuant&, ActivationRange, TensorView<const int8_t>,
                            TensorView<const int8_t>, TensorView<int8_t>);
template Status Add<int16_t>(const AddQuant&, ActivationRange, TensorView<const int16_t>,
                             TensorView<const int16_t>, TensorView<int16_t>);
template Status CheckAddMixedQuant<int16_t, int8_t, int16_t>(const AddQuant&, const char*);
template Status CheckAddMixedQuant<int8_t, int8_t, int16_t>(const AddQuant&, const char*);
template Status ValidateAddMixed<int8_t, int8_t, int8_t>(const AddQuant&, ActivationRange,
                                                        const TensorView<const int8_t>&,
                                                        const TensorView<const int8_t>&, const TensorView<int8_t>&);
template Status ValidateAddMixed<int16_t, int16_t, int16_t>(const AddQuant&, ActivationRange,
                                                           const TensorView<const int16_t>&,
                                                           const TensorView<const int16_t>&, const TensorView<int16_t>&);
template Status ValidateAddMixed<int16_t, int8_t, int16_t>(const AddQuant&, ActivationRange,
                                                           const TensorView<const int16_t>&,
                                                           const TensorView<const int8_t>&, const TensorView<int16_t>&);
template Status ValidateAddMixed<int8_t, int8_t, int16_t>(const AddQuant&, ActivationRange,
                                                          const TensorView<const int8_t>&,
                                                          const TensorView<const int8_t>&, const TensorView<int16_t>&);
template Status AddMixed<int16_t, int8_t, int16_t>(const AddQuant&, ActivationRange, TensorView<const int16_t>,
                                                   TensorView<const int8_t>, TensorView<int16_t>);
template Status AddMixed<int8_t, int8_t, int16_t>(const AddQuant&, ActivationRange, TensorView<const int8_t>,
                                                  TensorView<const int8_t>, TensorView<int16_t>);
#define SQHOI_REQUANTIZE_INSTANTIATE(TIn, TOut)                                                          \
  template Status ValidateRequantize<TIn, TOut>(const RequantizeQuant&, TensorView<const TIn>, TensorView<TOut>);
SQHOI_REQUANTIZE_INSTANTIATE(int8_t, int16_t)
SQHOI_REQUANTIZE_INSTANTIATE(int16_t, int8_t)
SQHOI_REQUANTIZE_INSTANTIATE(int8_t, int8_t)
SQHOI_REQUANTIZE_INSTANTIATE(int16_t, int16_t)
#undef SQHOI_REQUANTIZE_INSTANTIATE
template Status Requantize<int8_t, int16_t>(const RequantizeQuant&, TensorView<const int8_t>, TensorView<int16_t>);
template Status Requantize<int16_t, int8_t>(const RequantizeQuant&, TensorView<const int16_t>, TensorView<int8_t>);
template Status Requantize<int8_t, int8_t>(const RequantizeQuant&, TensorView<const int8_t>, TensorView<int8_t>);
template Status Requantize<int16_t, int16_t>(const RequantizeQuant&, TensorView<const int16_t>, TensorView<int16_t>);

}  // namespace sqhoi::ref
