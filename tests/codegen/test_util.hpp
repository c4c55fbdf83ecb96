// Shared helpers for the codegen tests: a tiny config and seeded random checkpoints.
#pragma once

#include <gtest/gtest.h>

#include <random>
#include <string>

#include "codegen/io/checkpoint.hpp"
#include "codegen/io/config.hpp"
#include "codegen/io/load_error.hpp"
#include "codegen/io/safetensors.hpp"

namespace sqhoi::codegen::testing {

// Small enough to run a whole clip in milliseconds, yet with feat_proj, a
// downsample-free block, several segments and several layers.
inline std::string TinyConfigJson() {
  return R"({
    "name": "tiny", "frames": 8, "window": 2, "image_size": 32,
    "backbone_widths": [4, 8, 8, 12], "backbone_blocks": [2, 1, 1, 1],
    "mean": [0.485, 0.456, 0.406], "std": [0.229, 0.224, 0.225],
    "d_model": 16, "heads": 2, "ffn": 24, "layers": 2,
    "layer_norm_eps": 1e-5, "batch_norm_eps": 1e-5,
    "verbs": ["grab", "place", "open"], "nouns": ["book", "milk"],
    "actions": [[0, 0], [0, 1], [1, 0], [2, 1]]
  })";
}

inline Config TinyConfig() { return ParseConfig(TinyConfigJson(), "tiny.json"); }

// Every tensor the config implies, uniform in [-0.5, 0.5] (variances in [0.5, 1.5]).
inline Safetensors RandomCheckpoint(const Config& c, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  Safetensors st;
  st.source = "random.safetensors";
  for (const auto& [name, shape] : ExpectedCheckpoint(c)) {
    StTensor t = MakeF32(shape, {});
    t.f32.resize(static_cast<size_t>(t.elements()));
    const bool var = name.size() > 12 && name.substr(name.size() - 12) == ".running_var";
    for (float& x : t.f32) x = var ? 1.0f + u(rng) : u(rng);
    st.tensors[name] = std::move(t);
  }
  return st;
}

// Runs f and expects a LoadError whose message contains every fragment.
template <typename F>
void ExpectLoadError(F&& f, std::initializer_list<std::string> fragments) {
  try {
    f();
    ADD_FAILURE() << "expected a LoadError";
  } catch (const LoadError& e) {
    const std::string message = e.what();
    for (const std::string& fragment : fragments)
      EXPECT_NE(message.find(fragment), std::string::npos) << "message: " << message << "\nmissing: " << fragment;
  }
}

}  // namespace sqhoi::codegen::testing
