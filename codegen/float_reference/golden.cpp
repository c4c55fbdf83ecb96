#include "codegen/float_reference/golden.hpp"

#include <algorithm>
#include <cmath>

#include "codegen/io/load_error.hpp"
#include "kernels/float/float_kernels.hpp"

namespace sqhoi::codegen {

TapError MeasureTap(const std::string& prefix, const std::string& name, const std::vector<float>& cpp,
                    const std::vector<float>& torch, const std::string& source) {
  if (cpp.size() != torch.size())
    throw LoadError(source + ": tensor '" + prefix + name + "': " + std::to_string(torch.size()) +
                    " values, the C++ tap has " + std::to_string(cpp.size()));
  TapError e{prefix, name, 0, 0};
  for (size_t i = 0; i < cpp.size(); ++i) {
    e.max_abs_error = std::max(e.max_abs_error, std::fabs(double(cpp[i]) - torch[i]));
    e.scale = std::max(e.scale, std::fabs(double(torch[i])));
  }
  return e;
}

std::vector<std::string> GoldenCases(const Safetensors& golden) {
  std::vector<std::string> prefixes;
  for (int k = 0; golden.has("case" + std::to_string(k) + ".input.valid"); ++k)
    prefixes.push_back("case" + std::to_string(k) + ".");
  if (prefixes.empty()) throw LoadError(golden.source + ": no case0.input.valid: not a golden fixture");
  return prefixes;
}

namespace {

// Per-frame features [T, widths[3]] -> [T, d] through feat_proj when the graph has one.
std::vector<float> Project(const Graph& g, const std::vector<float>& features) {
  if (!g.tensors.count("feat_proj")) return features;
  const TensorInfo& w = g.tensor("feat_proj.weight");
  std::vector<float> out(features.size() / w.shape[1] * w.shape[0]);
  fref::Linear(features.data(), static_cast<int32_t>(features.size() / w.shape[1]), w.shape[1], w.data.data(),
               g.tensor("feat_proj.bias").data.data(), w.shape[0], false, out.data());
  return out;
}

}  // namespace

std::vector<TapError> CompareGolden(const FloatExecutor& exec, const Safetensors& golden,
                                    std::vector<std::string>* skipped) {
  std::vector<TapError> errors;
  for (const std::string& p : GoldenCases(golden)) {
    const StTensor& valid = golden.at(p + "input.valid");
    if (valid.dtype != StDType::kI32 || valid.i32.size() != 1)
      throw LoadError(golden.source + ": tensor '" + p + "input.valid': expected I32 [1]");
    TensorMap taps;
    if (golden.has(p + "input.clip")) {
      const StTensor& clip = golden.at(p + "input.clip");
      if (clip.dtype != StDType::kU8) throw LoadError(golden.source + ": tensor '" + p + "input.clip': expected U8");
      taps = exec.RunClip(clip.u8.data(), clip.u8.size(), valid.i32[0]);
    } else {
      const std::vector<float>& features = golden.f32(p + "input.features");
      taps = exec.RunTemporal(Project(exec.graph(), features), valid.i32[0]);
      if (exec.graph().tensors.count("feat_proj")) taps["feat_proj"] = taps["clip.features"];
    }
    for (const auto& [name, t] : golden.tensors) {
      if (name.rfind(p, 0) != 0) continue;
      const std::string tap = name.substr(p.size());
      if (tap.rfind("input.", 0) == 0) continue;
      auto it = taps.find(tap);
      if (it == taps.end()) {
        if (skipped) skipped->push_back(name);
        continue;
      }
      errors.push_back(MeasureTap(p, tap, it->second, golden.f32(name), golden.source));
    }
  }
  return errors;
}

std::vector<TapError> CompareBackboneGolden(const FloatExecutor& exec, const Safetensors& golden) {
  const StTensor& clip = golden.at("case0.input.clip");
  const TensorInfo& frame = exec.graph().tensor("frame");
  const size_t bytes = static_cast<size_t>(frame.elements());
  if (clip.dtype != StDType::kU8 || clip.u8.size() % bytes != 0)
    throw LoadError(golden.source + ": tensor 'case0.input.clip': expected U8 [F, H, W, 3] frames of the config");
  std::vector<float> pooled;
  for (size_t f = 0; f < clip.u8.size() / bytes; ++f)
    exec.RunFrame(clip.u8.data() + f * bytes, bytes, [&](const TensorInfo& info, const float* data) {
      if (info.name == "backbone.features") pooled.insert(pooled.end(), data, data + info.elements());
    });
  return {MeasureTap("case0.", "backbone.features", pooled, golden.f32("case0.backbone.features"), golden.source)};
}

}  // namespace sqhoi::codegen
