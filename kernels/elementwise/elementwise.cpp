#include "kernels/elementwise/elementwise.hpp"

#include <cstdint>
#include <limits>

#include "kernels/elementwise/elementwise_job.hpp"

namespace sqhoi::kernels {

template <typename TIn, typename TOut>
Status Requantize(const KernelContext& /*context*/, const ref::RequantizeQuant& quant, TensorView<const TIn> input,
                  TensorView<TOut> output) {
#if defined(SQHOI_NEON_KERNELS)
  if (ActiveKernelVariant() == KernelVariant::kNeonDot) {
    SQHOI_RETURN_IF_ERROR((ref::ValidateRequantize<TIn, TOut>(quant, input, output)));
    simd::RequantizeJob j;
    j.input = input.data, j.input_type = simd::ElementTypeOf<TIn>();
    j.output = output.data, j.output_type = simd::ElementTypeOf<TOut>();
    j.count = output.size();
    j.input_zero_point = quant.input_zero_point, j.output_zero_point = quant.output_zero_point;
    j.multiplier = quant.scale.multiplier, j.shift = quant.scale.shift;
    j.min = std::numeric_limits<TOut>::min(), j.max = std::numeric_limits<TOut>::max();
    NoteRan(KernelVariant::kNeonDot);
    simd::RequantizeNeon(j);
    return Status::Ok();
  }
#endif
  NoteRan(KernelVariant::kScalar);
  return ref::Requantize<TIn, TOut>(quant, input, output);
}

template Status Requantize<int8_t, int8_t>(const KernelContext&, const ref::RequantizeQuant&, TensorView<const int8_t>,
                                           TensorView<int8_t>);
template Status Requantize<int8_t, int16_t>(const KernelContext&, const ref::RequantizeQuant&, TensorView<const int8_t>,
                                            TensorView<int16_t>);
template Status Requantize<int16_t, int8_t>(const KernelContext&, const ref::RequantizeQuant&, TensorView<const int16_t>,
                                            TensorView<int8_t>);
template Status Requantize<int16_t, int16_t>(const KernelContext&, const ref::RequantizeQuant&,
                                             TensorView<const int16_t>, TensorView<int16_t>);

namespace {

template <typename TIn>
Status TableLookupDispatch(const int8_t* table, TensorView<const TIn> input, TensorView<int8_t> output) {
#if defined(SQHOI_NEON_KERNELS)
  if (ActiveKernelVariant() == KernelVariant::kNeonDot) {
    SQHOI_RETURN_IF_ERROR(ref::ValidateTableLookup(table, input, output));
    simd::TableLookupJob j;
    j.table = table;
    j.input = input.data, j.input_int16 = sizeof(TIn) == 2;
    j.output = output.data;
    j.count = output.size();
    NoteRan(KernelVariant::kNeonDot);
    simd::TableLookupNeon(j);
    return Status::Ok();
  }
#endif
  NoteRan(KernelVariant::kScalar);
  return ref::TableLookup(table, input, output);
}

}  // namespace

Status TableLookup(const KernelContext& /*context*/, const int8_t* table, TensorView<const int8_t> input,
                   TensorView<int8_t> output) {
  return TableLookupDispatch(table, input, output);
}

Status TableLookup(const KernelContext& /*context*/, const int8_t* table, TensorView<const int16_t> input,
                   TensorView<int8_t> output) {
  return TableLookupDispatch(table, input, output);
}

template <typename TIn>
Status TableLookupPerChannel(const KernelContext& /*context*/, const int8_t* tables, int32_t channels,
                             TensorView<const TIn> input, TensorView<int8_t> output) {
  NoteRan(KernelVariant::kScalar);
  if (channels < 1) return Status::Error(StatusCode::kInvalidArgument, "table lookup per channel: channels < 1", 1, channels);
  SQHOI_RETURN_IF_ERROR(ref::ValidateTableLookup(tables, input, output));
  const int64_t n = output.size();
  for (int64_t i = 0; i < n; ++i)  // element by element, its channel's table
    SQHOI_RETURN_IF_ERROR(ref::TableLookup(tables + (i % channels) * ref::kLutEntries, {input.data + i, MakeShape(1)},
                                           {output.data + i, MakeShape(1)}));
  return Status::Ok();
}

template Status TableLookupPerChannel<int8_t>(const KernelContext&, const int8_t*, int32_t, TensorView<const int8_t>,
                                              TensorView<int8_t>);
template Status TableLookupPerChannel<int16_t>(const KernelContext&, const int8_t*, int32_t, TensorView<const int16_t>,
                                               TensorView<int8_t>);

}  // namespace sqhoi::kernels
