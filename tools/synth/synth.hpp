// Synthetic egocentric hand-object clips (docs/synthetic.md): a seeded scene
// (camera, superquadric object of a noun's shape family, two hands from the
// project hand model, clutter, lighting, camera motion) animated by a verb's
// motion and rendered frame by frame with a z-buffer. Desktop code: may
// allocate and throw std::runtime_error naming what and where.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "runtime/geometry/hand_model.hpp"
#include "runtime/geometry/superquadric.hpp"

namespace sqhoi::synth {

// The fields of config.json the generator needs (docs/formats.md).
struct SynthConfig {
  std::string name;
  int frames = 0;
  int image_size = 0;
  std::vector<std::string> verbs, nouns;
  std::vector<std::array<int, 2>> actions;  // (verb, noun)
};
SynthConfig LoadSynthConfig(const std::string& path);
// The same from config.json's text; `source` names it in errors.
SynthConfig ParseSynthConfig(const std::string& text, const std::string& source);

// Deterministic RNG (splitmix64): same seed, same numbers on every platform.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t next();
  double uniform(double lo = 0.0, double hi = 1.0);
  int below(int n);  // 0..n-1
  double normal();   // standard normal (Box-Muller)

 private:
  uint64_t state_;
};
uint64_t SplitMix64(uint64_t x);
// Seed of clip `index` of a dataset with seed `seed`.
uint64_t ClipSeed(uint64_t seed, uint64_t index);

// Written into every clip and dataset; bump it whenever the same seed gives other pixels or labels.
inline constexpr const char* kGeneratorVersion = "sqhoi-synth 3";

inline constexpr int kHandParams = geometry::kHandParams;
inline constexpr int kKeypoints = geometry::kHandKeypoints;

// Labels of one frame, camera frame of that frame.
struct FrameLabels {
  float hand_params[2][kHandParams];  // left, right: axis-angle 16x3, shape 10, translation (m)
  float joints[2][kKeypoints][3];     // mm
  uint8_t hand_visible[2];            // wrist and >= half of the keypoints project inside the image
};

// Supersampled render buffers of one frame (for tests and overlays).
inline constexpr uint8_t kIdBackground = 0, kIdObject = 1, kIdLeftHand = 2, kIdRightHand = 3,
                         kIdClutter = 4;
struct RenderAux {
  int size = 0;                 // image_size * supersample
  float focal = 0, cx = 0, cy = 0;  // pinhole intrinsics at this resolution (pixel centres at +0.5)
  std::vector<float> depth;     // metres along the optical axis, +inf where nothing was drawn
  std::vector<uint8_t> id;      // kId* per pixel
};

struct Frame {
  std::vector<uint8_t> rgb;  // image_size x image_size x 3, row-major RGB
  FrameLabels labels;
};

// Everything sampled once per clip.
struct ClipInfo {
  int verb = 0, noun = 0, action = 0;
  float theta[geometry::kThetaSize];  // object in the camera frame of frame 0 (metres, radians)
  float camera[4];                    // fx, fy, cx, cy at image_size (pixels)
};

// Streams a clip frame by frame (for the runtime); frames are rendered on demand.
class ClipStream {
 public:
  ClipStream(const SynthConfig& config, uint64_t seed, int action);
  ~ClipStream();
  ClipStream(const ClipStream&) = delete;
  ClipStream& operator=(const ClipStream&) = delete;

  const ClipInfo& info() const;
  int frames() const;
  int next_index() const;
  // Renders the next frame; false once all frames were produced. aux may be null.
  bool next(Frame* frame, RenderAux* aux = nullptr);

 private:
  struct Scene;
  std::unique_ptr<Scene> scene_;
  int next_ = 0;
};

// A whole clip in memory.
struct Clip {
  ClipInfo info;
  int frames = 0, size = 0;
  std::vector<uint8_t> rgb;          // [T, H, W, 3]
  std::vector<FrameLabels> labels;   // T
};
Clip GenerateClip(const SynthConfig& config, uint64_t seed, int action);

// safetensors bytes of a clip (docs/synthetic.md); same clip, same bytes.
std::vector<uint8_t> SerializeClip(const Clip& clip, uint64_t seed);
void WriteClip(const Clip& clip, uint64_t seed, const std::string& path);
// The frames side by side (optionally every `stride`-th), for looking at.
void WriteStripPng(const Clip& clip, const std::string& path, int stride = 1);

}  // namespace sqhoi::synth

namespace sqhoi::synth {

// A dataset: clip i has action i % actions and seed ClipSeed(seed, i); per action the first
// train_per_action clips are training clips, the next test_per_action test clips.
struct DatasetEntry {
  std::string file;  // relative to the dataset directory
  uint64_t seed = 0;
  int index = 0, action = 0, verb = 0, noun = 0;
  bool test = false;
};
std::vector<DatasetEntry> PlanDataset(const SynthConfig& config, uint64_t seed, int train_per_action,
                                      int test_per_action);

// S0: every training clip; S1 / S2: without the clips of 1 / 2 held-out nouns (chosen by a
// permutation of the nouns from split_seed). Test = every test clip in all three.
struct SplitManifest {
  std::string name;
  std::vector<int> held_out_nouns;
  std::vector<std::string> train, test;
};
std::vector<SplitManifest> MakeSplits(const SynthConfig& config, const std::vector<DatasetEntry>& entries,
                                      uint64_t split_seed);

}  // namespace sqhoi::synth
