// Integer LayerNorm vs double-precision LayerNorm of the dequantized input with
// the same float gamma, beta, eps. Error bound (docs/numerics.md (Softmax and LayerNorm)):
// every output is within 0.52 LSB of the exact value clamped to the output range
// (0.5 from the final rounding, < 0.02 from the inverse sqrt, the Q6.25 normalized
// value, the folded multipliers and eps rounding), i.e. it is the correctly rounded
// result unless the exact value lies within 0.02 LSB of a rounding tie.
//
// Every kernel variant against the reference, bit for bit, for every type
// and edge parameters, and its errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "kernels/kernels.hpp"
#include "kernels/layernorm/layernorm_params.hpp"
#include "kernels/layernorm/layernorm_ref.hpp"
#include "tests/kernels/random_quant.hpp"
#include "tests/kernels/variant_test.hpp"

namespace sqhoi::ref {
namespace {

constexpr double kBoundLsb = 0.52;

struct LnCase {
  int d = 0;
  std::vector<float> gamma, beta;
  float eps = 1e-5f, in_scale = 0.05f, out_scale = 0.03f;
  int32_t in_zp = 0, out_zp = 0;
  std::vector<Requantizer> scale;
  std::vector<int32_t> bias;
  LayerNormParams params;

  void Make() {
    scale.resize(d);
    bias.resize(d);
    const Status s = MakeLayerNormParams(gamma.data(), beta.data(), d, eps, in_scale, out_scale,
                                         out_zp, scale.data(), bias.data(), &params);
    ASSERT_TRUE(s.ok()) << s.message;
  }
};

LnCase RandomCase(int d, std::mt19937& rng) {
  LnCase s;
  s.d = d;
  std::uniform_real_distribution<float> g(0.3f, 1.8f), b(-0.5f, 0.5f), sign(0.0f, 1.0f);
  for (int c = 0; c < d; ++c) {
    s.gamma.push_back(sign(rng) < 0.1f ? -g(rng) : g(rng));  // some negative gammas
    s.beta.push_back(b(rng));
  }
  return s;
}

// Exact output (in output LSB, before rounding) of one row, clamped to Out's range.
template <typename In, typename Out>
std::vector<double> FloatLayerNorm(const LnCase& s, const In* row) {
  double mean = 0, var = 0;
  std::vector<double> x(s.d);
  for (int c = 0; c < s.d; ++c) mean += x[c] = s.in_scale * (static_cast<double>(row[c]) - s.in_zp);
  mean /= s.d;
  for (int c = 0; c < s.d; ++c) var += (x[c] - mean) * (x[c] - mean);
  var /= s.d;
  std::vector<double> q(s.d);
  for (int c = 0; c < s.d; ++c) {
    const double y = (x[c] - mean) / std::sqrt(var + s.eps) * s.gamma[c] + s.beta[c];
    q[c] = std::clamp(y / s.out_scale + s.out_zp, double{std::numeric_limits<Out>::min()},
                      double{std::numeric_limits<Out>::max()});
  }
  return q;
}

template <typename In, typename Out>
double RunAndCheck(const LnCase& s, const std::vector<In>& in, int rows) {
  std::vector<Out> out(in.size());
  const Status st = LayerNorm(s.params, {rows, s.d}, in.data(), out.data());
  EXPECT_TRUE(st.ok()) << st.message;
  double max_err = 0;
  for (int r = 0; r < rows; ++r) {
    const std::vector<double> q = FloatLayerNorm<In, Out>(s, in.data() + r * s.d);
    for (int c = 0; c < s.d; ++c) {
      const double err = std::abs(out[r * s.d + c] - q[c]);
      max_err = std::max(max_err, err);
      EXPECT_LE(err, kBoundLsb) << "row " << r << " channel " << c << " exact " << q[c];
    }
  }
  return max_err;
}

template <typename In>
std::vector<In> RandomRows(int rows, int d, int lo, int hi, std::mt19937& rng) {
  std::uniform_int_distribution<int> dist(lo, hi);
  std::vector<In> in(rows * d);
  for (int r = 0; r < rows; ++r) {
    // Each row gets its own offset and spread, as token rows do.
    const int center = dist(rng), spread = 1 + std::abs(dist(rng) - center);
    std::normal_distribution<float> n(static_cast<float>(center), static_cast<float>(spread) / 3);
    for (int c = 0; c < d; ++c)
      in[r * d + c] = static_cast<In>(std::clamp(static_cast<int>(std::lround(n(rng))), lo, hi));
  }
  return in;
}

TEST(LayerNorm, Int8ToInt8Within0p52LsbOfFloat) {
  std::mt19937 rng(1);
  for (int d : {128, 512, 2048}) {
    LnCase s = RandomCase(d, rng);
    s.in_zp = -7;
    s.out_zp = 3;
    s.Make();
    const double e = RunAndCheck<int8_t, int8_t>(s, RandomRows<int8_t>(8, d, -128, 127, rng), 8);
    std::printf("int8->int8 d=%d max error %.4f LSB\n", d, e);
  }
}

TEST(LayerNorm, Int16ResidualToInt8AndInt16Within0p52LsbOfFloat) {
  std::mt19937 rng(2);
  for (int d : {128, 512, 2048}) {
    LnCase s = RandomCase(d, rng);
    s.in_scale = 1.0f / 1024;
    s.out_scale = 0.025f;
    s.Make();
    const std::vector<int16_t> in = RandomRows<int16_t>(6, d, -32768, 32767, rng);
    const double e8 = RunAndCheck<int16_t, int8_t>(s, in, 6);
    LnCase s16 = s;
    s16.out_scale = 1.0f / 4096;  // int16 output: 8 units of range, fine LSB
    s16.Make();
    const double e16 = RunAndCheck<int16_t, int16_t>(s16, in, 6);
    LnCase s8in = s16;
    s8in.in_scale = 0.05f;
    s8in.Make();
    const double e816 = RunAndCheck<int8_t, int16_t>(s8in, RandomRows<int8_t>(6, d, -128, 127, rng), 6);
    std::printf("d=%d int16->int8 %.4f, int16->int16 %.4f, int8->int16 %.4f LSB\n", d, e8, e16, e816);
  }
}

TEST(LayerNorm, LowVarianceRowsWithEpsWithinBound) {
  std::mt19937 rng(3);
  LnCase s = RandomCase(512, rng);
  s.eps = 1e-3f;
  s.in_scale = 0.01f;  // eps / s^2 = 10 input units^2: eps matters
  s.Make();
  std::vector<int8_t> in(4 * 512, 40);
  for (int c = 0; c < 512; c += 7) in[c] = 41;          // row 0: one-step bumps
  for (int c = 0; c < 512; c += 2) in[512 + c] = 38;    // row 1: two levels
  in[2 * 512 + 100] = -128;                            // row 2: single outlier
  for (int c = 0; c < 512; ++c) in[3 * 512 + c] = static_cast<int8_t>(c % 3 - 1);  // row 3: {-1,0,1}
  const double e = RunAndCheck<int8_t, int8_t>(s, in, 4);
  std::printf("low variance max error %.4f LSB\n", e);
}

TEST(LayerNorm, ConstantRowGivesBetaWithAndWithoutEps) {
  std::mt19937 rng(4);
  for (float eps : {0.0f, 1e-5f}) {
    LnCase s = RandomCase(256, rng);
    s.eps = eps;
    s.out_zp = -5;
    s.Make();
    std::vector<int8_t> in(256, 93);
    std::vector<int8_t> out(256);
    ASSERT_TRUE(LayerNorm(s.params, {1, 256}, in.data(), out.data()).ok());
    for (int c = 0; c < 256; ++c)
      EXPECT_EQ(out[c], std::lround(s.beta[c] / s.out_scale) - 5) << "channel " << c;
  }
}

TEST(LayerNorm, SingleChannelGivesBeta) {
  LnCase s;
  s.d = 1;
  s.gamma = {1.7f};
  s.beta = {-0.4f};
  s.Make();
  for (int8_t v : {int8_t{-128}, int8_t{0}, int8_t{127}}) {
    int8_t out = 0;
    ASSERT_TRUE(LayerNorm(s.params, {1, 1}, &v, &out).ok());
    EXPECT_EQ(out, std::lround(-0.4 / 0.03));
  }
}

TEST(LayerNorm, InputZeroPointCancelsBitwise) {
  std::mt19937 rng(5);
  LnCase s = RandomCase(128, rng);
  s.Make();
  std::vector<int8_t> in = RandomRows<int8_t>(4, 128, -100, 27, rng);
  std::vector<int8_t> shifted(in.size()), out_a(in.size()), out_b(in.size());
  for (size_t i = 0; i < in.size(); ++i) shifted[i] = static_cast<int8_t>(in[i] + 100);
  ASSERT_TRUE(LayerNorm(s.params, {4, 128}, in.data(), out_a.data()).ok());
  ASSERT_TRUE(LayerNorm(s.params, {4, 128}, shifted.data(), out_b.data()).ok());
  EXPECT_EQ(out_a, out_b);
}

// Overflow worst cases: the largest variance (half the channels at each int16 end)
// and the largest |n| = sqrt(d - 1) (one channel at one end, the rest at the other),
// at d = 2048 (the FFN width) and d = 4096 (the kernel's limit).
TEST(LayerNorm, Int16ExtremesAtMaxChannelsDoNotOverflow) {
  std::mt19937 rng(6);
  for (int d : {2048, kLayerNormMaxChannels}) {
    LnCase s = RandomCase(d, rng);
    s.in_scale = 1.0f / 256;
    s.out_scale = 1.0f / 256;  // int16 output holds |n| * gamma up to 128
    s.eps = 0.0f;
    s.Make();
    std::vector<int16_t> in(3 * d, -32768);
    for (int c = 0; c < d; c += 2) in[c] = 32767;
    in[d + 17] = 32767;
    for (int c = 0; c < d; ++c) in[2 * d + c] = c == 5 ? -32768 : 32767;
    const double e = RunAndCheck<int16_t, int16_t>(s, in, 3);
    std::printf("extremes d=%d max error %.4f LSB\n", d, e);
  }
}

TEST(LayerNorm, ParamsDerivationFollowsTheDocumentedFormulas) {
  const float gamma[3] = {1.0f, -0.5f, 0.0f};
  const float beta[3] = {0.3f, -0.2f, 0.07f};
  Requantizer scale[3];
  int32_t bias[3];
  LayerNormParams p;
  ASSERT_TRUE(MakeLayerNormParams(gamma, beta, 3, 1e-2f, 0.1f, 0.05f, 4, scale, bias, &p).ok());
  EXPECT_EQ(p.eps_term, 9);  // 3^2 * 0.01 / 0.01
  EXPECT_EQ(scale[0], QuantizeMultiplier(1.0f / 0.05f / 131072.0f));
  EXPECT_EQ(scale[1].multiplier, -QuantizeMultiplier(0.5f / 0.05f / 131072.0f).multiplier);
  EXPECT_EQ(scale[2].multiplier, 0);
  EXPECT_EQ(bias[0], std::lround((0.3 / 0.05 + 4) * 256));
  EXPECT_EQ(bias[1], std::lround((-0.2 / 0.05 + 4) * 256));
  EXPECT_EQ(bias[2], std::lround((0.07 / 0.05 + 4) * 256));
}

TEST(LayerNorm, RejectsBadArgumentsWithNamedErrors) {
  const float one[2] = {1.0f, 1.0f};
  const float bad[2] = {1.0f, std::nanf("")};
  Requantizer scale[2];
  int32_t bias[2];
  LayerNormParams p;
  EXPECT_FALSE(MakeLayerNormParams(one, one, 0, 1e-5f, 0.1f, 0.1f, 0, scale, bias, &p).ok());
  EXPECT_FALSE(MakeLayerNormParams(one, one, kLayerNormMaxChannels + 1, 1e-5f, 0.1f, 0.1f, 0, scale,
                                   bias, &p).ok());
  EXPECT_FALSE(MakeLayerNormParams(one, one, 2, 1e-5f, 0.0f, 0.1f, 0, scale, bias, &p).ok());
  EXPECT_FALSE(MakeLayerNormParams(one, one, 2, -1.0f, 0.1f, 0.1f, 0, scale, bias, &p).ok());
  const Status g = MakeLayerNormParams(bad, one, 2, 1e-5f, 0.1f, 0.1f, 0, scale, bias, &p);
  EXPECT_FALSE(g.ok());
  EXPECT_EQ(g.found, 1);  // names the channel
  EXPECT_FALSE(MakeLayerNormParams(one, bad, 2, 1e-5f, 0.1f, 0.1f, 0, scale, bias, &p).ok());
  EXPECT_FALSE(MakeLayerNormParams(one, one, 2, 1e-5f, 0.1f, 1e-12f, 0, scale, bias, &p).ok());
  ASSERT_TRUE(MakeLayerNormParams(one, one, 2, 1e-5f, 0.1f, 0.1f, 0, scale, bias, &p).ok());
  int8_t in[4] = {}, out[4];
  const Status mismatch = LayerNorm(p, {2, 3}, in, out);
  EXPECT_STREQ(mismatch.message, "layernorm: params.channels != dims.channels");
  EXPECT_EQ(mismatch.expected, 2);
  EXPECT_EQ(mismatch.found, 3);
  EXPECT_FALSE(LayerNorm(p, {0, 2}, in, out).ok());
  EXPECT_FALSE(LayerNorm(p, {2, 2}, static_cast<const int8_t*>(nullptr), out).ok());
  LayerNormParams no_arrays = p;
  no_arrays.channel_bias = nullptr;
  EXPECT_FALSE(LayerNorm(no_arrays, {2, 2}, in, out).ok());
  Requantizer wild[2] = {{1 << 30, 31}, {1 << 30, 0}};
  LayerNormParams wild_p = p;
  wild_p.channel_scale = wild;
  EXPECT_FALSE(LayerNorm(wild_p, {2, 2}, in, out).ok());
}

}  // namespace
}  // namespace sqhoi::ref

