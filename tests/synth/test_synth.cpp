// sqhoi-synth: determinism, labels agree with the rendering, splits, errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <tuple>
#include <map>
#include <set>
#include <string>

#include "codegen/io/safetensors.hpp"
#include "runtime/geometry/evaluate.hpp"
#include "sqhoi_generated/hand_model_data.hpp"
#include "tools/synth/families.hpp"
#include "tools/synth/synth.hpp"

using namespace sqhoi::synth;
namespace geo = sqhoi::geometry;

namespace {

SynthConfig SmallConfig(int frames = 6, int size = 64) {
  SynthConfig c = LoadSynthConfig(SQHOI_EDGE_CONFIG);
  c.frames = frames;
  c.image_size = size;
  return c;
}

}  // namespace

TEST(Synth, SameSeedSameBytesOtherSeedOtherBytes) {
  const SynthConfig c = SmallConfig();
  for (int action : {0, 16, 34}) {
    const std::vector<uint8_t> a = SerializeClip(GenerateClip(c, 42, action), 42);
    const std::vector<uint8_t> b = SerializeClip(GenerateClip(c, 42, action), 42);
    EXPECT_EQ(a, b) << "action " << action;
    const Clip other = GenerateClip(c, 43, action);
    EXPECT_NE(a, SerializeClip(other, 43));
  }
}

TEST(Synth, StreamMatchesWholeClip) {
  const SynthConfig c = SmallConfig();
  const Clip clip = GenerateClip(c, 7, 5);
  ClipStream stream(c, 7, 5);
  Frame f;
  int k = 0;
  const size_t bytes = static_cast<size_t>(c.image_size) * c.image_size * 3;
  while (stream.next(&f)) {
    ASSERT_LT(k, clip.frames);
    EXPECT_TRUE(std::equal(f.rgb.begin(), f.rgb.end(), clip.rgb.begin() + bytes * k)) << "frame " << k;
    EXPECT_EQ(0, std::memcmp(f.labels.hand_params, clip.labels[k].hand_params, sizeof(f.labels.hand_params)));
    EXPECT_EQ(0, std::memcmp(f.labels.joints, clip.labels[k].joints, sizeof(f.labels.joints)));
    EXPECT_EQ(0, std::memcmp(f.labels.hand_visible, clip.labels[k].hand_visible, 2));
    ++k;
  }
  EXPECT_EQ(k, c.frames);
  EXPECT_FALSE(stream.next(&f));
}

TEST(Synth, FramesVaryAndUseTheirRange) {
  const Clip clip = GenerateClip(SmallConfig(), 3, 27);
  const size_t bytes = clip.rgb.size() / clip.frames;
  EXPECT_FALSE(std::equal(clip.rgb.begin(), clip.rgb.begin() + bytes, clip.rgb.end() - bytes));
  const auto [lo, hi] = std::minmax_element(clip.rgb.begin(), clip.rgb.end());
  EXPECT_LT(*lo, 60);
  EXPECT_GT(*hi, 160);
}

// Every keypoint lies on a capsule axis, so whatever is drawn at its pixel is at most its depth;
// a visible hand has its wrist and half its keypoints inside the image and some pixels of its own.
TEST(Synth, HandLabelsAgreeWithRendering) {
  const SynthConfig c = SmallConfig(8, 64);
  int visible_hands = 0, own_pixels = 0, checked = 0;
  for (int action = 0; action < static_cast<int>(c.actions.size()); action += 5) {
    ClipStream stream(c, 100 + action, action);
    Frame f;
    RenderAux aux;
    while (stream.next(&f, &aux)) {
      for (int h = 0; h < 2; ++h) {
        int inside = 0, own = 0;
        bool wrist_inside = false;
        for (int k = 0; k < kKeypoints; ++k) {
          const float* q = f.labels.joints[h][k];
          const float z = q[2] * 1e-3f;
          const float u = aux.focal * q[0] / q[2] + aux.cx, v = aux.focal * q[1] / q[2] + aux.cy;
          if (!(z > 0.05f) || u < 0 || v < 0 || u >= aux.size || v >= aux.size) continue;
          ++inside;
          wrist_inside |= k == 0;
          const size_t i = static_cast<size_t>(v) * aux.size + static_cast<size_t>(u);
          EXPECT_LE(aux.depth[i], z + 1e-3f) << "action " << action << " hand " << h << " keypoint " << k;
          own += aux.id[i] == (h == 0 ? kIdLeftHand : kIdRightHand);
          ++checked;
        }
        const bool visible = wrist_inside && 2 * inside >= kKeypoints;
        EXPECT_EQ(visible, f.labels.hand_visible[h] != 0);
        if (visible) {
          ++visible_hands;
          own_pixels += own > 0;
        }
      }
    }
  }
  EXPECT_GT(checked, 500);
  EXPECT_GT(visible_hands, 40);
  EXPECT_GE(own_pixels, visible_hands * 9 / 10);  // a few may be fully occluded by the object
}

