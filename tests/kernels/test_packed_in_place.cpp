// Packed filters read in place (kernels::PackedConv2dFilterAt, as the runtime
// reads a model package's packed weights): the view points into the packed
// bytes, Conv2dPacked / FullyConnectedPacked (int8 and int16 outputs) run the
// packed microkernel whatever variant is active and equal the reference bit
// for bit, and where the CPU cannot run the layout they refuse (there is no
// original filter to fall back to).
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "kernels/kernels.hpp"
#include "kernels/conv2d/conv2d_ref.hpp"
#include "kernels/fully_connected/fully_connected_ref.hpp"
#include "tests/kernels/variant_test.hpp"

namespace sqhoi::kernels {
namespace {

class PackedInPlace : public testing_util::KernelVariantTest {};

bool CpuRunsVnni() { return KernelVariantSupported(KernelVariant::kAvx512Vnni); }

std::vector<int8_t> RandomBytes(std::mt19937_64& rng, size_t n, int lo, int hi) {
  std::uniform_int_distribution<int> d(lo, hi);
  std::vector<int8_t> v(n);
  for (int8_t& x : v) x = static_cast<int8_t>(d(rng));
  return v;
}

// 64-byte aligned storage holding a filter packed for AVX-512 VNNI.
struct Packed {
  std::vector<uint8_t> storage;
  uint8_t* bytes = nullptr;
  int64_t size = 0;
  PackedConv2dFilter original;  // PackConv2dFilter's own view (with the original filter)
  Packed(const std::vector<int8_t>& filter, const Shape& shape, const std::vector<int32_t>& bias, int32_t zp) {
    size = PackedConv2dFilterBytes(KernelVariant::kAvx512Vnni, shape);
    storage.resize(static_cast<size_t>(size) + 64);
    bytes = storage.data() + (64 - reinterpret_cast<uintptr_t>(storage.data()) % 64) % 64;
    EXPECT_TRUE(PackConv2dFilter(KernelVariant::kAvx512Vnni, {filter.data(), shape}, {bias.data(), MakeShape(shape[0])},
                                 zp, bytes, size, &original)
                    .ok());
  }
};

TEST(PackedConv2dFilterAt, PointsIntoThePackedBytesAndChecksThem) {
  std::mt19937_64 rng(91);
  const Shape shape = MakeShape(20, 3, 3, 7);
  const std::vector<int8_t> filter = RandomBytes(rng, 20 * 63, -127, 127);
  const std::vector<int32_t> bias(20, 77);
  const Packed p(filter, shape, bias, -3);
  PackedConv2dFilter view;
  ASSERT_TRUE(PackedConv2dFilterAt(KernelVariant::kAvx512Vnni, shape, {bias.data(), MakeShape(20)}, -3, p.bytes, p.size,
                                   &view)
                  .ok());
  EXPECT_EQ(view.variant, KernelVariant::kAvx512Vnni);
  EXPECT_EQ(view.filter.data, nullptr);  // no original: the packed bytes are all there is
  EXPECT_TRUE(view.filter.shape == shape);
  EXPECT_EQ(view.input_zero_point, -3);
  EXPECT_EQ(view.weights, p.original.weights);
  EXPECT_EQ(view.bias_corr, p.original.bias_corr);

  const Status short_bytes = PackedConv2dFilterAt(KernelVariant::kAvx512Vnni, shape, {}, -3, p.bytes, p.size - 4, &view);
  EXPECT_STREQ(short_bytes.message, "PackedConv2dFilterAt: bytes != PackedConv2dFilterBytes");
  EXPECT_EQ(short_bytes.expected, p.size);
  EXPECT_EQ(short_bytes.found, p.size - 4);
  EXPECT_STREQ(PackedConv2dFilterAt(KernelVariant::kAvx512Vnni, shape, {}, -3, p.bytes + 4, p.size, &view).message,
               "PackedConv2dFilterAt: packed bytes null or not 64-byte aligned");
  EXPECT_STREQ(PackedConv2dFilterAt(KernelVariant::kScalar, shape, {}, -3, p.bytes, p.size, &view).message,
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
  const std::vector<int8_t> input = RandomBytes(rng, static_cast<size_t>(h) * w * cin, -128, 127);
  const std::vector<int8_t> filter = RandomBytes(rng, static_cast<size_t>(cout) * 9 * cin, -127, 127);
  std::vector<int32_t> bias;
  std::vector<Requantizer> requant;
  for (int c = 0; c < cout; ++c) bias.push_back(c * 131 - 2000), requant.push_back({(1 << 30) + 977 * c, -8 - c % 3});
  const Packed p(filter, shape, bias, zp_in);
  PackedConv2dFilter view;
  ASSERT_TRUE(PackedConv2dFilterAt(KernelVariant::kAvx512Vnni, shape, {bias.data(), MakeShape(cout)}, zp_in, p.bytes,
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

// The int16-output head (hand parameters) through the packed microkernel.
TEST_P(PackedInPlace, FullyConnectedInt8AndInt16OutputsMatchTheReference) {
  std::mt19937_64 rng(93);
  const int32_t m = 3, k = 70, n = 37, zp_in = -11;
  const std::vector<int8_t> input = RandomBytes(rng, static_cast<size_t>(m) * k, -128, 127);
  const std::vector<int8_t> weights = RandomBytes(rng, static_cast<size_t>(n) * k, -127, 127);
  std::vector<int32_t> bias;
  std::vector<Requantizer> requant;
  for (int j = 0; j < n; ++j) bias.push_back(j * 97 - 1500), requant.push_back({(1 << 30) + 4099 * j, -2 - j % 4});
  const Shape as_filter = MakeShape(n, 1, 1, k);
  const Packed p(weights, as_filter, bias, zp_in);
  PackedConv2dFilter view;
  ASSERT_TRUE(PackedConv2dFilterAt(KernelVariant::kAvx512Vnni, as_filter, {bias.data(), MakeShape(n)}, zp_in, p.bytes,
                                   p.size, &view)
                  .ok());
  const TensorView<const int8_t> x{input.data(), MakeShape(m, k)};
  const TensorView<const int8_t> w{weights.data(), MakeShape(n, k)};
  const TensorView<const int32_t> b{bias.data(), MakeShape(n)};
  {
    const ref::FullyConnectedQuant quant{zp_in, 3, requant.data()};
    std::vector<int8_t> want(static_cast<size_t>(m) * n), got(want.size());
    ASSERT_TRUE(ref::FullyConnected({ref::FullRange<int8_t>()}, quant, x, w, b, {want.data(), MakeShape(m, n)}).ok());
    const Status s = FullyConnectedPacked(testing_util::TestContext(), {ref::FullRange<int8_t>()}, quant, x, view, {got.data(), MakeShape(m, n)});
    if (CpuRunsVnni()) {
      ASSERT_TRUE(s.ok()) << s.message;
      EXPECT_EQ(got, want);
    } else {
      EXPECT_EQ(s.code, StatusCode::kUnsupported);
    }
  }
  {
    const ref::FullyConnectedQuant quant{zp_in, 0, requant.data()};
    std::vector<int16_t> want(static_cast<size_t>(m) * n), got(want.size());
    ASSERT_TRUE(ref::FullyConnected({ref::FullRange<int16_t>()}, quant, x, w, b, {want.data(), MakeShape(m, n)}).ok());
    const Status s = FullyConnectedPacked(testing_util::TestContext(), {ref::FullRange<int16_t>()}, quant, x, view, {got.data(), MakeShape(m, n)});
    if (CpuRunsVnni()) {
      ASSERT_TRUE(s.ok()) << s.message;
      EXPECT_EQ(got, want);
    } else {
      EXPECT_EQ(s.code, StatusCode::kUnsupported);
      EXPECT_STREQ(s.message,
                   "fully connected packed: this CPU cannot run the packed layout and there are no original weights");
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllVariants, PackedInPlace, testing_util::AllKernelVariants(),
                         testing_util::KernelVariantParamName);

}  // namespace
}  // namespace sqhoi::kernels
