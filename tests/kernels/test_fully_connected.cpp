// Fully connected int8 (int8 and int16 outputs) bit for bit against a straightforward TFLite
// FullyConnected (per-channel) written here, plus the K = 2048 bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "kernels/fully_connected/fully_connected_ref.hpp"
#include "tests/kernels/random_quant.hpp"
#include "tests/kernels/tflite_oracle.hpp"

namespace sqhoi::ref {
namespace {

using testing_util::RandomInt8;
using testing_util::RandomZeroPoint;
using testing_util::Uniform;

struct FcCase {
  int32_t m, n, k, zp_in, zp_out;
  ActivationRange act;
  std::vector<int8_t> x, w;
  std::vector<int32_t> bias;
  std::vector<Requantizer> requant;
  bool use_bias = true;
};

// TFLite reference_integer_ops::FullyConnected with per-channel multipliers.
std::vector<int8_t> OracleFc(const FcCase& c) {
  std::vector<int8_t> out(static_cast<size_t>(c.m) * c.n);
  for (int i = 0; i < c.m; ++i)
    for (int j = 0; j < c.n; ++j) {
      int64_t acc = c.use_bias ? c.bias[j] : 0;
      for (int t = 0; t < c.k; ++t) acc += int64_t{c.x[static_cast<size_t>(i) * c.k + t] - c.zp_in} * c.w[static_cast<size_t>(j) * c.k + t];
      const int64_t y = int64_t{oracle::Apply(testing_util::ToOracle(c.requant[j]), acc)} + c.zp_out;
      out[static_cast<size_t>(i) * c.n + j] = static_cast<int8_t>(std::clamp<int64_t>(y, c.act.min, c.act.max));
    }
  return out;
}

Status RunFc(const FcCase& c, std::vector<int8_t>& out) {
  out.assign(static_cast<size_t>(c.m) * c.n, 0);
  return FullyConnected({c.act}, {c.zp_in, c.zp_out, c.requant.data()}, {c.x.data(), MakeShape(c.m, c.k)},
                        {c.w.data(), MakeShape(c.n, c.k)}, {c.use_bias ? c.bias.data() : nullptr, MakeShape(c.n)},
                        {out.data(), MakeShape(c.m, c.n)});
}

FcCase RandomFc(std::mt19937_64& rng, int32_t max_k) {
  FcCase c;
  c.m = Uniform(rng, 1, 6);
  c.n = Uniform(rng, 1, 24);
  c.k = Uniform(rng, 1, max_k);
  c.zp_in = RandomZeroPoint(rng);
  c.zp_out = RandomZeroPoint(rng);
  c.x = RandomInt8(rng, static_cast<size_t>(c.m) * c.k);
  c.w = RandomInt8(rng, static_cast<size_t>(c.n) * c.k, -127, 127);
  c.use_bias = Uniform(rng, 0, 4) != 0;
  const double typical = std::sqrt(static_cast<double>(c.k)) * 100.0 * 70.0;
  for (int j = 0; j < c.n; ++j) {
    c.bias.push_back(Uniform(rng, -static_cast<int32_t>(typical), static_cast<int32_t>(typical)));
    c.requant.push_back(testing_util::RandomRequantizer(rng, typical));
  }
  c.act = Uniform(rng, 0, 1) ? FullRange<int8_t>() : ActivationRange{c.zp_out, 127};
  return c;
}

TEST(FullyConnected, MatchesTfliteFormulaOnRandomShapesAndEdgeQuantization) {
  std::mt19937_64 rng(21);
  for (int i = 0; i < 2000; ++i) {
    const FcCase c = RandomFc(rng, i % 10 == 0 ? 2048 : 64);
    std::vector<int8_t> got;
    const Status s = RunFc(c, got);
    ASSERT_TRUE(s.ok()) << s.message;
    ASSERT_EQ(got, OracleFc(c)) << "m " << c.m << " n " << c.n << " k " << c.k << " zp " << c.zp_in << "," << c.zp_out;
  }
}

// int16 output (hand parameters): the same accumulator and requantizer as the
// int8 path, clamped to int16 instead; output scales 256x finer than int8's.
TEST(FullyConnected, Int16OutputMatchesTfliteFormulaAndSaturates) {
  std::mt19937_64 rng(23);
  for (int i = 0; i < 500; ++i) {
    FcCase c = RandomFc(rng, i % 10 == 0 ? 2048 : 64);
    c.zp_out = 0;
    for (Requantizer& r : c.requant) r = QuantizeMultiplier(static_cast<float>(std::ldexp(static_cast<double>(r.multiplier), r.shift - 31) * 256.0));
    c.act = i % 7 == 0 ? ActivationRange{-300, 300} : FullRange<int16_t>();
    std::vector<int16_t> got(static_cast<size_t>(c.m) * c.n);
    const Status s = FullyConnected({c.act}, {c.zp_in, c.zp_out, c.requant.data()}, {c.x.data(), MakeShape(c.m, c.k)},
                                    {c.w.data(), MakeShape(c.n, c.k)},
                                    {c.use_bias ? c.bias.data() : nullptr, MakeShape(c.n)}, {got.data(), MakeShape(c.m, c.n)});
    ASSERT_TRUE(s.ok()) << s.message;
    for (int a = 0; a < c.m; ++a)
      for (int j = 0; j < c.n; ++j) {
        int64_t acc = c.use_bias ? c.bias[j] : 0;
        for (int t = 0; t < c.k; ++t) acc += int64_t{c.x[static_cast<size_t>(a) * c.k + t] - c.zp_in} * c.w[static_cast<size_t>(j) * c.k + t];
        const int64_t y = int64_t{oracle::Apply(testing_util::ToOracle(c.requant[j]), acc)} + c.zp_out;
        ASSERT_EQ(got[static_cast<size_t>(a) * c.n + j], std::clamp<int64_t>(y, c.act.min, c.act.max)) << i;
      }
  }
  // An int8 activation range is fine for int16; one outside int16 is rejected.
  FcCase c = RandomFc(rng, 8);
  std::vector<int16_t> out(static_cast<size_t>(c.m) * c.n);
  const Status s = FullyConnected({{-40000, 40000}}, {c.zp_in, 0, c.requant.data()}, {c.x.data(), MakeShape(c.m, c.k)},
                                  {c.w.data(), MakeShape(c.n, c.k)}, {c.bias.data(), MakeShape(c.n)},
                                  {out.data(), MakeShape(c.m, c.n)});
  EXPECT_STREQ(s.message, "fully connected: activation range outside the output type");
}

// At the bound: products K * 255 * 128 plus bias = 2^31 - 1 exactly, for the
// FFN's K = 2048 and the superquadric head's K = N * d = 8 * 512 = 4096.
TEST(FullyConnected, AccumulatorBoundAtK2048And4096IsExactAndEnforced) {
  ASSERT_EQ(int64_t{2048} * 255 * 128, 66846720);
  for (const int32_t k : {2048, 4096}) {
    FcCase c;
    c.m = 2, c.n = 2, c.k = k, c.zp_in = -128, c.zp_out = 0, c.act = FullRange<int8_t>();
    c.x.assign(static_cast<size_t>(2 * k), 127);
    std::fill(c.x.begin() + k, c.x.end(), static_cast<int8_t>(-128));  // row 1: x - zp = 0
    c.w.assign(static_cast<size_t>(2 * k), -128);
    const int64_t headroom = INT32_MAX - int64_t{k} * 255 * 128;
    c.bias = {static_cast<int32_t>(-headroom), static_cast<int32_t>(headroom)};
    c.requant.assign(2, QuantizeMultiplier(100.0f / 2147483647.0f));
    std::vector<int8_t> got;
    ASSERT_TRUE(RunFc(c, got).ok());
    EXPECT_EQ(got, OracleFc(c));
    EXPECT_EQ(got[0], -100);  // acc = -(2^31 - 1)
    c.bias[0] -= 1;
    const Status over = RunFc(c, got);
    EXPECT_EQ(over.code, StatusCode::kUnsupported);
    EXPECT_EQ(over.found, int64_t{INT32_MAX} + 1);
  }
}

TEST(FullyConnected, RejectsBadShapesWithSpecificErrors) {
  std::mt19937_64 rng(22);
  FcCase c = RandomFc(rng, 8);
  c.k = 8;
  c.x.resize(static_cast<size_t>(c.m) * 8);
  c.w.resize(static_cast<size_t>(c.n) * 8);
  std::vector<int8_t> out(static_cast<size_t>(c.m) * c.n);
  const FullyConnectedQuant q{c.zp_in, c.zp_out, c.requant.data()};
  Status s = FullyConnected({c.act}, q, {c.x.data(), MakeShape(c.m, 8)}, {c.w.data(), MakeShape(c.n, 7)},
                            {c.bias.data(), MakeShape(c.n)}, {out.data(), MakeShape(c.m, c.n)});
  EXPECT_STREQ(s.message, "fully connected: weights depth differs from input depth");
  EXPECT_EQ(s.expected, 8);
  EXPECT_EQ(s.found, 7);
  s = FullyConnected({c.act}, q, {c.x.data(), MakeShape(c.m, 8)}, {c.w.data(), MakeShape(c.n, 8)},
                     {c.bias.data(), MakeShape(c.n)}, {out.data(), MakeShape(c.m, c.n + 1)});
  EXPECT_STREQ(s.message, "fully connected: output shape must be [M][N]");
  s = FullyConnected({c.act}, q, {c.x.data(), MakeShape(c.m, 8)}, {c.w.data(), MakeShape(c.n, 8)},
                     {c.bias.data(), MakeShape(c.n + 1)}, {out.data(), MakeShape(c.m, c.n)});
  EXPECT_STREQ(s.message, "fully connected: bias shape must be [N]");
}

}  // namespace
}  // namespace sqhoi::ref