// The file: every tensor of docs/synthetic.md with its shape, and FK of the stored hand
// parameters gives the stored joints (the labels are one consistent hand, not two guesses).
TEST(Synth, FileHoldsConsistentLabels) {
  const SynthConfig c = SmallConfig();
  const Clip clip = GenerateClip(c, 11, 20);
  const auto st = sqhoi::codegen::ParseSafetensors(SerializeClip(clip, 11), "clip");
  const int T = c.frames, S = c.image_size;
  EXPECT_EQ(st.at("input.clip").shape, (std::vector<int64_t>{T, S, S, 3}));
  EXPECT_EQ(st.at("input.valid").i32, (std::vector<int32_t>{T}));
  EXPECT_EQ(st.at("label.action").i32, (std::vector<int32_t>{20}));
  EXPECT_EQ(st.at("label.verb").i32[0], c.actions[20][0]);
  EXPECT_EQ(st.at("label.noun").i32[0], c.actions[20][1]);
  EXPECT_EQ(st.at("label.theta").shape, (std::vector<int64_t>{11}));
  EXPECT_EQ(st.at("label.hand_visible").shape, (std::vector<int64_t>{T, 2}));
  EXPECT_EQ(st.metadata.at("seed"), "11");
  const std::vector<float>& params = st.f32("label.hand_params");
  const std::vector<float>& joints = st.f32("label.joints");
  ASSERT_EQ(params.size(), static_cast<size_t>(T) * 2 * kHandParams);
  ASSERT_EQ(joints.size(), static_cast<size_t>(T) * 2 * kKeypoints * 3);
  for (int t = 0; t < T; ++t) {
    float p[2][kHandParams], j[2][kKeypoints][3];
    std::copy_n(params.data() + t * 2 * kHandParams, 2 * kHandParams, &p[0][0]);
    ASSERT_TRUE(geo::hands_forward_kinematics(geo::kHandModel, p, j).ok());
    for (int k = 0; k < 2 * kKeypoints * 3; ++k)
      EXPECT_NEAR((&j[0][0][0])[k], joints[t * 2 * kKeypoints * 3 + k], 1e-3f) << "frame " << t;
    // Axis-angles are proper (angle <= pi) and the shape stays within a few standard deviations.
    for (int h = 0; h < 2; ++h) {
      for (int q = 0; q < 16; ++q)
        EXPECT_LE(std::hypot(p[h][3 * q], p[h][3 * q + 1], p[h][3 * q + 2]), 3.1416f);
      for (int b = 48; b < 58; ++b) EXPECT_LT(std::fabs(p[h][b]), 5.0f);
    }
  }
}

namespace {
// Back-projects frame-0 object pixels and returns the worst and 99th-percentile radial distance (mm)
// to the superquadric of `theta`.
void ObjectSurfaceError(const SynthConfig& c, uint64_t seed, int action, const float theta[11], float* worst,
                        float* p99, int* samples) {
  ClipStream stream(c, seed, action);
  Frame f;
  RenderAux aux;
  ASSERT_TRUE(stream.next(&f, &aux));
  geo::Superquadric sq;
  ASSERT_TRUE(geo::superquadric_from_theta(theta, &sq).ok());
  std::vector<float> err;
  for (int v = 0; v < aux.size; v += 2)
    for (int u = 0; u < aux.size; u += 2) {
      const size_t i = static_cast<size_t>(v) * aux.size + u;
      if (aux.id[i] != kIdObject) continue;
      const float z = aux.depth[i];
      const geo::Vec3 p{z * (u + 0.5f - aux.cx) / aux.focal, z * (v + 0.5f - aux.cy) / aux.focal, z};
      err.push_back(1e3f * geo::radial_distance(sq, p));
    }
  *samples = static_cast<int>(err.size());
  std::sort(err.begin(), err.end());
  *worst = err.empty() ? 0 : err.back();
  *p99 = err.empty() ? 0 : err[err.size() * 99 / 100];
}
}  // namespace

