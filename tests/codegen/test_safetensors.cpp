// The safetensors reader accepts what the writer (and the Python exporter's
// layout) produces and rejects every malformed class with a message naming
// the file, the tensor and the problem. Bad files are built here, byte by byte.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>

#include "test_util.hpp"

namespace sqhoi::codegen {
namespace {

using testing::ExpectLoadError;

std::vector<uint8_t> Bytes(const std::string& header, const std::vector<uint8_t>& data) {
  std::vector<uint8_t> out(8);
  for (int i = 0; i < 8; ++i) out[i] = static_cast<uint8_t>(static_cast<uint64_t>(header.size()) >> (8 * i));
  out.insert(out.end(), header.begin(), header.end());
  out.insert(out.end(), data.begin(), data.end());
  return out;
}

std::vector<uint8_t> FloatBytes(std::initializer_list<float> values) {
  std::vector<uint8_t> out(values.size() * 4);
  std::memcpy(out.data(), std::data(values), out.size());
  return out;
}

Safetensors Sample() {
  Safetensors st;
  st.source = "sample.safetensors";
  st.tensors["a.weight"] = MakeF32({2, 3}, {1, 2, 3, 4, 5, 6});
  StTensor u8;
  u8.dtype = StDType::kU8;
  u8.shape = {3};
  u8.u8 = {0, 128, 255};
  st.tensors["input.clip"] = u8;
  StTensor i32;
  i32.dtype = StDType::kI32;
  i32.shape = {1};
  i32.i32 = {-7};
  st.tensors["input.valid"] = i32;
  st.metadata["format"] = "pt";
  return st;
}

TEST(Safetensors, RoundTripsF32U8I32AndMetadataThroughAFile) {
  const std::string path = (std::filesystem::temp_directory_path() / "sqhoi_roundtrip.safetensors").string();
  WriteSafetensors(Sample(), path);
  const Safetensors st = LoadSafetensors(path);
  std::filesystem::remove(path);
  EXPECT_EQ(st.f32("a.weight"), std::vector<float>({1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(st.at("a.weight").shape, std::vector<int64_t>({2, 3}));
  EXPECT_EQ(st.at("input.clip").u8, std::vector<uint8_t>({0, 128, 255}));
  EXPECT_EQ(st.at("input.valid").i32, std::vector<int32_t>({-7}));
  EXPECT_EQ(st.metadata.at("format"), "pt");
}

TEST(Safetensors, AcceptsScalarAndEmptyTensors) {
  const auto file = Bytes(R"({"s":{"dtype":"F32","shape":[],"data_offsets":[0,4]},)"
                          R"("e":{"dtype":"F32","shape":[0,3],"data_offsets":[4,4]}})",
                          FloatBytes({2.5f}));
  const Safetensors st = ParseSafetensors(file, "ok.safetensors");
  EXPECT_EQ(st.f32("s"), std::vector<float>({2.5f}));
  EXPECT_TRUE(st.f32("e").empty());
}

std::vector<uint8_t> HalfBytes(const std::vector<uint16_t>& bits) {
  std::vector<uint8_t> out;
  for (uint16_t b : bits) out.insert(out.end(), {static_cast<uint8_t>(b & 0xff), static_cast<uint8_t>(b >> 8)});
  return out;
}

std::vector<uint8_t> HalfFile(const std::vector<uint16_t>& bits) {
  return Bytes(R"({"w":{"dtype":"F16","shape":[)" + std::to_string(bits.size()) + R"(],"data_offsets":[0,)" +
                   std::to_string(2 * bits.size()) + "]}}",
               HalfBytes(bits));
}

// F16 (half-size checkpoints) loads as F32 with every value exact: normals, both zeros, subnormals, the extremes.
TEST(Safetensors, ReadsF16AsExactF32) {
  const std::vector<std::pair<uint16_t, float>> cases = {
      {0x3c00, 1.0f},          {0xc000, -2.0f},           {0x3555, 0x1.554p-2f},  // 0.333251953125
      {0x7bff, 65504.0f},      {0xfbff, -65504.0f},       {0x0400, 0x1p-14f},     // smallest normal
      {0x0001, 0x1p-24f},      {0x03ff, 0x1.ff8p-15f},    {0x8001, -0x1p-24f},    // subnormals
      {0x0000, 0.0f},          {0x8000, -0.0f},           {0x5640, 100.0f}};
  std::vector<uint16_t> bits;
  for (const auto& c : cases) bits.push_back(c.first);
  const std::vector<float> w = ParseSafetensors(HalfFile(bits), "half.safetensors").f32("w");
  ASSERT_EQ(w.size(), cases.size());
  for (size_t i = 0; i < cases.size(); ++i) {
    EXPECT_EQ(w[i], cases[i].second) << "half 0x" << std::hex << cases[i].first;
    EXPECT_EQ(std::signbit(w[i]), std::signbit(cases[i].second)) << "half 0x" << std::hex << cases[i].first;
  }
  // All 63488 finite halves: normals keep sign and mantissa with the exponent rebiased (15 -> 127) and zero low
  // mantissa bits; zeros and subnormals are their mantissa times 2^-24 with the sign kept.
  std::vector<uint16_t> finite;
  for (uint32_t h = 0; h < 0x10000; ++h)
    if (((h >> 10) & 0x1f) != 0x1f) finite.push_back(static_cast<uint16_t>(h));
  const std::vector<float> all = ParseSafetensors(HalfFile(finite), "all.safetensors").f32("w");
  ASSERT_EQ(all.size(), 63488u);
  for (size_t i = 0; i < finite.size(); ++i) {
    const uint32_t h = finite[i];
    uint32_t f;
    std::memcpy(&f, &all[i], 4);
    EXPECT_EQ(f >> 31, h >> 15) << h;
    if ((h & 0x7c00) != 0) {
      EXPECT_EQ(f & 0x1fffu, 0u) << h;
      EXPECT_EQ(((f >> 23) & 0xff) - 112, (h >> 10) & 0x1f) << h;
      EXPECT_EQ((f >> 13) & 0x3ffu, h & 0x3ff) << h;
    } else {
      EXPECT_EQ(std::ldexp(std::fabs(all[i]), 24), static_cast<float>(h & 0x3ff)) << h;
    }
  }
}

TEST(SafetensorsRejects, NonFiniteF16NamingTheElement) {
  for (uint16_t bad : {0x7c00, 0xfc00, 0x7e00}) {  // +inf, -inf, NaN
    ExpectLoadError([&] { ParseSafetensors(HalfFile({0x3c00, bad}), "half.safetensors"); },
                    {"half.safetensors", "tensor 'w'", "non-finite", "element 1"});
  }
  const auto short_range = Bytes(R"({"w":{"dtype":"F16","shape":[2],"data_offsets":[0,8]}})", FloatBytes({1, 2}));
  ExpectLoadError([&] { ParseSafetensors(short_range, "half.safetensors"); }, {"x F16 is 4 bytes"});
}

TEST(SafetensorsRejects, FileShorterThanTheHeaderLength) {
  ExpectLoadError([] { ParseSafetensors({1, 2, 3}, "short.safetensors"); },
                  {"short.safetensors", "3 bytes", "8-byte header length"});
}

TEST(SafetensorsRejects, HeaderLengthBeyondTheFile) {
  auto file = Bytes(R"({})", {});
  file[0] = 200;
  ExpectLoadError([&] { ParseSafetensors(file, "long.safetensors"); },
                  {"long.safetensors", "header length 200", "exceeds the file"});
}

TEST(SafetensorsRejects, HeaderThatIsNotJson) {
  ExpectLoadError([] { ParseSafetensors(Bytes(R"({"a": )", {}), "bad.safetensors"); },
                  {"bad.safetensors", "not valid JSON"});
  ExpectLoadError([] { ParseSafetensors(Bytes(R"([1, 2])", {}), "bad.safetensors"); },
                  {"bad.safetensors", "not a JSON object"});
}

TEST(SafetensorsRejects, DuplicateTensorName) {
  const auto file = Bytes(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                          R"("a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})",
                          FloatBytes({1, 2}));
  ExpectLoadError([&] { ParseSafetensors(file, "dup.safetensors"); }, {"dup.safetensors", "'a'", "duplicate"});
}

TEST(SafetensorsRejects, UnsupportedDtype) {
  const auto file = Bytes(R"({"w":{"dtype":"BF16","shape":[2],"data_offsets":[0,4]}})", FloatBytes({1}));
  ExpectLoadError([&] { ParseSafetensors(file, "bf16.safetensors"); },
                  {"bf16.safetensors", "tensor 'w'", "unsupported dtype 'BF16'"});
}

TEST(SafetensorsRejects, MissingOrUnexpectedEntryField) {
  ExpectLoadError(
      [] { ParseSafetensors(Bytes(R"({"w":{"dtype":"F32","shape":[1]}})", FloatBytes({1})), "m.safetensors"); },
      {"tensor 'w'", "missing header field 'data_offsets'"});
  ExpectLoadError(
      [] {
        ParseSafetensors(Bytes(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4],"x":1}})", FloatBytes({1})),
                         "m.safetensors");
      },
      {"tensor 'w'", "unexpected header field 'x'"});
}

