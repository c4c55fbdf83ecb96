// Clips for the desktop tools: golden fixture cases (case{k}.input.clip U8
// [T,H,W,3] + input.valid), sqhoi-synth clips with labels (files, a dataset
// split, or rendered in-process), or seeded blob clips. Desktop only.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "codegen/io/safetensors.hpp"
#include "tools/synth/synth.hpp"

namespace sqhoi::tools {

// Ground truth of a sqhoi-synth clip (docs/synthetic.md).
struct ClipLabels {
  int32_t verb = 0, noun = 0, action = 0;
  std::array<float, 11> theta{};  // decoded theta, camera of frame 0 (metres, radians)
  std::array<float, 4> camera{};  // fx, fy, cx, cy (pixels)
  std::vector<float> joints;      // [T, 2, 21, 3] mm, each frame's camera
};

struct Clip {
  std::string name;            // "case1", "c000960" or "synthetic3"
  int32_t frames = 0, height = 0, width = 0;
  int32_t valid = 0;           // present frames (1..frames), positions 0..valid-1
  std::vector<uint8_t> pixels; // [frames, height, width, 3] RGB
  std::optional<ClipLabels> labels;
  const uint8_t* frame(int32_t i) const { return pixels.data() + static_cast<size_t>(i) * height * width * 3; }
};

// The per-clip labels of a sqhoi-synth clip (joints left empty: they come per frame).
ClipLabels LabelsOf(const sqhoi::synth::ClipInfo& info);

// Every case{k}. of a golden fixture file; throws std::runtime_error naming
// the file and case when shapes do not match (frames, height, width).
std::vector<Clip> LoadFixtureClips(const std::string& path, int32_t frames, int32_t height, int32_t width);

// A fixture file (case{k}. tensors) or a sqhoi-synth clip file (input.clip
// and label.* without a prefix; labels are read).
std::vector<Clip> LoadClipFile(const std::string& path, int32_t frames, int32_t height, int32_t width);
// The same from a parsed file; `path` names it in errors.
std::vector<Clip> ClipsFromFile(const codegen::Safetensors& st, const std::string& path, int32_t frames,
                                int32_t height, int32_t width);

// The `subset` ("train" or "test") clips of split `split` (S0, S1, S2) of a
// sqhoi-synth dataset directory, the first `limit` of them (0: all).
std::vector<Clip> LoadDatasetSplit(const std::string& dir, const std::string& split, const std::string& subset,
                                   int32_t limit, int32_t frames, int32_t height, int32_t width);

// The dataset `sqhoi-synth dataset --seed S --train-per-action A --test-per-action B`
// would write, rendered in memory: its first `count` test clips (test clips are
// in index order, so the first |actions| cover every action once). Same pixels
// and labels as the files.
struct SynthDatasetSpec {
  std::string config;  // config.json
  // Defaults: the dataset models/train_edge.sh trains the committed checkpoint on.
  uint64_t seed = 1;
  int32_t train_per_action = 250, test_per_action = 8;
};
std::vector<Clip> RenderSynthTestClips(const SynthDatasetSpec& spec, int32_t count);

// A deterministic clip: a moving coloured blob over a drifting gradient with
// noise, so the backbone sees structure and motion.
Clip SyntheticClip(uint32_t seed, int32_t frames, int32_t height, int32_t width, int32_t valid);

}  // namespace sqhoi::tools
