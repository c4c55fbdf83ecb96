// Desktop helpers behind task-level parity and the demo: sqhoi-synth clips
// through the file, dataset-split and in-memory paths agree (pixels and
// labels), bad files are rejected by name, and the object Chamfer distance
// has the value geometry says it must; the task report's per-noun counts and
// disagreement list add up; saturation is counted per tensor.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "codegen/io/config.hpp"
#include "codegen/float_reference/graph_builder.hpp"
#include "codegen/io/safetensors.hpp"
#include "runtime/plan.hpp"
#include "tools/common/model_registry.hpp"
#include "tools/common/clips.hpp"
#include "tools/parity/parity.hpp"
#include "tools/synth/synth.hpp"

namespace sqhoi::tools {
namespace {

const std::string kConfig = std::string(SQHOI_SOURCE_DIR) + "/models/trained/edge/config.json";

std::filesystem::path TempDir(const char* name) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(SynthClips, FileAndInMemoryRenderingAgree) {
  SynthDatasetSpec spec;
  spec.config = kConfig;
  spec.train_per_action = 2;
  spec.test_per_action = 1;
  const std::vector<Clip> rendered = RenderSynthTestClips(spec, 2);
  ASSERT_EQ(rendered.size(), 2u);
  // The first test clip is dataset index 2 * actions (action 0), the second action 1.
  const synth::SynthConfig config = synth::LoadSynthConfig(kConfig);
  const int actions = static_cast<int>(config.actions.size());
  EXPECT_EQ(rendered[0].labels->action, 0);
  EXPECT_EQ(rendered[1].labels->action, 1);
  const synth::Clip direct = synth::GenerateClip(config, synth::ClipSeed(1, 2 * actions + 1), 1);
  const auto dir = TempDir("sqhoi_task_tools_clip");
  const std::string path = (dir / "clip.safetensors").string();
  synth::WriteClip(direct, synth::ClipSeed(1, 2 * actions + 1), path);
  const std::vector<Clip> loaded = LoadClipFile(path, direct.frames, direct.size, direct.size);
  ASSERT_EQ(loaded.size(), 1u);
  ASSERT_TRUE(loaded[0].labels.has_value());
  EXPECT_EQ(loaded[0].pixels, rendered[1].pixels);
  EXPECT_EQ(loaded[0].labels->joints, rendered[1].labels->joints);
  EXPECT_EQ(loaded[0].labels->theta, rendered[1].labels->theta);
  EXPECT_EQ(loaded[0].labels->verb, config.actions[1][0]);
  EXPECT_EQ(loaded[0].labels->noun, config.actions[1][1]);
  EXPECT_EQ(loaded[0].valid, direct.frames);
  // A clip of another size is rejected naming the file and tensor.
  try {
    LoadClipFile(path, direct.frames, direct.size * 2, direct.size * 2);
    FAIL() << "a clip of the wrong size was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("input.clip"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(SynthClips, DatasetSplitErrorsNameTheProblem) {
  const auto dir = TempDir("sqhoi_task_tools_split");
  EXPECT_THROW(LoadDatasetSplit(dir.string(), "S0", "test", 0, 16, 96, 96), std::runtime_error);  // no manifest
  std::filesystem::create_directories(dir / "splits");
  std::ofstream(dir / "splits" / "S0.json") << R"({"train": [], "test": ["clips/missing.safetensors"]})";
  try {
    LoadDatasetSplit(dir.string(), "S0", "test", 0, 16, 96, 96);
    FAIL() << "a missing clip file was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("missing.safetensors"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadDatasetSplit(dir.string(), "S0", "train", 0, 16, 96, 96), std::runtime_error);  // empty list
  EXPECT_THROW(LoadDatasetSplit(dir.string(), "S0", "validation", 0, 16, 96, 96), std::runtime_error);
}

// theta: e1 e2 ax ay az ez ey ex tx ty tz (metres, radians).
std::array<float, 11> Sphere(float radius_m, float tz) { return {1, 1, radius_m, radius_m, radius_m, 0, 0, 0, 0, 0, tz}; }

TEST(Chamfer, IsZeroForOneShapeAndTheRadiusGapForConcentricSpheres) {
  const auto a = Sphere(0.05f, 0.4f), b = Sphere(0.06f, 0.4f);
  EXPECT_EQ(ChamferMm(a.data(), a.data()), 0.0);
  // Every point of one sphere is 10 mm (radially) from the other; the discrete
  // sampling (~1200 points) can only add a little.
  const double d = ChamferMm(a.data(), b.data());
  EXPECT_GE(d, 10.0 - 1e-3);
  EXPECT_LE(d, 10.5);
  EXPECT_DOUBLE_EQ(d, ChamferMm(b.data(), a.data()));  // symmetric
  // A translation by 20 mm along the axis of a sphere: between 0 and 20 mm.
  const auto c = Sphere(0.05f, 0.42f);
  const double t = ChamferMm(a.data(), c.data());
  EXPECT_GT(t, 5.0);
  EXPECT_LT(t, 20.0);
}

TEST(Chamfer, RejectsAThetaThatIsNoSuperquadric) {
  auto bad = Sphere(0.05f, 0.4f);
  bad[2] = -1.0f;
  EXPECT_THROW(ChamferMm(bad.data(), bad.data()), std::runtime_error);
}

// The trained package against its float graph on a few labelled clips.
ParityReport TrainedParity(const std::vector<Clip>& clips) {
  const ModelEntry* entry = FindModel("edge_trained");
  if (entry == nullptr) throw std::runtime_error("edge_trained is not linked");
  const Plan& plan = entry->plan();
  std::vector<std::string> names;
  for (int32_t i = 0; i < plan.tensors.size; ++i) names.push_back(PlanName(plan, plan.tensors[i].name));
  const codegen::Graph graph = codegen::BuildGraph(codegen::LoadConfig(entry->config),
                                                   codegen::LoadSafetensors(entry->checkpoint),
                                                   codegen::GraphOptionsOfTensors(names));
  return RunParity("edge_trained", graph, plan, clips);
}

TEST(TaskParity, PerNounCountsAndDisagreementsAddUpToTheTotals) {
  SynthDatasetSpec spec;
  spec.config = kConfig;
  const std::vector<Clip> clips = RenderSynthTestClips(spec, 6);
  const ParityReport r = TrainedParity(clips);
  ASSERT_EQ(r.task.clips, 6);
  ASSERT_EQ(r.task.by_noun.size(), codegen::LoadConfig(kConfig).nouns.size());
  int32_t clips_seen = 0;
  std::array<int32_t, 3> float_correct{0, 0, 0}, int8_correct{0, 0, 0};
  for (size_t n = 0; n < r.task.by_noun.size(); ++n) {
    const NounTask& g = r.task.by_noun[n];
    int32_t labelled = 0;
    for (const Clip& c : clips) labelled += c.labels->noun == static_cast<int32_t>(n) ? 1 : 0;
    EXPECT_EQ(g.clips, labelled) << "noun " << n;
    clips_seen += g.clips;
    for (size_t h = 0; h < 3; ++h) {
      EXPECT_LE(g.float_correct[h], g.clips);
      float_correct[h] += g.float_correct[h];
      int8_correct[h] += g.int8_correct[h];
    }
  }
  EXPECT_EQ(clips_seen, 6);
  EXPECT_EQ(float_correct, r.task.float_ref.top1_correct);
  EXPECT_EQ(int8_correct, r.task.int8.top1_correct);
  for (size_t h = 0; h < 3; ++h) {
    EXPECT_EQ(static_cast<int32_t>(r.e2e.disagreements[h].size()), r.e2e.clips - r.e2e.top1_agree[h]) << "head " << h;
    for (const Disagreement& d : r.e2e.disagreements[h]) {
      EXPECT_NE(d.float_top1, d.int8_top1) << d.clip;
      EXPECT_GE(d.float_margin, 0.0) << d.clip;
      // The int8 argmax can only win if some logit moved by at least half the float margin.
      EXPECT_GE(d.logit_error_max, 0.5 * d.float_margin) << d.clip;
    }
  }
}

TEST(TensorStats, CountsFloatValuesOutsideTheRepresentableRangeAsClipped) {
  TensorStats s;
  const float f[] = {-2.0f, -1.0f, 0.5f, 2.0f, 3.0f};
  const float q[] = {-1.0f, -1.0f, 0.5f, 2.0f, 2.0f};
  s.Add(f, q, 5, -1.0f, 2.0f);  // the bounds themselves are representable
  EXPECT_EQ(s.clipped, 2);
  EXPECT_EQ(s.values, 5);
  EXPECT_DOUBLE_EQ(s.clipped_fraction(), 0.4);
  s.Add(f, q, 5);  // no range given: nothing counts as clipped
  EXPECT_EQ(s.clipped, 2);
  EXPECT_DOUBLE_EQ(s.clipped_fraction(), 0.2);
}

TEST(TaskParity, ANounLabelOutsideTheModelIsRejectedNamingTheClip) {
  SynthDatasetSpec spec;
  spec.config = kConfig;
  std::vector<Clip> clips = RenderSynthTestClips(spec, 1);
  clips[0].labels->noun = 99;
  try {
    TrainedParity(clips);
    FAIL() << "a noun label outside the model was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(clips[0].name), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("99"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sqhoi::tools
