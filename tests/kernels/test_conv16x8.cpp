// 16x8 (int16 activations, int8 weights): ref::Conv2d, ref::FullyConnected,
// MaxPool2d and GlobalAveragePool on int16 tensors against a TFLite-formula
// oracle with an int64 accumulator (tests/kernels/tflite_oracle.hpp), and
// every kernel variant of kernels/kernels.hpp against the reference, bit
// for bit: random shapes, ResNet-18 geometries, int16 extremes (-32768,
// 32767), fused residuals, saturation, the per-channel accumulator bound and
// identical errors. Variants this build or CPU lacks are skipped.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "kernels/kernels.hpp"
#include "kernels/conv2d/conv2d_ref.hpp"
#include "kernels/fully_connected/fully_connected_ref.hpp"
#include "kernels/pool/pool_ref.hpp"
#include "tests/kernels/random_quant.hpp"
#include "tests/kernels/tflite_oracle.hpp"
#include "tests/kernels/variant_test.hpp"
#include "tools/common/std_thread_parallel_for.hpp"

namespace sqhoi::kernels {
namespace {

using testing_util::RandomInt8;
using testing_util::RandomZeroPoint;
using testing_util::Uniform;

// int16 data; one element in four at -32768, 32767 or 0.
std::vector<int16_t> RandomInt16(std::mt19937_64& rng, size_t n) {
  std::vector<int16_t> v(n);
  for (auto& x : v) {
    const int32_t r = Uniform(rng, 0, 11);
    x = static_cast<int16_t>(r == 0 ? -32768 : r == 1 ? 32767 : r == 2 ? 0 : Uniform(rng, -32768, 32767));
  }
  return v;
}

// One conv case for every (input, output) type: the data of the unused type stays empty.
struct Case {
  int32_t n = 1, h = 1, w = 1, cin = 1, cout = 1, kh = 1, kw = 1, stride = 1;
  ref::Padding pad;
  bool int16_in = true, int16_out = true, use_residual = false;
  int32_t zp_in = 0, zp_out = 0;
  ref::ActivationRange act;
  std::vector<int8_t> input8, filter, residual8;
  std::vector<int16_t> input16, residual16;
  std::vector<int32_t> bias;
  std::vector<Requantizer> requant;
  ref::AddQuant add;
  oracle::AddParams add_oracle{};
  int32_t OutH() const { return (h + pad.top + pad.bottom - kh) / stride + 1; }
  int32_t OutW() const { return (w + pad.left + pad.right - kw) / stride + 1; }
  size_t OutSize() const { return static_cast<size_t>(n) * OutH() * OutW() * cout; }
  Shape InShape() const { return MakeShape(n, h, w, cin); }
  Shape OutShape() const { return MakeShape(n, OutH(), OutW(), cout); }
  std::string Describe() const {
    return std::string(int16_in ? "int16" : "int8") + " -> " + (int16_out ? "int16 " : "int8 ") + std::to_string(n) +
           "x" + std::to_string(h) + "x" + std::to_string(w) + "x" + std::to_string(cin) + " -> " +
           std::to_string(cout) + " k" + std::to_string(kh) + "x" + std::to_string(kw) + " s" + std::to_string(stride) +
           " pad " + std::to_string(pad.top) + std::to_string(pad.left) + std::to_string(pad.bottom) +
           std::to_string(pad.right) + (use_residual ? " residual" : "");
  }
};

void Fill(std::mt19937_64& rng, Case& c) {
  const size_t in_size = static_cast<size_t>(c.n) * c.h * c.w * c.cin;
  if (c.int16_in) {
    c.zp_in = 0;
    c.input16 = RandomInt16(rng, in_size);
  } else {
    c.zp_in = RandomZeroPoint(rng);
    c.input8 = RandomInt8(rng, in_size);
  }
  c.filter = RandomInt8(rng, static_cast<size_t>(c.cout) * c.kh * c.kw * c.cin, -127, 127);
  const int32_t depth = c.kh * c.kw * c.cin;
  const double typical = std::sqrt(static_cast<double>(depth)) * 70.0 * (c.int16_in ? 16000.0 : 100.0);
  const int32_t out_lo = c.int16_out ? -32768 : -128, out_hi = c.int16_out ? 32767 : 127;
  c.zp_out = c.int16_out ? 0 : RandomZeroPoint(rng);
  c.bias.clear();
  c.requant.clear();
  for (int32_t oc = 0; oc < c.cout; ++oc) {
    const int32_t b = static_cast<int32_t>(std::min(typical, 5e8));
    c.bias.push_back(Uniform(rng, -b, b));
    // int16 outputs map typical onto ~12800 steps instead of ~50.
    Requantizer r = testing_util::RandomRequantizer(rng, typical / (c.int16_out ? 256.0 : 1.0));
    c.requant.push_back(r);
    // int16 inputs: halve a channel's weights until it fits the per-channel bound.
    int8_t* w = c.filter.data() + static_cast<size_t>(oc) * depth;
    while (c.int16_in && ref::Int16InputAccumulatorBound(w, depth, c.bias[oc]) > ref::kAccumulatorMax)
      for (int32_t k = 0; k < depth; ++k) w[k] = static_cast<int8_t>(w[k] / 2);
  }
  switch (Uniform(rng, 0, 2)) {
    case 0: c.act = {out_lo, out_hi}; break;
    case 1: c.act = {c.zp_out, out_hi}; break;  // fused ReLU
    default: {
      const int32_t a = Uniform(rng, out_lo, out_hi), b = Uniform(rng, out_lo, out_hi);
      c.act = {std::min(a, b), std::max(a, b)};
    }
  }
  if (c.use_residual) {
    const int32_t left_shift = c.int16_out ? 15 : 20;
    const int32_t zp_res = c.int16_out ? 0 : RandomZeroPoint(rng), zp_sum = c.int16_out ? 0 : RandomZeroPoint(rng);
    const double s_conv = std::exp2(Uniform(rng, -80, -20) / 10.0), s_res = std::exp2(Uniform(rng, -80, -20) / 10.0);
    const double s_sum = std::max(s_conv, s_res) * std::exp2(Uniform(rng, -10, 20) / 10.0);
    c.add_oracle = oracle::MakeAddParams(s_conv, c.zp_out, s_res, zp_res, s_sum, zp_sum, left_shift);
    const oracle::AddParams& ap = c.add_oracle;
    c.add = {c.zp_out, zp_res, zp_sum, left_shift, {ap.m1.multiplier, ap.m1.shift}, {ap.m2.multiplier, ap.m2.shift},
             {ap.m_out.multiplier, ap.m_out.shift}};
    if (c.int16_out)
      c.residual16 = RandomInt16(rng, c.OutSize());
    else
      c.residual8 = RandomInt8(rng, c.OutSize());
    c.act = Uniform(rng, 0, 1) ? ref::ActivationRange{zp_sum, out_hi} : ref::ActivationRange{out_lo, out_hi};
  }
}

// The TFLite formula with an int64 accumulator (which must fit int32).
std::vector<int32_t> Oracle(const Case& c) {
  std::vector<int32_t> out(c.OutSize());
  const int32_t oh = c.OutH(), ow = c.OutW();
  const int64_t lo = c.int16_out ? -32768 : -128, hi = c.int16_out ? 32767 : 127;
  for (int32_t b = 0; b < c.n; ++b)
    for (int32_t oy = 0; oy < oh; ++oy)
      for (int32_t ox = 0; ox < ow; ++ox)
        for (int32_t co = 0; co < c.cout; ++co) {
          int64_t acc = c.bias[co];
          for (int32_t ky = 0; ky < c.kh; ++ky)
            for (int32_t kx = 0; kx < c.kw; ++kx) {
              const int32_t iy = oy * c.stride - c.pad.top + ky, ix = ox * c.stride - c.pad.left + kx;
              if (iy < 0 || iy >= c.h || ix < 0 || ix >= c.w) continue;
              for (int32_t ci = 0; ci < c.cin; ++ci) {
                const size_t at = ((static_cast<size_t>(b) * c.h + iy) * c.w + ix) * c.cin + ci;
                const int64_t x = c.int16_in ? c.input16[at] : c.input8[at];
                acc += (x - c.zp_in) * c.filter[((static_cast<size_t>(co) * c.kh + ky) * c.kw + kx) * c.cin + ci];
              }
            }
          EXPECT_LE(std::abs(acc), int64_t{std::numeric_limits<int32_t>::max()}) << c.Describe();
          const size_t at = ((static_cast<size_t>(b) * oh + oy) * ow + ox) * c.cout + co;
          const int64_t y = int64_t{oracle::Apply(testing_util::ToOracle(c.requant[co]), acc)} + c.zp_out;
          if (!c.use_residual) {
            out[at] = oracle::ClampTo(y, c.act.min, c.act.max);
          } else {
            const int32_t conv = oracle::ClampTo(y, lo, hi);
            out[at] = oracle::Add(c.add_oracle, conv, c.int16_out ? c.residual16[at] : c.residual8[at], c.act.min,
                                  c.act.max);
          }
        }
  return out;
}

// Runs `conv` (ref::Conv2d, kernels::Conv2d or a Conv2dPacked wrapper) on the
// case's types; the result widened to int32.
template <typename Conv>
Status RunConv(const Case& c, std::vector<int32_t>& result, Conv conv) {
  const ref::Conv2dParams params{c.stride, c.stride, c.pad, c.act};
  const ref::Conv2dQuant quant{c.zp_in, c.zp_out, c.requant.data(), nullptr};
  const TensorView<const int8_t> filter{c.filter.data(), MakeShape(c.cout, c.kh, c.kw, c.cin)};
  const TensorView<const int32_t> bias{c.bias.data(), MakeShape(c.cout)};
  const ref::Conv2dResidual r8{{c.residual8.data(), c.OutShape()}, c.add};
  const ref::Conv2dResidual16 r16{{c.residual16.data(), c.OutShape()}, c.add};
  Status s;
  if (c.int16_out) {
    std::vector<int16_t> out(c.OutSize(), 0x5555);
    const TensorView<int16_t> o{out.data(), c.OutShape()};
    s = c.int16_in ? conv(params, quant, TensorView<const int16_t>{c.input16.data(), c.InShape()}, filter, bias,
                          c.use_residual ? &r16 : nullptr, o)
                   : conv(params, quant, TensorView<const int8_t>{c.input8.data(), c.InShape()}, filter, bias,
                          c.use_residual ? &r16 : nullptr, o);
    result.assign(out.begin(), out.end());
  } else {
    std::vector<int8_t> out(c.OutSize(), 0x55);
    const TensorView<int8_t> o{out.data(), c.OutShape()};
    s = c.int16_in ? conv(params, quant, TensorView<const int16_t>{c.input16.data(), c.InShape()}, filter, bias,
                          c.use_residual ? &r8 : nullptr, o)
                   : conv(params, quant, TensorView<const int8_t>{c.input8.data(), c.InShape()}, filter, bias,
                          c.use_residual ? &r8 : nullptr, o);
    result.assign(out.begin(), out.end());
  }
  return s;
}

const auto kRef = [](const auto&... args) { return ref::Conv2d(args...); };

Case RandomCase(std::mt19937_64& rng, bool int16_in, bool int16_out) {
  Case c;
  c.int16_in = int16_in, c.int16_out = int16_out;
  c.n = Uniform(rng, 1, 2);
  c.kh = Uniform(rng, 1, 5);
  c.kw = Uniform(rng, 1, 5);
  c.stride = Uniform(rng, 1, 2);
  c.pad = {Uniform(rng, 0, 2), Uniform(rng, 0, 2), Uniform(rng, 0, 2), Uniform(rng, 0, 2)};
  c.h = std::max(Uniform(rng, 1, 9), c.kh - c.pad.top - c.pad.bottom);
  c.w = std::max(Uniform(rng, 1, 9), c.kw - c.pad.left - c.pad.right);
  const int32_t widths[] = {1, 3, 4, 7, 8, 15, 16, 17, 31, 32, 33, 64, 65};
  c.cin = widths[Uniform(rng, 0, 12)];
  c.cout = widths[Uniform(rng, 0, 12)];
  c.use_residual = Uniform(rng, 0, 2) == 0;
  Fill(rng, c);
  return c;
}

struct TypePair {
  bool int16_in, int16_out;
};
constexpr TypePair kPairs[] = {{true, true}, {true, false}, {false, true}};

TEST(Conv2d16x8, ReferenceMatchesTheTfliteFormulaOnRandomShapesAndInt16Extremes) {
  std::mt19937_64 rng(1601);
  for (const TypePair& t : kPairs)
    for (int i = 0; i < 60; ++i) {
      const Case c = RandomCase(rng, t.int16_in, t.int16_out);
      std::vector<int32_t> got;
      const Status s = RunConv(c, got, kRef);
      ASSERT_TRUE(s.ok()) << s.message << " in " << c.Describe();
      const std::vector<int32_t> want = Oracle(c);
      for (size_t k = 0; k < want.size(); ++k) ASSERT_EQ(got[k], want[k]) << "element " << k << " of " << c.Describe();
    }
}

TEST(Conv2d16x8, ReferenceRejectsNonzeroInt16ZeroPointPadValuesAndTheChannelBound) {
  std::mt19937_64 rng(1602);
  Case c;
  c.cin = 8, c.cout = 3, c.kh = c.kw = 3, c.h = c.w = 4, c.pad = {1, 1, 1, 1};
  Fill(rng, c);
  std::vector<int32_t> got;
  const auto with_quant = [&](const ref::Conv2dQuant& q) {
    return [q](const ref::Conv2dParams& p, const ref::Conv2dQuant&, auto in, auto f, auto b, auto r, auto o) {
      return ref::Conv2d(p, q, in, f, b, r, o);
    };
  };
  const Status zp = RunConv(c, got, with_quant({1, 0, c.requant.data(), nullptr}));
  EXPECT_EQ(zp.code, StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(zp.message).find("int16 input zero point"), std::string::npos) << zp.message;
  const int8_t pad_values[8] = {};
  const Status pv = RunConv(c, got, with_quant({0, 0, c.requant.data(), pad_values}));
  EXPECT_EQ(pv.code, StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(pv.message).find("pad values"), std::string::npos) << pv.message;

  // Channel 1 at sum|w| = 72 * 127 = 9144 plus a bias that crosses INT32_MAX by one.
  for (int32_t k = 0; k < 72; ++k) c.filter[72 + k] = static_cast<int8_t>(k % 2 ? 127 : -127);
  c.bias[1] = static_cast<int32_t>(std::numeric_limits<int32_t>::max() - int64_t{9144} * 32768 + 1);
  const Status bound = RunConv(c, got, kRef);
  EXPECT_EQ(bound.code, StatusCode::kUnsupported);
  EXPECT_EQ(bound.found, 1);
  EXPECT_NE(std::string(bound.message).find("output channel"), std::string::npos) << bound.message;
  c.bias[1] -= 1;  // exactly at the bound: accepted, and the oracle's int64 sum fits
  const Status at = RunConv(c, got, kRef);
  EXPECT_TRUE(at.ok()) << at.message;
}

class Variant16x8 : public testing_util::KernelVariantTest {};

// kernels::Conv2d on 1 and 3 threads and Conv2dPacked (which runs the
// unpacked variants for 16x8) all equal ref::Conv2d.
void ExpectVariantMatchesReference(const Case& c) {
  std::vector<int32_t> want, got;
  const Status sw = RunConv(c, want, kRef);
  ASSERT_TRUE(sw.ok()) << sw.message << " in " << c.Describe();
  tools::StdThreadParallelFor threads(3);
  const ParallelFor parallel = threads.get();
  for (const ParallelFor* p : {static_cast<const ParallelFor*>(nullptr), &parallel}) {
    const auto dispatch = [p](const auto& params, const auto& quant, auto in, auto f, auto b, auto r, auto o) {
      return kernels::Conv2d(testing_util::TestContext(p), params, quant, in, f, b, r, o);
    };
    const Status sg = RunConv(c, got, dispatch);
    ASSERT_TRUE(sg.ok()) << sg.message << " in " << c.Describe();
    ASSERT_EQ(want, got) << "Conv2d" << (p ? " on 3 threads" : "") << " in " << c.Describe();
  }
  std::vector<uint8_t> storage(static_cast<size_t>(PackedConv2dFilterBytes(ActiveKernelVariant(),
                                                                           MakeShape(c.cout, c.kh, c.kw, c.cin))) + 64);
  uint8_t* aligned = storage.data() + (64 - reinterpret_cast<uintptr_t>(storage.data()) % 64) % 64;
  PackedConv2dFilter packed;
  ASSERT_TRUE(PackConv2dFilter(ActiveKernelVariant(), {c.filter.data(), MakeShape(c.cout, c.kh, c.kw, c.cin)},
                               {c.bias.data(), MakeShape(c.cout)}, c.zp_in, aligned,
                               static_cast<int64_t>(storage.size()) - 64, &packed)
                  .ok());
  const auto packed_conv = [&](const auto& params, const auto& quant, auto in, auto, auto, auto r, auto o) {
    return kernels::Conv2dPacked(testing_util::TestContext(&parallel), params, quant, in, packed, r, o);
  };
  if (c.int16_in || c.int16_out) {
    const Status sp = RunConv(c, got, packed_conv);
    ASSERT_TRUE(sp.ok()) << sp.message << " in " << c.Describe();
    ASSERT_EQ(want, got) << "Conv2dPacked in " << c.Describe();
  }
}

TEST_P(Variant16x8, Conv2dMatchesReferenceOnRandomShapes) {
  std::mt19937_64 rng(1603 + static_cast<int>(GetParam()));
  for (const TypePair& t : kPairs)
    for (int i = 0; i < 80; ++i) ExpectVariantMatchesReference(RandomCase(rng, t.int16_in, t.int16_out));
}

TEST_P(Variant16x8, Conv2dMatchesReferenceOnResNet18GeometriesAndSaturation) {
  std::mt19937_64 rng(1604);
  struct Geometry {
    int32_t hw, cin, cout, k, stride, pad;
    bool in16, residual;
  };
  const Geometry geometries[] = {
      {24, 3, 64, 7, 2, 3, false, false},   // conv1 reads the int8 image, writes int16
      {6, 64, 64, 3, 1, 1, true, true},     // layer1 conv2 + residual
      {6, 64, 128, 3, 2, 1, true, false},   // layer2.0 conv1
      {6, 64, 128, 1, 2, 0, true, false},   // layer2.0 downsample
      {3, 256, 512, 3, 2, 1, true, false},  // layer4.0 conv1
      {2, 512, 512, 3, 1, 1, true, true},   // layer4 conv2 + residual (K = 4608)
  };
  for (const Geometry& g : geometries) {
    Case c;
    c.int16_in = g.in16, c.int16_out = true, c.use_residual = g.residual;
    c.h = c.w = g.hw, c.cin = g.cin, c.cout = g.cout, c.kh = c.kw = g.k, c.stride = g.stride;
    c.pad = {g.pad, g.pad, g.pad, g.pad};
    Fill(rng, c);  // halves the weights of channels past the int16-input bound (K >= 2304)
    ExpectVariantMatchesReference(c);
    // Saturate: every input at -32768 against the largest weights of one
    // sign the bound allows (127 up to K = 516), zero bias.
    if (c.int16_in) {
      const int32_t depth = g.k * g.k * g.cin;
      const int32_t w_max = std::min(127, static_cast<int32_t>(ref::kAccumulatorMax / 32768 / depth));
      std::fill(c.input16.begin(), c.input16.end(), int16_t{-32768});
      for (size_t k = 0; k < c.filter.size(); ++k)
        c.filter[k] = static_cast<int8_t>(k / depth % 2 ? w_max : -w_max);
      std::fill(c.bias.begin(), c.bias.end(), 0);
      ExpectVariantMatchesReference(c);
    }
  }
}

TEST_P(Variant16x8, Conv2dErrorsAreTheReferenceErrors) {
  std::mt19937_64 rng(1605);
  Case c;
  c.cin = 600, c.cout = 2;
  Fill(rng, c);
  std::fill(c.filter.begin(), c.filter.end(), int8_t{127});  // 600 * 127 * 32768 > INT32_MAX
  std::vector<int32_t> got;
  const Status want = RunConv(c, got, kRef);
  const auto dispatch = [](const auto& params, const auto& quant, auto in, auto f, auto b, auto r, auto o) {
    return kernels::Conv2d(testing_util::TestContext(), params, quant, in, f, b, r, o);
  };
  const Status have = RunConv(c, got, dispatch);
  EXPECT_EQ(want.code, StatusCode::kUnsupported);
  EXPECT_EQ(have.code, want.code);
  EXPECT_EQ(have.found, want.found);
  EXPECT_STREQ(have.message, want.message);
}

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

INSTANTIATE_TEST_SUITE_P(AllVariants, Variant16x8, testing_util::AllKernelVariants(),
                         testing_util::KernelVariantParamName);

TEST(Pool16x8, MaxPoolKeepsInt16ExtremesAndPaddingNeverWins) {
  const std::vector<int16_t> x = {-32768, -32768, -32768, -32767, 32767, 5, -1, 0, 12};  // 3x3x1
  std::vector<int16_t> out(4, 0);
  ref::MaxPool2dParams p;  // 3x3, stride 2, pad 1
  p.padding = {1, 1, 1, 1};
  p.activation = ref::FullRange<int16_t>();
  ASSERT_TRUE(ref::MaxPool2d(p, {x.data(), MakeShape(1, 3, 3, 1)}, {out.data(), MakeShape(1, 2, 2, 1)}).ok());
  EXPECT_EQ(out, (std::vector<int16_t>{32767, 32767, 32767, 32767}));
  const std::vector<int16_t> low(9, -32768);
  ASSERT_TRUE(ref::MaxPool2d(p, {low.data(), MakeShape(1, 3, 3, 1)}, {out.data(), MakeShape(1, 2, 2, 1)}).ok());
  EXPECT_EQ(out, (std::vector<int16_t>(4, -32768)));  // padding (implicitly lower) never wins
  p.activation = {-100, 100};
  ASSERT_TRUE(ref::MaxPool2d(p, {x.data(), MakeShape(1, 3, 3, 1)}, {out.data(), MakeShape(1, 2, 2, 1)}).ok());
  EXPECT_EQ(out, (std::vector<int16_t>(4, 100)));
}

TEST(Pool16x8, GlobalAveragePoolMatchesTheTfliteMeanFormula) {
  std::mt19937_64 rng(1607);
  for (int i = 0; i < 40; ++i) {
    const int32_t h = Uniform(rng, 1, 9), w = Uniform(rng, 1, 9), c = Uniform(rng, 1, 40);
    const std::vector<int16_t> x = RandomInt16(rng, static_cast<size_t>(h) * w * c);
    const ref::MeanQuant q{0, 0, QuantizeMultiplier(std::exp2(Uniform(rng, -30, 10) / 10.0f))};
    std::vector<int16_t> got16(c);
    std::vector<int8_t> got8(c);
    ref::MeanQuant q8 = q;
    q8.output_zero_point = RandomZeroPoint(rng);
    q8.scale = QuantizeMultiplier(std::exp2(Uniform(rng, -100, -60) / 10.0f));
    ASSERT_TRUE(ref::GlobalAveragePool(q, {x.data(), MakeShape(1, h, w, c)}, {got16.data(), MakeShape(1, c)}).ok());
    ASSERT_TRUE(ref::GlobalAveragePool(q8, {x.data(), MakeShape(1, h, w, c)}, {got8.data(), MakeShape(1, c)}).ok());
    for (int32_t ch = 0; ch < c; ++ch) {
      int64_t sum = 0;
      for (int32_t p = 0; p < h * w; ++p) sum += x[static_cast<size_t>(p) * c + ch];
      const auto mean = [&](const Requantizer& r, int64_t lo, int64_t hi, int32_t zp) {
        const int64_t a = oracle::Apply(testing_util::ToOracle(r), sum), n = int64_t{h} * w;
        const int64_t rounded = a > 0 ? (a + n / 2) / n : (a - n / 2) / n;
        return std::clamp(rounded + zp, lo, hi);
      };
      ASSERT_EQ(got16[ch], mean(q.scale, -32768, 32767, 0)) << "channel " << ch;
      ASSERT_EQ(got8[ch], mean(q8.scale, -128, 127, q8.output_zero_point)) << "channel " << ch;
    }
  }
}

}  // namespace
}  // namespace sqhoi::kernels
