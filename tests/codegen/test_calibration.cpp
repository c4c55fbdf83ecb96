// Calibration sources: seeded synthetic clips, fixture files, videos, errors.
#include "codegen/quantize/calibration.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/videoio.hpp>

#include "codegen/io/load_error.hpp"

namespace sqhoi::codegen {
namespace {

std::vector<CalibrationClip> Drain(ClipSource& s) {
  std::vector<CalibrationClip> clips;
  CalibrationClip c;
  while (s.Next(&c)) clips.push_back(c);
  return clips;
}

TEST(SyntheticClips, AreDeterministicStructuredAndIncludeWarmUpClips) {
  const CalibrationClip a = SyntheticClip(3, 0, 8, 32);
  const CalibrationClip b = SyntheticClip(3, 0, 8, 32);
  const CalibrationClip c = SyntheticClip(3, 1, 8, 32);
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_NE(a.frames, c.frames);
  EXPECT_EQ(a.valid, 8);
  EXPECT_NE(std::vector<uint8_t>(a.frames.begin(), a.frames.begin() + 32 * 32 * 3),
            std::vector<uint8_t>(a.frames.begin() + 32 * 32 * 3, a.frames.begin() + 2 * 32 * 32 * 3));  // frames move
  const CalibrationClip warm = SyntheticClip(3, 3, 8, 32);
  EXPECT_EQ(warm.valid, 5);
  for (size_t i = static_cast<size_t>(warm.valid) * 32 * 32 * 3; i < warm.frames.size(); ++i) ASSERT_EQ(warm.frames[i], 0);
  auto src = OpenClipSource("synthetic:6:3", 8, 32);
  const auto clips = Drain(*src);
  ASSERT_EQ(clips.size(), 6u);
  EXPECT_EQ(clips[1].frames, c.frames);
}

TEST(FileClips, ReadEveryCaseOfAFixtureFile) {
  const std::string golden = std::string(SQHOI_SOURCE_DIR) + "/tests/fixtures/edge/golden.safetensors";
  auto src = OpenClipSource(golden, 16, 96);
  const auto clips = Drain(*src);
  ASSERT_GE(clips.size(), 2u);
  bool warm_up = false;
  for (const auto& c : clips) {
    EXPECT_EQ(c.frames.size(), size_t{16} * 96 * 96 * 3);
    EXPECT_GE(c.valid, 1);
    warm_up |= c.valid < 16;
  }
  EXPECT_TRUE(warm_up);
  EXPECT_THROW(OpenClipSource(golden, 8, 96)->Next(nullptr), LoadError);  // wrong T for this file
}

TEST(VideoClips, AreCutIntoClipsOfTFramesWithAWarmUpTail) {
  const auto dir = std::filesystem::temp_directory_path() / "sqhoi_test_calibration";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "clip.avi").string();
  {
    cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(64, 48));
    if (!w.isOpened()) GTEST_SKIP() << "no MJPG writer in this OpenCV";
    for (int f = 0; f < 11; ++f) w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(10 * f, 100, 200)));
  }
  auto src = OpenClipSource(path, 4, 32);
  const auto clips = Drain(*src);
  ASSERT_EQ(clips.size(), 3u);  // 4 + 4 + 3
  EXPECT_EQ(clips[0].valid, 4);
  EXPECT_EQ(clips[2].valid, 3);
  EXPECT_EQ(clips[0].frames.size(), size_t{4} * 32 * 32 * 3);
  EXPECT_NEAR(clips[0].frames[0], 200, 12);  // BGR (10f, 100, 200) -> RGB: red channel first
  EXPECT_NEAR(clips[0].frames[2], 0, 12);
  std::filesystem::remove_all(dir);
}

TEST(ClipSources, BadSpecsAreClearErrors) {
  for (const char* spec : {"synthetic:0", "synthetic:x", "synthetic:3:-1", "/nonexistent/clips"}) {
    try {
      OpenClipSource(spec, 4, 32);
      ADD_FAILURE() << spec;
    } catch (const LoadError& e) {
      EXPECT_NE(std::string(e.what()).find(spec), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace sqhoi::codegen
