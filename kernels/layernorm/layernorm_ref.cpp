// Integer LayerNorm, scalar reference (see layernorm.hpp for the contract).
#include "kernels/layernorm/layernorm_ref.hpp"

#include <limits>

#include "kernels/fixedpoint/fixed_point_math.hpp"

namespace sqhoi::ref {
namespace {

template <typename In, typename Out>
void LayerNormRow(const LayerNormParams& p, const In* in, Out* out) {
  const int32_t d = p.channels;
  // |sum| <= 4096 * 32768 = 2^27; sum of squares <= 4096 * 2^30 = 2^42 (int64).
  int32_t sum = 0;
  int64_t sum_sq = 0;
  for (int32_t c = 0; c < d; ++c) {
    const int32_t q = in[c];
    sum += q;
    sum_sq += int64_t{q} * q;
  }
  // V = d^2 * variance (exact, >= 0, <= 2^54) plus eps_term (<= 4e18 < 2^62).
  const int64_t v = int64_t{d} * sum_sq - int64_t{sum} * sum + p.eps_term;
  const InvSqrtResult inv = InvSqrt(v);  // v == 0 (constant row, eps 0) gives 0: n = 0
  constexpr int32_t kOutMin = std::numeric_limits<Out>::min();
  constexpr int32_t kOutMax = std::numeric_limits<Out>::max();
  for (int32_t c = 0; c < d; ++c) {
    // t = d * (q - mean): |t| <= 4096 * 65535 < 2^28; t * multiplier < 2^58.
    const int64_t t = int64_t{d} * in[c] - sum;
    int64_t n = 0;  // t / sqrt(V) in Q6.25; |n| <= sqrt(d - 1) < 64
    if (inv.multiplier != 0)
      n = RoundingDivideByPOT64(t * inv.multiplier, inv.shift - kLayerNormNormFracBits);
    const int32_t n32 = static_cast<int32_t>(n > std::numeric_limits<int32_t>::max()
                                                 ? std::numeric_limits<int32_t>::max()
                                                 : (n < -std::numeric_limits<int32_t>::max()
                                                        ? -std::numeric_limits<int32_t>::max()
                                                        : n));
    const int64_t acc = int64_t{p.channel_scale[c].Apply(n32)} + p.channel_bias[c];
    const int64_t y = RoundingDivideByPOT64(acc, kLayerNormOutFracBits);
    out[c] = static_cast<Out>(y < kOutMin ? kOutMin : (y > kOutMax ? kOutMax : y));
  }
}

}  // namespace

Status ValidateLayerNorm(const LayerNormParams& params, const LayerNormDims& dims, const void* input,
                         const void* output) {
  if (input == nullptr || output == nullptr || params.channel_scale == nullptr ||
      params.channel_bias == nullptr)
    return Status::Error(StatusCode::kInvalidArgument,
                         "layernorm: null input, output, channel_scale or channel_bias");
  if (dims.rows <= 0 || dims.channels <= 0)
    return Status::Error(StatusCode::kInvalidArgument, "layernorm: rows and channels must be positive");
  if (dims.channels > kLayerNormMaxChannels)
    return Status::Error(StatusCode::kUnsupported, "layernorm: too many channels",
                         kLayerNormMaxChannels, dims.channels);
  if (params.channels != dims.channels)
    return Status::Error(StatusCode::kInvalidArgument, "layernorm: params.channels != dims.channels",
                         params.channels, dims.channels);
  if (params.eps_term < 0 || params.eps_term > (int64_t{1} << 62))
    return Status::Error(StatusCode::kInvalidArgument, "layernorm: eps_term out of [0, 2^62]", 0,
                         params.eps_term);
  for (int32_t c = 0; c < dims.channels; ++c) {
    const Requantizer& r = params.channel_scale[c];
    if (r.shift < -31 || r.shift > 30)
      return Status::Error(StatusCode::kInvalidArgument,
                           "layernorm: channel_scale shift out of [-31, 30] at channel", c, r.shift);
  }
  return Status::Ok();
}

namespace {

template <typename In, typename Out>
Status LayerNormImpl(const LayerNormParams& params, const LayerNormDims& dims, const In* input,
                     Out* output) {
  SQHOI_RETURN_IF_ERROR(ValidateLayerNorm(params, dims, input, output));
  for (int32_t r = 0; r < dims.rows; ++r) {
    const int64_t offset = int64_t{r} * dims.channels;
    LayerNormRow(params, input + offset, output + offset);
  }
  return Status::Ok();
}

}  // namespace

#define SQHOI_LAYERNORM_REF_DEFINE(In, Out)                                                                  \
  Status LayerNorm(const LayerNormParams& params, const LayerNormDims& dims, const In* input, Out* output) { \
    return LayerNormImpl(params, dims, input, output);                                                       \
  }
SQHOI_LAYERNORM_TYPES(SQHOI_LAYERNORM_REF_DEFINE)
#undef SQHOI_LAYERNORM_REF_DEFINE

}  // namespace sqhoi::ref
