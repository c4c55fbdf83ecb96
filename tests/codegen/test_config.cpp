// The config reader accepts the project's configs and rejects each malformed
// class (missing, extra, mistyped fields, cross-field rules) naming the field.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "test_util.hpp"

namespace sqhoi::codegen {
namespace {

using nlohmann::json;
using testing::ExpectLoadError;
using testing::TinyConfigJson;

std::string Edited(const std::function<void(json&)>& edit) {
  json j = json::parse(TinyConfigJson());
  edit(j);
  return j.dump();
}

TEST(Config, ParsesEveryField) {
  const Config c = testing::TinyConfig();
  EXPECT_EQ(c.name, "tiny");
  EXPECT_EQ(c.frames, 8);
  EXPECT_EQ(c.window, 2);
  EXPECT_EQ(c.segments(), 4);
  EXPECT_EQ(c.image_size, 32);
  EXPECT_EQ(c.backbone_widths[3], 12);
  EXPECT_EQ(c.backbone_blocks[0], 2);
  EXPECT_FLOAT_EQ(c.std[2], 0.225f);
  EXPECT_EQ(c.d_model, 16);
  EXPECT_TRUE(c.has_feat_proj());
  EXPECT_EQ(c.verbs.size(), 3u);
  EXPECT_EQ(c.actions[3], std::make_pair(2, 1));
}

TEST(Config, LoadsTheProjectConfigsWhenPresent) {
  for (const char* name : {"edge", "paper"}) {
    const auto path = std::filesystem::path(SQHOI_SOURCE_DIR) / "models/configs" / (std::string(name) + ".json");
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not in this branch yet";
    const Config c = LoadConfig(path.string());
    EXPECT_EQ(c.name, name);
    EXPECT_EQ(c.verbs.size(), 11u);
    EXPECT_EQ(c.nouns.size(), 8u);
    EXPECT_EQ(c.actions.size(), 36u);
  }
}

TEST(ConfigRejects, InvalidJson) {
  ExpectLoadError([] { ParseConfig("{\"name\": ", "c.json"); }, {"c.json", "invalid JSON"});
  ExpectLoadError([] { ParseConfig("[]", "c.json"); }, {"c.json", "JSON object"});
}

TEST(ConfigRejects, MissingField) {
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j.erase("heads"); }), "c.json"); },
                  {"c.json", "field 'heads'", "missing"});
}

TEST(ConfigRejects, ExtraField) {
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["dropout"] = 0.1; }), "c.json"); },
                  {"field 'dropout'", "unexpected field"});
}

TEST(ConfigRejects, WrongTypes) {
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["frames"] = "8"; }), "c.json"); },
                  {"field 'frames'", "expected an integer, found string"});
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["d_model"] = 16.5; }), "c.json"); },
                  {"field 'd_model'", "expected an integer"});
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["mean"][1] = "x"; }), "c.json"); },
                  {"field 'mean[1]'", "expected a number"});
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["verbs"][0] = 3; }), "c.json"); },
                  {"field 'verbs[0]'", "expected a string"});
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["backbone_widths"] = 4; }), "c.json"); },
                  {"field 'backbone_widths'", "expected an array"});
}

TEST(ConfigRejects, WrongArrayLengths) {
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["backbone_widths"] = {4, 8, 8}; }), "c.json"); },
                  {"field 'backbone_widths'", "expected 4 elements, found 3"});
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["std"] = {1, 1}; }), "c.json"); },
                  {"field 'std'", "expected 3 elements"});
}

TEST(ConfigRejects, OutOfRangeValues) {
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["layers"] = 0; }), "c.json"); },
                  {"field 'layers'", "in 1..16, found 0"});
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["std"][0] = 0.0; }), "c.json"); },
                  {"field 'std[0]'", "> 0"});
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["layer_norm_eps"] = -1.0; }), "c.json"); },
                  {"field 'layer_norm_eps'", "> 0"});
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["image_size"] = 16; }), "c.json"); },
                  {"field 'image_size'", "in 32..2048, found 16"});
}

TEST(ConfigRejects, FramesNotDivisibleByWindow) {
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["window"] = 3; }), "c.json"); },
                  {"field 'window'", "frames 8 not divisible by window 3"});
}

TEST(ConfigRejects, DModelNotDivisibleByHeads) {
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["heads"] = 3; }), "c.json"); },
                  {"field 'heads'", "d_model 16 not divisible by heads 3"});
}

TEST(ConfigRejects, ActionsOutOfRangeMalformedOrDuplicate) {
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["actions"][1] = {3, 0}; }), "c.json"); },
                  {"field 'actions[1]'", "verb index 3 out of range (3 verbs)"});
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["actions"][0] = {0, 2}; }), "c.json"); },
                  {"field 'actions[0]'", "noun index 2 out of range (2 nouns)"});
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["actions"][2] = {1}; }), "c.json"); },
                  {"field 'actions[2]'", "expected [verb_index, noun_index]"});
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["actions"][2] = {0, 0}; }), "c.json"); },
                  {"field 'actions[2]'", "duplicate action"});
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["actions"][0] = {-1, 0}; }), "c.json"); },
                  {"field 'actions[0][0]'", "in 0..255, found -1"});
}

TEST(ConfigRejects, DuplicateOrEmptyNames) {
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["nouns"] = {"book", "book"}; }), "c.json"); },
                  {"field 'nouns[1]'", "duplicate name 'book'"});
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["verbs"] = json::array(); }), "c.json"); },
                  {"field 'verbs'", "at least one"});
}

TEST(ConfigRejects, UnreadableFile) {
  ExpectLoadError([] { LoadConfig("/nonexistent/config.json"); }, {"/nonexistent/config.json", "cannot open"});
}

}  // namespace
}  // namespace sqhoi::codegen

namespace sqhoi::codegen {
namespace {

// Sizes are bounded: a typo such as "layers": 2147483647 fails at load time,
// naming the field and its range, instead of hanging codegen or exhausting memory.
TEST(Config, SizesAboveTheirLimitsAreRejectedNamingTheField) {
  using nlohmann::json;
  const struct {
    const char* field;
    json value;
    const char* fragment;
  } cases[] = {
      {"layers", 2147483647, "expected an integer in 1..16"},
      {"layers", 4294967296.0, "expected an integer, found number"},
      {"frames", json::number_unsigned_t{18446744073709551615ull}, "expected an integer in 1..1024"},
      {"heads", -1, "expected an integer in 1..64"},
      {"image_size", 100000, "expected an integer in 32..2048"},
      {"d_model", 1.5, "expected an integer, found number"},
  };
  for (const auto& c : cases)
    ExpectLoadError([&] { ParseConfig(Edited([&](json& j) { j[c.field] = c.value; }), "big.json"); },
                    {"big.json", std::string("'") + c.field + "'", c.fragment});
  ExpectLoadError([] { ParseConfig(Edited([](json& j) { j["backbone_blocks"][2] = 1000; }), "big.json"); },
                  {"'backbone_blocks[2]'", "1..16"});
  ExpectLoadError(
      [] {
        ParseConfig(Edited([](json& j) {
                      j["image_size"] = 2048;
                      j["backbone_widths"][0] = 4096;
                    }),
                    "big.json");
      },
      {"'image_size'", "conv1's output", "above the limit"});
  ExpectLoadError(
      [] { ParseConfig(Edited([](json& j) { j["verbs"] = json::array_t(300, "v"); }), "big.json"); },
      {"'verbs'", "300 names"});
}

}  // namespace
}  // namespace sqhoi::codegen
