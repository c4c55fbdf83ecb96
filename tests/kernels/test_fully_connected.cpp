// Fully connected, every path. The int8 reference (int8 and int16 outputs)
// bit for bit against a straightforward TFLite FullyConnected (per-channel)
// written here, plus the K = 2048 bound; every kernel variant
// (kernels::FullyConnected and FullyConnectedPacked) against the reference
// on random and model shapes, int16 outputs and errors; int16 inputs (16x8)
// on every variant; packed weights read in place. Variants this build or CPU
// lacks are skipped with the reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "kernels/kernels.hpp"
#include "kernels/fully_connected/fully_connected_ref.hpp"
#include "tests/kernels/random_quant.hpp"
#include "tests/kernels/tflite_oracle.hpp"
#include "tests/kernels/variant_test.hpp"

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

namespace sqhoi::kernels {
namespace {

using testing_util::CpuRunsVnni;
using testing_util::PackedFilter;
using testing_util::RandomInt16;
using testing_util::RandomInt8;
using testing_util::RandomZeroPoint;
using testing_util::Uniform;
using testing_util::UniformInt8;

// ---- Every variant of kernels::FullyConnected against the reference ---------

SQHOI_KERNEL_VARIANT_SUITE(Variant);

struct FcCase {
  int32_t m = 1, k = 1, n = 1, zp_in = 0, zp_out = 0;
  ref::ActivationRange act;
  std::vector<int8_t> input, weights;
  std::vector<int32_t> bias;
  std::vector<Requantizer> requant;
  bool use_bias = true;
};

FcCase RandomFc(std::mt19937_64& rng, int32_t m, int32_t k, int32_t n) {
  FcCase c;
  c.m = m, c.k = k, c.n = n;
  c.zp_in = RandomZeroPoint(rng);
  c.zp_out = RandomZeroPoint(rng);
  c.input = RandomInt8(rng, static_cast<size_t>(m) * k);
  c.weights = RandomInt8(rng, static_cast<size_t>(n) * k, -127, 127);
  c.use_bias = Uniform(rng, 0, 4) != 0;
  const double typical = std::sqrt(static_cast<double>(k)) * 100.0 * 70.0;
  for (int j = 0; j < n; ++j) {
    c.bias.push_back(Uniform(rng, -static_cast<int32_t>(typical), static_cast<int32_t>(typical)));
    c.requant.push_back(testing_util::RandomRequantizer(rng, typical));
  }
  c.act = Uniform(rng, 0, 1) ? ref::ActivationRange{c.zp_out, 127} : ref::FullRange<int8_t>();
  return c;
}

// ref and kernels FullyConnected each have an int8- and an int16-output overload.
constexpr auto kRefFc = [](const auto&... args) { return ref::FullyConnected(args...); };
constexpr auto kBestFc = [](const auto&... args) { return kernels::FullyConnected(testing_util::TestContext(), args...); };

template <typename TOut, typename Fn>
Status CallFc(const FcCase& c, std::vector<TOut>& out, Fn fc) {
  out.assign(static_cast<size_t>(c.m) * c.n, 0);
  return fc(ref::FullyConnectedParams{c.act}, ref::FullyConnectedQuant{c.zp_in, c.zp_out, c.requant.data()},
            TensorView<const int8_t>{c.input.data(), MakeShape(c.m, c.k)},
            TensorView<const int8_t>{c.weights.data(), MakeShape(c.n, c.k)},
            TensorView<const int32_t>{c.use_bias ? c.bias.data() : nullptr, MakeShape(c.n)},
            TensorView<TOut>{out.data(), MakeShape(c.m, c.n)});
}

// kernels::FullyConnected and FullyConnectedPacked (weights packed as a
// [N][1][1][K] filter for the active variant) both equal ref.
void ExpectFcMatchesReference(const FcCase& c) {
  std::vector<int8_t> want, got;
  const Status sw = CallFc(c, want, kRefFc), sg = CallFc(c, got, kBestFc);
  ASSERT_TRUE(sw.ok()) << sw.message;
  ASSERT_TRUE(sg.ok()) << sg.message;
  for (size_t i = 0; i < want.size(); ++i)
    ASSERT_EQ(int{got[i]}, int{want[i]}) << "element " << i << " of M=" << c.m << " K=" << c.k << " N=" << c.n
                                         << " zp " << c.zp_in << "," << c.zp_out;
  const PackedFilter pf(ActiveKernelVariant(), {c.weights.data(), MakeShape(c.n, 1, 1, c.k)},
                        {c.use_bias ? c.bias.data() : nullptr, MakeShape(c.n)}, c.zp_in);
  ASSERT_TRUE(pf.status.ok()) << pf.status.message;
  const PackedConv2dFilter& packed = pf.packed;
  const auto fc = [&](const ref::FullyConnectedParams& params, const ref::FullyConnectedQuant& quant,
                      TensorView<const int8_t> input, TensorView<const int8_t>, TensorView<const int32_t>,
                      TensorView<int8_t> output) { return kernels::FullyConnectedPacked(testing_util::TestContext(), params, quant, input, packed, output); };
  const Status sp = CallFc(c, got, fc);
  ASSERT_TRUE(sp.ok()) << sp.message;
  for (size_t i = 0; i < want.size(); ++i)
    ASSERT_EQ(int{got[i]}, int{want[i]}) << "packed: element " << i << " of M=" << c.m << " K=" << c.k << " N=" << c.n
                                         << " zp " << c.zp_in << "," << c.zp_out;
}

TEST_P(Variant, FullyConnectedMatchesReferenceOnRandomShapes) {
  std::mt19937_64 rng(75);
  for (int i = 0; i < 300; ++i) {
    const int32_t m = Uniform(rng, 1, 9), k = Uniform(rng, 1, 300), n = Uniform(rng, 1, 70);
    ExpectFcMatchesReference(RandomFc(rng, m, k, n));
  }
}

// The model's linear layers (tokens x in -> out): attention projections,
// FFN, the superquadric head at K = 4096, a channel count past one block
// (257 > 256), and K = 5000 beyond the SIMD depth limit (scalar fallback).
TEST_P(Variant, FullyConnectedMatchesReferenceOnModelShapes) {
  std::mt19937_64 rng(76);
  const int32_t shapes[][3] = {{9, 512, 512}, {5, 512, 2048}, {5, 2048, 512}, {2, 4096, 21}, {3, 64, 257}, {2, 5000, 7}};
  for (const auto& s : shapes) ExpectFcMatchesReference(RandomFc(rng, s[0], s[1], s[2]));
}

// int16 output (the hand head and theta_raw): output scales 256x finer than
// int8's, so results spread over int16 and saturate at both ends; zero point 0
// (int16 tensors are symmetric) and nonzero, full and narrow clamps.
TEST_P(Variant, FullyConnectedInt16OutputMatchesReference) {
  std::mt19937_64 rng(78);
  const int32_t model_shapes[][3] = {{4, 128, 488}, {1, 512, 11}, {4, 512, 1952}, {1, 4096, 11}, {2, 5000, 7}};
  for (int i = 0; i < 205; ++i) {
    FcCase c = i < 200 ? RandomFc(rng, Uniform(rng, 1, 9), Uniform(rng, 1, 300), Uniform(rng, 1, 70))
                       : RandomFc(rng, model_shapes[i - 200][0], model_shapes[i - 200][1], model_shapes[i - 200][2]);
    for (Requantizer& r : c.requant) r.shift = std::min(r.shift + 8, 30);  // 256x finer output scale
    c.zp_out = i % 3 == 0 ? Uniform(rng, -32768, 32767) : 0;
    c.act = i % 5 == 0 ? ref::ActivationRange{std::max(c.zp_out, -32768), 32767}   // ReLU
            : i % 7 == 0 ? ref::ActivationRange{-300, 300}
                         : ref::FullRange<int16_t>();
    std::vector<int16_t> want, got;
    const Status sw = CallFc(c, want, kRefFc), sg = CallFc(c, got, kBestFc);
    ASSERT_TRUE(sw.ok()) << sw.message;
    ASSERT_TRUE(sg.ok()) << sg.message;
    for (size_t e = 0; e < want.size(); ++e)
      ASSERT_EQ(int{got[e]}, int{want[e]}) << "case " << i << " element " << e << " of M=" << c.m << " K=" << c.k
                                           << " N=" << c.n << " zp " << c.zp_in << "," << c.zp_out;
  }
  // A clamp outside int16 is the reference's error, not a wrapped store.
  FcCase bad = RandomFc(rng, 2, 16, 3);
  bad.act = {-40000, 40000};
  std::vector<int16_t> want, got;
  const Status sw = CallFc(bad, want, kRefFc), sg = CallFc(bad, got, kBestFc);
  EXPECT_EQ(sg.code, StatusCode::kInvalidArgument);
  EXPECT_STREQ(sg.message, sw.message);
}

TEST_P(Variant, FullyConnectedReturnsTheReferenceErrors) {
  std::mt19937_64 rng(77);
  FcCase c = RandomFc(rng, 2, 16, 3);
  c.requant[1].shift = 31;
  std::vector<int8_t> want, got;
  const Status sw = CallFc(c, want, kRefFc), sg = CallFc(c, got, kBestFc);
  EXPECT_EQ(sg.code, StatusCode::kInvalidArgument);
  EXPECT_STREQ(sg.message, sw.message);
}

// ---- 16x8: int16 activations, int8 weights ---------------------------------

SQHOI_KERNEL_VARIANT_SUITE(Variant16x8);

TEST_P(Variant16x8, FullyConnectedInt16InputMatchesReference) {
  std::mt19937_64 rng(1606);
  for (int i = 0; i < 60; ++i) {
    const int32_t m = Uniform(rng, 1, 20), k = Uniform(rng, 1, 700), n = Uniform(rng, 1, 70);
    const std::vector<int16_t> x = RandomInt16(rng, static_cast<size_t>(m) * k);
    const std::vector<int8_t> w = RandomInt8(rng, static_cast<size_t>(n) * k, -127, 127);
    std::vector<int32_t> bias(n);
    std::vector<Requantizer> requant(n);
    const bool int16_out = i % 2 == 0;
    const double typical = std::sqrt(static_cast<double>(k)) * 70.0 * 16000.0;
    for (int32_t j = 0; j < n; ++j) {
      bias[j] = Uniform(rng, -1000000, 1000000);
      requant[j] = testing_util::RandomRequantizer(rng, typical / (int16_out ? 256.0 : 1.0));
    }
    const int32_t zp_out = int16_out ? 0 : RandomZeroPoint(rng);
    const ref::FullyConnectedParams params{
        int16_out ? ref::ActivationRange{i % 4 ? -32768 : 0, 32767} : ref::ActivationRange{zp_out, 127}};
    const ref::FullyConnectedQuant quant{0, zp_out, requant.data()};
    const TensorView<const int16_t> in{x.data(), MakeShape(m, k)};
    const TensorView<const int8_t> wv{w.data(), MakeShape(n, k)};
    const TensorView<const int32_t> bv{bias.data(), MakeShape(n)};
    const std::string what = "M " + std::to_string(m) + " K " + std::to_string(k) + " N " + std::to_string(n);
    if (int16_out) {
      std::vector<int16_t> want(static_cast<size_t>(m) * n), got(want.size(), 0x5555);
      ASSERT_TRUE(ref::FullyConnected(params, quant, in, wv, bv, {want.data(), MakeShape(m, n)}).ok()) << what;
      ASSERT_TRUE(kernels::FullyConnected(testing_util::TestContext(), params, quant, in, wv, bv, {got.data(), MakeShape(m, n)}).ok()) << what;
      ASSERT_EQ(want, got) << what;
    } else {
      std::vector<int8_t> want(static_cast<size_t>(m) * n), got(want.size(), 0x55);
      ASSERT_TRUE(ref::FullyConnected(params, quant, in, wv, bv, {want.data(), MakeShape(m, n)}).ok()) << what;
      ASSERT_TRUE(kernels::FullyConnected(testing_util::TestContext(), params, quant, in, wv, bv, {got.data(), MakeShape(m, n)}).ok()) << what;
      ASSERT_EQ(want, got) << what;
    }
  }
}

// ---- Packed weights read in place ------------------------------------------

// Packed weights read in place (kernels::PackedConv2dFilterAt, as the runtime
// reads a model package's packed weights): FullyConnectedPacked (int8 and
// int16 outputs) runs the packed microkernel whatever variant is active and
// equals the reference bit for bit, and where the CPU cannot run the layout
// it refuses (there are no original weights to fall back to).
SQHOI_KERNEL_VARIANT_SUITE(PackedInPlace);

// The int16-output head (hand parameters) through the packed microkernel.
TEST_P(PackedInPlace, FullyConnectedInt8AndInt16OutputsMatchTheReference) {
  std::mt19937_64 rng(93);
  const int32_t m = 3, k = 70, n = 37, zp_in = -11;
  const std::vector<int8_t> input = UniformInt8(rng, static_cast<size_t>(m) * k, -128, 127);
  const std::vector<int8_t> weights = UniformInt8(rng, static_cast<size_t>(n) * k, -127, 127);
  std::vector<int32_t> bias;
  std::vector<Requantizer> requant;
  for (int j = 0; j < n; ++j) bias.push_back(j * 97 - 1500), requant.push_back({(1 << 30) + 4099 * j, -2 - j % 4});
  const Shape as_filter = MakeShape(n, 1, 1, k);
  const PackedFilter p(KernelVariant::kAvx512Vnni, {weights.data(), as_filter}, {bias.data(), MakeShape(n)}, zp_in);
  EXPECT_TRUE(p.status.ok()) << p.status.message;
  PackedConv2dFilter view;
  ASSERT_TRUE(PackedConv2dFilterAt(KernelVariant::kAvx512Vnni, as_filter, {bias.data(), MakeShape(n)}, zp_in, p.bytes.data,
                                   p.size, &view)
                  .ok());
  const TensorView<const int8_t> x{input.data(), MakeShape(m, k)};
  const TensorView<const int8_t> w{weights.data(), MakeShape(n, k)};
  const TensorView<const int32_t> b{bias.data(), MakeShape(n)};
  // int8 (zero point 3) and int16 (zero point 0) outputs.
  const auto expect_matches_reference = [&]<typename TOut>(TOut, int32_t zp_out) {
    const ref::FullyConnectedQuant quant{zp_in, zp_out, requant.data()};
    std::vector<TOut> want(static_cast<size_t>(m) * n), got(want.size());
    ASSERT_TRUE(ref::FullyConnected({ref::FullRange<TOut>()}, quant, x, w, b, {want.data(), MakeShape(m, n)}).ok());
    const Status s = FullyConnectedPacked(testing_util::TestContext(), {ref::FullRange<TOut>()}, quant, x, view,
                                          {got.data(), MakeShape(m, n)});
    if (CpuRunsVnni()) {
      ASSERT_TRUE(s.ok()) << s.message;
      EXPECT_EQ(got, want);
    } else {
      EXPECT_EQ(s.code, StatusCode::kUnsupported);
      EXPECT_STREQ(s.message,
                   "fully connected packed: this CPU cannot run the packed layout and there are no original weights");
    }
  };
  expect_matches_reference(int8_t{}, 3);
  expect_matches_reference(int16_t{}, 0);
}

}  // namespace
}  // namespace sqhoi::kernels