TEST(SafetensorsRejects, NegativeOrNonIntegerShape) {
  ExpectLoadError(
      [] { ParseSafetensors(Bytes(R"({"w":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]}})", FloatBytes({1})), "s"); },
      {"tensor 'w'", "shape [-1]"});
  ExpectLoadError(
      [] { ParseSafetensors(Bytes(R"({"w":{"dtype":"F32","shape":[1.5],"data_offsets":[0,4]}})", FloatBytes({1})), "s"); },
      {"tensor 'w'", "non-integer"});
}

TEST(SafetensorsRejects, ShapeTimesDtypeSizeNotEqualToByteRange) {
  const auto file = Bytes(R"({"w":{"dtype":"F32","shape":[2,2],"data_offsets":[0,12]}})", FloatBytes({1, 2, 3}));
  ExpectLoadError([&] { ParseSafetensors(file, "size.safetensors"); },
                  {"size.safetensors", "tensor 'w'", "16 bytes", "span 12"});
}

TEST(SafetensorsRejects, OffsetsOutOfBounds) {
  const auto file = Bytes(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", FloatBytes({1}));
  ExpectLoadError([&] { ParseSafetensors(file, "oob.safetensors"); },
                  {"oob.safetensors", "tensor 'w'", "out of bounds", "4 bytes"});
}

TEST(SafetensorsRejects, BeginAfterEnd) {
  const auto file = Bytes(R"({"w":{"dtype":"F32","shape":[0],"data_offsets":[4,0]}})", FloatBytes({1}));
  ExpectLoadError([&] { ParseSafetensors(file, "rev.safetensors"); }, {"tensor 'w'", "begin after end"});
}

TEST(SafetensorsRejects, OverlappingTensors) {
  const auto file = Bytes(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                          R"("b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})",
                          FloatBytes({1, 2, 3}));
  ExpectLoadError([&] { ParseSafetensors(file, "overlap.safetensors"); },
                  {"overlap.safetensors", "tensor 'b'", "overlaps tensor 'a'"});
}

