// Integer softmax, scalar reference (see softmax.hpp for the contract).
#include "kernels/softmax/softmax_ref.hpp"

#include "kernels/fixedpoint/fixed_point_math.hpp"

namespace sqhoi::ref {
namespace {

// Keys a row may see before the per-key byte mask: [begin, end).
struct KeyRange {
  int32_t begin;
  int32_t end;
};

KeyRange VisibleRange(const SoftmaxMask& mask, int32_t keys, int32_t query) {
  int32_t begin = 0;
  int32_t end = mask.valid_keys < keys ? mask.valid_keys : keys;
  if (mask.window > 0) {
    const int64_t w_begin = int64_t{query} * mask.window;
    const int64_t w_end = w_begin + mask.window;
    begin = static_cast<int32_t>(w_begin);
    if (w_end < end) end = static_cast<int32_t>(w_end);
  }
  return {begin, end};
}

bool Present(const SoftmaxMask& mask, int32_t k) {
  return mask.key_present == nullptr || mask.key_present[k] != 0;
}

// exp(logit_k - logit_max) in Q0.31, or 0 when the difference is below -32
// logits (exp < 1.3e-14: invisible at either output precision).
int32_t ExpOfDiff(const Requantizer& scale, int64_t diff) {
  // |diff| <= 2^32 and multiplier < 2^31: the product fits in int64.
  const int64_t scaled = RoundingDivideByPOT64(diff * scale.multiplier, 31 - scale.shift);
  if (scaled < std::numeric_limits<int32_t>::min()) return 0;
  return ExpOnNegativeValues(static_cast<int32_t>(scaled));
}

template <typename In, typename Out, int kOutFracBits>
void SoftmaxRow(const Requantizer& scale, const SoftmaxMask& mask, KeyRange range,
                const In* in, Out* out, int32_t keys) {
  for (int32_t k = 0; k < keys; ++k) out[k] = 0;
  bool any = false;
  int32_t max_value = 0;
  for (int32_t k = range.begin; k < range.end; ++k) {
    if (!Present(mask, k)) continue;
    const int32_t v = in[k];
    if (!any || v > max_value) max_value = v;
    any = true;
  }
  if (!any) return;  // fully masked row: all zeros
  // Sum of exps: at most keys * (2^31 - 1) < 2^47.
  int64_t sum = 0;
  for (int32_t k = range.begin; k < range.end; ++k)
    if (Present(mask, k)) sum += ExpOfDiff(scale, int64_t{in[k]} - max_value);
  // sum >= exp(0) = 2^31 - 1, so reciprocal <= 2^31 + 1 and exp * reciprocal < 2^62.
  const int64_t reciprocal = (int64_t{1} << 62) / sum;
  constexpr int32_t kOutMax = std::numeric_limits<Out>::max();
  for (int32_t k = range.begin; k < range.end; ++k) {
    if (!Present(mask, k)) continue;
    const int64_t e = ExpOfDiff(scale, int64_t{in[k]} - max_value);
    const int64_t p = RoundingDivideByPOT64(e * reciprocal, 62 - kOutFracBits);
    out[k] = static_cast<Out>(p > kOutMax ? kOutMax : p);
  }
}

}  // namespace

Status ValidateSoftmax(const SoftmaxParams& params, const SoftmaxMask& mask, const SoftmaxDims& dims,
                       const void* input, const void* output) {
  if (input == nullptr || output == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "softmax: null input or output");
  if (dims.batches <= 0 || dims.queries <= 0 || dims.keys <= 0)
    return Status::Error(StatusCode::kInvalidArgument,
                         "softmax: batches, queries and keys must be positive");
  if (dims.keys > kSoftmaxMaxKeys)
    return Status::Error(StatusCode::kUnsupported, "softmax: too many keys", kSoftmaxMaxKeys,
                         dims.keys);
  if (mask.valid_keys < 0)
    return Status::Error(StatusCode::kInvalidArgument, "softmax: mask valid_keys is negative", 0,
                         mask.valid_keys);
  if (mask.window < 0 || int64_t{mask.window} * dims.queries > dims.keys)
    return Status::Error(StatusCode::kInvalidArgument,
                         "softmax: mask window * queries exceeds keys", dims.keys,
                         int64_t{mask.window} * dims.queries);
  const Requantizer& s = params.logit_scale;
  if (s.multiplier <= 0 || s.shift < -31 || s.shift > 30)
    return Status::Error(StatusCode::kInvalidArgument,
                         "softmax: logit_scale needs multiplier > 0 and shift in [-31, 30]", 0,
                         s.shift);
  return Status::Ok();
}

namespace {

template <typename In, typename Out>
Status SoftmaxImpl(const SoftmaxParams& params, const SoftmaxMask& mask, const SoftmaxDims& dims,
                   const In* input, Out* output) {
  constexpr int kOutFracBits = sizeof(Out) == 1 ? kSoftmaxU8OutputFracBits : kSoftmaxS16OutputFracBits;
  SQHOI_RETURN_IF_ERROR(ValidateSoftmax(params, mask, dims, input, output));
  const Requantizer& s = params.logit_scale;
  for (int32_t b = 0; b < dims.batches; ++b) {
    for (int32_t q = 0; q < dims.queries; ++q) {
      const int64_t row = (int64_t{b} * dims.queries + q) * dims.keys;
      SoftmaxRow<In, Out, kOutFracBits>(s, mask, VisibleRange(mask, dims.keys, q), input + row,
                                        output + row, dims.keys);
    }
  }
  return Status::Ok();
}

}  // namespace

#define SQHOI_SOFTMAX_REF_DEFINE(In, Out)                                                        \
  Status Softmax(const SoftmaxParams& params, const SoftmaxMask& mask, const SoftmaxDims& dims, \
                 const In* input, Out* output) {                                                \
    return SoftmaxImpl<In, Out>(params, mask, dims, input, output);                             \
  }
SQHOI_SOFTMAX_TYPES(SQHOI_SOFTMAX_REF_DEFINE)
#undef SQHOI_SOFTMAX_REF_DEFINE

}  // namespace sqhoi::ref
