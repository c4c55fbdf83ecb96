#include "codegen/quantize/quantize.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sqhoi::codegen {

QuantParams ChooseInt8Params(float lo, float hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi)
    throw std::invalid_argument("activation range [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                "] is not a finite interval");
  const double l = std::min(0.0, static_cast<double>(lo));
  double h = std::max(0.0, static_cast<double>(hi));
  if (h - l < 1e-6) h = l + 1e-6;  // constant-zero tensor: any small scale is exact
  const double scale = (h - l) / 255.0;
  const double zp = std::round(-128.0 - l / scale);
  return {static_cast<float>(scale), static_cast<int32_t>(std::clamp(zp, -128.0, 127.0))};
}

QuantParams ChooseInt16Params(float lo, float hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi)
    throw std::invalid_argument("activation range [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                "] is not a finite interval");
  const double m = std::max({std::fabs(static_cast<double>(lo)), std::fabs(static_cast<double>(hi)), 1e-6});
  return {static_cast<float>(m / 32767.0), 0};
}

int8_t QuantizeValue(float x, const QuantParams& q) {
  const double v = std::round(static_cast<double>(x) / q.scale) + q.zero_point;
  return static_cast<int8_t>(std::clamp(v, -128.0, 127.0));
}

ChannelQuantized QuantizeWeightsPerChannel(const std::vector<float>& w, int32_t out_channels) {
  if (out_channels <= 0 || w.size() % static_cast<size_t>(out_channels) != 0)
    throw std::invalid_argument("weights of " + std::to_string(w.size()) + " values do not split into " +
                                std::to_string(out_channels) + " output channels");
  const size_t per = w.size() / static_cast<size_t>(out_channels);
  ChannelQuantized r;
  r.values.resize(w.size());
  r.scales.resize(static_cast<size_t>(out_channels));
  for (size_t c = 0; c < static_cast<size_t>(out_channels); ++c) {
    float m = 0.0f;
    for (size_t i = 0; i < per; ++i) m = std::max(m, std::fabs(w[c * per + i]));
    // An all-zero channel, or one too small for a normal float scale (a folded
    // BatchNorm can make one), gets scale 1 and so quantizes to zeros: its
    // contribution is below 1e-36.
    const float scale = m / 127.0f >= std::numeric_limits<float>::min() ? m / 127.0f : 1.0f;
    r.scales[c] = scale;
    for (size_t i = 0; i < per; ++i) {
      const double v = std::round(static_cast<double>(w[c * per + i]) / scale);
      r.values[c * per + i] = static_cast<int8_t>(std::clamp(v, -127.0, 127.0));
    }
  }
  return r;
}

int32_t FitInt16InputBound(const std::vector<float>& w, const std::vector<float>& bias, float input_scale,
                           ChannelQuantized& cq) {
  const size_t channels = cq.scales.size();
  if (channels == 0 || w.size() % channels != 0 || bias.size() != channels || !(input_scale > 0.0f))
    throw std::invalid_argument("FitInt16InputBound: weights, bias and scales do not match");
  const size_t per = w.size() / channels;
  constexpr double kMaxAbsInput = 32768.0;
  // Rounding may add half a step to every |w_q| and to |bias_q|.
  const double limit = static_cast<double>(std::numeric_limits<int32_t>::max()) - kMaxAbsInput * 0.5 * per - 1.0;
  if (limit <= 0.0) throw std::invalid_argument("FitInt16InputBound: depth too large for an int16 input");
  int32_t widened = 0;
  for (size_t c = 0; c < channels; ++c) {
    double sum_abs = 0.0;
    for (size_t i = 0; i < per; ++i) sum_abs += std::fabs(static_cast<double>(w[c * per + i]));
    const double needed = (kMaxAbsInput * sum_abs + std::fabs(static_cast<double>(bias[c])) / input_scale) / limit;
    if (needed <= cq.scales[c]) continue;
    const float scale = static_cast<float>(needed * (1.0 + 1e-6));
    cq.scales[c] = scale;
    for (size_t i = 0; i < per; ++i) {
      const double v = std::round(static_cast<double>(w[c * per + i]) / scale);
      cq.values[c * per + i] = static_cast<int8_t>(std::clamp(v, -127.0, 127.0));
    }
    ++widened;
  }
  return widened;
}

std::vector<int32_t> QuantizeBias(const std::vector<float>& bias, float input_scale,
                                  const std::vector<float>& weight_scales) {
  if (bias.size() != weight_scales.size())
    throw std::invalid_argument("bias has " + std::to_string(bias.size()) + " values for " +
                                std::to_string(weight_scales.size()) + " channels");
  std::vector<int32_t> q(bias.size());
  constexpr double lim = std::numeric_limits<int32_t>::max();
  for (size_t c = 0; c < bias.size(); ++c) {
    const double v = std::round(static_cast<double>(bias[c]) /
                                (static_cast<double>(input_scale) * weight_scales[c]));
    q[c] = static_cast<int32_t>(std::clamp(v, -lim, lim));
  }
  return q;
}

Requantizer MakeRequantizer(double real, const std::string& what) {
  if (!std::isfinite(real) || real < 0.0)
    throw std::invalid_argument(what + ": requantization multiplier " + std::to_string(real) +
                                " is not a finite non-negative number");
  if (real >= 1073741824.0)  // would need shift > 30 (QuantizeMultiplier saturates)
    throw std::invalid_argument(what + ": requantization multiplier " + std::to_string(real) +
                                " is >= 2^30");
  return QuantizeMultiplier(static_cast<float>(real));
}

std::vector<Requantizer> ChannelRequantizers(float input_scale, const std::vector<float>& weight_scales,
                                             float output_scale) {
  std::vector<Requantizer> r;
  r.reserve(weight_scales.size());
  for (float ws : weight_scales)
    r.push_back(MakeRequantizer(static_cast<double>(input_scale) * ws / output_scale, "channel requantizer"));
  return r;
}

AddRequantizers MakeAddRequantizers(float s1, float s2, float s_out, const std::string& what, int32_t left_shift) {
  AddRequantizers a;
  a.left_shift = left_shift;
  const double twice_max = 2.0 * std::max(s1, s2);
  a.input1 = MakeRequantizer(s1 / twice_max, what + " input 1");
  a.input2 = MakeRequantizer(s2 / twice_max, what + " input 2");
  a.output = MakeRequantizer(twice_max / (static_cast<double>(1 << a.left_shift) * s_out), what + " output");
  return a;
}

}  // namespace sqhoi::codegen