TEST(SafetensorsRejects, UnindexedGapAndTrailingBytes) {
  const auto gap = Bytes(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", FloatBytes({1, 2}));
  ExpectLoadError([&] { ParseSafetensors(gap, "gap.safetensors"); }, {"tensor 'a'", "gap of 4"});
  const auto tail = Bytes(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", FloatBytes({1, 2}));
  ExpectLoadError([&] { ParseSafetensors(tail, "tail.safetensors"); }, {"tail.safetensors", "4 trailing bytes"});
}

TEST(SafetensorsRejects, NonFiniteValuesNamingTheElement) {
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity()}) {
    const auto file = Bytes(R"({"w":{"dtype":"F32","shape":[3],"data_offsets":[0,12]}})", FloatBytes({1, 2, bad}));
    ExpectLoadError([&] { ParseSafetensors(file, "nan.safetensors"); },
                    {"nan.safetensors", "tensor 'w'", "non-finite", "element 2"});
  }
}

TEST(SafetensorsRejects, MetadataThatIsNotStringToString) {
  const auto file = Bytes(R"({"__metadata__":{"k":1}})", {});
  ExpectLoadError([&] { ParseSafetensors(file, "meta.safetensors"); }, {"__metadata__ 'k'", "not a string"});
}

TEST(SafetensorsRejects, MissingTensorOrWrongDtypeOnAccess) {
  const Safetensors st = Sample();
  ExpectLoadError([&] { st.at("nope"); }, {"sample.safetensors", "tensor 'nope'", "missing"});
  ExpectLoadError([&] { st.f32("input.clip"); }, {"tensor 'input.clip'", "expected dtype F32, found U8"});
}

// Any corruption of a valid file either still parses or raises LoadError:
// never a crash or an out-of-bounds read (run under ASan in the debug preset).
TEST(SafetensorsRejects, RandomByteCorruptionNeverCrashes) {
  const std::vector<uint8_t> good = SerializeSafetensors(Sample());
  std::mt19937 rng(11);
  int rejected = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<uint8_t> bad = good;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) bad[rng() % bad.size()] = static_cast<uint8_t>(rng());
    if (rng() % 8 == 0) bad.resize(rng() % bad.size());  // truncation
    try {
      ParseSafetensors(bad, "fuzz.safetensors");
    } catch (const LoadError& e) {
      ++rejected;
      EXPECT_NE(std::string(e.what()).find("fuzz.safetensors"), std::string::npos);
    }
  }
  EXPECT_GT(rejected, 1500);  // most corruptions are detected
}

TEST(SafetensorsRejects, UnreadableFile) {
  ExpectLoadError([] { LoadSafetensors("/nonexistent/x.safetensors"); }, {"/nonexistent/x.safetensors", "cannot open"});
}

}  // namespace
}  // namespace sqhoi::codegen
