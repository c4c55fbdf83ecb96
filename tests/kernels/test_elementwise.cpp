// Add (int8, int16 and mixed int8/int16), requantize (int8 <-> int16) and the table lookup,
// bit for bit against the TFLite formulas written in tflite_oracle.hpp,
// exhaustively over every int8 input (pair) for random quantizations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "kernels/elementwise/elementwise_ref.hpp"
#include "tests/kernels/random_quant.hpp"
#include "tests/kernels/tflite_oracle.hpp"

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
