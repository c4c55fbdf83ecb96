// Conv2dMaxPool (the conv streamed in row stripes into a max pool) against
// ref::Conv2d then ref::MaxPool2d, bit for bit, on every variant: random
// conv and pool geometries (strides, paddings, pools that overlap, touch or
// skip conv rows), every stripe height from 1 to past the output, the four
// conv type pairs, extreme zero points and pad values, plain and packed
// filters, 1 and 3 threads; the paper and edge stems. It runs in exactly its
// scratch and, short of it or on a bad shape, fails naming what without
// writing the output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "kernels/conv2d/conv2d_max_pool.hpp"
#include "kernels/kernels.hpp"
#include "tests/kernels/random_quant.hpp"
#include "tests/kernels/variant_test.hpp"
#include "tools/common/std_thread_parallel_for.hpp"

namespace sqhoi::kernels {
namespace {

using testing_util::PackedFilter;
using testing_util::RandomInt16;
using testing_util::RandomInt8;
using testing_util::RandomZeroPoint;
using testing_util::Scratch;
using testing_util::Uniform;

SQHOI_KERNEL_VARIANT_SUITE(Variant);

template <typename TIn, typename TOut>
struct Case {
  int32_t h = 1, w = 1, cin = 1, cout = 1, k = 1, stride = 1, pad = 0;
  int32_t pool_k = 3, pool_stride = 2, pool_pad = 1, stripe_rows = 1;
  int32_t zp_in = 0, zp_out = 0;
  ref::ActivationRange act = ref::FullRange<TOut>();
  std::vector<TIn> input;
  std::vector<int8_t> filter, pad_values;
  std::vector<int32_t> bias;
  std::vector<Requantizer> requant;
  bool use_pad_values = false;

