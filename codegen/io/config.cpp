#include "codegen/io/config.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "codegen/io/input_file.hpp"
#include "codegen/io/load_error.hpp"
#include "runtime/plan_check.hpp"

namespace sqhoi::codegen {
namespace {

using nlohmann::json;

// Far above the paper config (T = 128, 256x256, widths <= 512, d = 512, 8 heads, 2 layers,
// blocks 2): bounds that keep every size product and tensor count of codegen finite and
// small, so a typo fails here instead of hanging or exhausting memory.
constexpr int32_t kMaxFrames = 1024;
constexpr int32_t kMaxImageSize = 2048;
constexpr int32_t kMaxWidth = 4096;
constexpr int32_t kMaxBlocks = 16;
constexpr int32_t kMaxHeads = 64;
constexpr int32_t kMaxLayers = 16;
constexpr int64_t kMaxActivationElements = int64_t{1} << 26;  // paper: 2^20

class FieldReader {
 public:
  FieldReader(const json& root, std::string source) : root_(root), source_(std::move(source)) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& problem) const {
    throw LoadError(source_ + ": field '" + field + "': " + problem);
  }

  const json& Get(const std::string& field) {
    seen_.insert(field);
    auto it = root_.find(field);
    if (it == root_.end()) Fail(field, "missing");
    return *it;
  }

  int32_t Int(const json& v, const std::string& where, int32_t min_value, int32_t max_value) const {
    if (!v.is_number_integer()) Fail(where, "expected an integer, found " + Kind(v));
    // Above INT64_MAX only an unsigned read is exact.
    const bool huge = v.is_number_unsigned() && v.get<uint64_t>() > static_cast<uint64_t>(max_value);
    if (huge || v.get<int64_t>() < min_value || v.get<int64_t>() > max_value)
      Fail(where, "expected an integer in " + std::to_string(min_value) + ".." + std::to_string(max_value) +
                      ", found " + JsonPreview(v));
    return static_cast<int32_t>(v.get<int64_t>());
  }
  int32_t Int(const std::string& field, int32_t min_value, int32_t max_value) {
    return Int(Get(field), field, min_value, max_value);
  }

  float Float(const json& v, const std::string& where) const {
    if (!v.is_number()) Fail(where, "expected a number, found " + Kind(v));
    const double x = v.get<double>();
    if (!std::isfinite(x) || std::fabs(x) > std::numeric_limits<float>::max())
      Fail(where, "not a finite float32: " + JsonPreview(v));
    return static_cast<float>(x);
  }
  float PositiveFloat(const std::string& field) {
    const float x = Float(Get(field), field);
    if (!(x > 0.0f)) Fail(field, "expected > 0, found " + JsonPreview(Get(field)));
    return x;
  }

  const json& Array(const std::string& field, size_t size) {
    const json& v = Get(field);
    if (!v.is_array()) Fail(field, "expected an array, found " + Kind(v));
    if (size != 0 && v.size() != size)
      Fail(field, "expected " + std::to_string(size) + " elements, found " +
                      std::to_string(v.size()));
    return v;
  }

  std::string String(const json& v, const std::string& where) const {
    if (!v.is_string()) Fail(where, "expected a string, found " + Kind(v));
    const auto s = v.get<std::string>();
    if (s.empty()) Fail(where, "empty string");
    return s;
  }

  std::vector<std::string> Names(const std::string& field) {
    const json& v = Array(field, 0);
    if (v.empty()) Fail(field, "expected at least one name");
    if (v.size() > static_cast<size_t>(kMaxClasses))
      Fail(field, std::to_string(v.size()) + " names, above the runtime's " + std::to_string(kMaxClasses));
    std::vector<std::string> names;
    std::set<std::string> unique;
    for (size_t i = 0; i < v.size(); ++i) {
      const std::string where = field + "[" + std::to_string(i) + "]";
      names.push_back(String(v[i], where));
      if (!unique.insert(names.back()).second) Fail(where, "duplicate name '" + names.back() + "'");
    }
    return names;
  }

  void RejectExtraFields() const {
    for (auto it = root_.begin(); it != root_.end(); ++it)
      if (!seen_.count(it.key())) Fail(it.key(), "unexpected field");
  }

  static std::string Kind(const json& v) { return v.type_name(); }

 private:
  const json& root_;
  std::string source_;
  std::set<std::string> seen_;
};

}  // namespace

