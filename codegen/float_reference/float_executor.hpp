// The float reference executor: runs the graph (graph.hpp) in float32 with
// the kernels of kernels/float, exposing every node output (tap) by name.
// Offline: one frame, or a clip of T frames with `valid`. Streaming:
// FloatStream keeps a ring of T features like the runtime and infers after
// any frame; it equals the offline clip of the same frames to float tolerance.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "codegen/float_reference/graph.hpp"

namespace sqhoi::geometry {
struct HandModel;
}

namespace sqhoi::codegen {

using TensorMap = std::map<std::string, std::vector<float>>;
// Called for every node output in execution order; data has info.elements() floats.
using TapFn = std::function<void(const TensorInfo& info, const float* data)>;

class FloatExecutor {
 public:
  // Keeps references. With a hand model, RunTemporal also returns "joints"
  // [T, 2, 21, 3] (mm): the runtime's hand FK applied to hand_params per frame.
  explicit FloatExecutor(const Graph& graph, const geometry::HandModel* hand_model = nullptr)
      : graph_(graph), hand_model_(hand_model) {}

  // frame: u8 [H, W, 3] (image_size square). Returns the d_model feature.
  std::vector<float> RunFrame(const uint8_t* frame, size_t bytes, const TapFn& tap = {}) const;

  // features: [T, d_model] in temporal order; positions >= valid are padding.
  // Returns every temporal tensor (node outputs) by name.
  TensorMap RunTemporal(const std::vector<float>& features, int32_t valid, const TapFn& tap = {}) const;

  // clip: u8 [T, H, W, 3]. Temporal tensors plus the per-frame backbone
  // outputs stacked over frames: "backbone.features" [T, w3], "clip.features"
  // [T, d] (and "feat_proj" [T, d] when present).
  TensorMap RunClip(const uint8_t* clip, size_t bytes, int32_t valid) const;

  const Graph& graph() const { return graph_; }

 private:
  void Run(const Subgraph& sg, TensorMap& values, int32_t valid, const TapFn& tap) const;
  const Graph& graph_;
  const geometry::HandModel* hand_model_;
};

// Streaming: push_frame writes ring slot count mod T, memory never shifted;
// Infer reads the ring in temporal order with valid = min(count, T).
class FloatStream {
 public:
  explicit FloatStream(const FloatExecutor& executor);
  void PushFrame(const uint8_t* frame, size_t bytes);
  TensorMap Infer() const;  // throws std::logic_error before the first frame
  int64_t count() const { return count_; }

 private:
  const FloatExecutor& executor_;
  std::vector<float> ring_;  // [T, d]
  int64_t count_ = 0;
};

}  // namespace sqhoi::codegen
