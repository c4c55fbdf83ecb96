// conv2d, every path. The int8 reference bit for bit against a
// straightforward TFLite ConvPerChannel written here (int64 accumulator,
// gemmlowp rounding), on random shapes with padding edges, stride-2 partial
// windows, extreme zero points and weights, saturating requantizers, fused
// ReLU, pad values and the fused residual add. Every kernel variant
// (kernels::Conv2d and Conv2dPacked, on 1 to 7 threads, in exactly their
// scratch) against the reference, bit for bit: ResNet-18 geometries,
// requantization ties and saturation, the int32 accumulator bound at
// K = 4608, identical errors. The 16x8 (int16 activations) reference against
// the TFLite formula and its variants against it; packed filters read in
// place. Variants this build or CPU lacks are skipped with the reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "kernels/kernels.hpp"
#include "kernels/conv2d/conv2d_ref.hpp"
#include "tests/kernels/random_quant.hpp"
#include "tests/kernels/tflite_oracle.hpp"
#include "tests/kernels/variant_test.hpp"
#include "tools/common/std_thread_parallel_for.hpp"

namespace sqhoi::ref {
namespace {

using testing_util::RandomInt8;
using testing_util::RandomZeroPoint;
using testing_util::Uniform;

// One int8 conv case, for the reference and the variant tests.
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

// Data and quantization biased toward the edges.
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

// ---- The reference against the TFLite formula ------------------------------

// TFLite reference_integer_ops::ConvPerChannel, plus the pad-value extension.
std::vector<int8_t> OracleConv(const ConvCase& c, ActivationRange act) {
  const int32_t oh = c.OutH(), ow = c.OutW();
  std::vector<int8_t> out(static_cast<size_t>(c.n) * oh * ow * c.cout);
  for (int b = 0; b < c.n; ++b)
    for (int oy = 0; oy < oh; ++oy)
      for (int ox = 0; ox < ow; ++ox)
        for (int oc = 0; oc < c.cout; ++oc) {
          int64_t acc = 0;
          for (int fy = 0; fy < c.kh; ++fy)
            for (int fx = 0; fx < c.kw; ++fx)
              for (int ic = 0; ic < c.cin; ++ic) {
                const int iy = oy * c.stride_h - c.pad.top + fy, ix = ox * c.stride_w - c.pad.left + fx;
                int32_t v;
                if (iy >= 0 && iy < c.h && ix >= 0 && ix < c.w)
                  v = c.input[((static_cast<size_t>(b) * c.h + iy) * c.w + ix) * c.cin + ic];
                else if (c.use_pad_values)
                  v = c.pad_values[ic];
                else
                  continue;
                acc += int64_t{v - c.zp_in} * c.filter[((static_cast<size_t>(oc) * c.kh + fy) * c.kw + fx) * c.cin + ic];
              }
          if (c.use_bias) acc += c.bias[oc];
          const int64_t y = int64_t{oracle::Apply(testing_util::ToOracle(c.requant[oc]), acc)} + c.zp_out;
          out[((static_cast<size_t>(b) * oh + oy) * ow + ox) * c.cout + oc] =
              static_cast<int8_t>(std::clamp<int64_t>(y, act.min, act.max));
        }
  return out;
}

ConvCase RandomCase(std::mt19937_64& rng) {
  ConvCase c;
  c.n = Uniform(rng, 1, 2);
  c.kh = Uniform(rng, 1, 7);
  c.kw = Uniform(rng, 1, 7);
  c.stride_h = Uniform(rng, 1, 3);
  c.stride_w = Uniform(rng, 1, 3);
  c.pad = {Uniform(rng, 0, 3), Uniform(rng, 0, 3), Uniform(rng, 0, 3), Uniform(rng, 0, 3)};
  c.h = std::max(Uniform(rng, 1, 11), c.kh - c.pad.top - c.pad.bottom);
  c.w = std::max(Uniform(rng, 1, 11), c.kw - c.pad.left - c.pad.right);
  c.cin = Uniform(rng, 1, 9);
  c.cout = Uniform(rng, 1, 9);
  return c;
}

Status RunConv(const ConvCase& c, const Conv2dResidual* residual, std::vector<int8_t>& out) {
  out.assign(static_cast<size_t>(c.n) * c.OutH() * c.OutW() * c.cout, 0);
  const Conv2dParams params{c.stride_h, c.stride_w, c.pad, c.act};
  const Conv2dQuant quant{c.zp_in, c.zp_out, c.requant.data(), c.use_pad_values ? c.pad_values.data() : nullptr};
  return Conv2d(params, quant, {c.input.data(), MakeShape(c.n, c.h, c.w, c.cin)},
                {c.filter.data(), MakeShape(c.cout, c.kh, c.kw, c.cin)},
                {c.use_bias ? c.bias.data() : nullptr, MakeShape(c.cout)}, residual,
                {out.data(), MakeShape(c.n, c.OutH(), c.OutW(), c.cout)});
}

void ExpectConvMatchesOracle(const ConvCase& c) {
  std::vector<int8_t> got;
  const Status s = RunConv(c, nullptr, got);
  ASSERT_TRUE(s.ok()) << s.message << " expected " << s.expected << " found " << s.found;
  const std::vector<int8_t> want = OracleConv(c, c.act);
  ASSERT_EQ(got, want) << "in " << c.n << "x" << c.h << "x" << c.w << "x" << c.cin << " k " << c.kh << "x" << c.kw
                       << " s " << c.stride_h << "," << c.stride_w << " pad " << c.pad.top << c.pad.left
                       << c.pad.bottom << c.pad.right << " zp " << c.zp_in << "," << c.zp_out;
}

TEST(Conv2d, MatchesTfliteFormulaOnRandomShapesPaddingStridesAndEdgeQuantization) {
  std::mt19937_64 rng(11);
  int saturated = 0, outputs = 0;
  for (int i = 0; i < 1000; ++i) {
    ConvCase c = RandomCase(rng);
    FillData(rng, c);
    ExpectConvMatchesOracle(c);
    for (int8_t v : OracleConv(c, FullRange<int8_t>())) saturated += (v == -128 || v == 127), ++outputs;
  }
  // The requantizer spread must exercise saturation without making it the rule.
  EXPECT_GT(saturated, outputs / 50);
  EXPECT_LT(saturated, outputs / 2);
}

TEST(Conv2d, MatchesTfliteFormulaOnResNet18LayerGeometries) {
  struct Geometry { int32_t h, cin, cout, k, stride, pad; };
  // conv1 7x7/2 pad 3, 3x3/1 pad 1, 3x3/2 pad 1 (partial last window), 1x1/2 downsample.
  const Geometry geometries[] = {{19, 3, 8, 7, 2, 3}, {9, 16, 8, 3, 1, 1}, {9, 16, 8, 3, 2, 1}, {10, 16, 8, 3, 2, 1},
                                 {9, 16, 8, 1, 2, 0}, {8, 16, 8, 1, 2, 0}};
  std::mt19937_64 rng(12);
  for (const Geometry& g : geometries) {
    for (int rep = 0; rep < 6; ++rep) {
      ConvCase c{};
      c.n = 1, c.h = g.h, c.w = g.h + 1, c.cin = g.cin, c.cout = g.cout, c.kh = g.k, c.kw = g.k;
      c.stride_h = c.stride_w = g.stride;
      c.pad = {g.pad, g.pad, g.pad, g.pad};
      FillData(rng, c);
      ExpectConvMatchesOracle(c);
    }
  }
}

TEST(Conv2d, PadValuesEnterPaddedPositionsOnly) {
  // With pad_values == zp_in everywhere, the result must equal the no-pad-values run.
  std::mt19937_64 rng(13);
  for (int i = 0; i < 100; ++i) {
    ConvCase c = RandomCase(rng);
    FillData(rng, c);
    c.use_pad_values = false;
    std::vector<int8_t> plain, padded;
    ASSERT_TRUE(RunConv(c, nullptr, plain).ok());
    c.use_pad_values = true;
    c.pad_values.assign(static_cast<size_t>(c.cin), static_cast<int8_t>(c.zp_in));
    ASSERT_TRUE(RunConv(c, nullptr, padded).ok());
    ASSERT_EQ(plain, padded);
  }
}

TEST(Conv2d, FusedResidualEqualsConvThenTfliteAdd) {
  std::mt19937_64 rng(14);
  for (int i = 0; i < 300; ++i) {
    ConvCase c = RandomCase(rng);
    FillData(rng, c);
    const int32_t zp_res = RandomZeroPoint(rng), zp_sum = RandomZeroPoint(rng);
    const double s_conv = std::exp2(Uniform(rng, -80, -20) / 10.0), s_res = std::exp2(Uniform(rng, -80, -20) / 10.0);
    const double s_sum = std::max(s_conv, s_res) * std::exp2(Uniform(rng, -10, 20) / 10.0);
    const oracle::AddParams ap = oracle::MakeAddParams(s_conv, c.zp_out, s_res, zp_res, s_sum, zp_sum, 20);
    const std::vector<int8_t> res = RandomInt8(rng, static_cast<size_t>(c.n) * c.OutH() * c.OutW() * c.cout);
    Conv2dResidual residual{{res.data(), MakeShape(c.n, c.OutH(), c.OutW(), c.cout)},
                            {c.zp_out, zp_res, zp_sum, 20, {ap.m1.multiplier, ap.m1.shift},
                             {ap.m2.multiplier, ap.m2.shift}, {ap.m_out.multiplier, ap.m_out.shift}}};
    // The add's ReLU is on the sum's zero point.
    c.act = Uniform(rng, 0, 1) ? ActivationRange{zp_sum, 127} : FullRange<int8_t>();
    std::vector<int8_t> got;
    const Status s = RunConv(c, &residual, got);
    ASSERT_TRUE(s.ok()) << s.message << " " << s.expected << " " << s.found;
    const std::vector<int8_t> conv = OracleConv(c, FullRange<int8_t>());
    for (size_t j = 0; j < got.size(); ++j)
      ASSERT_EQ(got[j], oracle::Add(ap, conv[j], res[j], c.act.min, c.act.max)) << "element " << j;
  }
}

// Worst case of the documented bound at the model's largest conv (3x3x512,
// K = 4608): every product at 255 * 128 with the bias filling the rest of
// int32, so |acc| = 2^31 - 1 exactly; one more unit of bias is refused.
TEST(Conv2d, AccumulatorBoundAtK4608IsExactAndEnforced) {
  const int32_t cin = 512, depth = 3 * 3 * cin;
  const int64_t products = int64_t{depth} * 255 * 128;
  ASSERT_EQ(products, 150405120);
  struct Extreme { int8_t x; int32_t zp; int8_t w; int32_t sign; };
  for (const Extreme e : {Extreme{127, -128, -128, -1}, Extreme{-128, 127, -128, 1}, Extreme{127, -128, 127, 1}}) {
    ConvCase c{};
    c.n = 1, c.h = 3, c.w = 3, c.cin = cin, c.cout = 2, c.kh = 3, c.kw = 3, c.stride_h = c.stride_w = 1;
    c.zp_in = e.zp, c.zp_out = 0, c.act = FullRange<int8_t>();
    c.input.assign(static_cast<size_t>(3 * 3 * cin), e.x);
    c.filter.assign(static_cast<size_t>(2 * depth), e.w);
    const int64_t prod = int64_t{depth} * (e.x - e.zp) * e.w;
    const int64_t headroom = INT32_MAX - int64_t{depth} * 255 * 128;
    c.bias = {static_cast<int32_t>(e.sign * headroom), static_cast<int32_t>(-e.sign * headroom)};
    // Map +-(2^31 - 1) onto about +-100 so the exact accumulator is visible in the output.
    c.requant.assign(2, QuantizeMultiplier(100.0f / 2147483647.0f));
    std::vector<int8_t> got;
    const Status s = RunConv(c, nullptr, got);
    ASSERT_TRUE(s.ok()) << s.message << " " << s.expected << " " << s.found;
    const int64_t acc0 = prod + c.bias[0];
    if (e.w == -128) {
      EXPECT_EQ(std::abs(prod) + headroom, INT32_MAX);  // the bound is attained
    }
    EXPECT_EQ(got, OracleConv(c, c.act));
    EXPECT_EQ(got[0], static_cast<int8_t>(std::lround(static_cast<double>(acc0) * 100.0 / 2147483647.0)));
    c.bias[0] += c.bias[0] > 0 ? 1 : -1;
    const Status over = RunConv(c, nullptr, got);
    EXPECT_EQ(over.code, StatusCode::kUnsupported);
    EXPECT_EQ(over.found, int64_t{INT32_MAX} + 1);
  }
}

TEST(Conv2d, RejectsBadShapesAndQuantizationWithSpecificErrors) {
  std::mt19937_64 rng(15);
  ConvCase c{};
  c.n = 1, c.h = 5, c.w = 5, c.cin = 3, c.cout = 2, c.kh = 3, c.kw = 3, c.stride_h = c.stride_w = 2;
  c.pad = {1, 1, 1, 1};
  FillData(rng, c);
  std::vector<int8_t> out(static_cast<size_t>(3 * 3 * 2));
  const Conv2dParams params{2, 2, c.pad, c.act};
  const Conv2dQuant quant{c.zp_in, c.zp_out, c.requant.data(), nullptr};
  const TensorView<const int8_t> in{c.input.data(), MakeShape(1, 5, 5, 3)};
  const TensorView<const int8_t> f{c.filter.data(), MakeShape(2, 3, 3, 3)};
  const TensorView<const int32_t> bias{c.bias.data(), MakeShape(2)};
  ASSERT_TRUE(Conv2d(params, quant, in, f, bias, nullptr, {out.data(), MakeShape(1, 3, 3, 2)}).ok());

  Status s = Conv2d(params, quant, in, f, bias, nullptr, {out.data(), MakeShape(1, 2, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: output height");
  EXPECT_EQ(s.expected, 3);
  EXPECT_EQ(s.found, 2);
  s = Conv2d(params, quant, in, {c.filter.data(), MakeShape(2, 3, 3, 2)}, bias, nullptr, {out.data(), MakeShape(1, 3, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: filter input channels differ from input channels");
  s = Conv2d(params, quant, {c.input.data(), MakeShape(5, 5, 3)}, f, bias, nullptr, {out.data(), MakeShape(1, 3, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: input rank (NHWC)");
  s = Conv2d({0, 2, c.pad, c.act}, quant, in, f, bias, nullptr, {out.data(), MakeShape(1, 3, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: stride must be >= 1");
  s = Conv2d(params, {c.zp_in, c.zp_out, nullptr, nullptr}, in, f, bias, nullptr, {out.data(), MakeShape(1, 3, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: null per-channel output requantizers");
  s = Conv2d(params, {200, c.zp_out, c.requant.data(), nullptr}, in, f, bias, nullptr, {out.data(), MakeShape(1, 3, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: input zero point outside int8");
  std::vector<Requantizer> bad = c.requant;
  bad[1].shift = 31;
  s = Conv2d(params, {c.zp_in, c.zp_out, bad.data(), nullptr}, in, f, bias, nullptr, {out.data(), MakeShape(1, 3, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: output requantizer of a channel out of range");
  s = Conv2d({2, 2, c.pad, {10, -10}}, quant, in, f, bias, nullptr, {out.data(), MakeShape(1, 3, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: activation range outside int8");
  const std::vector<int8_t> res(out.size());
  Conv2dResidual r{{res.data(), MakeShape(1, 3, 3, 2)}, {c.zp_out + 1 > 127 ? 0 : c.zp_out + 1, 0, 0, 20, {1 << 30, 0}, {1 << 30, 0}, {1 << 30, -5}}};
  s = Conv2d(params, quant, in, f, bias, &r, {out.data(), MakeShape(1, 3, 3, 2)});
  EXPECT_STREQ(s.message, "conv2d: residual add input1 zero point differs from conv output zero point");
}

}  // namespace
}  // namespace sqhoi::ref

namespace sqhoi::kernels {
namespace {

using ref::ConvCase;
using ref::FillData;
using testing_util::CpuRunsVnni;
using testing_util::PackedFilter;
using testing_util::RandomInt16;
using testing_util::RandomInt8;
using testing_util::RandomZeroPoint;
using testing_util::Scratch;
using testing_util::UniformInt8;
using testing_util::Uniform;

// ---- Every variant of kernels::Conv2d against the reference -----------------

SQHOI_KERNEL_VARIANT_SUITE(Variant);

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

// c's filter packed for `variant`.
PackedFilter PackFilter(const ConvCase& c, KernelVariant variant) {
  return PackedFilter(variant, {c.filter.data(), MakeShape(c.cout, c.kh, c.kw, c.cin)},
                      {c.use_bias ? c.bias.data() : nullptr, MakeShape(c.cout)}, c.zp_in);
}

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
  const PackedFilter pf = PackFilter(c, ActiveKernelVariant());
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
    const PackedFilter pf = PackFilter(c, ActiveKernelVariant());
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
// packed microkernel where the CPU has it (VNNI, NEON dot), else the original filter.
TEST_P(Variant, Conv2dPackedForAnotherVariantFallsBackToTheOriginalFilter) {
  std::mt19937_64 rng(79);
  ConvCase c;
  c.h = 7, c.w = 6, c.cin = 33, c.cout = 20, c.kh = c.kw = 3, c.pad = {1, 1, 1, 1};
  FillData(rng, c);
  std::vector<int8_t> want, got;
  ASSERT_TRUE(CallConv(c, want, RefConv2d).ok());
  for (const KernelVariant layout : {KernelVariant::kAvx512Vnni, KernelVariant::kNeonDot}) {
    const PackedFilter pf = PackFilter(c, layout);
    ASSERT_TRUE(pf.status.ok()) << pf.status.message;
    EXPECT_NE(pf.packed.weights, nullptr);
    ASSERT_TRUE(CallConvPacked(c, pf.packed, got, nullptr).ok());
    ExpectSameOutput(want, got, c, layout == KernelVariant::kNeonDot ? "Conv2dPacked (NEON layout)" : "Conv2dPacked (VNNI layout)");
  }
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
  // The NEON dot layout: the same bytes, bias_corr without the + 128 (sdot takes the raw x).
  EXPECT_EQ(PackedConv2dFilterBytes(KernelVariant::kNeonDot, shape), 2 * 12 * 64 + 2 * 16 * 4);
  alignas(64) static uint8_t neon[4096];
  PackedConv2dFilter packed_neon;
  ASSERT_TRUE(PackConv2dFilter(KernelVariant::kNeonDot, {filter.data(), shape}, {bias.data(), MakeShape(17)}, -5,
                               neon, sizeof(neon), &packed_neon).ok());
  EXPECT_EQ(std::memcmp(packed_neon.weights, packed.weights, 2 * 12 * 64), 0);
  EXPECT_EQ(packed_neon.bias_corr[5], 1000 - (-5) * sum_w);
  EXPECT_EQ(packed_neon.bias_corr[20], 0);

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
  const PackedFilter pf = PackFilter(c, ActiveKernelVariant());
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

// ---- Scratch: the *ScratchBytes twins are exact -------------------------------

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
    const PackedFilter pf = PackFilter(c, ActiveKernelVariant());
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

// ---- 16x8: int16 activations, int8 weights ---------------------------------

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

SQHOI_KERNEL_VARIANT_SUITE(Variant16x8);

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
  const PackedFilter pf(ActiveKernelVariant(), {c.filter.data(), MakeShape(c.cout, c.kh, c.kw, c.cin)},
                        {c.bias.data(), MakeShape(c.cout)}, c.zp_in);
  ASSERT_TRUE(pf.status.ok()) << pf.status.message;
  const PackedConv2dFilter& packed = pf.packed;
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

// ---- Packed filters read in place ------------------------------------------

// Packed filters read in place (kernels::PackedConv2dFilterAt, as the runtime
// reads a model package's packed weights): the view points into the packed
// bytes, Conv2dPacked runs the packed microkernel whatever variant is active
// and equals the reference bit for bit, and where the CPU cannot run the
// layout it refuses (there is no original filter to fall back to).
SQHOI_KERNEL_VARIANT_SUITE(PackedInPlace);

TEST(PackedConv2dFilterAt, PointsIntoThePackedBytesAndChecksThem) {
  std::mt19937_64 rng(91);
  const Shape shape = MakeShape(20, 3, 3, 7);
  const std::vector<int8_t> filter = UniformInt8(rng, 20 * 63, -127, 127);
  const std::vector<int32_t> bias(20, 77);
  const PackedFilter p(KernelVariant::kAvx512Vnni, {filter.data(), shape}, {bias.data(), MakeShape(20)}, -3);
  EXPECT_TRUE(p.status.ok()) << p.status.message;
  PackedConv2dFilter view;
  ASSERT_TRUE(PackedConv2dFilterAt(KernelVariant::kAvx512Vnni, shape, {bias.data(), MakeShape(20)}, -3, p.bytes.data, p.size,
                                   &view)
                  .ok());
  EXPECT_EQ(view.variant, KernelVariant::kAvx512Vnni);
  EXPECT_EQ(view.filter.data, nullptr);  // no original: the packed bytes are all there is
  EXPECT_TRUE(view.filter.shape == shape);
  EXPECT_EQ(view.input_zero_point, -3);
  EXPECT_EQ(view.weights, p.packed.weights);
  EXPECT_EQ(view.bias_corr, p.packed.bias_corr);

  const Status short_bytes = PackedConv2dFilterAt(KernelVariant::kAvx512Vnni, shape, {}, -3, p.bytes.data, p.size - 4, &view);
  EXPECT_STREQ(short_bytes.message, "PackedConv2dFilterAt: bytes != PackedConv2dFilterBytes");
  EXPECT_EQ(short_bytes.expected, p.size);
  EXPECT_EQ(short_bytes.found, p.size - 4);
  EXPECT_STREQ(PackedConv2dFilterAt(KernelVariant::kAvx512Vnni, shape, {}, -3, p.bytes.data + 4, p.size, &view).message,
               "PackedConv2dFilterAt: packed bytes null or not 64-byte aligned");
  EXPECT_STREQ(PackedConv2dFilterAt(KernelVariant::kScalar, shape, {}, -3, p.bytes.data, p.size, &view).message,
               "PackedConv2dFilterAt: the variant has no packed layout for this shape");
}

// Deeper than the microkernel takes (3x3x512): no packed layout, so codegen keeps such weights plain.
TEST(PackedConv2dFilterAt, NoPackedLayoutAboveTheMicrokernelsDepth) {
  EXPECT_GT(PackedConv2dFilterBytes(KernelVariant::kAvx512Vnni, MakeShape(16, 3, 3, 512)), 0);
  EXPECT_EQ(PackedConv2dFilterBytes(KernelVariant::kAvx512Vnni, MakeShape(16, 3, 3, 513)), 0);
}

TEST_P(PackedInPlace, ConvRunsItsLayoutWhateverTheActiveVariantOrRefuses) {
  std::mt19937_64 rng(92);
  const int32_t h = 9, w = 8, cin = 21, cout = 35, zp_in = 5, zp_out = -7;
  const Shape shape = MakeShape(cout, 3, 3, cin);
  const std::vector<int8_t> input = UniformInt8(rng, static_cast<size_t>(h) * w * cin, -128, 127);
  const std::vector<int8_t> filter = UniformInt8(rng, static_cast<size_t>(cout) * 9 * cin, -127, 127);
  std::vector<int32_t> bias;
  std::vector<Requantizer> requant;
  for (int c = 0; c < cout; ++c) bias.push_back(c * 131 - 2000), requant.push_back({(1 << 30) + 977 * c, -8 - c % 3});
  const PackedFilter p(KernelVariant::kAvx512Vnni, {filter.data(), shape}, {bias.data(), MakeShape(cout)}, zp_in);
  EXPECT_TRUE(p.status.ok()) << p.status.message;
  PackedConv2dFilter view;
  ASSERT_TRUE(PackedConv2dFilterAt(KernelVariant::kAvx512Vnni, shape, {bias.data(), MakeShape(cout)}, zp_in, p.bytes.data,
                                   p.size, &view)
                  .ok());
  const ref::Conv2dParams params{1, 1, {1, 1, 1, 1}, {zp_out, 127}};
  const ref::Conv2dQuant quant{zp_in, zp_out, requant.data(), nullptr};
  const Shape out_shape = MakeShape(1, h, w, cout);
  std::vector<int8_t> want(static_cast<size_t>(h) * w * cout), got(want.size());
  ASSERT_TRUE(ref::Conv2d(params, quant, {input.data(), MakeShape(1, h, w, cin)}, {filter.data(), shape},
                          {bias.data(), MakeShape(cout)}, nullptr, {want.data(), out_shape})
                  .ok());
  const Status s = Conv2dPacked(testing_util::TestContext(), params, quant, {input.data(), MakeShape(1, h, w, cin)}, view,
                                static_cast<const ref::Conv2dResidual*>(nullptr), {got.data(), out_shape});
  if (!CpuRunsVnni()) {
    EXPECT_EQ(s.code, StatusCode::kUnsupported);
    EXPECT_STREQ(s.message, "conv2d packed: this CPU cannot run the packed layout and there is no original filter");
    return;
  }
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(got, want);
}

}  // namespace
}  // namespace sqhoi::kernels
