// sqhoi::TextBuffer, FormatPrediction, FormatTheta and the ModelInfo lookups
// (runtime/result_text.hpp, runtime/model_info.hpp): text without printf.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "runtime/result_text.hpp"

namespace {

std::string Float(float v, int decimals) {
  char buf[64];
  sqhoi::TextBuffer t(buf, sizeof buf);
  return t.AppendFloat(v, decimals).text();
}

TEST(TextBuffer, IntegersIncludingTheExtremes) {
  char buf[64];
  sqhoi::TextBuffer t(buf, sizeof buf);
  t.Append(int64_t{0}).Append(" ").Append(int64_t{-42}).Append(" ").Append(INT64_MIN).Append(" ").Append(INT64_MAX);
  EXPECT_STREQ(t.text(), "0 -42 -9223372036854775808 9223372036854775807");
  EXPECT_FALSE(t.truncated());
}

TEST(TextBuffer, FloatsRoundHalfAwayFromZeroAtTheirDecimals) {
  EXPECT_EQ(Float(0.0f, 4), "0.0000");
  EXPECT_EQ(Float(1.5f, 0), "2");
  EXPECT_EQ(Float(-1.5f, 0), "-2");
  EXPECT_EQ(Float(3.14159f, 4), "3.1416");
  EXPECT_EQ(Float(-0.12345f, 3), "-0.123");
  EXPECT_EQ(Float(9.99996f, 4), "10.0000");  // the fraction carries into the integer
  EXPECT_EQ(Float(-0.00001f, 2), "0.00");    // no "-0.00"
  EXPECT_EQ(Float(123456.0f, 1), "123456.0");
  EXPECT_EQ(Float(2e9f, 2), "big");
  EXPECT_EQ(Float(-2e9f, 2), "-big");
  const float zero = 0.0f;
  EXPECT_EQ(Float(1.0f / zero, 2), "inf");
  EXPECT_EQ(Float(-1.0f / zero, 2), "-inf");
  EXPECT_EQ(Float(zero / zero, 2), "nan");
}

TEST(TextBuffer, TruncatesAndStaysTerminated) {
  char buf[6];
  sqhoi::TextBuffer t(buf, sizeof buf);
  t.Append("hello world");
  EXPECT_STREQ(t.text(), "hello");
  EXPECT_EQ(t.size(), 5);
  EXPECT_TRUE(t.truncated());
  t.Append(int64_t{7});
  EXPECT_STREQ(t.text(), "hello");
  sqhoi::TextBuffer none(nullptr, 10);  // no buffer: nothing written, no crash
  none.Append("x");
  EXPECT_EQ(none.size(), 0);
}

TEST(TextBuffer, Hex) {
  char buf[32];
  sqhoi::TextBuffer t(buf, sizeof buf);
  EXPECT_STREQ(t.AppendHex(0x313ce10bu, 8).text(), "0x313ce10b");
}

constexpr const char* kVerbs[] = {"grab", "place"};
constexpr const char* kNouns[] = {"book", "milk", "cup"};
constexpr const char* kActions[] = {"grab book", "place milk", "place cup"};
constexpr int32_t kTable[3][2] = {{0, 0}, {1, 1}, {1, 2}};
constexpr sqhoi::ModelInfo kInfo = {.package = "tiny", .actions = 3, .verbs = 2, .nouns = 3,
                                    .action_names = kActions, .verb_names = kVerbs, .noun_names = kNouns,
                                    .action_verb_noun = kTable};

TEST(ModelInfo, LooksUpNamesAndTheActionTable) {
  static_assert(sqhoi::ActionVerb(kInfo, 2) == 1 && sqhoi::ActionNoun(kInfo, 2) == 2);
  EXPECT_STREQ(sqhoi::ActionName(kInfo, 1), "place milk");
  EXPECT_STREQ(sqhoi::VerbName(kInfo, 0), "grab");
  EXPECT_STREQ(sqhoi::NounName(kInfo, 2), "cup");
  EXPECT_STREQ(sqhoi::NounName(kInfo, 3), "?");
  EXPECT_EQ(sqhoi::ActionVerb(kInfo, 3), -1);
  EXPECT_STREQ(sqhoi::ActionName(sqhoi::ModelInfo{}, 0), "?");
}

TEST(FormatPrediction, NamesActionVerbAndNoun) {
  sqhoi::Result r;
  r.frames = 16;
  r.actions = 3;
  r.verbs = 2;
  r.nouns = 3;
  r.action = 2;
  r.verb = 1;
  r.noun = 1;
  r.action_logits[2] = 6.25f;
  char buf[256];
  sqhoi::TextBuffer t(buf, sizeof buf);
  EXPECT_STREQ(sqhoi::FormatPrediction(r, kInfo, t),
               "action 2 'place cup' (logit 6.2500), verb 1 'place', noun 1 'milk', frames 16");
  sqhoi::Result none;  // before infer: indices -1
  sqhoi::TextBuffer u(buf, sizeof buf);
  EXPECT_STREQ(sqhoi::FormatPrediction(none, kInfo, u), "action -1 '?', verb -1 '?', noun -1 '?', frames 0");
}

TEST(FormatTheta, ElevenDecodedValues) {
  sqhoi::Result r;
  for (int i = 0; i < sqhoi::kThetaSize; ++i) r.theta[i] = 0.5f * static_cast<float>(i) - 1.0f;
  char buf[256];
  sqhoi::TextBuffer t(buf, sizeof buf);
  EXPECT_STREQ(sqhoi::FormatTheta(r, t, 2),
               "theta (e1 e2 ax ay az ez ey ex tx ty tz) = -1.00 -0.50 0.00 0.50 1.00 1.50 2.00 2.50 3.00 3.50 4.00");
}

}  // namespace
