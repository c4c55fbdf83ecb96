// Every kernel variant of kernels/kernels.hpp against the scalar reference
// kernels/ref, bit for bit: random shapes (channel counts off the vector
// widths, padding edges, stride-2 partial windows), every ResNet-18 conv
// geometry with fused ReLU and residual, requantization ties and saturation,
// -128 inputs, zero points -128 / 127, weights +-127, the int32 accumulator
// bound at K = 4608, and identical errors. Variants this build or CPU lacks
// are skipped with the reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "kernels/kernels.hpp"
#include "kernels/conv2d/conv2d_ref.hpp"
#include "kernels/fully_connected/fully_connected_ref.hpp"
#include "kernels/fixedpoint/fixed_point_math.hpp"
#include "kernels/softmax/softmax_params.hpp"
#include "tests/kernels/random_quant.hpp"
#include "tests/kernels/tflite_oracle.hpp"
#include "tests/kernels/variant_test.hpp"
#include "tools/common/std_thread_parallel_for.hpp"

namespace sqhoi::kernels {
namespace {

using testing_util::RandomInt8;
using testing_util::RandomZeroPoint;
using testing_util::Uniform;

class Variant : public testing_util::KernelVariantTest {};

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

// ref::Conv2d's int8 overload (it has 16x8 overloads too).
const auto RefConv2d = [](const auto&... args) { return ref::Conv2d(args...); };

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

// kernels::Conv2d, optionally with a ParallelFor.
Status CallConvDispatch(const ConvCase& c, std::vector<int8_t>& out, const ParallelFor* parallel = nullptr) {
  const auto conv = [&](const ref::Conv2dParams& params, const ref::Conv2dQuant& quant, TensorView<const int8_t> input,
                        TensorView<const int8_t> filter, TensorView<const int32_t> bias,
                        const ref::Conv2dResidual* residual, TensorView<int8_t> output) {
    return kernels::Conv2d(testing_util::TestContext(parallel), params, quant, input, filter, bias, residual, output);
  };
  return CallConv(c, out, conv);
}

Status CallConvPacked(const ConvCase& c, const PackedConv2dFilter& packed, std::vector<int8_t>& out,
                      const ParallelFor* parallel) {
  const auto conv = [&](const ref::Conv2dParams& params, const ref::Conv2dQuant& quant, TensorView<const int8_t> input,
                        TensorView<const int8_t>, TensorView<const int32_t>, const ref::Conv2dResidual* residual,
                        TensorView<int8_t> output) {
    return kernels::Conv2dPacked(testing_util::TestContext(parallel), params, quant, input, packed, residual, output);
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

// kernels::Conv2d and Conv2dPacked (filter packed for the active variant),
// each on one and on three threads, all equal ref::Conv2d.
void ExpectConvMatchesReference(const ConvCase& c) {
  std::vector<int8_t> want, got;
  const Status sw = CallConv(c, want, RefConv2d);
  const Status sg = CallConvDispatch(c, got);
  ASSERT_TRUE(sw.ok()) << sw.message << " in " << c.Describe();
  ASSERT_TRUE(sg.ok()) << sg.message << " in " << c.Describe();
  ExpectSameOutput(want, got, c, "Conv2d");
  tools::StdThreadParallelFor threads(3);
  const ParallelFor parallel = threads.get();
  const Status s3 = CallConvDispatch(c, got, &parallel);
  ASSERT_TRUE(s3.ok()) << s3.message << " in " << c.Describe();
  ExpectSameOutput(want, got, c, "Conv2d on 3 threads");
  const PackedFilter pf(c, ActiveKernelVariant());
  ASSERT_TRUE(pf.status.ok()) << pf.status.message << " in " << c.Describe();
  const Status sp = CallConvPacked(c, pf.packed, got, nullptr);
  ASSERT_TRUE(sp.ok()) << sp.message << " in " << c.Describe();
  ExpectSameOutput(want, got, c, "Conv2dPacked");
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

// Past the packed kernel's blocking: more pixels than one super-tile of
// gathered windows (96 KiB / row bytes), pixel counts off the 6-pixel tile,
// channel counts off the 64-channel group and the 16-lane block, the conv1
// stem (K = 147); the ParallelFor splits (1, 2, 3, 7 threads) all agree.
TEST_P(Variant, Conv2dPackedAcrossSuperTilesChannelGroupsAndThreadCounts) {
  struct Geometry {
    int32_t h, w, cin, cout, k, stride, pad;
  };
  const Geometry geometries[] = {{20, 21, 64, 97, 3, 1, 1},  {45, 47, 3, 64, 7, 2, 3}, {13, 13, 1, 130, 1, 1, 0},
                                 {17, 9, 16, 48, 3, 1, 0},   {2, 2, 600, 5, 3, 1, 1},  {31, 30, 128, 81, 1, 2, 0}};
  std::mt19937_64 rng(78);
  for (const Geometry& g : geometries) {
    ConvCase c;
    c.h = g.h, c.w = g.w, c.cin = g.cin, c.cout = g.cout, c.kh = c.kw = g.k, c.stride_h = c.stride_w = g.stride;
    c.pad = {g.pad, g.pad, g.pad, g.pad};
    FillData(rng, c);
    ExpectConvMatchesReference(c);
    std::vector<int8_t> want, got;
    ASSERT_TRUE(CallConv(c, want, RefConv2d).ok());
    const PackedFilter pf(c, ActiveKernelVariant());
    ASSERT_TRUE(pf.status.ok()) << pf.status.message;
    for (int32_t n : {1, 2, 7}) {
      tools::StdThreadParallelFor threads(n);
      const ParallelFor parallel = threads.get();
      ASSERT_TRUE(CallConvPacked(c, pf.packed, got, &parallel).ok());
      ExpectSameOutput(want, got, c, "Conv2dPacked, threads 1/2/7");
      ASSERT_TRUE(CallConvDispatch(c, got, &parallel).ok());
      ExpectSameOutput(want, got, c, "Conv2d, threads 1/2/7");
    }
  }
}

// A filter packed for AVX-512 VNNI still gives the reference bits when
// another variant is active: the layout fixes the variant, so it runs the
// packed microkernel where the CPU has VNNI, else the original filter.
TEST_P(Variant, Conv2dPackedForAnotherVariantFallsBackToTheOriginalFilter) {
  std::mt19937_64 rng(79);
  ConvCase c;
  c.h = 7, c.w = 6, c.cin = 33, c.cout = 20, c.kh = c.kw = 3, c.pad = {1, 1, 1, 1};
  FillData(rng, c);
  const PackedFilter pf(c, KernelVariant::kAvx512Vnni);
  ASSERT_TRUE(pf.status.ok()) << pf.status.message;
  EXPECT_NE(pf.packed.weights, nullptr);
  std::vector<int8_t> want, got;
  ASSERT_TRUE(CallConv(c, want, RefConv2d).ok());
  ASSERT_TRUE(CallConvPacked(c, pf.packed, got, nullptr).ok());
  ExpectSameOutput(want, got, c, "Conv2dPacked (VNNI layout)");
}

TEST(PackConv2dFilter, LayoutSizeAndErrorsNameWhatIsWrong) {
  const Shape shape = MakeShape(17, 3, 3, 5);  // 2 blocks of 16 channels, K = 45 -> 12 steps of 4
  EXPECT_EQ(PackedConv2dFilterBytes(KernelVariant::kAvx512Vnni, shape), 2 * 12 * 64 + 2 * 16 * 4);
  EXPECT_EQ(PackedConv2dFilterBytes(KernelVariant::kScalar, shape), 0);
  EXPECT_EQ(PackedConv2dFilterBytes(KernelVariant::kAvx512Vnni, MakeShape(17, 3, 5)), 0);
  std::vector<int8_t> filter(17 * 45);
  for (size_t i = 0; i < filter.size(); ++i) filter[i] = static_cast<int8_t>(i % 255 - 127);
  std::vector<int32_t> bias(17, 1000);
  alignas(64) static uint8_t buffer[4096];
  PackedConv2dFilter packed;
  ASSERT_TRUE(PackConv2dFilter(KernelVariant::kAvx512Vnni, {filter.data(), shape}, {bias.data(), MakeShape(17)}, -5,
                               buffer, sizeof(buffer), &packed).ok());
  // Channel 16 lands in block 1, lane 0; depth 44 in step 11, byte 0; padding is zero.
  const int8_t* w = packed.weights;
  EXPECT_EQ(w[(1 * 12 + 11) * 64 + 0 * 4 + 0], filter[16 * 45 + 44]);
  EXPECT_EQ(w[(0 * 12 + 2) * 64 + 3 * 4 + 1], filter[3 * 45 + 9]);
  EXPECT_EQ(w[(1 * 12 + 11) * 64 + 0 * 4 + 1], 0);
  EXPECT_EQ(w[(1 * 12 + 0) * 64 + 1 * 4 + 0], 0);
  int64_t sum_w = 0;
  for (int k = 0; k < 45; ++k) sum_w += filter[5 * 45 + k];
  EXPECT_EQ(packed.bias_corr[5], 1000 - (128 - 5) * sum_w);
  EXPECT_EQ(packed.bias_corr[20], 0);

  const Status small = PackConv2dFilter(KernelVariant::kAvx512Vnni, {filter.data(), shape}, {bias.data(), MakeShape(17)},
                                        0, buffer, 100, &packed);
  EXPECT_EQ(small.code, StatusCode::kBufferTooSmall);
  EXPECT_EQ(small.expected, 2 * 12 * 64 + 2 * 16 * 4);
  EXPECT_EQ(small.found, 100);
  const Status misaligned = PackConv2dFilter(KernelVariant::kAvx512Vnni, {filter.data(), shape},
                                             {bias.data(), MakeShape(17)}, 0, buffer + 1, 4000, &packed);
  EXPECT_STREQ(misaligned.message, "PackConv2dFilter: buffer null or not 64-byte aligned");
  const Status bad_bias = PackConv2dFilter(KernelVariant::kAvx512Vnni, {filter.data(), shape},
                                           {bias.data(), MakeShape(16)}, 0, buffer, sizeof(buffer), &packed);
  EXPECT_STREQ(bad_bias.message, "PackConv2dFilter: bias shape must be [C_out]");
  EXPECT_EQ(PackConv2dFilter(KernelVariant::kAvx512Vnni, {filter.data(), shape}, {}, 128, buffer, sizeof(buffer), &packed)
                .code,
            StatusCode::kInvalidArgument);
  // No layout for the scalar variant: no buffer needed, the original is used.
  ASSERT_TRUE(PackConv2dFilter(KernelVariant::kScalar, {filter.data(), shape}, {}, 0, nullptr, 0, &packed).ok());
  EXPECT_EQ(packed.weights, nullptr);
  EXPECT_EQ(packed.filter.data, filter.data());
}

TEST_P(Variant, Conv2dPackedRejectsAnotherInputZeroPoint) {
  std::mt19937_64 rng(80);
  ConvCase c;
  c.h = 4, c.w = 4, c.cin = 8, c.cout = 4, c.kh = c.kw = 3;
  FillData(rng, c);
  const PackedFilter pf(c, ActiveKernelVariant());
  ASSERT_TRUE(pf.status.ok());
  const int32_t packed_zp = c.zp_in;
  c.zp_in = packed_zp == 0 ? 1 : 0;
  std::vector<int8_t> got;
  const Status s = CallConvPacked(c, pf.packed, got, nullptr);
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  EXPECT_STREQ(s.message, "conv2d packed: input zero point differs from the packed one");
  EXPECT_EQ(s.expected, packed_zp);
  EXPECT_EQ(s.found, c.zp_in);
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
  const Status sw = CallConv(c, want, RefConv2d), sg = CallConvDispatch(c, got);
  EXPECT_EQ(sg.code, StatusCode::kUnsupported);
  EXPECT_EQ(sg.code, sw.code);
  EXPECT_STREQ(sg.message, sw.message);
  EXPECT_EQ(sg.found, sw.found);
  c.bias[2] = 0;
  std::vector<int8_t> out(100);
  const ref::Conv2dQuant quant{c.zp_in, c.zp_out, c.requant.data(), nullptr};
  const Status bad = kernels::Conv2d(testing_util::TestContext(), {}, quant, {c.input.data(), MakeShape(1, 5, 5, 8)}, {c.filter.data(), MakeShape(4, 3, 3, 8)},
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
  const Shape shape = MakeShape(c.n, 1, 1, c.k);
  const KernelVariant v = ActiveKernelVariant();
  std::vector<uint8_t> storage(static_cast<size_t>(PackedConv2dFilterBytes(v, shape)) + 64);
  uint8_t* aligned = storage.data() + (64 - reinterpret_cast<uintptr_t>(storage.data()) % 64) % 64;
  PackedConv2dFilter packed;
  ASSERT_TRUE(PackConv2dFilter(v, {c.weights.data(), shape}, {c.use_bias ? c.bias.data() : nullptr, MakeShape(c.n)},
                               c.zp_in, aligned, PackedConv2dFilterBytes(v, shape), &packed).ok());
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

// ---- Attention matmuls ------------------------------------------------------

template <typename T>
T RandomElem(std::mt19937_64& rng) {
  const int32_t lo = std::numeric_limits<T>::min(), hi = std::numeric_limits<T>::max();
  const int32_t r = Uniform(rng, 0, 7);  // extremes one time in four
  return static_cast<T>(r == 0 ? lo : r == 1 ? hi : Uniform(rng, lo, hi));
}

struct MatMulCase {
  MatMulShape shape;
  MatMulQuant quant;
  int32_t a_row = 0, a_head = 0, b_row = 0, b_head = 0, c_row = 0, c_head = 0;
  int32_t zp_a = 0, zp_b = 0, zp_c = 0;
};

// Strided heads (row stride past the columns, heads interleaved or apart),
// edge zero points, random or tie-making requantization, sub-range clamps.
template <typename TA, typename TC>
MatMulCase RandomMatMul(std::mt19937_64& rng, bool b_transposed, int32_t m, int32_t n, int32_t k) {
  MatMulCase c;
  c.shape = {Uniform(rng, 1, 3), m, n, k};
  const int32_t b_rows = b_transposed ? n : k, b_cols = b_transposed ? k : n;
  c.a_row = k + Uniform(rng, 0, 5), c.a_head = c.a_row * m + Uniform(rng, 0, 3);
  c.b_row = b_cols + Uniform(rng, 0, 5), c.b_head = c.b_row * b_rows + Uniform(rng, 0, 3);
  c.c_row = n + Uniform(rng, 0, 5), c.c_head = c.c_row * m + Uniform(rng, 0, 3);
  if constexpr (std::is_same_v<TA, int16_t>)
    c.zp_a = Uniform(rng, 0, 5) == 0 ? Uniform(rng, -300, 300) : 0;  // non-zero: the ref fallback
  else
    c.zp_a = RandomZeroPoint(rng, std::numeric_limits<TA>::min(), std::numeric_limits<TA>::max());
  c.zp_b = RandomZeroPoint(rng);
  c.zp_c = RandomZeroPoint(rng, std::numeric_limits<TC>::min(), std::numeric_limits<TC>::max());
  const double typical = std::sqrt(static_cast<double>(k)) * (std::is_same_v<TA, int16_t> ? 9000.0 : 90.0) * 90.0;
  c.quant.output = Uniform(rng, 0, 3) == 0 ? Requantizer{1 << 30, -Uniform(rng, 0, 12)}  // exact halves: ties
                                           : testing_util::RandomRequantizer(rng, typical);
  const int32_t lo = std::numeric_limits<TC>::min(), hi = std::numeric_limits<TC>::max();
  switch (Uniform(rng, 0, 2)) {
    case 0: c.quant.activation = {lo, hi}; break;
    case 1: c.quant.activation = {c.zp_c, hi}; break;
    default: {
      const int32_t x = Uniform(rng, lo, hi), y = Uniform(rng, lo, hi);
      c.quant.activation = {std::min(x, y), std::max(x, y)};
    }
  }
  return c;
}

template <typename TA, typename TC>
void ExpectMatMulMatchesReference(std::mt19937_64& rng, bool b_transposed, const MatMulCase& mc) {
  const MatMulShape& sh = mc.shape;
  std::vector<TA> a(static_cast<size_t>(mc.a_head) * sh.heads);
  for (auto& x : a) x = RandomElem<TA>(rng);
  const std::vector<int8_t> b = RandomInt8(rng, static_cast<size_t>(mc.b_head) * sh.heads);
  std::vector<TC> want(static_cast<size_t>(mc.c_head) * sh.heads, TC{7}), got(want);
  const MatrixSlices<const TA> as{a.data(), static_cast<int64_t>(a.size()), mc.a_row, mc.a_head, mc.zp_a};
  const MatrixSlices<const int8_t> bs{b.data(), static_cast<int64_t>(b.size()), mc.b_row, mc.b_head, mc.zp_b};
  const MatrixSlices<TC> cw{want.data(), static_cast<int64_t>(want.size()), mc.c_row, mc.c_head, mc.zp_c};
  const MatrixSlices<TC> cg{got.data(), static_cast<int64_t>(got.size()), mc.c_row, mc.c_head, mc.zp_c};
  const Status sw = b_transposed ? ref::MatMulABt<TA, TC>(sh, mc.quant, as, bs, cw) : ref::MatMulAB<TA, TC>(sh, mc.quant, as, bs, cw);
  const Status sg = b_transposed ? kernels::MatMulABt<TA, TC>(testing_util::TestContext(), sh, mc.quant, as, bs, cg)
                                 : kernels::MatMulAB<TA, TC>(testing_util::TestContext(), sh, mc.quant, as, bs, cg);
  ASSERT_EQ(sw.code, sg.code) << sw.message << " / " << sg.message;
  ASSERT_STREQ(sw.message, sg.message);
  for (size_t i = 0; i < want.size(); ++i)  // untouched gaps between rows and heads must stay 7 too
    ASSERT_EQ(int{got[i]}, int{want[i]}) << (b_transposed ? "ABt" : "AB") << " element " << i << " of heads "
                                         << sh.heads << " m " << sh.m << " n " << sh.n << " k " << sh.k << " zp "
                                         << mc.zp_a << "," << mc.zp_b << "," << mc.zp_c;
}

template <typename TA, typename TC>
void MatMulRandomSuite(uint64_t seed, int cases) {
  std::mt19937_64 rng(seed);
  for (int i = 0; i < cases; ++i) {
    const bool bt = i % 2 == 0;
    const int32_t m = Uniform(rng, 1, 20), n = Uniform(rng, 1, 70), k = Uniform(rng, 1, bt ? 130 : 150);
    ExpectMatMulMatchesReference<TA, TC>(rng, bt, RandomMatMul<TA, TC>(rng, bt, m, n, k));
  }
}

TEST_P(Variant, MatMulInt8AMatchesReference) {
  MatMulRandomSuite<int8_t, int8_t>(81, 120);
  MatMulRandomSuite<int8_t, int16_t>(82, 60);
}
TEST_P(Variant, MatMulUInt8AMatchesReference) {
  MatMulRandomSuite<uint8_t, int8_t>(83, 80);
  MatMulRandomSuite<uint8_t, int16_t>(84, 40);
}
TEST_P(Variant, MatMulInt16AMatchesReference) {
  MatMulRandomSuite<int16_t, int8_t>(85, 80);
  MatMulRandomSuite<int16_t, int16_t>(86, 40);
}

// The model's attention shapes (d_head 64, up to 257 tokens), shapes past
// the stack limits (reference fallback), and identical errors.
TEST_P(Variant, MatMulModelShapesLimitsAndErrorsMatchReference) {
  std::mt19937_64 rng(87);
  const int32_t shapes[][3] = {{129, 129, 64}, {9, 9, 64}, {257, 257, 64}, {5, 1100, 40}, {3, 2100, 8}, {2, 4, 5000}};
  for (const auto& s : shapes) {
    ExpectMatMulMatchesReference<int8_t, int8_t>(rng, true, RandomMatMul<int8_t, int8_t>(rng, true, s[0], s[1], s[2]));
    ExpectMatMulMatchesReference<int16_t, int8_t>(rng, false, RandomMatMul<int16_t, int8_t>(rng, false, s[0], s[2], s[1] < 257 ? s[1] : 257));
    ExpectMatMulMatchesReference<uint8_t, int8_t>(rng, false, RandomMatMul<uint8_t, int8_t>(rng, false, s[0], s[2], s[1]));
  }
  MatMulCase bad = RandomMatMul<int8_t, int8_t>(rng, true, 3, 4, 5);
  bad.c_row = 2;  // row stride below n
  ExpectMatMulMatchesReference<int8_t, int8_t>(rng, true, bad);
  MatMulCase too_deep = RandomMatMul<int16_t, int8_t>(rng, false, 1, 2, 300);  // bound: 300 * 32768 * 255 > 2^31
  ExpectMatMulMatchesReference<int16_t, int8_t>(rng, false, too_deep);
}

// ---- Softmax ------------------------------------------------------------------

// Random rows of every input/output type: scales from 2^-12 to 16 logits per
// input unit (exps flushing to zero, single-key saturation at the output
// maximum), ties, extremes of the input type, and every mask rule.
template <typename In, typename Out>
void ExpectSoftmaxMatchesReference(uint64_t seed, int cases) {
  std::mt19937_64 rng(seed);
  for (int i = 0; i < cases; ++i) {
    ref::SoftmaxDims dims{Uniform(rng, 1, 3), Uniform(rng, 1, 9), Uniform(rng, 1, 140)};
    if (i % 17 == 0) dims.keys = 16 * Uniform(rng, 1, 4);  // whole vectors
    const size_t n = static_cast<size_t>(dims.batches) * dims.queries * dims.keys;
    std::vector<In> in(n);
    const int32_t spread = Uniform(rng, 0, 3) == 0 ? 3 : std::numeric_limits<In>::max();  // small spread: many ties
    for (auto& x : in) {
      if constexpr (std::is_same_v<In, int32_t>)
        x = Uniform(rng, 0, 7) == 0 ? (Uniform(rng, 0, 1) ? INT32_MAX : INT32_MIN) : Uniform(rng, -spread, spread);
      else
        x = Uniform(rng, 0, 7) == 0 ? RandomElem<In>(rng) : static_cast<In>(Uniform(rng, -spread, spread));
    }
    ref::SoftmaxParams params;
    ASSERT_TRUE(ref::MakeSoftmaxParams(std::exp2(static_cast<float>(Uniform(rng, -120, 35)) / 10.0f) /
                                           (std::is_same_v<In, int32_t> ? 65536.0f : 1.0f),
                                       1.0f, &params).ok());
    std::vector<uint8_t> present(static_cast<size_t>(dims.keys));
    for (auto& p : present) p = static_cast<uint8_t>(Uniform(rng, 0, 3) != 0);
    ref::SoftmaxMask mask;
    if (Uniform(rng, 0, 2) == 0) mask.key_present = present.data();
    if (Uniform(rng, 0, 2) == 0) mask.valid_keys = Uniform(rng, 0, dims.keys + 2);
    if (Uniform(rng, 0, 3) == 0) mask.window = Uniform(rng, 0, dims.keys / dims.queries);
    std::vector<Out> want(n, Out{3}), got(n, Out{5});
    const Status sw = ref::Softmax(params, mask, dims, in.data(), want.data());
    const Status sg = kernels::Softmax(testing_util::TestContext(), params, mask, dims, in.data(), got.data());
    ASSERT_EQ(sw.code, sg.code);
    ASSERT_TRUE(sw.ok()) << sw.message;
    for (size_t e = 0; e < n; ++e)
      ASSERT_EQ(int64_t{got[e]}, int64_t{want[e]}) << "softmax element " << e << " of " << dims.batches << "x"
                                                   << dims.queries << "x" << dims.keys << " case " << i;
  }
}

TEST_P(Variant, SoftmaxMatchesReferenceForEveryTypeScaleAndMask) {
  ExpectSoftmaxMatchesReference<int8_t, int16_t>(91, 150);
  ExpectSoftmaxMatchesReference<int16_t, int16_t>(92, 100);
  ExpectSoftmaxMatchesReference<int32_t, int16_t>(93, 100);
  ExpectSoftmaxMatchesReference<int8_t, uint8_t>(94, 100);
  ExpectSoftmaxMatchesReference<int16_t, uint8_t>(95, 60);
  ExpectSoftmaxMatchesReference<int32_t, uint8_t>(96, 60);
}

// The exp step on its own: exact rounding ties of RoundingDivideByPOT64
// (multiplier 2^30, so diff * m / 2^(31 - shift) lands on halves), the -32
// logit cut-off, every bit of k/4, and |diff| up to 2^32.
TEST_P(Variant, SoftmaxExpOfDiffMatchesReferenceOnTiesAndBoundaries) {
  std::vector<int64_t> diffs;
  for (int64_t t = 0; t < 300; ++t) diffs.push_back(-t);
  for (int64_t t = 0; t < 200; ++t) diffs.push_back(-32 - 64 * t), diffs.push_back(-(int64_t{1} << 32) + t);
  std::mt19937_64 rng(98);
  for (int t = 0; t < 2000; ++t) diffs.push_back(-static_cast<int64_t>(rng() % (uint64_t{1} << Uniform(rng, 1, 32))));
  std::vector<Requantizer> scales = {{1 << 30, -5}, {1 << 30, 0}, {1 << 30, -20}, {1 << 30, 30}, {1 << 30, -31}};
  for (int t = 0; t < 20; ++t) scales.push_back({Uniform(rng, 1 << 30, INT32_MAX), Uniform(rng, -31, 30)});
  std::vector<int32_t> got(diffs.size());
  for (const Requantizer& s : scales) {
    if (!SoftmaxExpOfDiffForTest(diffs.data(), static_cast<int32_t>(diffs.size()), s, got.data()))
      GTEST_SKIP() << "no SIMD softmax in this variant";
    for (size_t i = 0; i < diffs.size(); ++i) {
      const int64_t scaled = ref::RoundingDivideByPOT64(diffs[i] * s.multiplier, 31 - s.shift);
      const int32_t want = scaled < INT32_MIN ? 0 : ref::ExpOnNegativeValues(static_cast<int32_t>(scaled));
      ASSERT_EQ(got[i], want) << "diff " << diffs[i] << " multiplier " << s.multiplier << " shift " << s.shift;
    }
  }
}

TEST_P(Variant, SoftmaxErrorsAndLongRowsMatchReference) {
  ref::SoftmaxParams params;
  ASSERT_TRUE(ref::MakeSoftmaxParams(1.0f / 64, 1.0f, &params).ok());
  std::vector<int8_t> in(5000);
  std::mt19937_64 rng(97);
  for (auto& x : in) x = RandomElem<int8_t>(rng);
  std::vector<int16_t> want(5000), got(5000);
  ASSERT_TRUE(ref::Softmax(params, {}, {1, 1, 5000}, in.data(), want.data()).ok());  // past the SIMD buffer
  ASSERT_TRUE(kernels::Softmax(testing_util::TestContext(), params, {}, {1, 1, 5000}, in.data(), got.data()).ok());
  EXPECT_EQ(got, want);
  ref::SoftmaxMask bad;
  bad.window = 3;
  const Status sw = ref::Softmax(params, bad, {1, 4, 10}, in.data(), want.data());
  const Status sg = kernels::Softmax(testing_util::TestContext(), params, bad, {1, 4, 10}, in.data(), got.data());
  EXPECT_EQ(sg.code, StatusCode::kInvalidArgument);
  EXPECT_STREQ(sg.message, sw.message);
  EXPECT_EQ(sg.found, sw.found);
}

// ---- LayerNorm ----------------------------------------------------------------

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

// ---- Add ----------------------------------------------------------------------

// kernels::Add<int8> (AVX-512 with kAvx512Vnni) against ref::Add, element by
// element; `in_place` 1 / 2 writes over input1 / input2 as the runtime may.
void ExpectAddMatches(const ref::AddQuant& q, ref::ActivationRange act, const std::vector<int8_t>& a,
                      const std::vector<int8_t>& b, int in_place, const std::string& what) {
  const Shape shape = MakeShape(static_cast<int32_t>(a.size()));
  std::vector<int8_t> want(a.size(), 3);
  ASSERT_TRUE(ref::Add<int8_t>(q, act, {a.data(), shape}, {b.data(), shape}, {want.data(), shape}).ok()) << what;
  std::vector<int8_t> x = a, y = b, got(a.size(), 5);
  int8_t* out = in_place == 1 ? x.data() : in_place == 2 ? y.data() : got.data();
  const Status s = kernels::Add(testing_util::TestContext(), q, act, {x.data(), shape}, {y.data(), shape}, {out, shape});
  ASSERT_TRUE(s.ok()) << s.message << " " << what;
  for (size_t e = 0; e < a.size(); ++e) ASSERT_EQ(int{out[e]}, int{want[e]}) << "add element " << e << " " << what;
}

// Random lengths (off the 16-lane width), zero points including -128 / 127,
// scales from TFLite's Add parameters (left shift 20) over 2^-8..2^-2 with
// sums that saturate, -128 / 127 inputs one time in four, ReLU / full /
// random clamps, in place over either input.
TEST_P(Variant, AddMatchesReferenceOnRandomAndEdgeCases) {
  std::mt19937_64 rng(211);
  const int32_t lengths[] = {1, 2, 15, 16, 17, 31, 33, 64, 100, 1027};
  for (int i = 0; i < 300; ++i) {
    const size_t n = static_cast<size_t>(lengths[Uniform(rng, 0, 9)]);
    const int32_t zp1 = Uniform(rng, 0, 4) == 0 ? (Uniform(rng, 0, 1) ? -128 : 127) : RandomZeroPoint(rng);
    const int32_t zp2 = RandomZeroPoint(rng), zp_out = RandomZeroPoint(rng);
    const double s1 = std::exp2(Uniform(rng, -80, -20) / 10.0), s2 = std::exp2(Uniform(rng, -80, -20) / 10.0);
    const double s_out = std::max(s1, s2) * std::exp2(Uniform(rng, -40, 20) / 10.0);  // < s_in: saturates
    const oracle::AddParams ap = oracle::MakeAddParams(s1, zp1, s2, zp2, s_out, zp_out, 20);
    const ref::AddQuant q{zp1, zp2, zp_out, 20, {ap.m1.multiplier, ap.m1.shift}, {ap.m2.multiplier, ap.m2.shift},
                          {ap.m_out.multiplier, ap.m_out.shift}};
    ref::ActivationRange act = ref::FullRange<int8_t>();
    if (const int k = Uniform(rng, 0, 2); k == 1) {
      act = {zp_out, 127};
    } else if (k == 2) {
      const int32_t lo = Uniform(rng, -128, 127), hi = Uniform(rng, -128, 127);
      act = {std::min(lo, hi), std::max(lo, hi)};
    }
    std::vector<int8_t> a(n), b(n);
    for (auto& v : a) v = RandomElem<int8_t>(rng);
    for (auto& v : b) v = RandomElem<int8_t>(rng);
    if (i % 25 == 0) std::fill(a.begin(), a.end(), int8_t{-128});
    ExpectAddMatches(q, act, a, b, i % 3, "case " + std::to_string(i) + " n " + std::to_string(n));
  }
}

// Requantizers at the limits ref accepts: input multipliers up to INT32_MAX
// with shift 0, output left shifts (saturating) and right shifts to 31, and
// left shifts 0..20 of the inputs; each case both ok or both the same error.
TEST_P(Variant, AddMatchesReferenceAtRequantizerLimits) {
  std::mt19937_64 rng(223);
  int ok = 0;
  for (int i = 0; i < 400; ++i) {
    const int32_t n = Uniform(rng, 1, 40);
    const ref::AddQuant q{RandomZeroPoint(rng), RandomZeroPoint(rng), RandomZeroPoint(rng), Uniform(rng, 0, 20),
                          {Uniform(rng, 1 << 30, INT32_MAX), Uniform(rng, -31, 0)},
                          {Uniform(rng, 0, 1) ? INT32_MAX : Uniform(rng, 0, INT32_MAX), Uniform(rng, -31, 0)},
                          {Uniform(rng, 1 << 30, INT32_MAX), Uniform(rng, -31, 10)}};
    std::vector<int8_t> a(static_cast<size_t>(n)), b(a.size()), want(a.size()), got(a.size());
    for (auto& v : a) v = RandomElem<int8_t>(rng);
    for (auto& v : b) v = RandomElem<int8_t>(rng);
    const Shape shape = MakeShape(n);
    const ref::ActivationRange act = ref::FullRange<int8_t>();
    const Status sw = ref::Add<int8_t>(q, act, {a.data(), shape}, {b.data(), shape}, {want.data(), shape});
    const Status sg = kernels::Add(testing_util::TestContext(), q, act, {a.data(), shape}, {b.data(), shape}, {got.data(), shape});
    ASSERT_EQ(sg.code, sw.code) << "case " << i;
    EXPECT_STREQ(sg.message, sw.message);
    if (!sw.ok()) continue;
    ++ok;
    EXPECT_EQ(got, want) << "case " << i;
  }
  EXPECT_GT(ok, 100);  // the limits must mostly be accepted, or this tests nothing
}

TEST_P(Variant, AddReturnsTheReferenceErrors) {
  std::vector<int8_t> a(20), b(20), out(20);
  const Shape shape = MakeShape(20);
  ref::AddQuant q{0, 0, 0, 20, {1 << 30, -1}, {1 << 30, -1}, {1 << 30, -20}};
  const auto both = [&](const ref::AddQuant& bad, TensorView<const int8_t> y, const char* message) {
    const Status sw = ref::Add<int8_t>(bad, ref::FullRange<int8_t>(), {a.data(), shape}, y, {out.data(), shape});
    const Status sg = kernels::Add(testing_util::TestContext(), bad, ref::FullRange<int8_t>(), {a.data(), shape}, y, {out.data(), shape});
    EXPECT_EQ(sg.code, sw.code);
    EXPECT_STREQ(sg.message, sw.message);
    EXPECT_STREQ(sg.message, message);
  };
  ASSERT_TRUE(kernels::Add(testing_util::TestContext(), q, ref::FullRange<int8_t>(), {a.data(), shape}, {b.data(), shape}, {out.data(), shape}).ok());
  ref::AddQuant negative = q;
  negative.input2.multiplier = -(1 << 30);  // negative multipliers are not allowed
  both(negative, {b.data(), shape}, "add: quantization (zero point, requantizer, left shift or sum bound) invalid");
  ref::AddQuant shift = q;
  shift.left_shift = 31;
  both(shift, {b.data(), shape}, "add: quantization (zero point, requantizer, left shift or sum bound) invalid");
  both(q, {b.data(), MakeShape(19)}, "add: input2 shape differs from output");
  both(q, {nullptr, shape}, "add: null data pointer");
}

// kernels::AddMixed (int16 residual streams) against ref::AddMixed: int16 +
// int8 and int8 + int8 -> int16, left shift 15, random lengths off the lane
// width, int16 extremes, int8 -128 / 127 and every int8 zero point class,
// ReLU / full / random clamps, sums that saturate, in place over the int16
// input; a quantization ref rejects is rejected with the same message.
TEST_P(Variant, AddMixedMatchesReferenceOnRandomAndEdgeCases) {
  std::mt19937_64 rng(227);
  const int32_t lengths[] = {1, 7, 15, 16, 17, 33, 100, 2176};
  for (int i = 0; i < 300; ++i) {
    const int32_t n = lengths[Uniform(rng, 0, 7)];
    const int32_t zp2 = Uniform(rng, 0, 4) == 0 ? (Uniform(rng, 0, 1) ? -128 : 127) : RandomZeroPoint(rng);
    const bool wide = i % 2 == 0;  // input1 int16 (zp 0) or int8 (any zp)
    const int32_t zp1 = wide ? 0 : RandomZeroPoint(rng);
    const double s1 = std::exp2(Uniform(rng, -160, -20) / 10.0), s2 = std::exp2(Uniform(rng, -80, -20) / 10.0);
    const double s_out = std::max(s1, s2 / 128) * std::exp2(Uniform(rng, -20, 30) / 10.0);  // small: saturates
    const oracle::AddParams ap = oracle::MakeAddParams(s1, zp1, s2, zp2, s_out, 0, 15);
    const ref::AddQuant q{zp1, zp2, 0, 15, {ap.m1.multiplier, ap.m1.shift}, {ap.m2.multiplier, ap.m2.shift},
                          {ap.m_out.multiplier, ap.m_out.shift}};
    ref::ActivationRange act = ref::FullRange<int16_t>();
    if (const int k = Uniform(rng, 0, 2); k == 1) {
      act = {0, 32767};
    } else if (k == 2) {
      const int32_t lo = Uniform(rng, -32768, 32767), hi = Uniform(rng, -32768, 32767);
      act = {std::min(lo, hi), std::max(lo, hi)};
    }
    const Shape shape = MakeShape(n);
    std::vector<int16_t> a16(static_cast<size_t>(n)), want(a16.size(), 3), got(a16.size(), 5);
    std::vector<int8_t> a8(a16.size()), b(a16.size());
    for (auto& v : a16) v = RandomElem<int16_t>(rng);
    for (auto& v : a8) v = RandomElem<int8_t>(rng);
    for (auto& v : b) v = RandomElem<int8_t>(rng);
    if (i % 10 == 0) std::fill(a16.begin(), a16.end(), int16_t{-32768}), std::fill(b.begin(), b.end(), int8_t{-128});
    const std::string what = "case " + std::to_string(i) + " n " + std::to_string(n);
    if (wide) {
      ASSERT_TRUE((ref::AddMixed<int16_t, int8_t, int16_t>(q, act, {a16.data(), shape}, {b.data(), shape},
                                                           {want.data(), shape}).ok())) << what;
      std::vector<int16_t> x = a16;  // in place over the int16 input every other case
      int16_t* out = i % 4 == 0 ? x.data() : got.data();
      ASSERT_TRUE(kernels::AddMixed(testing_util::TestContext(), q, act, {x.data(), shape}, {b.data(), shape}, {out, shape}).ok()) << what;
      for (int32_t e = 0; e < n; ++e) ASSERT_EQ(out[e], want[static_cast<size_t>(e)]) << "element " << e << " " << what;
    } else {
      ASSERT_TRUE((ref::AddMixed<int8_t, int8_t, int16_t>(q, act, {a8.data(), shape}, {b.data(), shape},
                                                          {want.data(), shape}).ok())) << what;
      ASSERT_TRUE(kernels::AddMixed(testing_util::TestContext(), q, act, {a8.data(), shape}, {b.data(), shape}, {got.data(), shape}).ok()) << what;
      EXPECT_EQ(got, want) << what;
    }
  }
  std::vector<int16_t> a(20), out(20);
  std::vector<int8_t> b(20);
  const ref::AddQuant bad{0, 0, 0, 20, {1 << 30, 0}, {1 << 30, 0}, {1 << 30, 0}};  // 2^15 << 20 overflows
  const Shape shape = MakeShape(20);
  const Status sw = ref::AddMixed<int16_t, int8_t, int16_t>(bad, ref::FullRange<int16_t>(), {a.data(), shape},
                                                            {b.data(), shape}, {out.data(), shape});
  const Status sg = kernels::AddMixed(testing_util::TestContext(), bad, ref::FullRange<int16_t>(), {a.data(), shape}, {b.data(), shape},
                                      {out.data(), shape});
  EXPECT_EQ(sg.code, StatusCode::kUnsupported);
  EXPECT_EQ(sg.code, sw.code);
  EXPECT_STREQ(sg.message, sw.message);
}

// ---- Scratch: the *ScratchBytes twins are exact -------------------------------

// `bytes` of 64-byte aligned scratch (data() aligned), for exact-size checks.
struct Scratch {
  std::vector<uint8_t> storage;
  uint8_t* data = nullptr;
  explicit Scratch(int64_t bytes) : storage(static_cast<size_t>(bytes) + 64) {
    data = storage.data() + (64 - reinterpret_cast<uintptr_t>(storage.data()) % 64) % 64;
  }
};

Status CallConvWith(const ConvCase& c, std::vector<int8_t>& out, const KernelContext& context,
                    const PackedConv2dFilter* packed) {
  const auto conv = [&](const ref::Conv2dParams& params, const ref::Conv2dQuant& quant, TensorView<const int8_t> input,
                        TensorView<const int8_t> filter, TensorView<const int32_t> bias,
                        const ref::Conv2dResidual* residual, TensorView<int8_t> output) {
    return packed != nullptr ? kernels::Conv2dPacked(context, params, quant, input, *packed, residual, output)
                             : kernels::Conv2d(context, params, quant, input, filter, bias, residual, output);
  };
  return CallConv(c, out, conv);
}

// Conv2d and Conv2dPacked run with exactly their twin's bytes (on 1 thread,
// and on a ParallelFor of 2 that then stays on one task: bit-identical), and
// a scratch one 64-byte line short is kBufferTooSmall naming the op.
TEST_P(Variant, Conv2dRunsInExactlyItsScratchBytesAndNamesTheOpWhenShort) {
  std::mt19937_64 rng(501);
  tools::StdThreadParallelFor threads(2);
  const ParallelFor parallel = threads.get();
  for (int i = 0; i < 30; ++i) {
    ConvCase c = RandomShape(rng);
    FillData(rng, c);
    std::vector<int8_t> want, got;
    ASSERT_TRUE(CallConv(c, want, RefConv2d).ok());
    const Shape filter = MakeShape(c.cout, c.kh, c.kw, c.cin), output = MakeShape(c.n, c.OutH(), c.OutW(), c.cout);
    const PackedFilter pf(c, ActiveKernelVariant());
    ASSERT_TRUE(pf.status.ok());
    struct Path {
      const char* name;
      int64_t bytes;
      const PackedConv2dFilter* packed;
    };
    const Path paths[] = {
        {"Conv2d", Conv2dScratchBytes(filter, ActivationType::kInt8, ActiveKernelVariant()), nullptr},
        {"Conv2dPacked", Conv2dPackedScratchBytes(filter, output, ActivationType::kInt8, ActiveKernelVariant()),
         &pf.packed}};
    for (const Path& path : paths) {
      if (ActiveKernelVariant() == KernelVariant::kScalar) {
        EXPECT_EQ(path.bytes, 0) << path.name;
      }
      Scratch exact(path.bytes);
      for (const ParallelFor* p : {static_cast<const ParallelFor*>(nullptr), &parallel}) {
        const Status s = CallConvWith(c, got, {path.bytes > 0 ? exact.data : nullptr, path.bytes, p}, path.packed);
        ASSERT_TRUE(s.ok()) << path.name << ": " << s.message << " in " << c.Describe();
        ExpectSameOutput(want, got, c, path.name);
      }
      if (path.bytes == 0) continue;
      const Status short_by_one = CallConvWith(c, got, {exact.data, path.bytes - 64, nullptr}, path.packed);
      EXPECT_EQ(short_by_one.code, StatusCode::kBufferTooSmall) << path.name << " in " << c.Describe();
      EXPECT_EQ(short_by_one.expected, path.bytes);
      EXPECT_NE(std::string(short_by_one.message).find("conv2d"), std::string::npos) << short_by_one.message;
    }
  }
}

// A scratch of two task slices splits a conv over two tasks; any split is
// bit-identical to one thread.
TEST_P(Variant, Conv2dTasksAreCappedByScratchSlicesAndAgree) {
  std::mt19937_64 rng(502);
  ConvCase c;
  c.h = c.w = 12, c.cin = 16, c.cout = 24, c.kh = c.kw = 3, c.pad = {1, 1, 1, 1};
  FillData(rng, c);
  std::vector<int8_t> want, got;
  ASSERT_TRUE(CallConv(c, want, RefConv2d).ok());
  const int64_t one = Conv2dScratchBytes(MakeShape(c.cout, c.kh, c.kw, c.cin), ActivationType::kInt8, ActiveKernelVariant());
  Scratch two(2 * one);
  for (int32_t n : {2, 3, 7}) {
    tools::StdThreadParallelFor threads(n);
    const ParallelFor parallel = threads.get();
    ASSERT_TRUE(CallConvWith(c, got, {one > 0 ? two.data : nullptr, 2 * one, &parallel}, nullptr).ok());
    ExpectSameOutput(want, got, c, "Conv2d over two scratch slices");
  }
}

// The twins of the attention kernels size what the variants use: exactly
// enough runs, a line less is kBufferTooSmall naming the op.
TEST_P(Variant, MatMulAndSoftmaxRunInExactlyTheirScratchBytes) {
  std::mt19937_64 rng(503);
  const MatMulShape sh{2, 5, 37, 70};
  const std::vector<int8_t> a = RandomInt8(rng, 2 * 5 * 70), b = RandomInt8(rng, 2 * 37 * 70);
  std::vector<int8_t> c(2 * 5 * 37);
  const MatMulQuant q{testing_util::RandomRequantizer(rng, 3000.0), ref::FullRange<int8_t>()};
  const MatrixSlices<const int8_t> as{a.data(), static_cast<int64_t>(a.size()), 70, 5 * 70, 3};
  const MatrixSlices<const int8_t> bs{b.data(), static_cast<int64_t>(b.size()), 70, 37 * 70, -2};
  const MatrixSlices<int8_t> cs{c.data(), static_cast<int64_t>(c.size()), 37, 5 * 37, 1};
  const int64_t need = MatMulABtScratchBytes(sh, ActiveKernelVariant());
  Scratch exact(need);
  ASSERT_TRUE((kernels::MatMulABt<int8_t, int8_t>({need > 0 ? exact.data : nullptr, need, nullptr}, sh, q, as, bs, cs).ok()));
  if (need > 0) {
    const Status s = kernels::MatMulABt<int8_t, int8_t>({exact.data, need - 64, nullptr}, sh, q, as, bs, cs);
    EXPECT_EQ(s.code, StatusCode::kBufferTooSmall);
    EXPECT_NE(std::string(s.message).find("matmul"), std::string::npos) << s.message;
  }
  ref::SoftmaxParams params;
  ASSERT_TRUE(ref::MakeSoftmaxParams(0.05f, 1.0f, &params).ok());
  const ref::SoftmaxDims dims{1, 3, 300};
  const std::vector<int8_t> in = RandomInt8(rng, 3 * 300);
  std::vector<int16_t> out(3 * 300);
  const int64_t sneed = SoftmaxScratchBytes(dims, ActiveKernelVariant());
  Scratch sexact(sneed);
  ASSERT_TRUE(kernels::Softmax({sneed > 0 ? sexact.data : nullptr, sneed, nullptr}, params, {}, dims, in.data(), out.data()).ok());
  if (sneed > 0) {
    const Status s = kernels::Softmax({sexact.data, sneed - 64, nullptr}, params, {}, dims, in.data(), out.data());
    EXPECT_EQ(s.code, StatusCode::kBufferTooSmall);
    EXPECT_NE(std::string(s.message).find("softmax"), std::string::npos) << s.message;
  }
}

// Codegen sizes scratch for every variant on one host: the twins need no
// variant to be built in (the NEON sizes are computable on x86 and back).
TEST(KernelScratch, EveryVariantsBytesAreComputableOnAnyHost) {
  const Shape filter = MakeShape(64, 3, 3, 64);
  EXPECT_EQ(Conv2dScratchBytes(filter, ActivationType::kInt8, KernelVariant::kScalar), 0);
  for (KernelVariant v : {KernelVariant::kAvx2, KernelVariant::kAvx512Vnni, KernelVariant::kNeonDot})
    for (ActivationType t : {ActivationType::kInt8, ActivationType::kInt16}) {
      const int64_t bytes = Conv2dScratchBytes(filter, t, v);
      EXPECT_GT(bytes, 4 * 576) << KernelVariantName(v);  // four gathered windows at least
      EXPECT_EQ(bytes % 64, 0) << KernelVariantName(v);
    }
  EXPECT_EQ(Conv2dScratchBytes(MakeShape(8, 3, 3, 1024), ActivationType::kInt8, KernelVariant::kNeonDot), 0)
      << "K > 4608 runs the reference";
}

INSTANTIATE_TEST_SUITE_P(AllVariants, Variant, testing_util::AllKernelVariants(),
                         testing_util::KernelVariantParamName);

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
