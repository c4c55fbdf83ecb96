#include "codegen/quantize/quantize.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <vector>
#include <random>

#include "codegen/quantize/observers.hpp"

namespace sqhoi::codegen {
namespace {

TEST(ChooseInt8Params, CoversTheRangeAndRepresentsZeroExactly) {
  for (auto [lo, hi] : {std::pair{-1.0f, 3.0f}, {0.5f, 2.0f}, {-4.0f, -1.0f}, {0.0f, 6.0f}}) {
    const QuantParams q = ChooseInt8Params(lo, hi);
    EXPECT_GE(q.zero_point, -128);
    EXPECT_LE(q.zero_point, 127);
    EXPECT_EQ(QuantizeValue(0.0f, q), q.zero_point);
    EXPECT_LE(q.scale * (-128 - q.zero_point), std::min(lo, 0.0f) + q.scale / 2);
    EXPECT_GE(q.scale * (127 - q.zero_point), std::max(hi, 0.0f) - q.scale / 2);
  }
  EXPECT_EQ(ChooseInt8Params(0.0f, 6.0f).zero_point, -128);  // post-ReLU
  EXPECT_GT(ChooseInt8Params(0.0f, 0.0f).scale, 0.0f);
  EXPECT_THROW(ChooseInt8Params(2.0f, 1.0f), std::invalid_argument);
  EXPECT_THROW(ChooseInt8Params(0.0f, NAN), std::invalid_argument);
}

TEST(QuantizeWeightsPerChannel, EachChannelUsesItsOwnMaxAndStaysIn127) {
  const std::vector<float> w = {1.0f, -0.5f, 0.25f, 0.0f, 0.0f, 0.0f, -8.0f, 4.0f, 2.0f};
  const ChannelQuantized q = QuantizeWeightsPerChannel(w, 3);
  EXPECT_FLOAT_EQ(q.scales[0], 1.0f / 127);
  EXPECT_FLOAT_EQ(q.scales[1], 1.0f);  // all-zero channel
  EXPECT_FLOAT_EQ(q.scales[2], 8.0f / 127);
  EXPECT_EQ(q.values[0], 127);
  EXPECT_EQ(q.values[1], -64);  // -63.5 rounds away from zero
  EXPECT_EQ(q.values[6], -127);
  EXPECT_EQ(q.values[7], 64);
  EXPECT_THROW(QuantizeWeightsPerChannel(w, 2), std::invalid_argument);
}

// max|w| / 127 below the smallest normal float would be a denormal or zero
// scale (a NaN bias downstream): such a channel is quantized as all zeros.
TEST(QuantizeWeightsPerChannel, AChannelTooSmallForANormalScaleIsZero) {
  const std::vector<float> w = {1e-37f, -2e-37f, 0.5f, 0.25f};
  const ChannelQuantized q = QuantizeWeightsPerChannel(w, 2);
  EXPECT_FLOAT_EQ(q.scales[0], 1.0f);
  EXPECT_EQ(q.values[0], 0);
  EXPECT_EQ(q.values[1], 0);
  EXPECT_FLOAT_EQ(q.scales[1], 0.5f / 127);
  EXPECT_EQ(q.values[2], 127);
}

TEST(QuantizeBias, UsesInputTimesWeightScaleAndSaturates) {
  const auto b = QuantizeBias({1.0f, -2.0f, 1e30f}, 0.5f, {0.01f, 0.1f, 1.0f});
  EXPECT_EQ(b[0], 200);
  EXPECT_EQ(b[1], -40);
  EXPECT_EQ(b[2], 2147483647);
}

// Channel 1's bias dwarfs its weights: at its max-abs scale its int16-input
// bound (32768 * sum|w_q| + |bias_q|) is about 4e13. Widening its scale brings
// it under INT32_MAX; channel 0 keeps its scale and codes.
TEST(FitInt16InputBound, WidensOnlyTheChannelsWhoseBiasOverflowsInt32) {
  const std::vector<float> w = {0.5f, -0.25f, 0.125f, 0.0625f, 1e-4f, -2e-4f, 5e-5f, 1e-4f};
  const std::vector<float> bias = {0.1f, 3.0f};
  const float input_scale = 10.0f / 32767.0f;
  ChannelQuantized cq = QuantizeWeightsPerChannel(w, 2);
  const ChannelQuantized before = cq;
  const auto bound = [&](size_t c) {
    const std::vector<int32_t> b = QuantizeBias(bias, input_scale, cq.scales);
    int64_t sum = 0;
    for (size_t i = 0; i < 4; ++i) sum += std::abs(int{cq.values[c * 4 + i]});
    return sum * 32768 + std::abs(int64_t{b[c]});
  };
  EXPECT_GT(bound(1), int64_t{std::numeric_limits<int32_t>::max()});
  EXPECT_EQ(FitInt16InputBound(w, bias, input_scale, cq), 1);
  EXPECT_EQ(cq.scales[0], before.scales[0]);
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(cq.values[i], before.values[i]);
  EXPECT_GT(cq.scales[1], before.scales[1]);
  EXPECT_LE(bound(1), int64_t{std::numeric_limits<int32_t>::max()});
  EXPECT_GT(bound(1), int64_t{std::numeric_limits<int32_t>::max()} / 2);  // no wider than needed
  EXPECT_EQ(FitInt16InputBound(w, bias, input_scale, cq), 0);  // already fits
}

TEST(MakeRequantizer, ApproximatesTheRealMultiplier) {
  for (double real : {0.5, 0.001234, 1.75, 3e-7}) {
    const Requantizer r = MakeRequantizer(real, "t");
    const double back = r.multiplier * std::ldexp(1.0, r.shift - 31);
    EXPECT_NEAR(back / real, 1.0, 1e-6) << real;
  }
  EXPECT_THROW(MakeRequantizer(-1.0, "t"), std::invalid_argument);
  EXPECT_THROW(MakeRequantizer(1e20, "t"), std::invalid_argument);
}

TEST(MakeAddRequantizers, ReconstructTheRealSumOfTwoInputs) {
  const float s1 = 0.02f, s2 = 0.05f, so = 0.06f;
  const AddRequantizers a = MakeAddRequantizers(s1, s2, so, "add");
  for (int x1 : {-100, -3, 0, 77}) {
    for (int x2 : {-128, 5, 127}) {
      const int32_t acc = a.input1.Apply(x1 << a.left_shift) + a.input2.Apply(x2 << a.left_shift);
      const int32_t out = a.output.Apply(acc);
      EXPECT_NEAR(out, (s1 * x1 + s2 * x2) / so, 1.01) << x1 << " " << x2;
    }
  }
}

TEST(Observers, MinMaxIsExactAndPercentileClipsOutliers) {
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::vector<float> x(200000);
  for (float& v : x) v = n(rng);
  x[1234] = 100.0f;  // one outlier
  RangeObserver o;
  o.Observe(x.data(), static_cast<int64_t>(x.size()));
  EXPECT_EQ(o.count(), 200000);
  EXPECT_EQ(o.Range(ObserverKind::kMinMax).second, 100.0f);
  const auto p = o.Range(ObserverKind::kPercentile);
  EXPECT_LT(p.second, 6.0f);
  EXPECT_GT(p.second, 3.0f);
  EXPECT_LT(p.first, -3.0f);
}

TEST(Observers, MseRangeHasNoMoreErrorThanMinMax) {
  std::mt19937 rng(5);
  std::exponential_distribution<float> e(1.0f);
  std::vector<float> x(50000);
  for (float& v : x) v = e(rng);
  RangeObserver o;
  o.Observe(x.data(), static_cast<int64_t>(x.size()));
  const auto mm = o.Range(ObserverKind::kMinMax);
  const auto mse = o.Range(ObserverKind::kMse);
  EXPECT_LT(mse.second, mm.second);  // a long tail is worth clipping
  EXPECT_LE(QuantizationMse(x, mse.first, mse.second), QuantizationMse(x, mm.first, mm.second));
}

TEST(Observers, RejectNonFiniteValuesAndUnknownNames) {
  RangeObserver o;
  const float bad[2] = {1.0f, INFINITY};
  EXPECT_THROW(o.Observe(bad, 2), std::invalid_argument);
  EXPECT_THROW(ParseObserver("median"), std::invalid_argument);
  EXPECT_EQ(ParseObserver("mse"), ObserverKind::kMse);
}

}  // namespace
}  // namespace sqhoi::codegen
