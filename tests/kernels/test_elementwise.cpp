// Add (int8, int16 and mixed int8/int16), requantize (int8 <-> int16) and the table lookup,
// bit for bit against the TFLite formulas written in tflite_oracle.hpp,
// exhaustively over every int8 input (pair) for random quantizations.
//
// Every kernel variant of Add and AddMixed against the reference, bit for
// bit: random and edge cases, requantizer limits, in place, errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "kernels/kernels.hpp"
#include "kernels/elementwise/elementwise_ref.hpp"
#include "tests/kernels/random_quant.hpp"
#include "tests/kernels/tflite_oracle.hpp"
#include "tests/kernels/variant_test.hpp"

namespace sqhoi::ref {
namespace {

using testing_util::RandomZeroPoint;
using testing_util::Uniform;

AddQuant ToAddQuant(const oracle::AddParams& p) {
  return {p.zp1, p.zp2, p.zp_out, p.left_shift, {p.m1.multiplier, p.m1.shift}, {p.m2.multiplier, p.m2.shift},
          {p.m_out.multiplier, p.m_out.shift}};
}

double RandomScale(std::mt19937_64& rng) { return std::exp2(std::uniform_real_distribution<double>(-12.0, 0.0)(rng)); }

TEST(AddInt8, MatchesTfliteAddOnEveryInputPairForRandomQuantizations) {
  std::vector<int8_t> a(256 * 256), b(256 * 256), out(256 * 256);
  for (int i = 0; i < 256 * 256; ++i) a[i] = static_cast<int8_t>(i / 256 - 128), b[i] = static_cast<int8_t>(i % 256 - 128);
  std::mt19937_64 rng(41);
  for (int rep = 0; rep < 24; ++rep) {
    const double s1 = RandomScale(rng), s2 = rep % 4 == 0 ? s1 : RandomScale(rng);
    const double s_out = std::max(s1, s2) * std::exp2(std::uniform_real_distribution<double>(-1.0, 2.0)(rng));
    const oracle::AddParams p = oracle::MakeAddParams(s1, RandomZeroPoint(rng), s2, RandomZeroPoint(rng), s_out,
                                                      RandomZeroPoint(rng), 20);
    const ActivationRange act = rep % 3 == 0 ? ActivationRange{p.zp_out, 127} : FullRange<int8_t>();
    const Shape shape = MakeShape(256, 256);
    const Status s = Add<int8_t>(ToAddQuant(p), act, {a.data(), shape}, {b.data(), shape}, {out.data(), shape});
    ASSERT_TRUE(s.ok()) << s.message << " " << s.expected << " " << s.found;
    for (int i = 0; i < 256 * 256; ++i) ASSERT_EQ(out[i], oracle::Add(p, a[i], b[i], act.min, act.max)) << a[i] << " + " << b[i];
  }
}

// Documented error: within 3/4 + 2^-17 * max(s1, s2) / s_out output LSB of
// the exact real sum (where not clamped); every input pair, random scales.
TEST(AddInt8, ErrorVsExactRealSumIsWithinTheDocumentedBound) {
  std::mt19937_64 rng(46);
  double worst = 0;
  for (int rep = 0; rep < 24; ++rep) {
    const double s1 = RandomScale(rng), s2 = RandomScale(rng);
    const double s_out = std::max(s1, s2) * std::exp2(std::uniform_real_distribution<double>(-1.0, 2.0)(rng));
    const oracle::AddParams p = oracle::MakeAddParams(s1, RandomZeroPoint(rng), s2, RandomZeroPoint(rng), s_out,
                                                      RandomZeroPoint(rng), 20);
    const AddQuant q = ToAddQuant(p);
    ASSERT_TRUE(CheckAddQuant<int8_t>(q, "add").ok());
    const double bound = 0.75 + std::exp2(-17.0) * std::max(s1, s2) / s_out;
    for (int a = -128; a <= 127; ++a)
      for (int b = -128; b <= 127; ++b) {
        const double exact = (s1 * (a - p.zp1) + s2 * (b - p.zp2)) / s_out + p.zp_out;
        if (exact < -128.0 || exact > 127.0) continue;
        const double err = std::fabs(AddElement(q, FullRange<int8_t>(), a, b) - exact);
        ASSERT_LE(err, bound) << a << " + " << b;
        worst = std::max(worst, err);
      }
  }
  EXPECT_GT(worst, 0.5);  // the bound is not vacuous: errors beyond plain rounding occur
}

TEST(AddInt16, MatchesTfliteAddForTheResidualStream) {
  std::mt19937_64 rng(42);
  const int n = 1 << 16;
  std::vector<int16_t> a(n), b(n), out(n);
  for (int rep = 0; rep < 16; ++rep) {
    for (int i = 0; i < n; ++i) {
      a[i] = static_cast<int16_t>(i % 7 == 0 ? -32768 : Uniform(rng, -32768, 32767));
      b[i] = static_cast<int16_t>(i % 11 == 0 ? 32767 : Uniform(rng, -32768, 32767));
    }
    // The accumulator worst cases: both inputs at the same extreme.
    a[1] = b[1] = -32768;
    a[2] = b[2] = 32767;
    a[3] = -32768, b[3] = 32767;
    const double s1 = RandomScale(rng), s2 = RandomScale(rng);
    const double s_out = std::max(s1, s2) * std::exp2(std::uniform_real_distribution<double>(-1.0, 2.0)(rng));
    const oracle::AddParams p = oracle::MakeAddParams(s1, 0, s2, 0, s_out, 0, 15);
    const Shape shape = MakeShape(n);
    const Status s = Add<int16_t>(ToAddQuant(p), FullRange<int16_t>(), {a.data(), shape}, {b.data(), shape}, {out.data(), shape});
    ASSERT_TRUE(s.ok()) << s.message << " " << s.expected << " " << s.found;
    for (int i = 0; i < n; ++i) ASSERT_EQ(out[i], oracle::Add(p, a[i], b[i], -32768, 32767));
  }
}

TEST(Add, RejectsQuantizationsWhoseSumCouldOverflow) {
  const std::vector<int16_t> a(4), b(4);
  std::vector<int16_t> out(4);
  // Input multipliers just below one: each scaled input nears 2^31, their sum overflows.
  const AddQuant q{0, 0, 0, 15, {INT32_MAX, 0}, {INT32_MAX, 0}, {1 << 30, 0}};
  Status s = Add<int16_t>(q, FullRange<int16_t>(), {a.data(), MakeShape(4)}, {b.data(), MakeShape(4)}, {out.data(), MakeShape(4)});
  EXPECT_EQ(s.code, StatusCode::kUnsupported);
  // Input multipliers above one (shift > 0) are outside TFLite ADD.
  const AddQuant q2{0, 0, 0, 15, {1 << 30, 1}, {1 << 30, 0}, {1 << 30, 0}};
  s = Add<int16_t>(q2, FullRange<int16_t>(), {a.data(), MakeShape(4)}, {b.data(), MakeShape(4)}, {out.data(), MakeShape(4)});
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  // left_shift 20 is for int8: 2^15 << 20 does not fit int32.
  const AddQuant q3{0, 0, 0, 20, {1 << 30, 0}, {1 << 30, 0}, {1 << 30, 0}};
  s = Add<int16_t>(q3, FullRange<int16_t>(), {a.data(), MakeShape(4)}, {b.data(), MakeShape(4)}, {out.data(), MakeShape(4)});
  EXPECT_EQ(s.code, StatusCode::kUnsupported);
  const AddQuant ok{0, 0, 0, 15, {1 << 30, 0}, {1 << 30, 0}, {1 << 30, 0}};
  s = Add<int16_t>(ok, FullRange<int16_t>(), {a.data(), MakeShape(4)}, {b.data(), MakeShape(2, 2)}, {out.data(), MakeShape(4)});
  EXPECT_STREQ(s.message, "add: input2 shape differs from output");
}

// The int16 residual stream: stream (int16, zp 0) + sublayer output (int8,
// any zp) -> int16, left shift 15, against the TFLite element formula.
TEST(AddMixed, Int16PlusInt8MatchesTfliteFormulaIncludingExtremes) {
  std::mt19937_64 rng(47);
  const int n = 1 << 16;
  std::vector<int16_t> a(n), out(n);
  std::vector<int8_t> b(n);
  for (int rep = 0; rep < 16; ++rep) {
    for (int i = 0; i < n; ++i) {
      a[i] = static_cast<int16_t>(i % 7 == 0 ? -32768 : Uniform(rng, -32768, 32767));
      b[i] = static_cast<int8_t>(i % 256 - 128);  // every int8 value, -128 included
    }
    a[1] = -32768, b[1] = -128;
    a[2] = 32767, b[2] = 127;
    const double s1 = RandomScale(rng), s2 = s1 * std::exp2(std::uniform_real_distribution<double>(-3.0, 9.0)(rng));
    const double s_out = std::max(s1, s2 / 256) * std::exp2(std::uniform_real_distribution<double>(0.0, 2.0)(rng));
    const oracle::AddParams p = oracle::MakeAddParams(s1, 0, s2, RandomZeroPoint(rng), s_out, 0, 15);
    const ActivationRange act = rep % 4 == 0 ? ActivationRange{0, 32767} : FullRange<int16_t>();
    const Shape shape = MakeShape(n);
    const Status s = AddMixed<int16_t, int8_t, int16_t>(ToAddQuant(p), act, {a.data(), shape}, {b.data(), shape},
                                                        {out.data(), shape});
    ASSERT_TRUE(s.ok()) << s.message << " " << s.expected << " " << s.found;
    for (int i = 0; i < n; ++i) ASSERT_EQ(out[i], oracle::Add(p, a[i], b[i], act.min, act.max)) << a[i] << " + " << int{b[i]};
  }
}

// A stream that starts from int8 tensors (a learned query + attention output):
// every int8 pair, int16 output, and the result is close to the real sum.
TEST(AddMixed, Int8PlusInt8ToInt16MatchesTfliteAndTheRealSum) {
  std::vector<int8_t> a(256 * 256), b(256 * 256);
  std::vector<int16_t> out(256 * 256);
  for (int i = 0; i < 256 * 256; ++i) a[i] = static_cast<int8_t>(i / 256 - 128), b[i] = static_cast<int8_t>(i % 256 - 128);
  std::mt19937_64 rng(48);
  for (int rep = 0; rep < 12; ++rep) {
    const double s1 = RandomScale(rng), s2 = RandomScale(rng);
    const double s_out = 2.0 * 255.0 * std::max(s1, s2) / 32767.0;  // int16 covering both inputs' full ranges
    const oracle::AddParams p = oracle::MakeAddParams(s1, RandomZeroPoint(rng), s2, RandomZeroPoint(rng), s_out, 0, 15);
    const Shape shape = MakeShape(256, 256);
    const Status s = AddMixed<int8_t, int8_t, int16_t>(ToAddQuant(p), FullRange<int16_t>(), {a.data(), shape},
                                                       {b.data(), shape}, {out.data(), shape});
    ASSERT_TRUE(s.ok()) << s.message << " " << s.expected << " " << s.found;
    for (int i = 0; i < 256 * 256; ++i) {
      ASSERT_EQ(out[i], oracle::Add(p, a[i], b[i], -32768, 32767)) << int{a[i]} << " + " << int{b[i]};
      const double exact = (s1 * (a[i] - p.zp1) + s2 * (b[i] - p.zp2)) / s_out;
      ASSERT_LE(std::fabs(out[i] - exact), 1.0) << int{a[i]} << " + " << int{b[i]};
    }
  }
}

TEST(AddMixed, ChecksZeroPointsAndSumBoundPerOperandType) {
  const std::vector<int16_t> a(4);
  const std::vector<int8_t> b(4);
  std::vector<int16_t> out(4);
  const Shape shape = MakeShape(4);
  const auto run = [&](const AddQuant& q) {
    return AddMixed<int16_t, int8_t, int16_t>(q, FullRange<int16_t>(), {a.data(), shape}, {b.data(), shape},
                                              {out.data(), shape});
  };
  EXPECT_TRUE(run({0, -128, 0, 15, {1 << 30, 0}, {1 << 30, 0}, {1 << 30, 0}}).ok());
  // The int8 operand's zero point must be an int8 value.
  EXPECT_EQ(run({0, 200, 0, 15, {1 << 30, 0}, {1 << 30, 0}, {1 << 30, 0}}).code, StatusCode::kInvalidArgument);
  // left_shift 20 fits the int8 operand but not the int16 one (2^15 << 20).
  EXPECT_EQ(run({0, 0, 0, 20, {1 << 30, 0}, {1 << 30, 0}, {1 << 30, 0}}).code, StatusCode::kUnsupported);
  // The bound follows the int16 operand's zero point: with a multiplier near one,
  // zp 0 spans 2^30 and fits; zp 32767 spans 65535 << 15 and the sum overflows.
  EXPECT_TRUE(run({0, 0, 0, 15, {INT32_MAX, 0}, {1 << 30, 0}, {1 << 30, 0}}).ok());
  EXPECT_EQ(run({32767, 0, 0, 15, {INT32_MAX, 0}, {1 << 30, 0}, {1 << 30, 0}}).code, StatusCode::kUnsupported);
  const Status s = AddMixed<int16_t, int8_t, int16_t>({0, 0, 0, 15, {1 << 30, 0}, {1 << 30, 0}, {1 << 30, 0}},
                                                      FullRange<int16_t>(), {a.data(), shape}, {b.data(), MakeShape(2, 2)},
                                                      {out.data(), shape});
  EXPECT_STREQ(s.message, "add: input2 shape differs from output");
}

template <typename TIn, typename TOut>
void ExpectRequantizeMatchesTflite(std::mt19937_64& rng, double ratio_lo, double ratio_hi) {
  constexpr int32_t lo = std::numeric_limits<TIn>::min(), hi = std::numeric_limits<TIn>::max();
  std::vector<TIn> x;
  for (int32_t v = lo; v <= hi; ++v) x.push_back(static_cast<TIn>(v));
  std::vector<TOut> out(x.size());
  for (int rep = 0; rep < 16; ++rep) {
    const double ratio = std::exp2(std::uniform_real_distribution<double>(ratio_lo, ratio_hi)(rng));
    const int32_t zp_in = sizeof(TIn) == 1 ? RandomZeroPoint(rng) : 0;
    const int32_t zp_out = sizeof(TOut) == 1 ? RandomZeroPoint(rng) : 0;
    const oracle::Multiplier m = oracle::QuantizeMultiplier(ratio);
    const RequantizeQuant q{zp_in, zp_out, {m.multiplier, m.shift}};
    const Shape shape = MakeShape(static_cast<int32_t>(x.size()));
    const Status s = Requantize<TIn, TOut>(q, {x.data(), shape}, {out.data(), shape});
    ASSERT_TRUE(s.ok()) << s.message;
    for (size_t i = 0; i < x.size(); ++i) {
      const int64_t want = int64_t{oracle::Apply(m, int64_t{x[i]} - zp_in)} + zp_out;
      ASSERT_EQ(out[i], std::clamp<int64_t>(want, std::numeric_limits<TOut>::min(), std::numeric_limits<TOut>::max()))
          << "x " << x[i] << " ratio " << ratio;
    }
  }
}

TEST(Requantize, Int8ToInt16MatchesTfliteOnEveryInput) {
  std::mt19937_64 rng(43);
  ExpectRequantizeMatchesTflite<int8_t, int16_t>(rng, 0.0, 9.0);  // s_in / s_out in [1, 512]
}

TEST(Requantize, Int16ToInt8MatchesTfliteOnEveryInput) {
  std::mt19937_64 rng(44);
  ExpectRequantizeMatchesTflite<int16_t, int8_t>(rng, -9.0, 0.0);
}

TEST(Requantize, SaturatesInsteadOfWrappingWithHugeMultiplier) {
  const std::vector<int8_t> x = {-128, -1, 0, 1, 127};
  std::vector<int16_t> out(5);
  const RequantizeQuant q{-128, 0, {INT32_MAX, 30}};  // ~2^30: every nonzero input saturates
  ASSERT_TRUE((Requantize<int8_t, int16_t>(q, {x.data(), MakeShape(5)}, {out.data(), MakeShape(5)}).ok()));
  EXPECT_EQ(out, (std::vector<int16_t>{0, 32767, 32767, 32767, 32767}));
}

TEST(TableLookup, MapsEveryInt8ThroughTheTable) {
  std::mt19937_64 rng(45);
  int8_t table[kLutEntries];
  for (int8_t& t : table) t = static_cast<int8_t>(Uniform(rng, -128, 127));
  std::vector<int8_t> x, out(256);
  for (int v = -128; v <= 127; ++v) x.push_back(static_cast<int8_t>(v));
  std::shuffle(x.begin(), x.end(), rng);
  ASSERT_TRUE(TableLookup(table, {x.data(), MakeShape(256)}, {out.data(), MakeShape(256)}).ok());
  for (int i = 0; i < 256; ++i) ASSERT_EQ(out[i], table[x[i] + 128]);
  EXPECT_STREQ(TableLookup(nullptr, {x.data(), MakeShape(256)}, {out.data(), MakeShape(256)}).message,
               "table lookup: null table");
}

// int16 input: every value indexes the table entry of its value rounded (half
// up) to a multiple of 256, clamped to the int8 range.
TEST(TableLookup, MapsEveryInt16ByItsRoundedTopByte) {
  int8_t table[kLutEntries];
  for (int i = 0; i < kLutEntries; ++i) table[i] = static_cast<int8_t>(i - 128);  // identity: out = index
  std::vector<int16_t> x;
  for (int v = -32768; v <= 32767; ++v) x.push_back(static_cast<int16_t>(v));
  std::vector<int8_t> out(x.size());
  const Shape shape = MakeShape(static_cast<int32_t>(x.size()));
  ASSERT_TRUE(TableLookup(table, {x.data(), shape}, {out.data(), shape}).ok());
  for (size_t i = 0; i < x.size(); ++i) {
    const double want = std::clamp(std::floor(x[i] / 256.0 + 0.5), -128.0, 127.0);
    ASSERT_EQ(out[i], static_cast<int8_t>(want)) << x[i];
  }
  EXPECT_EQ(out[0], -128);       // -32768
  EXPECT_EQ(out.back(), 127);    // 32767 rounds to 128, clamped
  EXPECT_EQ(LutIndexOfInt16(127), 0);
  EXPECT_EQ(LutIndexOfInt16(128), 1);   // the tie rounds up
  EXPECT_EQ(LutIndexOfInt16(-128), 0);
  EXPECT_EQ(LutIndexOfInt16(-129), -1);
}

}  // namespace
}  // namespace sqhoi::ref