Config ParseConfig(const std::string& json_text, const std::string& source) {
  const json root = ParseJson(json_text, source);
  if (!root.is_object()) throw LoadError(source + ": expected a JSON object at the top level");
  FieldReader r(root, source);
  Config c;
  c.name = r.String(r.Get("name"), "name");
  c.frames = r.Int("frames", 1, kMaxFrames);
  c.window = r.Int("window", 1, kMaxFrames);
  c.image_size = r.Int("image_size", 32, kMaxImageSize);
  for (const char* field : {"backbone_widths", "backbone_blocks"}) {
    const json& v = r.Array(field, 4);
    auto& dst = std::string(field) == "backbone_widths" ? c.backbone_widths : c.backbone_blocks;
    for (size_t i = 0; i < 4; ++i)
      dst[i] = r.Int(v[i], std::string(field) + "[" + std::to_string(i) + "]", 1,
                     std::string(field) == "backbone_widths" ? kMaxWidth : kMaxBlocks);
  }
  for (const char* field : {"mean", "std"}) {
    const json& v = r.Array(field, 3);
    auto& dst = std::string(field) == "mean" ? c.mean : c.std;
    for (size_t i = 0; i < 3; ++i) dst[i] = r.Float(v[i], std::string(field) + "[" + std::to_string(i) + "]");
  }
  for (size_t i = 0; i < 3; ++i)
    if (!(c.std[i] > 0.0f)) r.Fail("std[" + std::to_string(i) + "]", "expected > 0");
  c.d_model = r.Int("d_model", 1, kMaxWidth);
  c.heads = r.Int("heads", 1, kMaxHeads);
  c.ffn = r.Int("ffn", 1, 4 * kMaxWidth);
  c.layers = r.Int("layers", 1, kMaxLayers);
  c.layer_norm_eps = r.PositiveFloat("layer_norm_eps");
  c.batch_norm_eps = r.PositiveFloat("batch_norm_eps");
  c.verbs = r.Names("verbs");
  c.nouns = r.Names("nouns");
  const json& actions = r.Array("actions", 0);
  if (actions.empty()) r.Fail("actions", "expected at least one action");
  std::set<std::pair<int32_t, int32_t>> unique;
  for (size_t i = 0; i < actions.size(); ++i) {
    const std::string where = "actions[" + std::to_string(i) + "]";
    if (!actions[i].is_array() || actions[i].size() != 2)
      r.Fail(where, "expected [verb_index, noun_index], found " + JsonPreview(actions[i]));
    const int32_t verb = r.Int(actions[i][0], where + "[0]", 0, kMaxClasses - 1);
    const int32_t noun = r.Int(actions[i][1], where + "[1]", 0, kMaxClasses - 1);
    if (verb >= static_cast<int32_t>(c.verbs.size()))
      r.Fail(where, "verb index " + std::to_string(verb) + " out of range (" +
                        std::to_string(c.verbs.size()) + " verbs)");
    if (noun >= static_cast<int32_t>(c.nouns.size()))
      r.Fail(where, "noun index " + std::to_string(noun) + " out of range (" +
                        std::to_string(c.nouns.size()) + " nouns)");
    if (!unique.insert({verb, noun}).second) r.Fail(where, "duplicate action " + JsonPreview(actions[i]));
    c.actions.emplace_back(verb, noun);
  }
  r.RejectExtraFields();

  if (c.frames % c.window != 0)
    r.Fail("window", "frames " + std::to_string(c.frames) + " not divisible by window " +
                         std::to_string(c.window));
  if (c.d_model % c.heads != 0)
    r.Fail("heads", "d_model " + std::to_string(c.d_model) + " not divisible by heads " +
                        std::to_string(c.heads));
  if (c.d_model % 2 != 0) r.Fail("d_model", "must be even (sine PE pairs)");
  // conv1's output is the largest activation: (image_size / 2)^2 x widths[0].
  const int64_t conv1_elements = int64_t{c.image_size / 2} * (c.image_size / 2) * c.backbone_widths[0];
  if (conv1_elements > kMaxActivationElements)
    r.Fail("image_size", "conv1's output of " + std::to_string(conv1_elements) + " elements (image_size " +
                             std::to_string(c.image_size) + ", backbone_widths[0] " +
                             std::to_string(c.backbone_widths[0]) + ") is above the limit of " +
                             std::to_string(kMaxActivationElements));
  return c;
}

Config LoadConfig(const std::string& path) {
  return ParseConfig(ReadInputFile(path, kMaxJsonBytes), path);
}

}  // namespace sqhoi::codegen
