// Float reference vs int8 runtime on clips, tensor by tensor and end to end
// (docs/parity.md). Desktop only.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "codegen/float_reference/graph.hpp"
#include "runtime/plan.hpp"
#include "tools/common/clips.hpp"

namespace sqhoi::tools {

// Running comparison of one tensor over every call: float reference f vs
// dequantized int8 q.
struct TensorStats {
  double signal = 0, noise = 0, dot = 0, ff = 0, qq = 0, max_abs_error = 0;
  int64_t values = 0, calls = 0;
  int64_t clipped = 0;  // float values outside [lo, hi] (the int8 tensor saturates there)
  const char* op_kind = "";  // OpKindName of the op writing the tensor ("conv", ...)
  void Add(const float* f, const float* q, size_t n, float lo = -std::numeric_limits<float>::infinity(),
           float hi = std::numeric_limits<float>::infinity());
  double sqnr_db() const;  // 10 log10(sum f^2 / sum (f - q)^2); 200 when exact
  double cosine() const;   // <f, q> / (|f| |q|); 1 when both are zero
  double clipped_fraction() const { return values ? static_cast<double>(clipped) / values : 0.0; }
};

inline constexpr std::array<const char*, 11> kThetaNames = {"e1", "e2", "ax", "ay", "az", "euler_z",
                                                            "euler_y", "euler_x", "tx", "ty", "tz"};

// One clip whose float and int8 argmax differ: how close the float decision was.
struct Disagreement {
  std::string clip;
  int32_t float_top1 = 0, int8_top1 = 0;
  double float_margin = 0;     // float logit of its top-1 minus its runner-up
  double logit_error_max = 0;  // max |float - int8| over the head's logits
};

struct EndToEnd {
  int32_t clips = 0;
  // Per head (action, verb, noun): logit cosine min and mean over clips, top-1 agreement.
  std::array<double, 3> logit_cosine_min{1, 1, 1}, logit_cosine_mean{0, 0, 0};
  std::array<int32_t, 3> top1_agree{0, 0, 0};
  std::array<double, 11> theta_abs_error_max{}, theta_abs_error_mean{};
  double joint_error_mm_mean = 0, joint_error_mm_max = 0;
  int64_t joints_compared = 0;  // keypoints over present frames
  std::array<std::vector<Disagreement>, 3> disagreements;  // per head, in clip order
};

// Against the ground truth of labelled clips (sqhoi-synth): float and int8 side by side.
struct TaskSide {
  std::array<int32_t, 3> top1_correct{0, 0, 0};  // action, verb, noun
  double mepe_mm = 0;           // mean joint distance to the labels, all frames, both hands
  double theta_l1 = 0;          // mean |theta - label| over the 11 parameters and clips
  double chamfer_mm = 0;        // mean symmetric Chamfer distance of the object surface to the label's
};
// Top-1 counts of the clips of one labelled noun (the paper's per-object tables).
struct NounTask {
  int32_t clips = 0;
  std::array<int32_t, 3> float_correct{0, 0, 0}, int8_correct{0, 0, 0};  // action, verb, noun
};
struct TaskMetrics {
  int32_t clips = 0;            // labelled clips
  TaskSide float_ref, int8;
  std::vector<NounTask> by_noun;  // indexed by the label's noun
  double chamfer_float_int8_mm = 0;  // between the float and the int8 object surfaces
  int32_t all_heads_agree = 0;  // clips whose action, verb and noun argmax all agree
};

struct ParityReport {
  std::string model;
  std::vector<std::string> clip_names;
  std::map<std::string, TensorStats> frame_tensors;  // backbone, per present frame
  std::map<std::string, TensorStats> clip_tensors;   // temporal modules, per clip
  std::vector<std::string> unmatched;                // int8 op outputs without a float tap
  EndToEnd e2e;
  TaskMetrics task;
};

// Symmetric Chamfer distance (mm): mean over both point sets of the distance to
// the nearest point of the other, surfaces sampled at equal distance.
double ChamferMm(const float theta_a[11], const float theta_b[11]);

// Runs every clip through the float graph and the int8 plan. With
// float_features the clip plan reads the float backbone features quantized to
// its input (not the int8 frame plan's): the temporal plan's error alone.
ParityReport RunParity(const std::string& model, const codegen::Graph& graph, const Plan& plan,
                       const std::vector<Clip>& clips, bool float_features = false);

}  // namespace sqhoi::tools
