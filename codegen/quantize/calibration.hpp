// Calibration: clips from a source (seeded synthetic, a folder, a video) run
// through the float reference; every tap feeds a RangeObserver. Also the
// attention scores (Q K^T / sqrt(d_head) over visible pairs), which are not
// graph taps.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "codegen/float_reference/float_executor.hpp"
#include "codegen/quantize/observers.hpp"

namespace sqhoi::codegen {

struct CalibrationClip {
  std::vector<uint8_t> frames;  // u8 [T, H, W, 3]
  int32_t valid = 0;            // present frames (1..T); rows >= valid are padding
};

class ClipSource {
 public:
  virtual ~ClipSource() = default;
  // Fills the next clip; false at the end. Throws LoadError on bad input.
  virtual bool Next(CalibrationClip* clip) = 0;
  virtual std::string Describe() const = 0;
};

// "synthetic:N[:SEED]": N seeded clips (smooth colour fields, a moving disc,
// noise); every fourth clip is a warm-up clip with valid = T/2 + 1.
// A directory: its files in name order, each a video (OpenCV) or a
// .safetensors with U8 "[prefix]input.clip" [T, H, W, 3] (+ I32 "[prefix]input.valid").
// Any other path: one video file, cut into clips of T frames (center crop,
// resize to the model's image size, BGR -> RGB).
std::unique_ptr<ClipSource> OpenClipSource(const std::string& spec, int32_t frames, int32_t image_size);

// One synthetic clip, deterministic in (seed, index).
CalibrationClip SyntheticClip(uint32_t seed, int32_t index, int32_t frames, int32_t image_size);

struct CalibrationStats {
  int64_t clips = 0, frames = 0;
};

using ProgressFn = std::function<void(int64_t clips_done)>;

// Runs every clip of `source` through the float executor and observes each
// backbone tap (present frames only), each temporal tap and each attention's
// scores. Padding rows of the features are zero, as in the runtime.
Observations Calibrate(const FloatExecutor& executor, ClipSource& source, CalibrationStats* stats,
                       const ProgressFn& progress = {});

}  // namespace sqhoi::codegen