namespace sqhoi::kernels {
namespace {

using testing_util::RandomElem;
using testing_util::Uniform;

// ---- Every variant of kernels::LayerNorm against the reference --------------

SQHOI_KERNEL_VARIANT_SUITE(Variant);

// Random rows (extremes, constant rows, channel counts off 16, up to the
// 4096-channel limit), per-channel scales of either sign (gamma < 0) with
// left and right shifts (saturating), biases near the output range, eps 0 or
// large; every input/output type.
template <typename In, typename Out>
void ExpectLayerNormMatchesReference(uint64_t seed, int cases) {
  std::mt19937_64 rng(seed);
  for (int i = 0; i < cases; ++i) {
    const int32_t widths[] = {1, 2, 7, 15, 16, 17, 31, 64, 100, 512, 4096};
    ref::LayerNormDims dims{Uniform(rng, 1, 5), widths[Uniform(rng, 0, i % 7 == 0 ? 10 : 9)]};
    const size_t n = static_cast<size_t>(dims.rows) * dims.channels;
    std::vector<In> in(n);
    for (auto& x : in) x = RandomElem<In>(rng);
    if (Uniform(rng, 0, 9) == 0) std::fill(in.begin(), in.end(), RandomElem<In>(rng));  // constant rows
    std::vector<Requantizer> scale(static_cast<size_t>(dims.channels));
    std::vector<int32_t> bias(scale.size());
    for (size_t c = 0; c < scale.size(); ++c) {
      const int32_t magnitude = Uniform(rng, 1 << 30, INT32_MAX);
      scale[c] = {Uniform(rng, 0, 1) ? magnitude : -magnitude, Uniform(rng, 0, 9) == 0 ? Uniform(rng, 1, 30) : Uniform(rng, -31, -10)};
      if (Uniform(rng, 0, 19) == 0) scale[c].multiplier = INT32_MIN;
      bias[c] = Uniform(rng, -(1 << 24), 1 << 24);
    }
    ref::LayerNormParams params;
    params.channels = dims.channels;
    params.eps_term = Uniform(rng, 0, 2) == 0 ? 0 : static_cast<int64_t>(rng() % (uint64_t{1} << Uniform(rng, 1, 62)));
    params.channel_scale = scale.data();
    params.channel_bias = bias.data();
    std::vector<Out> want(n, Out{3}), got(n, Out{5});
    const Status sw = ref::LayerNorm(params, dims, in.data(), want.data());
    const Status sg = kernels::LayerNorm(testing_util::TestContext(), params, dims, in.data(), got.data());
    ASSERT_TRUE(sw.ok()) << sw.message;
    ASSERT_TRUE(sg.ok()) << sg.message;
    for (size_t e = 0; e < n; ++e)
      ASSERT_EQ(int{got[e]}, int{want[e]}) << "layernorm element " << e << " of " << dims.rows << "x" << dims.channels
                                           << " case " << i;
  }
}

TEST_P(Variant, LayerNormMatchesReferenceForEveryTypeAndEdgeParameters) {
  ExpectLayerNormMatchesReference<int8_t, int8_t>(101, 120);
  ExpectLayerNormMatchesReference<int16_t, int8_t>(102, 80);
  ExpectLayerNormMatchesReference<int8_t, int16_t>(103, 80);
  ExpectLayerNormMatchesReference<int16_t, int16_t>(104, 80);
}

TEST_P(Variant, LayerNormReturnsTheReferenceErrors) {
  std::vector<int8_t> in(32), out(32);
  std::vector<Requantizer> scale(16, Requantizer{1 << 30, -3});
  std::vector<int32_t> bias(16, 0);
  scale[9].shift = 31;
  ref::LayerNormParams params{16, 0, scale.data(), bias.data()};
  const Status sw = ref::LayerNorm(params, {2, 16}, in.data(), out.data());
  const Status sg = kernels::LayerNorm(testing_util::TestContext(), params, {2, 16}, in.data(), out.data());
  EXPECT_EQ(sg.code, StatusCode::kInvalidArgument);
  EXPECT_STREQ(sg.message, sw.message);
  EXPECT_EQ(sg.expected, 9);
  params.channels = 15;
  EXPECT_STREQ(kernels::LayerNorm(testing_util::TestContext(), params, {2, 16}, in.data(), out.data()).message,
               "layernorm: params.channels != dims.channels");
}

}  // namespace
}  // namespace sqhoi::kernels
