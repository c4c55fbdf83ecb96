#include "codegen/io/model_info.hpp"

#include <nlohmann/json.hpp>

#include "codegen/io/input_file.hpp"
#include "codegen/io/load_error.hpp"

namespace sqhoi::codegen {

sqhoi::ModelConfig ToModelConfig(const Config& c) {
  sqhoi::ModelConfig m;
  m.frames = c.frames;
  m.window = c.window;
  m.segments = c.segments();
  m.image_height = m.image_width = c.image_size;
  m.d_model = c.d_model;
  m.verbs = static_cast<int32_t>(c.verbs.size());
  m.nouns = static_cast<int32_t>(c.nouns.size());
  m.actions = static_cast<int32_t>(c.actions.size());
  return m;
}

namespace {

const nlohmann::json& Field(const nlohmann::json& j, const char* name, size_t size, const std::string& source) {
  if (!j.contains(name) || !j[name].is_array() || j[name].size() != size)
    throw LoadError(source + ": field '" + name + "' must be an array of " + std::to_string(size));
  return j[name];
}

template <size_t R, size_t C>
void Floats2(const nlohmann::json& j, const char* name, float (&out)[R][C], const std::string& source) {
  const auto& a = Field(j, name, R, source);
  for (size_t r = 0; r < R; ++r) {
    if (!a[r].is_array() || a[r].size() != C)
      throw LoadError(source + ": " + name + "[" + std::to_string(r) + "] must have " + std::to_string(C) + " numbers");
    for (size_t c = 0; c < C; ++c) {
      if (!a[r][c].is_number()) throw LoadError(source + ": " + name + "[" + std::to_string(r) + "] is not numeric");
      out[r][c] = a[r][c].get<float>();
    }
  }
}

template <typename T, size_t N>
void Ints(const nlohmann::json& j, const char* name, T (&out)[N], const std::string& source) {
  const auto& a = Field(j, name, N, source);
  for (size_t i = 0; i < N; ++i) {
    if (!a[i].is_number_integer()) throw LoadError(source + ": " + name + "[" + std::to_string(i) + "] is not an integer");
    out[i] = static_cast<T>(a[i].get<int32_t>());
  }
}

}  // namespace

sqhoi::HandModelTable ParseHandModel(const std::string& text, const std::string& source) {
  const nlohmann::json j = ParseJson(text, source);
  if (!j.is_object()) throw LoadError(source + ": expected a JSON object");
  sqhoi::HandModelTable h = {};
  Floats2(j, "rest_joints", h.rest_joints, source);
  Floats2(j, "rest_tips", h.rest_tips, source);
  Floats2(j, "shape_basis", h.shape_basis, source);
  Ints(j, "parents", h.parents, source);
  Ints(j, "tip_parents", h.tip_parents, source);
  const auto& ks = Field(j, "keypoint_source", 21, source);
  for (size_t i = 0; i < 21; ++i) {
    const auto& k = ks[i];
    if (!k.is_array() || k.size() != 2 || !k[0].is_string() || !k[1].is_number_integer() ||
        (k[0] != "joint" && k[0] != "tip"))
      throw LoadError(source + ": keypoint_source[" + std::to_string(i) + "] must be [\"joint\"|\"tip\", index]");
    const int32_t index = k[1].get<int32_t>();
    const bool tip = k[0] == "tip";
    if (index < 0 || index >= (tip ? 5 : 16))
      throw LoadError(source + ": keypoint_source[" + std::to_string(i) + "] index out of range");
    h.keypoint_source[i] = {static_cast<uint8_t>(tip ? 1 : 0), static_cast<uint8_t>(index)};
  }
  for (int i = 0; i < 16; ++i)
    if (h.parents[i] < -1 || h.parents[i] >= i) throw LoadError(source + ": parents[" + std::to_string(i) + "] must precede the joint");
  for (int i = 0; i < 5; ++i)
    if (h.tip_parents[i] < 0 || h.tip_parents[i] >= 16) throw LoadError(source + ": tip_parents[" + std::to_string(i) + "] out of range");
  const sqhoi::Status st = sqhoi::geometry::validate(h);
  if (!st.ok()) throw LoadError(source + ": " + st.message);
  return h;
}

sqhoi::HandModelTable LoadHandModel(const std::string& path) {
  return ParseHandModel(ReadInputFile(path, kMaxJsonBytes), path);
}

}  // namespace sqhoi::codegen
