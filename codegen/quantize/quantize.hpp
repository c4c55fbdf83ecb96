// Quantization arithmetic of codegen (desktop, float/double allowed here):
// activation ranges -> int8 asymmetric params, per-output-channel symmetric
// weights, int32 biases, and the requantizers of each plan op kind.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "kernels/quant.hpp"
#include "kernels/tensor.hpp"

namespace sqhoi::codegen {

// int8 asymmetric params covering [lo, hi] (widened to contain 0 so that real
// zero is exact; a degenerate range gets a tiny positive width).
QuantParams ChooseInt8Params(float lo, float hi);

// int16 symmetric params (zero point 0) covering [lo, hi]: scale max|x| / 32767.
QuantParams ChooseInt16Params(float lo, float hi);

// Round-to-nearest quantization of one value with the given params, clamped.
int8_t QuantizeValue(float x, const QuantParams& q);

// Weights [out, per_channel...] -> int8 in [-127, 127] with one scale per
// output channel (max |w| / 127; an all-zero channel gets scale 1).
struct ChannelQuantized {
  std::vector<int8_t> values;
  std::vector<float> scales;
};
ChannelQuantized QuantizeWeightsPerChannel(const std::vector<float>& w, int32_t out_channels);
// 16x8 (int16 input, zero point 0): widens the weight scale of each channel
// whose int32 accumulator bound 32768 * sum|w_q| + |bias_q| (bias at
// input_scale * weight scale) would exceed INT32_MAX, i.e. a channel whose
// bias dwarfs its weights, and requantizes that channel's weights; the same
// remedy as TFLite's converter for biases that do not fit int32. Returns the
// number of channels widened.
int32_t FitInt16InputBound(const std::vector<float>& w, const std::vector<float>& bias, float input_scale,
                           ChannelQuantized& cq);

// bias[c] / (input_scale * weight_scale[c]) rounded to int32 (saturated).
std::vector<int32_t> QuantizeBias(const std::vector<float>& bias, float input_scale,
                                  const std::vector<float>& weight_scales);

// Per-channel requantizers input_scale * weight_scale[c] / output_scale.
std::vector<Requantizer> ChannelRequantizers(float input_scale, const std::vector<float>& weight_scales,
                                             float output_scale);

// A real multiplier as a Requantizer; throws naming `what` if it is negative,
// not finite or too large for the int32 shift range.
Requantizer MakeRequantizer(double real, const std::string& what);

// TFLite Add parameters: inputs scaled by s_i / (2 max(s1, s2)) after a left
// shift (20 for int8, 15 when an operand or the output is int16), output by
// 2 max(s1, s2) / (2^left_shift s_out).
inline constexpr int32_t kAddLeftShiftInt8 = 20;
inline constexpr int32_t kAddLeftShiftInt16 = 15;
struct AddRequantizers {
  int32_t left_shift = kAddLeftShiftInt8;
  Requantizer input1, input2, output;
};
AddRequantizers MakeAddRequantizers(float s1, float s2, float s_out, const std::string& what,
                                    int32_t left_shift = kAddLeftShiftInt8);

}  // namespace sqhoi::codegen
