#include "codegen/io/checkpoint.hpp"

#include <cmath>

#include "codegen/io/load_error.hpp"

namespace sqhoi::codegen {
namespace {

using Spec = std::map<std::string, std::vector<int64_t>>;

void AddLinear(Spec& s, const std::string& p, int64_t out, int64_t in) {
  s[p + ".weight"] = {out, in};
  s[p + ".bias"] = {out};
}
void AddNorm(Spec& s, const std::string& p, int64_t d) {
  s[p + ".weight"] = {d};
  s[p + ".bias"] = {d};
}
void AddBatchNorm(Spec& s, const std::string& p, int64_t c) {
  for (const char* f : {".weight", ".bias", ".running_mean", ".running_var"}) s[p + f] = {c};
}
void AddAttention(Spec& s, const std::string& p, int64_t d) {
  for (const char* proj : {".q_proj", ".k_proj", ".v_proj", ".out_proj"}) AddLinear(s, p + proj, d, d);
}
void AddFfn(Spec& s, const std::string& p, const Config& c) {
  AddLinear(s, p + ".ffn.fc1", c.ffn, c.d_model);
  AddLinear(s, p + ".ffn.fc2", c.d_model, c.ffn);
}
void AddEncoder(Spec& s, const std::string& module, const Config& c) {
  s[module + ".token"] = {1, c.d_model};
  for (int32_t i = 0; i < c.layers; ++i) {
    const std::string p = module + ".layers." + std::to_string(i);
    AddNorm(s, p + ".norm1", c.d_model);
    AddAttention(s, p + ".self_attn", c.d_model);
    AddNorm(s, p + ".norm2", c.d_model);
    AddFfn(s, p, c);
  }
  AddNorm(s, module + ".norm", c.d_model);
}
void AddDecoder(Spec& s, const std::string& module, const Config& c) {
  for (int32_t i = 0; i < c.layers; ++i) {
    const std::string p = module + ".layers." + std::to_string(i);
    AddNorm(s, p + ".norm1", c.d_model);
    AddAttention(s, p + ".self_attn", c.d_model);
    AddNorm(s, p + ".norm2", c.d_model);
    AddAttention(s, p + ".cross_attn", c.d_model);
    AddNorm(s, p + ".norm3", c.d_model);
    AddFfn(s, p, c);
  }
  AddNorm(s, module + ".norm", c.d_model);
}

std::string ShapeText(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ",";
    s += std::to_string(shape[i]);
  }
  return s + "]";
}

}  // namespace

std::vector<BasicBlockSpec> BackboneBlocks(const Config& c) {
  std::vector<BasicBlockSpec> blocks;
  int32_t in_c = c.backbone_widths[0];
  for (int32_t stage = 0; stage < 4; ++stage) {
    const int32_t w = c.backbone_widths[stage];
    for (int32_t b = 0; b < c.backbone_blocks[stage]; ++b) {
      const int32_t stride = (stage > 0 && b == 0) ? 2 : 1;
      blocks.push_back({"backbone.layer" + std::to_string(stage + 1) + "." + std::to_string(b), in_c,
                        w, stride, stride != 1 || in_c != w});
      in_c = w;
    }
  }
  return blocks;
}

