// Every kernel variant of kernels/dispatch.hpp against the scalar reference
// kernels/ref, bit for bit: random shapes (channel counts off the vector
// widths, padding edges, stride-2 partial windows), every ResNet-18 conv
// geometry with fused ReLU and residual, requantization ties and saturation,
// -128 inputs, zero points -128 / 127, weights +-127, the int32 accumulator
// bound at K = 4608, and identical errors. Variants this build or CPU lacks
// are skipped with the reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "kernels/dispatch.hpp"
#include "kernels/ref/conv2d.hpp"
#include "kernels/ref/fully_connected.hpp"
#include "tests/kernels/random_quant.hpp"
#include "tests/kernels/tflite_oracle.hpp"
#include "tools/common/std_thread_parallel_for.hpp"

namespace sqhoi::kernels {
namespace {

using testing_util::RandomInt8;
using testing_util::RandomZeroPoint;
using testing_util::Uniform;

class Variant : public ::testing::TestWithParam<KernelVariant> {
 protected:
  void SetUp() override {
    if (!KernelVariantSupported(GetParam()))
      GTEST_SKIP() << KernelVariantName(GetParam()) << " is not built into this binary or not supported by this CPU";
    ASSERT_TRUE(SetKernelVariant(GetParam()).ok());
    ASSERT_EQ(ActiveKernelVariant(), GetParam());
  }
  void TearDown() override { ResetKernelVariant(); }
};

struct ConvCase {
  int32_t n = 1, h = 1, w = 1, cin = 1, cout = 1, kh = 1, kw = 1, stride_h = 1, stride_w = 1;
  ref::Padding pad;
  int32_t zp_in = 0, zp_out = 0;
  ref::ActivationRange act;
  std::vector<int8_t> input, filter, pad_values, residual;
  std::vector<int32_t> bias;
  std::vector<Requantizer> requant;
  bool use_pad_values = false, use_bias = true, use_residual = false;
  ref::AddQuant add;
  int32_t OutH() const { return (h + pad.top + pad.bottom - kh) / stride_h + 1; }
  int32_t OutW() const { return (w + pad.left + pad.right - kw) / stride_w + 1; }
  size_t OutSize() const { return static_cast<size_t>(n) * OutH() * OutW() * cout; }
  std::string Describe() const {
    return std::to_string(n) + "x" + std::to_string(h) + "x" + std::to_string(w) + "x" + std::to_string(cin) + " -> " +
           std::to_string(cout) + " k" + std::to_string(kh) + "x" + std::to_string(kw) + " s" +
           std::to_string(stride_h) + "," + std::to_string(stride_w) + " pad " + std::to_string(pad.top) +
           std::to_string(pad.left) + std::to_string(pad.bottom) + std::to_string(pad.right) + " zp " +
           std::to_string(zp_in) + "," + std::to_string(zp_out) + (use_pad_values ? " pad values" : "") +
           (use_residual ? " residual" : "");
  }
};

// Data and quantization biased toward the edges, as in test_conv2d.cpp.
void FillData(std::mt19937_64& rng, ConvCase& c) {
  c.zp_in = RandomZeroPoint(rng);
  c.zp_out = RandomZeroPoint(rng);
  c.input = RandomInt8(rng, static_cast<size_t>(c.n) * c.h * c.w * c.cin);
  c.filter = RandomInt8(rng, static_cast<size_t>(c.cout) * c.kh * c.kw * c.cin, -127, 127);
  c.use_pad_values = Uniform(rng, 0, 2) == 0;
  c.pad_values = RandomInt8(rng, static_cast<size_t>(c.cin));
  c.use_bias = Uniform(rng, 0, 4) != 0;
  const double typical = std::sqrt(static_cast<double>(c.kh * c.kw * c.cin)) * 100.0 * 70.0;
  c.bias.clear();
  c.requant.clear();
  for (int oc = 0; oc < c.cout; ++oc) {
    c.bias.push_back(Uniform(rng, -static_cast<int32_t>(typical), static_cast<int32_t>(typical)));
    c.requant.push_back(testing_util::RandomRequantizer(rng, typical));
  }
  switch (Uniform(rng, 0, 2)) {
    case 0: c.act = ref::FullRange<int8_t>(); break;
    case 1: c.act = {c.zp_out, 127}; break;  // fused ReLU
    default: {
      const int32_t a = Uniform(rng, -128, 127), b = Uniform(rng, -128, 127);
      c.act = {std::min(a, b), std::max(a, b)};
    }
  }
}

void AddResidual(std::mt19937_64& rng, ConvCase& c) {
  c.use_residual = true;
  const int32_t zp_res = RandomZeroPoint(rng), zp_sum = RandomZeroPoint(rng);
  const double s_conv = std::exp2(Uniform(rng, -80, -20) / 10.0), s_res = std::exp2(Uniform(rng, -80, -20) / 10.0);
  const double s_sum = std::max(s_conv, s_res) * std::exp2(Uniform(rng, -10, 20) / 10.0);
  const oracle::AddParams ap = oracle::MakeAddParams(s_conv, c.zp_out, s_res, zp_res, s_sum, zp_sum, 20);
  c.add = {c.zp_out, zp_res, zp_sum, 20, {ap.m1.multiplier, ap.m1.shift}, {ap.m2.multiplier, ap.m2.shift},
           {ap.m_out.multiplier, ap.m_out.shift}};
  c.residual = RandomInt8(rng, c.OutSize());
  c.act = Uniform(rng, 0, 1) ? ref::ActivationRange{zp_sum, 127} : ref::FullRange<int8_t>();
}

template <typename Fn>
Status CallConv(const ConvCase& c, std::vector<int8_t>& out, Fn conv) {
  out.assign(c.OutSize(), 0);
  const ref::Conv2dParams params{c.stride_h, c.stride_w, c.pad, c.act};
  const ref::Conv2dQuant quant{c.zp_in, c.zp_out, c.requant.data(), c.use_pad_values ? c.pad_values.data() : nullptr};
  const ref::Conv2dResidual residual{{c.residual.data(), MakeShape(c.n, c.OutH(), c.OutW(), c.cout)}, c.add};
  return conv(params, quant, TensorView<const int8_t>{c.input.data(), MakeShape(c.n, c.h, c.w, c.cin)},
              TensorView<const int8_t>{c.filter.data(), MakeShape(c.cout, c.kh, c.kw, c.cin)},
              TensorView<const int32_t>{c.use_bias ? c.bias.data() : nullptr, MakeShape(c.cout)},
              c.use_residual ? &residual : nullptr, TensorView<int8_t>{out.data(), MakeShape(c.n, c.OutH(), c.OutW(), c.cout)});
}

// A filter packed for `variant` into a 64-byte aligned buffer it owns.
struct PackedFilter {
  std::vector<uint8_t> storage;
  PackedConv2dFilter packed;
  Status status;
  PackedFilter(const ConvCase& c, KernelVariant variant) {
    const Shape shape = MakeShape(c.cout, c.kh, c.kw, c.cin);
    const int64_t bytes = PackedConv2dFilterBytes(variant, shape);
    storage.resize(static_cast<size_t>(bytes) + 64);
    uint8_t* aligned = storage.data() + (64 - reinterpret_cast<uintptr_t>(storage.data()) % 64) % 64;
    status = PackConv2dFilter(variant, {c.filter.data(), shape}, {c.use_bias ? c.bias.data() : nullptr, MakeShape(c.cout)},
                              c.zp_in, aligned, bytes, &packed);
  }
};

Status CallConvPacked(const ConvCase& c, const PackedConv2dFilter& packed, std::vector<int8_t>& out,
                      const ParallelFor* parallel) {
  const auto conv = [&](const ref::Conv2dParams& params, const ref::Conv2dQuant& quant, TensorView<const int8_t> input,
                        TensorView<const int8_t>, TensorView<const int32_t>, const ref::Conv2dResidual* residual,
                        TensorView<int8_t> output) {
    return kernels::Conv2dPacked(params, quant, input, packed, residual, output, parallel);
  };
  return CallConv(c, out, conv);
}

void ExpectSameOutput(const std::vector<int8_t>& want, const std::vector<int8_t>& got, const ConvCase& c,
                      const char* path) {
  ASSERT_EQ(want.size(), got.size());
  for (size_t i = 0; i < want.size(); ++i)
    ASSERT_EQ(int{got[i]}, int{want[i]}) << path << ": output element " << i << " (channel " << i % c.cout << ") of "
                                         << c.Describe();
}

// kernels::Conv2d, and Conv2dPacked on a filter packed for the active
// variant on one and on three threads, all equal ref::Conv2d.
void ExpectConvMatchesReference(const ConvCase& c) {
  std::vector<int8_t> want, got;
  const Status sw = CallConv(c, want, ref::Conv2d);
  const Status sg = CallConv(c, got, kernels::Conv2d);
  ASSERT_TRUE(sw.ok()) << sw.message << " in " << c.Describe();
  ASSERT_TRUE(sg.ok()) << sg.message << " in " << c.Describe();
  ExpectSameOutput(want, got, c, "Conv2d");
  const PackedFilter pf(c, ActiveKernelVariant());
  ASSERT_TRUE(pf.status.ok()) << pf.status.message << " in " << c.Describe();
  const Status sp = CallConvPacked(c, pf.packed, got, nullptr);
  ASSERT_TRUE(sp.ok()) << sp.message << " in " << c.Describe();
  ExpectSameOutput(want, got, c, "Conv2dPacked");
  tools::StdThreadParallelFor threads(3);
  const ParallelFor parallel = threads.get();
  const Status st = CallConvPacked(c, pf.packed, got, &parallel);
  ASSERT_TRUE(st.ok()) << st.message << " in " << c.Describe();
  ExpectSameOutput(want, got, c, "Conv2dPacked on 3 threads");
}

ConvCase RandomShape(std::mt19937_64& rng) {
  ConvCase c;
  c.n = Uniform(rng, 1, 2);
  c.kh = Uniform(rng, 1, 7);
  c.kw = Uniform(rng, 1, 7);
  c.stride_h = Uniform(rng, 1, 3);
  c.stride_w = Uniform(rng, 1, 3);
  c.pad = {Uniform(rng, 0, 3), Uniform(rng, 0, 3), Uniform(rng, 0, 3), Uniform(rng, 0, 3)};
  c.h = std::max(Uniform(rng, 1, 10), c.kh - c.pad.top - c.pad.bottom);
  c.w = std::max(Uniform(rng, 1, 10), c.kw - c.pad.left - c.pad.right);
  // Channel counts around the vector widths (4, 8, 16, 64 lanes / bytes).
  const int32_t widths[] = {1, 3, 4, 5, 7, 8, 15, 16, 17, 31, 33, 63, 64, 65};
  c.cin = widths[Uniform(rng, 0, 13)];
  c.cout = widths[Uniform(rng, 0, 13)];
  return c;
}

TEST_P(Variant, Conv2dMatchesReferenceOnRandomShapesPaddingStridesAndEdgeQuantization) {
  std::mt19937_64 rng(71);
  for (int i = 0; i < 400; ++i) {
    ConvCase c = RandomShape(rng);
    FillData(rng, c);
    ExpectConvMatchesReference(c);
  }
}

TEST_P(Variant, Conv2dFusedResidualMatchesReference) {
  std::mt19937_64 rng(72);
  for (int i = 0; i < 150; ++i) {
    ConvCase c = RandomShape(rng);
    FillData(rng, c);
    AddResidual(rng, c);
    ExpectConvMatchesReference(c);
  }
}

// The ResNet-18 conv geometries (spatial sizes reduced; depth and channels as
// in the model): stem 7x7/2 p3 with pad values, 3x3/1, 3x3/2, 1x1/2
// downsample, fused ReLU and fused residual, up to K = 3x3x512 = 4608.
TEST_P(Variant, Conv2dMatchesReferenceOnResNet18Geometries) {
  struct Geometry {
    int32_t h, cin, cout, k, stride, pad;
  };
  const Geometry geometries[] = {{23, 3, 64, 7, 2, 3},  {9, 64, 64, 3, 1, 1},   {9, 64, 128, 3, 2, 1},
                                 {8, 64, 128, 1, 2, 0}, {5, 128, 128, 3, 1, 1}, {6, 128, 256, 3, 2, 1},
                                 {4, 256, 512, 3, 2, 1}, {3, 512, 512, 3, 1, 1}, {4, 256, 512, 1, 2, 0}};
  std::mt19937_64 rng(73);
  for (const Geometry& g : geometries) {
    for (int variant = 0; variant < 3; ++variant) {  // plain + ReLU, pad values, residual
      ConvCase c;
      c.h = g.h, c.w = g.h + 1, c.cin = g.cin, c.cout = g.cout, c.kh = c.kw = g.k, c.stride_h = c.stride_w = g.stride;
      c.pad = {g.pad, g.pad, g.pad, g.pad};
      FillData(rng, c);
      c.use_pad_values = variant == 1;
      if (variant == 0) c.act = {c.zp_out, 127};
      if (variant == 2) AddResidual(rng, c);
      ExpectConvMatchesReference(c);
    }
  }
}

// 1x1 convs whose accumulators, by construction, hit exact rounding ties of
// both roundings (high-mul ties toward +inf, divide-by-POT ties away from
// zero) and saturate in the left shift: every input value, weights +-1,
// multiplier 2^30 (real 1/2) with right shifts 0..8, and left shifts to 30.
TEST_P(Variant, Conv2dRequantizationTiesAndSaturationMatchReference) {
  ConvCase c;
  c.h = 16, c.w = 16, c.cin = 1, c.cout = 40;  // 256 pixels: every int8 input value
  c.zp_in = 0, c.zp_out = 0;
  for (int i = 0; i < 256; ++i) c.input.push_back(static_cast<int8_t>(i - 128));
  for (int oc = 0; oc < c.cout; ++oc) {
    c.filter.push_back(static_cast<int8_t>(oc % 2 == 0 ? 1 : -1));
    c.bias.push_back(oc < 20 ? oc * 3 : (oc % 3 == 0 ? 1 << 22 : -(1 << 22)));
    // Channels 0..19: real 2^-(1 + r) (ties); 20..39: left shifts 10..29 saturating.
    c.requant.push_back(oc < 20 ? Requantizer{1 << 30, -(oc / 2 % 9)} : Requantizer{(1 << 30) + oc, 10 + (oc - 20)});
  }
  ExpectConvMatchesReference(c);
  c.zp_out = 127, c.act = {-128, 127};
  ExpectConvMatchesReference(c);
  c.zp_out = -128;
  ExpectConvMatchesReference(c);
}

// Worst-case accumulators at the depth limit of the SIMD variants: -128 inputs
// with zero point 127 (offset -255) or 127 inputs with zero point -128 (+255),
// weights all +127 or all -127 (and -128, outside the contract, bound still
// holds), bias filling what the bound leaves.
TEST_P(Variant, Conv2dAccumulatorExtremesAtK4608MatchReference) {
  for (int trial = 0; trial < 4; ++trial) {
    ConvCase c;
    c.h = 3, c.w = 3, c.cin = 512, c.cout = 17, c.kh = c.kw = 3, c.pad = {1, 1, 1, 1};
    const bool low = trial % 2 == 0;
    c.zp_in = low ? 127 : -128;
    c.input.assign(static_cast<size_t>(c.h) * c.w * c.cin, static_cast<int8_t>(low ? -128 : 127));
    const int8_t weight = static_cast<int8_t>(trial < 2 ? 127 : -128);
    c.filter.assign(static_cast<size_t>(c.cout) * 9 * 512, weight);
    for (int oc = 0; oc < c.cout; ++oc) {
      if (oc % 2) c.filter[static_cast<size_t>(oc) * 9 * 512 + 7] = static_cast<int8_t>(-weight);
      const int64_t room = INT32_MAX - int64_t{4608} * 255 * 128;
      c.bias.push_back(static_cast<int32_t>(oc % 3 == 0 ? room : (oc % 3 == 1 ? -room : 0)));
      c.requant.push_back({(1 << 30) + 12345 * oc, -(oc % 31)});
    }
    ExpectConvMatchesReference(c);
  }
}

TEST_P(Variant, Conv2dReturnsTheReferenceErrors) {
  std::mt19937_64 rng(74);
  ConvCase c;
  c.h = 5, c.w = 5, c.cin = 8, c.cout = 4, c.kh = c.kw = 3;
  FillData(rng, c);
  std::vector<int8_t> want, got;
  // Accumulator bound exceeded by one bias step; then a wrong output height.
  c.bias[2] = static_cast<int32_t>(INT32_MAX - int64_t{72} * ref::MaxAbsOffset<int8_t>(c.zp_in) * 128 + 1);
  c.use_bias = true;
  const Status sw = CallConv(c, want, ref::Conv2d), sg = CallConv(c, got, kernels::Conv2d);
  EXPECT_EQ(sg.code, StatusCode::kUnsupported);
  EXPECT_EQ(sg.code, sw.code);
  EXPECT_STREQ(sg.message, sw.message);
  EXPECT_EQ(sg.found, sw.found);
  c.bias[2] = 0;
  std::vector<int8_t> out(100);
  const ref::Conv2dQuant quant{c.zp_in, c.zp_out, c.requant.data(), nullptr};
  const Status bad = kernels::Conv2d({}, quant, {c.input.data(), MakeShape(1, 5, 5, 8)}, {c.filter.data(), MakeShape(4, 3, 3, 8)},
                                     {c.bias.data(), MakeShape(4)}, nullptr, {out.data(), MakeShape(1, 4, 3, 4)});
  EXPECT_EQ(bad.code, StatusCode::kInvalidArgument);
  EXPECT_STREQ(bad.message, "conv2d: output height");
  EXPECT_EQ(bad.expected, 3);
  EXPECT_EQ(bad.found, 4);
}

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

template <typename Fn>
Status CallFc(const FcCase& c, std::vector<int8_t>& out, Fn fc) {
  out.assign(static_cast<size_t>(c.m) * c.n, 0);
  return fc(ref::FullyConnectedParams{c.act}, ref::FullyConnectedQuant{c.zp_in, c.zp_out, c.requant.data()},
            TensorView<const int8_t>{c.input.data(), MakeShape(c.m, c.k)},
            TensorView<const int8_t>{c.weights.data(), MakeShape(c.n, c.k)},
            TensorView<const int32_t>{c.use_bias ? c.bias.data() : nullptr, MakeShape(c.n)},
            TensorView<int8_t>{out.data(), MakeShape(c.m, c.n)});
}

void ExpectFcMatchesReference(const FcCase& c) {
  std::vector<int8_t> want, got;
  const Status sw = CallFc(c, want, ref::FullyConnected), sg = CallFc(c, got, kernels::FullyConnected);
  ASSERT_TRUE(sw.ok()) << sw.message;
  ASSERT_TRUE(sg.ok()) << sg.message;
  for (size_t i = 0; i < want.size(); ++i)
    ASSERT_EQ(int{got[i]}, int{want[i]}) << "element " << i << " of M=" << c.m << " K=" << c.k << " N=" << c.n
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

TEST_P(Variant, FullyConnectedReturnsTheReferenceErrors) {
  std::mt19937_64 rng(77);
  FcCase c = RandomFc(rng, 2, 16, 3);
  c.requant[1].shift = 31;
  std::vector<int8_t> want, got;
  const Status sw = CallFc(c, want, ref::FullyConnected), sg = CallFc(c, got, kernels::FullyConnected);
  EXPECT_EQ(sg.code, StatusCode::kInvalidArgument);
  EXPECT_STREQ(sg.message, sw.message);
}

INSTANTIATE_TEST_SUITE_P(AllVariants, Variant,
                         ::testing::Values(KernelVariant::kScalar, KernelVariant::kAvx2, KernelVariant::kAvx512Vnni,
                                           KernelVariant::kNeonDot),
                         [](const ::testing::TestParamInfo<KernelVariant>& info) {
                           std::string name = KernelVariantName(info.param);
                           name.erase(std::remove(name.begin(), name.end(), '-'), name.end());
                           return name;
                         });

TEST(KernelVariantSelection, ScalarIsAlwaysSupportedAndTheBestIsSupported) {
  EXPECT_TRUE(KernelVariantSupported(KernelVariant::kScalar));
  EXPECT_TRUE(KernelVariantSupported(BestKernelVariant()));
  ResetKernelVariant();
  EXPECT_EQ(ActiveKernelVariant(), BestKernelVariant());
  ASSERT_TRUE(SetKernelVariant(KernelVariant::kScalar).ok());
  EXPECT_EQ(ActiveKernelVariant(), KernelVariant::kScalar);
  ResetKernelVariant();
}

TEST(KernelVariantSelection, UnsupportedVariantIsRefusedAndNothingChanges) {
  ResetKernelVariant();
  const KernelVariant before = ActiveKernelVariant();
#if defined(__x86_64__)
  const KernelVariant foreign = KernelVariant::kNeonDot;
#else
  const KernelVariant foreign = KernelVariant::kAvx512Vnni;
#endif
  EXPECT_FALSE(KernelVariantSupported(foreign));
  const Status s = SetKernelVariant(foreign);
  EXPECT_EQ(s.code, StatusCode::kUnsupported);
  EXPECT_EQ(ActiveKernelVariant(), before);
}

#if defined(__x86_64__)
// This build machine has AVX-512 VNNI; on one that does not, the check is moot.
TEST(KernelVariantSelection, DetectionPicksVnniWhenTheCpuHasIt) {
  if (!__builtin_cpu_supports("avx512vnni") || !__builtin_cpu_supports("avx512bw"))
    GTEST_SKIP() << "CPU without AVX-512 VNNI";
  EXPECT_EQ(BestKernelVariant(), KernelVariant::kAvx512Vnni);
  EXPECT_TRUE(KernelVariantSupported(KernelVariant::kAvx2));
}
#endif

}  // namespace
}  // namespace sqhoi::kernels
