#include "codegen/io/output_files.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace sqhoi::codegen {
namespace {

std::string ReadAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(BlobBuilder, EveryEntryStartsOn64BytesAndPaddingIsZero) {
  BlobBuilder blob;
  const std::vector<int8_t> a(3, 7);
  const std::vector<int32_t> b(17, -1);
  EXPECT_EQ(blob.AppendVector(a), 0);
  EXPECT_EQ(blob.AppendVector(b), 64);
  EXPECT_EQ(blob.size(), 64 + 128);
  for (int i = 3; i < 64; ++i) EXPECT_EQ(blob.bytes()[i], 0) << i;
  EXPECT_EQ(blob.bytes()[64], 0xff);
  EXPECT_EQ(blob.Append(nullptr, 0), 192);
}

TEST(WriteFileAtomic, WritesContentAndLeavesNoTemporary) {
  const auto dir = std::filesystem::temp_directory_path() / "sqhoi_test_output_files";
  std::filesystem::create_directories(dir);
  const auto path = dir / "x.bin";
  const std::string content("ab\0cd", 5);
  WriteFileAtomic(path, content);
  EXPECT_EQ(ReadAll(path), content);
  WriteFileAtomic(path, "new");
  EXPECT_EQ(ReadAll(path), "new");
  EXPECT_FALSE(std::filesystem::exists(dir / "x.bin.tmp"));
  std::filesystem::remove_all(dir);
}

TEST(WriteFileAtomic, FailureNamesThePath) {
  try {
    WriteFileAtomic("/nonexistent-dir-sqhoi/x.txt", "x");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir-sqhoi/x.txt"), std::string::npos);
  }
}

TEST(NameTable, OffsetZeroIsEmptyAndEqualNamesShareStorage) {
  NameTable t;
  EXPECT_EQ(t.Add(""), 0);
  const int32_t a = t.Add("conv1");
  const int32_t b = t.Add("fc");
  EXPECT_EQ(t.Add("conv1"), a);
  EXPECT_STREQ(t.data().c_str() + a, "conv1");
  EXPECT_STREQ(t.data().c_str() + b, "fc");
  EXPECT_EQ(t.data()[0], '\0');
}

TEST(CppStringLiteral, EscapesQuotesControlAndNulWithoutSwallowingDigits) {
  EXPECT_EQ(CppStringLiteral("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(CppStringLiteral(std::string("x\0" "1", 3)), "\"x\\0001\"");
  EXPECT_EQ(CppStringLiteral("\n"), "\"\\012\"");
}

TEST(IncbinAssembly, DefinesAnAlignedReadOnlySymbolOverTheBinFile) {
  const std::string s = IncbinAssembly("edge_weights", "edge_weights.bin", 128);
  EXPECT_NE(s.find(".balign 64"), std::string::npos);
  EXPECT_NE(s.find(".globl edge_weights"), std::string::npos);
  EXPECT_NE(s.find(".incbin \"edge_weights.bin\""), std::string::npos);
  EXPECT_NE(s.find(".size edge_weights, 128"), std::string::npos);
  EXPECT_EQ(s.find("/tmp"), std::string::npos);  // no directory in the text
}

}  // namespace
}  // namespace sqhoi::codegen