std::map<std::string, std::vector<int64_t>> ExpectedCheckpoint(const Config& c) {
  Spec s;
  const int64_t d = c.d_model, n = c.segments();
  s["backbone.conv1.weight"] = {c.backbone_widths[0], 3, 7, 7};
  AddBatchNorm(s, "backbone.bn1", c.backbone_widths[0]);
  for (const BasicBlockSpec& b : BackboneBlocks(c)) {
    s[b.prefix + ".conv1.weight"] = {b.out_c, b.in_c, 3, 3};
    AddBatchNorm(s, b.prefix + ".bn1", b.out_c);
    s[b.prefix + ".conv2.weight"] = {b.out_c, b.out_c, 3, 3};
    AddBatchNorm(s, b.prefix + ".bn2", b.out_c);
    if (b.downsample) {
      s[b.prefix + ".downsample.0.weight"] = {b.out_c, b.in_c, 1, 1};
      AddBatchNorm(s, b.prefix + ".downsample.1", b.out_c);
    }
  }
  if (c.has_feat_proj()) AddLinear(s, "feat_proj", d, c.backbone_widths[3]);
  AddEncoder(s, "app_encoder", c);
  s["geo_decoder.query"] = {n, d};
  AddDecoder(s, "geo_decoder", c);
  AddLinear(s, "sq_head", 11, n * d);
  AddEncoder(s, "hand_encoder", c);
  AddLinear(s, "hand_mlp.fc1", d, d);
  AddLinear(s, "hand_mlp.fc2", d, d);
  AddLinear(s, "hand_mlp.fc3", int64_t{c.window} * 2 * 61, d);
  AddLinear(s, "noun_head", static_cast<int64_t>(c.nouns.size()), 11 + d);
  AddLinear(s, "verb_head", static_cast<int64_t>(c.verbs.size()), 2 * d);
  AddDecoder(s, "inter_decoder", c);
  AddLinear(s, "action_mlp.fc1", d, d);
  AddLinear(s, "action_mlp.fc2", d, d);
  AddLinear(s, "action_mlp.fc3", static_cast<int64_t>(c.actions.size()), d);
  return s;
}

namespace {

// The first value of a float tensor that quantization cannot take, or "": NaN
// and Inf poison every scale downstream, a denormal weight scale underflows to
// 0 (a NaN bias), and a negative BatchNorm variance has no square root.
std::string BadValue(const std::string& name, const StTensor& t) {
  if (t.dtype != StDType::kF32) return "";
  const bool variance = name.size() >= 12 && name.compare(name.size() - 12, 12, ".running_var") == 0;
  for (size_t i = 0; i < t.f32.size(); ++i) {
    const float v = t.f32[i];
    const char* what = !std::isfinite(v)                                   ? "is not finite"
                       : std::fpclassify(v) == FP_SUBNORMAL                ? "is denormal (flush it to zero)"
                       : variance && v < 0.0f                              ? "is a negative variance"
                                                                           : nullptr;
    if (what != nullptr)
      return "tensor '" + name + "': element " + std::to_string(i) + " (" + std::to_string(v) + ") " + what;
  }
  return "";
}

}  // namespace

void ValidateCheckpoint(const Safetensors& st, const Config& c) {
  const Spec expected = ExpectedCheckpoint(c);
  std::vector<std::string> problems;
  for (const auto& [name, shape] : expected) {
    auto it = st.tensors.find(name);
    if (it == st.tensors.end()) {
      problems.push_back("tensor '" + name + "': missing (expected shape " + ShapeText(shape) + ")");
    } else if (it->second.dtype != StDType::kF32) {
      problems.push_back("tensor '" + name + "': expected dtype F32, found " + StDTypeName(it->second.dtype));
    } else if (it->second.shape != shape) {
      problems.push_back("tensor '" + name + "': expected shape " + ShapeText(shape) + " for config '" +
                         c.name + "', found " + ShapeText(it->second.shape));
    }
  }
  for (const auto& [name, t] : st.tensors)
    if (!expected.count(name)) problems.push_back("tensor '" + name + "': unexpected for config '" + c.name + "'");
  for (const auto& [name, t] : st.tensors) {
    const std::string problem = BadValue(name, t);
    if (!problem.empty()) problems.push_back(problem);
  }
  if (problems.empty()) return;
  std::string message = st.source + ": checkpoint does not match the config (" +
                        std::to_string(problems.size()) + " problems)";
  for (size_t i = 0; i < problems.size() && i < 10; ++i) message += "\n  " + problems[i];
  if (problems.size() > 10) message += "\n  ...";
  throw LoadError(message);
}

}  // namespace sqhoi::codegen