namespace sqhoi::kernels {
namespace {

using testing_util::RandomElem;
using testing_util::RandomZeroPoint;
using testing_util::Uniform;

// ---- Every variant of kernels::Add(Mixed) against the reference -------------

SQHOI_KERNEL_VARIANT_SUITE(Variant);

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

// int16 + int16 (the residual stream's ADD, zp 0, left shift 15): lengths off
// the 8-lane width, -32768 / 32767 runs, sums that saturate, clamps, in place.
TEST_P(Variant, AddInt16MatchesReferenceOnRandomAndEdgeCases) {
  std::mt19937_64 rng(229);
  const int32_t lengths[] = {1, 3, 7, 8, 9, 15, 16, 17, 64, 133};
  for (int i = 0; i < 200; ++i) {
    const int32_t n = lengths[Uniform(rng, 0, 9)];
    const double s1 = std::exp2(Uniform(rng, -160, -20) / 10.0), s2 = std::exp2(Uniform(rng, -160, -20) / 10.0);
    const double s_out = std::max(s1, s2) * std::exp2(Uniform(rng, -20, 30) / 10.0);
    const oracle::AddParams ap = oracle::MakeAddParams(s1, 0, s2, 0, s_out, 0, 15);
    const ref::AddQuant q{0, 0, 0, 15, {ap.m1.multiplier, ap.m1.shift}, {ap.m2.multiplier, ap.m2.shift},
                          {ap.m_out.multiplier, ap.m_out.shift}};
    ref::ActivationRange act = ref::FullRange<int16_t>();
    if (Uniform(rng, 0, 2) == 0) act = {Uniform(rng, -32768, 0), Uniform(rng, 0, 32767)};
    const Shape shape = MakeShape(n);
    std::vector<int16_t> a(static_cast<size_t>(n)), b(a.size()), want(a.size(), 3), got(a.size(), 5);
    for (auto& v : a) v = RandomElem<int16_t>(rng);
    for (auto& v : b) v = RandomElem<int16_t>(rng);
    if (i % 8 == 0) std::fill(a.begin(), a.end(), int16_t{-32768}), std::fill(b.begin(), b.end(), int16_t{-32768});
    if (i % 8 == 1) std::fill(a.begin(), a.end(), int16_t{32767}), std::fill(b.begin(), b.end(), int16_t{32767});
    const std::string what = "case " + std::to_string(i) + " n " + std::to_string(n);
    ASSERT_TRUE(ref::Add<int16_t>(q, act, {a.data(), shape}, {b.data(), shape}, {want.data(), shape}).ok()) << what;
    std::vector<int16_t> x = a, y = b;
    int16_t* out = i % 3 == 0 ? x.data() : i % 3 == 1 ? y.data() : got.data();
    ASSERT_TRUE(kernels::Add(testing_util::TestContext(), q, act, {x.data(), shape}, {y.data(), shape}, {out, shape}).ok()) << what;
    for (int32_t e = 0; e < n; ++e) ASSERT_EQ(out[e], want[static_cast<size_t>(e)]) << "element " << e << " " << what;
  }
}

// kernels::Requantize against the reference for every type pair: zero points
// at the type's ends, ties (multiplier 2^30, so x / 2^k lands on halves),
// positive shifts that saturate, lengths off the 8-lane width, in place.
template <typename TIn, typename TOut>
void ExpectRequantizeMatchesReference(uint64_t seed) {
  std::mt19937_64 rng(seed);
  const int32_t lengths[] = {1, 5, 7, 8, 9, 16, 23, 100};
  for (int i = 0; i < 120; ++i) {
    const int32_t n = lengths[Uniform(rng, 0, 7)];
    ref::RequantizeQuant q;
    q.input_zero_point = sizeof(TIn) == 1 ? RandomZeroPoint(rng) : (Uniform(rng, 0, 3) == 0 ? Uniform(rng, -300, 300) : 0);
    q.output_zero_point = sizeof(TOut) == 1 ? RandomZeroPoint(rng) : (Uniform(rng, 0, 3) == 0 ? Uniform(rng, -300, 300) : 0);
    switch (Uniform(rng, 0, 2)) {
      case 0: q.scale = {1 << 30, -Uniform(rng, 0, 12)}; break;  // exact halves: ties
      case 1: q.scale = {Uniform(rng, 1 << 30, INT32_MAX), Uniform(rng, 0, 30)}; break;  // saturates
      default: q.scale = {Uniform(rng, 1 << 30, INT32_MAX), Uniform(rng, -20, 9)};
    }
    const Shape shape = MakeShape(n);
    std::vector<TIn> x(static_cast<size_t>(n));
    for (auto& v : x) v = Uniform(rng, 0, 4) == 0 ? std::numeric_limits<TIn>::min() : RandomElem<TIn>(rng);
    std::vector<TOut> want(x.size(), TOut{3}), got(x.size(), TOut{5});
    const Status sw = ref::Requantize<TIn, TOut>(q, {x.data(), shape}, {want.data(), shape});
    ASSERT_TRUE(sw.ok()) << sw.message;
    TOut* out = got.data();
    std::vector<TIn> in_place = x;
    if constexpr (sizeof(TIn) == sizeof(TOut)) {
      if (i % 2 == 0) out = reinterpret_cast<TOut*>(in_place.data());
    }
    const Status sg = kernels::Requantize<TIn, TOut>(testing_util::TestContext(), q, {in_place.data(), shape}, {out, shape});
    ASSERT_TRUE(sg.ok()) << sg.message;
    for (int32_t e = 0; e < n; ++e)
      ASSERT_EQ(int{out[e]}, int{want[static_cast<size_t>(e)]}) << "element " << e << " case " << i << " x " << int{x[e]};
  }
  std::vector<TIn> x(4);
  std::vector<TOut> y(5);
  const ref::RequantizeQuant q{0, 0, {1 << 30, 0}};
  const Status sw = ref::Requantize<TIn, TOut>(q, {x.data(), MakeShape(4)}, {y.data(), MakeShape(5)});
  const Status sg = kernels::Requantize<TIn, TOut>(testing_util::TestContext(), q, {x.data(), MakeShape(4)}, {y.data(), MakeShape(5)});
  EXPECT_EQ(sg.code, sw.code);
  EXPECT_STREQ(sg.message, sw.message);
}

TEST_P(Variant, RequantizeMatchesReferenceForEveryTypePair) {
  ExpectRequantizeMatchesReference<int8_t, int8_t>(231);
  ExpectRequantizeMatchesReference<int8_t, int16_t>(232);
  ExpectRequantizeMatchesReference<int16_t, int8_t>(233);
  ExpectRequantizeMatchesReference<int16_t, int16_t>(234);
}

// kernels::TableLookup: every int8 and every int16 input (the int16 rounding
// ties at multiples of 128, -32768, 32767) in lengths off the 16-lane width,
// in place for int8; the per-channel lookup and the errors.
TEST_P(Variant, TableLookupMatchesReferenceOnEveryInput) {
  std::mt19937_64 rng(235);
  int8_t table[ref::kLutEntries * 3];
  for (int8_t& t : table) t = static_cast<int8_t>(Uniform(rng, -128, 127));
  for (const int32_t n : {1, 15, 16, 17, 255, 256, 300}) {
    std::vector<int8_t> x(static_cast<size_t>(n)), want(x.size()), got(x.size());
    for (int32_t i = 0; i < n; ++i) x[static_cast<size_t>(i)] = static_cast<int8_t>(i * 37 + (i / 256) - 128);
    const Shape shape = MakeShape(n);
    ASSERT_TRUE(ref::TableLookup(table, {x.data(), shape}, {want.data(), shape}).ok());
    ASSERT_TRUE(kernels::TableLookup(testing_util::TestContext(), table, {x.data(), shape}, {got.data(), shape}).ok());
    EXPECT_EQ(got, want) << n;
    ASSERT_TRUE(kernels::TableLookup(testing_util::TestContext(), table, {x.data(), shape}, {x.data(), shape}).ok());
    EXPECT_EQ(x, want) << "in place " << n;
    std::vector<int8_t> pc_want(x.size()), pc_got(x.size());
    for (int32_t i = 0; i < n; ++i) pc_want[static_cast<size_t>(i)] = table[(i % 3) * 256 + x[static_cast<size_t>(i)] + 128];
    ASSERT_TRUE(kernels::TableLookupPerChannel<int8_t>(testing_util::TestContext(), table, 3, {x.data(), shape}, {pc_got.data(), shape}).ok());
    EXPECT_EQ(pc_got, pc_want) << "per channel " << n;
  }
  std::vector<int16_t> x16;
  for (int v = -32768; v <= 32767; ++v) x16.push_back(static_cast<int16_t>(v));
  x16.push_back(0);  // 65537 elements: a tail
  const Shape shape = MakeShape(static_cast<int32_t>(x16.size()));
  std::vector<int8_t> want(x16.size()), got(x16.size());
  ASSERT_TRUE(ref::TableLookup(table, {x16.data(), shape}, {want.data(), shape}).ok());
  ASSERT_TRUE(kernels::TableLookup(testing_util::TestContext(), table, {x16.data(), shape}, {got.data(), shape}).ok());
  for (size_t i = 0; i < want.size(); ++i) ASSERT_EQ(got[i], want[i]) << "int16 input " << x16[i];
  const Status sw = ref::TableLookup(nullptr, {x16.data(), shape}, {want.data(), shape});
  const Status sg = kernels::TableLookup(testing_util::TestContext(), nullptr, {x16.data(), shape}, {got.data(), shape});
  EXPECT_EQ(sg.code, sw.code);
  EXPECT_STREQ(sg.message, sw.message);
}

}  // namespace
}  // namespace sqhoi::kernels