TEST(Synth, ThetaDecodesToTheRenderedSurface) {
  const SynthConfig c = SmallConfig(2, 96);
  for (int action = 0; action < static_cast<int>(c.actions.size()); action += 3) {
    const ClipInfo info = ClipStream(c, 200 + action, action).info();
    float worst = 0, p99 = 0;
    int samples = 0;
    ObjectSurfaceError(c, 200 + action, action, info.theta, &worst, &p99, &samples);
    ASSERT_GT(samples, 20) << "action " << action;
    // Mesh facets (40 x 48) deviate from the exact surface by well under a millimetre.
    EXPECT_LT(p99, 1.0f) << "action " << action;
    EXPECT_LT(worst, 3.0f) << "action " << action;
    // The check can fail: 5 mm off in x, or 10% too large, is seen.
    float shifted[11], grown[11];
    std::copy(info.theta, info.theta + 11, shifted);
    std::copy(info.theta, info.theta + 11, grown);
    shifted[8] += 0.005f;
    for (int k = 2; k < 5; ++k) grown[k] *= 1.1f;
    ObjectSurfaceError(c, 200 + action, action, shifted, &worst, &p99, &samples);
    EXPECT_GT(p99, 1.0f) << "action " << action;
    ObjectSurfaceError(c, 200 + action, action, grown, &worst, &p99, &samples);
    EXPECT_GT(p99, 1.0f) << "action " << action;
  }
}

TEST(Synth, SplitsAreDisjointAndHoldOutNouns) {
  const SynthConfig c = SmallConfig();
  const std::vector<DatasetEntry> plan = PlanDataset(c, 9, 4, 2);
  ASSERT_EQ(plan.size(), c.actions.size() * 6);
  std::set<uint64_t> seeds;
  for (const DatasetEntry& e : plan) seeds.insert(e.seed);
  EXPECT_EQ(seeds.size(), plan.size());
  const std::vector<SplitManifest> splits = MakeSplits(c, plan, 1);
  ASSERT_EQ(splits.size(), 3u);
  std::set<std::string> all;
  for (const DatasetEntry& e : plan) all.insert(e.file);
  std::map<std::string, int> noun_of;
  for (const DatasetEntry& e : plan) noun_of[e.file] = e.noun;
  for (size_t s = 0; s < 3; ++s) {
    const SplitManifest& m = splits[s];
    EXPECT_EQ(m.held_out_nouns.size(), s);
    std::set<std::string> train(m.train.begin(), m.train.end()), test(m.test.begin(), m.test.end());
    EXPECT_EQ(train.size(), m.train.size());
    for (const std::string& f : test) EXPECT_EQ(train.count(f), 0u) << m.name << " " << f;
    for (const std::string& f : train)
      EXPECT_EQ(std::count(m.held_out_nouns.begin(), m.held_out_nouns.end(), noun_of.at(f)), 0) << m.name << " " << f;
    EXPECT_EQ(test.size(), c.actions.size() * 2);
  }
  EXPECT_EQ(splits[0].train.size() + splits[0].test.size(), all.size());
  EXPECT_EQ(splits[1].held_out_nouns[0], splits[2].held_out_nouns[0]);
  EXPECT_NE(splits[2].held_out_nouns[0], splits[2].held_out_nouns[1]);
  EXPECT_LT(splits[2].train.size(), splits[1].train.size());
  EXPECT_LT(splits[1].train.size(), splits[0].train.size());
  // Another split seed may hold out another noun; the same one always the same.
  EXPECT_EQ(MakeSplits(c, plan, 1)[2].held_out_nouns, splits[2].held_out_nouns);
}

TEST(Synth, BadInputNamesTheProblem) {
  const SynthConfig c = SmallConfig();
  try {
    ClipStream s(c, 1, 99);
    FAIL() << "no error for action 99";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("action 99"), std::string::npos) << e.what();
  }
  try {
    LoadSynthConfig("/nonexistent/config.json");
    FAIL() << "no error for a missing config";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/config.json"), std::string::npos) << e.what();
  }
}

