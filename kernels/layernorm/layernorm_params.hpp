// Codegen-side derivation of LayerNormParams from float gamma, beta, eps and
// the input/output quantization (float only, no double). The caller owns the
// per-channel arrays (codegen emits them as static const data).
#pragma once

#include <cstdint>

#include "kernels/quant.hpp"
#include "kernels/layernorm/layernorm_ref.hpp"
#include "kernels/status.hpp"

namespace sqhoi::ref {

// Rounds a finite float to the nearest integer, ties away from zero; false if
// it does not fit in [lo, hi].
constexpr bool RoundFloatToInt64(float v, float lo, float hi, int64_t* out) {
  if (!(v >= lo && v <= hi)) return false;
  const float a = v < 0.0f ? -v : v;
  auto r = static_cast<int64_t>(a);  // truncation; a - r is exact in float
  if (a - static_cast<float>(r) >= 0.5f) ++r;
  *out = v < 0.0f ? -r : r;
  return true;
}

// Fills channel_scale[d], channel_bias[d] and params->eps_term:
//   channel_scale[c] = QuantizeMultiplier(|gamma_c| / s_out * 2^-17), sign of gamma_c;
//   channel_bias[c]  = round((beta_c / s_out + zp_out) * 2^8);
//   eps_term         = round(d^2 * eps / s_in^2).
// out_zero_point must lie in the output type's range (checked by the caller's
// type choice; here only |zp| <= 32768).
constexpr Status MakeLayerNormParams(const float* gamma, const float* beta, int32_t channels,
                                     float eps, float input_scale, float output_scale,
                                     int32_t output_zero_point, Requantizer* channel_scale,
                                     int32_t* channel_bias, LayerNormParams* params) {
  if (channels <= 0 || channels > kLayerNormMaxChannels)
    return Status::Error(StatusCode::kInvalidArgument, "layernorm params: channels out of [1, 4096]",
                         kLayerNormMaxChannels, channels);
  if (!(input_scale > 0.0f) || !(output_scale > 0.0f) || !(eps >= 0.0f))
    return Status::Error(StatusCode::kInvalidArgument,
                         "layernorm params: scales must be > 0 and eps >= 0");
  if (output_zero_point < -32768 || output_zero_point > 32767)
    return Status::Error(StatusCode::kInvalidArgument, "layernorm params: output zero point",
                         0, output_zero_point);
  const float d = static_cast<float>(channels);
  int64_t eps_term = 0;
  if (!RoundFloatToInt64(d * d * (eps / input_scale / input_scale), 0.0f, 4.0e18f, &eps_term))
    return Status::Error(StatusCode::kInvalidArgument,
                         "layernorm params: eps / input_scale^2 too large or not finite");
  constexpr float kScaleFold = 1.0f / static_cast<float>(1 << (kLayerNormNormFracBits -
                                                                kLayerNormOutFracBits));
  constexpr float kBiasFold = static_cast<float>(1 << kLayerNormOutFracBits);
  for (int32_t c = 0; c < channels; ++c) {
    const float g = gamma[c];
    const float real = (g < 0.0f ? -g : g) / output_scale * kScaleFold;
    if (!(real < 1073741824.0f))
      return Status::Error(StatusCode::kInvalidArgument,
                           "layernorm params: |gamma| / output_scale too large or not finite at channel",
                           0, c);
    Requantizer r = QuantizeMultiplier(real);
    if (g < 0.0f) r.multiplier = -r.multiplier;
    channel_scale[c] = r;
    int64_t bias = 0;
    if (!RoundFloatToInt64((beta[c] / output_scale + static_cast<float>(output_zero_point)) * kBiasFold,
                           -2147483520.0f, 2147483520.0f, &bias))
      return Status::Error(StatusCode::kInvalidArgument,
                           "layernorm params: beta / output_scale out of range at channel", 0, c);
    channel_bias[c] = static_cast<int32_t>(bias);
  }
  params->channels = channels;
  params->eps_term = eps_term;
  params->channel_scale = channel_scale;
  params->channel_bias = channel_bias;
  return Status::Ok();
}

}  // namespace sqhoi::ref