  int32_t ConvH() const { return (h + 2 * pad - k) / stride + 1; }
  int32_t ConvW() const { return (w + 2 * pad - k) / stride + 1; }
  int32_t PoolH() const { return (ConvH() + 2 * pool_pad - pool_k) / pool_stride + 1; }
  int32_t PoolW() const { return (ConvW() + 2 * pool_pad - pool_k) / pool_stride + 1; }
  Shape In() const { return MakeShape(1, h, w, cin); }
  Shape Filter() const { return MakeShape(cout, k, k, cin); }
  Shape ConvOut() const { return MakeShape(1, ConvH(), ConvW(), cout); }
  Shape PoolOut() const { return MakeShape(1, PoolH(), PoolW(), cout); }
  ref::Conv2dParams Params() const { return {stride, stride, {pad, pad, pad, pad}, act}; }
  ref::Conv2dQuant Quant() const {
    return {zp_in, zp_out, requant.data(), use_pad_values ? pad_values.data() : nullptr};
  }
  MaxPoolStripes Stripes() const {
    MaxPoolStripes s;
    s.pool = {pool_k, pool_k, pool_stride, pool_stride, {pool_pad, pool_pad, pool_pad, pool_pad}, ref::FullRange<TOut>()};
    s.stripe_rows = stripe_rows;
    return s;
  }
  std::string Describe() const {
    return std::to_string(h) + "x" + std::to_string(w) + "x" + std::to_string(cin) + " -> " + std::to_string(cout) +
           " conv k" + std::to_string(k) + " s" + std::to_string(stride) + " p" + std::to_string(pad) + ", pool k" +
           std::to_string(pool_k) + " s" + std::to_string(pool_stride) + " p" + std::to_string(pool_pad) +
           ", stripes of " + std::to_string(stripe_rows) + " rows, zp " + std::to_string(zp_in) + "," +
           std::to_string(zp_out) + (use_pad_values ? ", pad values" : "") + (sizeof(TIn) == 2 ? ", int16 in" : "") +
           (sizeof(TOut) == 2 ? ", int16 out" : "");
  }
};

template <typename TIn, typename TOut>
void FillData(std::mt19937_64& rng, Case<TIn, TOut>& c) {
  constexpr bool kIn16 = sizeof(TIn) == 2, kOut16 = sizeof(TOut) == 2;
  c.zp_in = kIn16 ? 0 : RandomZeroPoint(rng);
  c.zp_out = kOut16 ? 0 : RandomZeroPoint(rng);
  const size_t in_n = static_cast<size_t>(c.h) * c.w * c.cin;
  if constexpr (kIn16) {
    c.input = RandomInt16(rng, in_n);
  } else {
    c.input = RandomInt8(rng, in_n);
  }
  const int32_t depth = c.k * c.k * c.cin;
  // An int16 input needs 32768 * sum|w| + |bias| within int32 (the 16x8 bound).
  const int32_t wmax = kIn16 ? std::max(1, std::min(127, 60000 / depth)) : 127;
  c.filter = RandomInt8(rng, static_cast<size_t>(c.cout) * depth, -wmax, wmax);
  c.use_pad_values = !kIn16 && Uniform(rng, 0, 1) == 0;
  c.pad_values = RandomInt8(rng, static_cast<size_t>(c.cin));
  const double typical = std::sqrt(static_cast<double>(depth)) * (kIn16 ? 20000.0 : 100.0) * wmax * 0.5;
  c.bias.clear();
  c.requant.clear();
  const int32_t bias_max = kIn16 ? 1000 : static_cast<int32_t>(std::min(typical, 1e9));
  for (int oc = 0; oc < c.cout; ++oc) {
    c.bias.push_back(Uniform(rng, -bias_max, bias_max));
    c.requant.push_back(testing_util::RandomRequantizer(rng, typical / (kOut16 ? 256.0 : 1.0)));
  }
  c.act = ref::FullRange<TOut>();
  if (Uniform(rng, 0, 1) == 0) c.act.min = c.zp_out;  // a fused ReLU
}

// The conv, then the pool, by the references: what the fused call must give.
template <typename TIn, typename TOut>
std::vector<TOut> Expected(const Case<TIn, TOut>& c) {
  std::vector<TOut> conv(static_cast<size_t>(c.ConvOut().elements())), out(static_cast<size_t>(c.PoolOut().elements()));
  const Status s = ref::Conv2d(c.Params(), c.Quant(), TensorView<const TIn>{c.input.data(), c.In()},
                               TensorView<const int8_t>{c.filter.data(), c.Filter()},
                               TensorView<const int32_t>{c.bias.data(), MakeShape(c.cout)},
                               static_cast<const ref::Conv2dResidualT<TOut>*>(nullptr),
                               TensorView<TOut>{conv.data(), c.ConvOut()});
  EXPECT_TRUE(s.ok()) << s.message << " in " << c.Describe();
  const Status p = ref::MaxPool2d(c.Stripes().pool, TensorView<const TOut>{conv.data(), c.ConvOut()},
                                  TensorView<TOut>{out.data(), c.PoolOut()});
  EXPECT_TRUE(p.ok()) << p.message << " in " << c.Describe();
  return out;
}

template <typename TIn, typename TOut>
Status RunFused(const Case<TIn, TOut>& c, const KernelContext& context, const PackedConv2dFilter* packed,
                std::vector<TOut>& out) {
  const TensorView<const TIn> in{c.input.data(), c.In()};
  const TensorView<TOut> o{out.data(), c.PoolOut()};
  if (packed != nullptr) return Conv2dMaxPool(context, c.Params(), c.Quant(), in, *packed, c.Stripes(), o);
  return Conv2dMaxPool(context, c.Params(), c.Quant(), in, TensorView<const int8_t>{c.filter.data(), c.Filter()},
                       TensorView<const int32_t>{c.bias.data(), MakeShape(c.cout)}, c.Stripes(), o);
}

// Plain and packed (for the active variant) filters, on 1 and 3 threads.
template <typename TIn, typename TOut>
void ExpectFusedMatchesReference(const Case<TIn, TOut>& c) {
  const std::vector<TOut> want = Expected(c);
  tools::StdThreadParallelFor threads(3);
  const ParallelFor parallel = threads.get();
  const PackedFilter pf(ActiveKernelVariant(), {c.filter.data(), c.Filter()}, {c.bias.data(), MakeShape(c.cout)},
                        c.zp_in);
  ASSERT_TRUE(pf.status.ok()) << pf.status.message;
  for (const PackedConv2dFilter* packed : {static_cast<const PackedConv2dFilter*>(nullptr), &pf.packed})
    for (const ParallelFor* par : {static_cast<const ParallelFor*>(nullptr), &parallel}) {
      std::vector<TOut> got(want.size(), 0);
      const Status s = RunFused(c, testing_util::TestContext(par), packed, got);
      ASSERT_TRUE(s.ok()) << s.message << " in " << c.Describe();
      for (size_t i = 0; i < want.size(); ++i)
        ASSERT_EQ(int{got[i]}, int{want[i]}) << (packed ? "packed" : "plain") << (par ? ", 3 threads" : "")
                                             << ": element " << i << " of " << c.Describe();
    }
}

template <typename TIn, typename TOut>
Case<TIn, TOut> RandomCase(std::mt19937_64& rng) {
  Case<TIn, TOut> c;
  c.k = Uniform(rng, 1, 7);
  c.stride = Uniform(rng, 1, 3);
  c.pad = Uniform(rng, 0, c.k - 1);
  c.pool_k = Uniform(rng, 1, 4);
  c.pool_stride = Uniform(rng, 1, 4);  // > pool_k: conv rows no window reads
  c.pool_pad = Uniform(rng, 0, c.pool_k - 1);
  const int32_t widths[] = {1, 3, 4, 8, 15, 16, 17, 33, 64};
  c.cin = widths[Uniform(rng, 0, 8)];
  c.cout = widths[Uniform(rng, 0, 8)];
  c.h = Uniform(rng, 1, 24);
  c.w = Uniform(rng, 1, 12);
  while (c.ConvH() < 1 || c.ConvW() < 1 || c.h + 2 * c.pad < c.k || c.w + 2 * c.pad < c.k ||
         c.ConvH() + 2 * c.pool_pad < c.pool_k || c.ConvW() + 2 * c.pool_pad < c.pool_k)
    ++c.h, ++c.w;
  c.stripe_rows = Uniform(rng, 1, c.PoolH() + 1);
  return c;
}

template <typename TIn, typename TOut>
void RandomCases(uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  for (int i = 0; i < count; ++i) {
    Case<TIn, TOut> c = RandomCase<TIn, TOut>(rng);
    FillData(rng, c);
    ExpectFusedMatchesReference(c);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST_P(Variant, Conv2dMaxPoolMatchesConvThenPoolOnRandomGeometriesAndStripes) {
  RandomCases<int8_t, int8_t>(91, 250);
}

TEST_P(Variant, Conv2dMaxPoolMatchesConvThenPoolForEvery16x8TypePair) {
  RandomCases<int8_t, int16_t>(92, 80);
  RandomCases<int16_t, int16_t>(93, 80);
  RandomCases<int16_t, int8_t>(94, 80);
}

// The stems: paper 7x7/2 p3 -> 3x3/2 p1 (reduced from 256x256; 64 channels
// from 3), edge (96x96 -> 16 channels), every stripe height 1..5 and whole.
TEST_P(Variant, Conv2dMaxPoolMatchesConvThenPoolOnTheStems) {
  std::mt19937_64 rng(95);
  for (const int32_t size : {40, 96})
    for (const int32_t cout : {16, 64})
      for (const int32_t rows : {1, 2, 3, 5, 100}) {
        Case<int8_t, int8_t> c;
        c.h = c.w = size, c.cin = 3, c.cout = cout, c.k = 7, c.stride = 2, c.pad = 3, c.stripe_rows = rows;
        FillData(rng, c);
        c.use_pad_values = true;
        ExpectFusedMatchesReference(c);
      }
}

// Scratch: exactly the stripe's rows plus the conv's scratch over one stripe
// runs; one byte less of either fails with the op named, output untouched.
TEST_P(Variant, Conv2dMaxPoolRunsInExactlyItsScratchAndNamesTheOpWhenShort) {
  std::mt19937_64 rng(96);
  Case<int8_t, int8_t> c;
  c.h = c.w = 30, c.cin = 3, c.cout = 16, c.k = 7, c.stride = 2, c.pad = 3, c.stripe_rows = 2;
  FillData(rng, c);
  const std::vector<int8_t> want = Expected(c);
  const int64_t stripe = RoundUpScratch(Conv2dMaxPoolStripeBytes(c.ConvOut(), ActivationType::kInt8, c.Stripes()));
  EXPECT_EQ(stripe, RoundUpScratch(int64_t{5} * c.ConvW() * c.cout));  // (2 - 1) * 2 + 3 rows
  const int64_t conv = Conv2dScratchBytes(c.Filter(), ActivationType::kInt8, ActiveKernelVariant());
  const int64_t exact = stripe + conv;
  Scratch scratch(exact);
  std::vector<int8_t> got(want.size(), 0);
  const Status s = RunFused(c, {scratch.data, exact, nullptr}, nullptr, got);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(got, want);
  for (const int64_t bytes : {stripe - 1, conv > 0 ? exact - 1 : stripe - 64}) {
    std::vector<int8_t> untouched(want.size(), 55);
    const Status short_of = RunFused(c, {scratch.data, bytes, nullptr}, nullptr, untouched);
    EXPECT_EQ(short_of.code, StatusCode::kBufferTooSmall) << bytes;
    EXPECT_NE(std::string(short_of.message).find(bytes < stripe ? "conv2d_max_pool" : "conv2d"), std::string::npos)
        << short_of.message;
    EXPECT_EQ(untouched, std::vector<int8_t>(want.size(), 55)) << "output written by a failed call";
  }
}

TEST(Conv2dMaxPool, RejectsBadShapesAndStripesNamingWhat) {
  std::mt19937_64 rng(97);
  Case<int8_t, int8_t> c;
  c.h = c.w = 12, c.cin = 3, c.cout = 4, c.k = 3, c.stride = 1, c.pad = 1;
  FillData(rng, c);
  std::vector<int8_t> out(static_cast<size_t>(c.PoolOut().elements()), 0);
  const KernelContext context = testing_util::TestContext();
  Case<int8_t, int8_t> bad = c;
  bad.stripe_rows = 0;
  EXPECT_STREQ(RunFused(bad, context, nullptr, out).message, "conv2d_max_pool: stripe_rows must be >= 1");
  bad = c;
  bad.pad = 3;  // padding >= kernel: a conv row of padding only
  EXPECT_STREQ(RunFused(bad, context, nullptr, out).message,
               "conv2d_max_pool: conv top and bottom padding must be in [0, kernel height)");
  // The pooled output one row short.
  const Status s = Conv2dMaxPool(context, c.Params(), c.Quant(), TensorView<const int8_t>{c.input.data(), c.In()},
                                 TensorView<const int8_t>{c.filter.data(), c.Filter()},
                                 TensorView<const int32_t>{c.bias.data(), MakeShape(c.cout)}, c.Stripes(),
                                 TensorView<int8_t>{out.data(), MakeShape(1, c.PoolH() - 1, c.PoolW(), c.cout)});
  EXPECT_STREQ(s.message, "max pool: output height");
  bad = c;
  bad.stripe_rows = 0;
  EXPECT_EQ(Conv2dMaxPoolStripeBytes(c.ConvOut(), ActivationType::kInt8, bad.Stripes()), 0);
}

}  // namespace
}  // namespace sqhoi::kernels
