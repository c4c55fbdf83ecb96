// sqhoi::Runtime: streams camera frames through a model package's int8 plan
// inside one caller-provided arena. No heap, no exceptions; every entry point
// returns a Status. See docs/runtime.md.
#pragma once

#include <cstdint>

#include "kernels/kernels.hpp"
#include "kernels/status.hpp"
#include "runtime/geometry/hand_object.hpp"
#include "runtime/plan.hpp"
#include "runtime/plan_check.hpp"

namespace sqhoi {

enum class PixelFormat : uint8_t { kRGB8, kBGR8 };

// One camera frame: height rows of width 3-byte pixels, rows stride_bytes apart.
struct ImageView {
  const uint8_t* data = nullptr;
  int32_t width = 0;
  int32_t height = 0;
  int64_t stride_bytes = 0;
  PixelFormat format = PixelFormat::kRGB8;
};

inline constexpr int kKeypointsPerHand = 21;

// What infer() returns. Logits are dequantized int8 outputs; per-frame
// outputs go to caller buffers (nullptr: skipped), positions 0..frames-1 in
// temporal order (oldest first).
struct Result {
  int32_t frames = 0;  // valid = min(frames pushed, T)
  int32_t actions = 0, verbs = 0, nouns = 0;
  float action_logits[kMaxClasses] = {};
  float verb_logits[kMaxClasses] = {};
  float noun_logits[kMaxClasses] = {};
  int32_t action = -1, verb = -1, noun = -1;  // argmax (lowest index on ties)
  float theta_raw[kThetaSize] = {};  // dequantized head output, before decode
  float theta[kThetaSize] = {};      // decoded: e1 e2 ax ay az ez ey ex tx ty tz

  float* hand_params = nullptr;  // [T, 2, 61] floats (capacity >= T*2*61)
  int64_t hand_params_capacity = 0;
  float* joints = nullptr;       // [T, 2, 21, 3] floats, mm (capacity >= T*2*21*3)
  int64_t joints_capacity = 0;
  // Per present frame: hand-object contacts and penetration against the
  // decoded superquadric (capacity >= T); written only when theta decodes to
  // a valid superquadric (has_geometry).
  geometry::HandObjectGeometry* hand_object = nullptr;
  int64_t hand_object_capacity = 0;
  geometry::HandObjectOptions hand_object_options;
  bool has_geometry = false;
};

// Hooks around every op with its plan (tools: parity taps, per-layer
// profile). Plain function pointers, each optional (nullptr: skipped, one
// branch per op): no allocation. before_op runs just before the op's kernel,
// after_op just after it returned Ok (not after a failing op).
struct OpObserver {
  using Hook = void (*)(void* context, const Plan& plan, const Op& op, bool clip_plan, const uint8_t* arena);
  Hook after_op = nullptr;
  void* context = nullptr;
  Hook before_op = nullptr;  // last, so {after_op, context} initializers keep their meaning
};

class Runtime {
 public:
  // Validates the plan and the arena (size >= plan.arena_bytes, 64-byte
  // aligned), and that this CPU runs the plan's target (kUnsupported naming
  // the target and its ISA otherwise; the portable target runs everywhere).
  // Packed weights are read in place from the plan's blob: no other buffer.
  Status Init(const Plan& plan, uint8_t* arena, int64_t arena_bytes);

  // Runs the frame plan on one image and stores its feature in ring slot count mod T.
  Status push_frame(const ImageView& image);
  // Runs the clip plan over the last min(count, T) frames (rest masked).
  Status infer(Result* result);
  // Forgets all frames (the ring is not cleared: count 0 makes it unread).
  Status reset();

  // Offline path (tests, tools): the frame plan into `feature` ([d]) without
  // touching the ring, and the clip plan on `features` ([valid, d], oldest
  // first), in the package's feature type (feature_dtype(): int8, or int16
  // for a 16x8 backbone); the other type's overload returns kInvalidArgument.
  Status run_frame(const ImageView& image, int8_t* feature);
  Status run_frame(const ImageView& image, int16_t* feature);
  Status infer_clip(const int8_t* features, int32_t valid, Result* result);
  Status infer_clip(const int16_t* features, int32_t valid, Result* result);
  // The frame feature's type (DType::kInt8 before Init).
  DType feature_dtype() const;

  void set_observer(OpObserver observer) { observer_ = observer; }

  // Optional: convs split their output pixels over `parallel` (copied; its
  // ctx must outlive its use). Bit-identical to one thread; the runtime
  // allocates nothing either way. A default ParallelFor{} = one thread.
  void set_parallel_for(const kernels::ParallelFor& parallel) { parallel_ = parallel; }
  bool initialized() const { return plan_ != nullptr; }
  int64_t frame_count() const { return count_; }
  int32_t valid_frames() const;
  const Plan* plan() const { return plan_; }
  const uint8_t* arena() const { return arena_; }

 private:
  Status CheckImage(const ImageView& image) const;
  Status RunFramePlan(const ImageView& image);
  Status RunClipPlan(int32_t valid, Result* result);
  Status RunFrameInto(const ImageView& image, void* feature, DType dtype);
  Status InferClipFrom(const void* features, DType dtype, int32_t valid, Result* result);
  int64_t FeatureBytes() const;  // one frame's feature: d * dtype bytes
  Status RunOps(const Table<Op>& ops, int32_t valid, bool clip_plan);
  Status CheckResult(const Result* result) const;

  const Plan* plan_ = nullptr;
  uint8_t* arena_ = nullptr;
  int64_t count_ = 0;
  OpObserver observer_;
  kernels::ParallelFor parallel_;
};

}  // namespace sqhoi
