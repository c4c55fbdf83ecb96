// config.json: the network's hyper-parameters (docs/formats.md, MODEL.md).
// ParseConfig is strict: every field required, no extra field, exact types,
// and the cross-field rules (T divisible by t, d divisible by heads, ...).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace sqhoi::codegen {

struct Config {
  std::string name;
  int32_t frames = 0;      // T
  int32_t window = 0;      // t
  int32_t image_size = 0;  // square RGB input
  std::array<int32_t, 4> backbone_widths{};
  std::array<int32_t, 4> backbone_blocks{};
  std::array<float, 3> mean{}, std{};
  int32_t d_model = 0, heads = 0, ffn = 0, layers = 0;
  float layer_norm_eps = 1e-5f, batch_norm_eps = 1e-5f;
  std::vector<std::string> verbs, nouns;
  std::vector<std::pair<int32_t, int32_t>> actions;  // (verb, noun)

  int32_t segments() const { return frames / window; }  // N
  bool has_feat_proj() const { return backbone_widths[3] != d_model; }
};

// `source` names the file in error messages. Throws LoadError.
Config ParseConfig(const std::string& json_text, const std::string& source);
Config LoadConfig(const std::string& path);

}  // namespace sqhoi::codegen