// A synth config number must be an integer in range: 16.9 is not truncated to 16,
// 1e30 is not cast (undefined behaviour), and an action naming a missing verb fails.
TEST(Synth, ConfigNumbersMustBeIntegersInRange) {
  const std::string dir = ::testing::TempDir();
  const auto write = [&](const std::string& frames, const std::string& action) {
    const std::string path = dir + "/synth_config_numbers.json";
    std::ofstream(path) << R"({"name": "n", "frames": )" << frames
                        << R"(, "image_size": 32, "verbs": ["a"], "nouns": ["b"], "actions": [)" << action << "]}";
    return path;
  };
  EXPECT_EQ(LoadSynthConfig(write("8", "[0, 0]")).frames, 8);
  for (const auto& [frames, action, fragment] :
       {std::tuple<std::string, std::string, std::string>{"16.9", "[0, 0]", "frames: expected an integer in 1..4096, found 16.9"},
        {"1e30", "[0, 0]", "frames: expected an integer"},
        {"0", "[0, 0]", "frames: expected an integer"},
        {"8", "[1, 0]", "actions[0] verb: expected an integer in 0..0, found 1"},
        {"8", "[0]", "actions[0]: expected [verb, noun]"}}) {
    try {
      LoadSynthConfig(write(frames, action));
      ADD_FAILURE() << "no error for frames " << frames << " action " << action;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
}

namespace {

// Scale-free silhouette cues of a family (the depth, so the absolute size, is unknown).
struct Cues {
  Range height_over_width, depth_over_width, front_roundness, section_roundness;
};
Cues CuesOf(const ShapeFamily& f) {
  const Range ay = f.round ? Range{f.ax.lo * 0.95f, f.ax.hi * 1.05f} : f.ay;
  const Range width = f.ax, height = f.faces_camera ? ay : f.az, depth = f.faces_camera ? f.az : ay;
  const Range depth_over_width = f.round ? Range{0.95f, 1.05f} : Range{depth.lo / width.hi, depth.hi / width.lo};
  // The front silhouette's corners follow e2 for a panel facing the camera, e1 for an upright object.
  return {{height.lo / width.hi, height.hi / width.lo}, depth_over_width,
          f.faces_camera ? f.e2 : f.e1, f.faces_camera ? f.e1 : f.e2};
}
// Ratio ranges apart by at least 15%, exponent ranges by at least 0.2 (the old lotion and spray were not).
bool RatiosApart(Range a, Range b) { return a.hi * 1.15f < b.lo || b.hi * 1.15f < a.lo; }
bool ExponentsApart(Range a, Range b) { return a.hi + 0.2f < b.lo || b.hi + 0.2f < a.lo; }

}  // namespace

TEST(Synth, NounFamiliesDifferInAScaleFreeCue) {
  const SynthConfig c = SmallConfig();
  for (size_t i = 0; i < c.nouns.size(); ++i)
    for (size_t j = i + 1; j < c.nouns.size(); ++j) {
      const Cues a = CuesOf(FamilyForNoun(c.nouns[i])), b = CuesOf(FamilyForNoun(c.nouns[j]));
      const bool apart = RatiosApart(a.height_over_width, b.height_over_width) ||
                         RatiosApart(a.depth_over_width, b.depth_over_width) ||
                         ExponentsApart(a.front_roundness, b.front_roundness) ||
                         ExponentsApart(a.section_roundness, b.section_roundness);
      EXPECT_TRUE(apart) << c.nouns[i] << " and " << c.nouns[j] << " overlap in every silhouette cue";
    }
}

TEST(Synth, ThetaShapeLiesInTheNounsFamily) {
  const SynthConfig c = SmallConfig(1, 32);
  for (int action = 0; action < static_cast<int>(c.actions.size()); ++action)
    for (uint64_t seed : {3u, 4u}) {
      ClipStream s(c, seed, action);
      const ShapeFamily f = FamilyForNoun(c.nouns[s.info().noun]);
      const float* th = s.info().theta;
      const Range ay = f.round ? Range{th[2] * 0.95f, th[2] * 1.05f} : f.ay;
      const std::pair<float, Range> checks[] = {{th[0], f.e1}, {th[1], f.e2}, {th[2], f.ax}, {th[3], ay}, {th[4], f.az}};
      for (const auto& [value, range] : checks)
        EXPECT_TRUE(value >= range.lo - 1e-6f && value <= range.hi + 1e-6f) << "action " << action << " seed " << seed << ": " << value
                                                            << " outside " << range.lo << ".." << range.hi;
    }
}
