// Bounded input: a directory, a missing or oversized file, and JSON nested
// deeper than any sqhoi file needs each get a LoadError naming the file, in
// every reader (config, safetensors header, hand model), and error messages
// show a value cut short instead of dumping it whole.
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "codegen/io/input_file.hpp"
#include "codegen/io/model_info.hpp"
#include "test_util.hpp"

namespace sqhoi::codegen {
namespace {

using testing::ExpectLoadError;

std::filesystem::path TempDir() {
  const auto dir = std::filesystem::temp_directory_path() / ("sqhoi_input_file_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

// 20,000 nested arrays: deep enough to overflow the stack of a recursive dump.
std::string Nested(int levels) { return std::string(levels, '[') + std::string(levels, ']'); }

TEST(InputFile, DirectoryMissingAndOversizedFilesAreClearErrors) {
  const auto dir = TempDir();
  ExpectLoadError([&] { ReadInputFile(dir.string(), 1 << 20); }, {dir.string(), "is a directory, not a file"});
  ExpectLoadError([&] { ReadInputFile((dir / "none.json").string(), 1 << 20); }, {"none.json", "no such file"});
  const auto big = dir / "big.json";
  std::ofstream(big) << std::string(2000, ' ');
  ExpectLoadError([&] { ReadInputFile(big.string(), 1000); }, {"big.json", "2000 bytes", "limit of 1000"});
  EXPECT_EQ(ReadInputFile(big.string(), 2000).size(), 2000u);
  // The loaders take the same path.
  ExpectLoadError([&] { LoadConfig(dir.string()); }, {dir.string(), "is a directory"});
  ExpectLoadError([&] { LoadSafetensors(dir.string()); }, {dir.string(), "is a directory"});
  ExpectLoadError([&] { LoadHandModel(dir.string()); }, {dir.string(), "is a directory"});
  std::filesystem::remove_all(dir);
}

TEST(InputFile, JsonDeeperThanTheLimitIsRejectedAtTheLimit) {
  EXPECT_NO_THROW(ParseJson(Nested(kMaxJsonDepth), "ok.json"));
  ExpectLoadError([] { ParseJson(Nested(kMaxJsonDepth + 1), "deep.json"); }, {"deep.json", "nested deeper than 8"});
  ExpectLoadError([] { ParseJson(Nested(20000), "deep.json"); }, {"deep.json", "nested deeper"});
  ExpectLoadError([] { ParseJson("{\"a\": ", "cut.json"); }, {"cut.json", "invalid JSON"});
}

TEST(InputFile, EveryJsonReaderRejectsDeepNesting) {
  std::string config = testing::TinyConfigJson();
  config.replace(config.find("\"frames\": 8"), 11, "\"frames\": " + Nested(20000));
  ExpectLoadError([&] { ParseConfig(config, "deep_config.json"); }, {"deep_config.json", "nested deeper"});
  const std::string header = "{\"a\": {\"dtype\": \"F32\", \"shape\": " + Nested(20000) + ", \"data_offsets\": [0, 4]}}";
  std::vector<uint8_t> file(8 + header.size() + 4, 0);  // length, header, one float
  for (int i = 0; i < 8; ++i) file[i] = static_cast<uint8_t>(static_cast<uint64_t>(header.size()) >> (8 * i));
  std::copy(header.begin(), header.end(), file.begin() + 8);
  ExpectLoadError([&] { ParseSafetensors(file, "deep.safetensors"); }, {"deep.safetensors", "nested deeper"});
  ExpectLoadError([] { ParseHandModel("{\"rest_joints\": " + Nested(20000) + "}", "deep_hand.json"); },
                  {"deep_hand.json", "nested deeper"});
}

TEST(InputFile, ErrorMessagesShowAValueCutShort) {
  const nlohmann::json long_array = nlohmann::json::array_t(1000, 7);
  const std::string preview = JsonPreview(long_array, 20);
  EXPECT_EQ(preview.size(), 23u);
  EXPECT_EQ(preview.substr(20), "...");
  EXPECT_EQ(JsonPreview(nlohmann::json(5)), "5");
  std::string config = testing::TinyConfigJson();
  config.replace(config.find("\"frames\": 8"), 11, "\"frames\": -" + std::string(400, '9'));
  try {
    ParseConfig(config, "long.json");
    ADD_FAILURE() << "expected a LoadError";
  } catch (const LoadError& e) {
    EXPECT_LT(std::string(e.what()).size(), 200u) << e.what();
  }
}

}  // namespace
}  // namespace sqhoi::codegen
