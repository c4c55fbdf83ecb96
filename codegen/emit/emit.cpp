#include "codegen/emit/emit.hpp"

#include <cinttypes>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "codegen/emit/row_text.hpp"
#include "codegen/io/output_files.hpp"
#include "runtime/target.hpp"

namespace sqhoi::codegen {
namespace {

std::string F(float v) { return HexFloat(v); }
std::string I(int64_t v) { return std::to_string(v); }
std::string Quant(const QuantParams& q) { return CppText(q); }

// `constexpr T kName[] = {...};` (or nothing for an empty table) and the
// Table expression that refers to it.
template <typename T>
std::string TableDef(std::ostringstream& out, const std::string& type, const std::string& name,
                     const std::vector<T>& rows) {
  if (rows.empty()) return "{nullptr, 0}";
  out << "constexpr sqhoi::" << type << " " << name << "[] = {\n";
  for (const T& r : rows) out << "    " << CppText(r) << ",\n";
  out << "};\n\n";
  return "{" + name + ", " + std::to_string(rows.size()) + "}";
}

template <size_t N>
std::string FloatArray(const float (&a)[N]) {
  std::string s = "{";
  for (size_t i = 0; i < N; ++i) {
    if (i) s += ", ";
    s += F(a[i]);
  }
  return s + "}";
}
template <typename T, size_t N>
std::string IntArray(const T (&a)[N]) {
  std::string s = "{";
  for (size_t i = 0; i < N; ++i) {
    if (i) s += ", ";
    s += I(a[i]);
  }
  return s + "}";
}
template <typename T, size_t R, size_t C, typename F2>
std::string Array2(const T (&a)[R][C], F2 f) {
  std::string s = "{";
  for (size_t r = 0; r < R; ++r) {
    if (r) s += ", ";
    s += f(a[r]);
  }
  return s + "}";
}

std::string WeightsSymbol(const Package& p) { return "sqhoi_" + p.name + "_weights"; }

const TargetInfo& TargetOf(const Package& p) {
  const TargetInfo* t = FindTarget(p.target);
  if (t == nullptr) throw std::runtime_error("package '" + p.name + "' has an unknown target");
  return *t;
}

// Weights stored in a packed layout: how many tensors, how many blob bytes.
struct PackedWeights {
  int64_t tensors = 0, bytes = 0;
};
PackedWeights PackedWeightsOf(const Package& p) {
  PackedWeights w;
  for (const sqhoi::TensorDesc& t : p.tensors)
    if (t.layout != sqhoi::WeightLayout::kPlain) ++w.tensors, w.bytes += t.bytes;
  return w;
}

std::string Hex64(uint64_t v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%016" PRIx64 "u", v);
  return buf;
}

// `inline constexpr const char* kName[] = {"a", "b"};` with n entries: the
// given names, or "<fallback> i" where there are none.
std::string NameArray(const std::string& name, const std::vector<std::string>& names, int32_t n,
                      const std::string& fallback) {
  std::string s = "inline constexpr const char* " + name + "[" + std::to_string(n) + "] = {";
  for (int32_t i = 0; i < n; ++i) {
    if (i) s += ", ";
    s += CppStringLiteral(i < static_cast<int32_t>(names.size()) ? names[i] : fallback + " " + std::to_string(i));
  }
  return s + "};\n";
}

// The class names, the action table and the provenance (PackageMetadata) as
// constexpr data, and kInfo gathering them for sqhoi::FormatPrediction.
std::string RenderMetadata(const Package& p, const PackageMetadata& m) {
  const int32_t actions = p.config.actions, verbs = p.config.verbs, nouns = p.config.nouns;
  std::vector<std::string> action_names;
  std::ostringstream table;  // (ostringstream: GCC 12's -Wrestrict misfires on "{" + to_string(..))
  table << "inline constexpr int32_t kActionVerbNoun[" << actions << "][2] = {";
  for (int32_t a = 0; a < actions; ++a) {
    const bool known = a < static_cast<int32_t>(m.actions.size());
    const int32_t v = known ? m.actions[a].first : -1, n = known ? m.actions[a].second : -1;
    table << (a ? ", " : "") << "{" << v << ", " << n << "}";
    const bool named = known && v >= 0 && v < static_cast<int32_t>(m.verbs.size()) && n >= 0 &&
                       n < static_cast<int32_t>(m.nouns.size());
    action_names.push_back(named ? m.verbs[v] + " " + m.nouns[n] : "action " + std::to_string(a));
  }
  table << "};\n";
  std::ostringstream o;
  o << "// Class names (config.json) and each action's (verb, noun).\n"
    << NameArray("kVerbNames", m.verbs, verbs, "verb") << NameArray("kNounNames", m.nouns, nouns, "noun")
    << NameArray("kActionNames", action_names, actions, "action") << table.str() << "\n"
    << "// Where the package came from (FNV-1a 64 of the files' bytes; no paths).\n"
    << "inline constexpr const char* kCodegenVersion = " << CppStringLiteral(m.codegen_version) << ";\n"
    << "inline constexpr const char* kConfigName = " << CppStringLiteral(m.config_name) << ";\n"
    << "inline constexpr uint64_t kConfigHash = " << Hex64(m.config_hash) << ";\n"
    << "inline constexpr uint64_t kCheckpointHash = " << Hex64(m.checkpoint_hash) << ";\n"
    << "inline constexpr const char* kCalibrationSource = " << CppStringLiteral(m.calibration) << ";\n"
    << "inline constexpr uint64_t kCalibrationHash = " << Hex64(m.calibration_hash) << ";\n\n"
    << "inline constexpr sqhoi::ModelInfo kInfo = {\n"
    << "    .package = " << CppStringLiteral(p.name) << ",\n"
    << "    .target = kTargetName,\n"
    << "    .codegen_version = kCodegenVersion,\n"
    << "    .config_name = kConfigName,\n"
    << "    .config_hash = kConfigHash,\n"
    << "    .checkpoint_hash = kCheckpointHash,\n"
    << "    .calibration = kCalibrationSource,\n"
    << "    .calibration_hash = kCalibrationHash,\n"
    << "    .actions = kActions,\n"
    << "    .verbs = kVerbs,\n"
    << "    .nouns = kNouns,\n"
    << "    .action_names = kActionNames,\n"
    << "    .verb_names = kVerbNames,\n"
    << "    .noun_names = kNounNames,\n"
    << "    .action_verb_noun = kActionVerbNoun,\n"
    << "};\n\n";
  return o.str();
}

std::string RenderHeader(const Package& p, const PackageMetadata& metadata) {
  const auto& t = p.tensors;
  const auto q = [&](int16_t i) { return "sqhoi::QuantParams" + Quant(t[i].q); };
  std::ostringstream o;
  o << "// Generated by sqhoi-codegen. Do not edit. Model package '" << p.name << "'.\n"
    << "#pragma once\n\n#include <cstdint>\n\n#include \"runtime/model_info.hpp\"\n#include \"runtime/plan.hpp\"\n\n"
    << "namespace sqhoi_models::" << p.name << " {\n\n"
    << "// One caller-provided arena of this size, 64-byte aligned (ring included).\n"
    << "inline constexpr int64_t kArenaBytes = " << p.arena_bytes << ";\n"
    << "inline constexpr int64_t kArenaLowerBound = " << p.memory.lower_bound << ";  // peak live bytes\n"
    << "inline constexpr int64_t kRingBytes = " << p.ring_slot_bytes * p.config.frames << ";\n"
    << "inline constexpr int64_t kWeightsBytes = " << p.blob.size() << ";\n\n"
    << "// The kernels this package is built for (sqhoi-codegen --target); Runtime::Init\n"
    << "// refuses a CPU without its ISA. Packed weights are part of kWeightsBytes.\n"
    << "inline constexpr sqhoi::Target kTarget = sqhoi::Target::" << TargetOf(p).enumerator << ";\n"
    << "inline constexpr const char* kTargetName = \"" << TargetOf(p).name << "\";\n"
    << "inline constexpr int32_t kPackedWeightTensors = " << PackedWeightsOf(p).tensors << ";\n"
    << "inline constexpr int64_t kPackedWeightsBytes = " << PackedWeightsOf(p).bytes << ";\n\n"
    << "inline constexpr int32_t kFrames = " << p.config.frames << ";\n"
    << "inline constexpr int32_t kWindow = " << p.config.window << ";\n"
    << "inline constexpr int32_t kSegments = " << p.config.segments << ";\n"
    << "inline constexpr int32_t kImageHeight = " << p.config.image_height << ";\n"
    << "inline constexpr int32_t kImageWidth = " << p.config.image_width << ";\n"
    << "inline constexpr int32_t kDModel = " << p.config.d_model << ";\n"
    << "inline constexpr int32_t kVerbs = " << p.config.verbs << ";\n"
    << "inline constexpr int32_t kNouns = " << p.config.nouns << ";\n"
    << "inline constexpr int32_t kActions = " << p.config.actions << ";\n\n"
    << "// IO quantization (real = scale * (q - zero_point)).\n"
    << "inline constexpr sqhoi::QuantParams kFrameInputQuant = " << q(p.frame_input) << ";\n"
    << "inline constexpr sqhoi::QuantParams kFeatureQuant = " << q(p.frame_output) << ";\n"
    << "inline constexpr sqhoi::QuantParams kActionLogitsQuant = " << q(p.action_logits) << ";\n"
    << "inline constexpr sqhoi::QuantParams kVerbLogitsQuant = " << q(p.verb_logits) << ";\n"
    << "inline constexpr sqhoi::QuantParams kNounLogitsQuant = " << q(p.noun_logits) << ";\n"
    << "inline constexpr sqhoi::QuantParams kThetaRawQuant = " << q(p.theta_raw) << ";\n"
    << "inline constexpr sqhoi::QuantParams kHandParamsQuant = " << q(p.hand_params) << ";\n\n"
    << RenderMetadata(p, metadata)
    << "// The plan (constant-initialized, read-only).\n"
    << "const sqhoi::Plan& plan();\n\n"
    << "}  // namespace sqhoi_models::" << p.name << "\n";
  return o.str();
}

std::string RenderSource(const Package& p) {
  std::ostringstream o, tables;
  const std::string tensors = TableDef(tables, "TensorDesc", "kTensors", p.tensors);
  std::string op_tables;  // "  p.convs = {kConvOps, 20};" per op kind
  sqhoi::ForEachOpKind([&]<typename T>(sqhoi::KindTag<T>) {
    using Traits = sqhoi::OpTraits<T>;
    op_tables += std::string("  p.") + Traits::table_name + " = " +
                 TableDef(tables, Traits::type, "k" + std::string(Traits::type) + "s", p.rows<T>()) + ";\n";
  });
  const std::string frame_ops = TableDef(tables, "Op", "kFrameOps", p.frame_ops);
  const std::string clip_ops = TableDef(tables, "Op", "kClipOps", p.clip_ops);
  const sqhoi::HandModelTable& h = p.hand_model;
  const auto f3 = [](const float(&r)[3]) { return FloatArray(r); };
  const auto f20 = [](const float(&r)[20]) { return FloatArray(r); };
  std::string keypoints = "{";
  for (int k = 0; k < sqhoi::geometry::kHandKeypoints; ++k) {
    if (k) keypoints += ", ";
    keypoints += "{.is_tip = " + I(h.keypoint_source[k].is_tip) + ", .index = " + I(h.keypoint_source[k].index) + "}";
  }
  keypoints += "}";

  o << "// Generated by sqhoi-codegen. Do not edit. Model package '" << p.name << "'.\n"
    << "#include \"" << p.name << "_model.hpp\"\n\n"
    << "// The weights blob (" << p.blob.size() << " bytes), assembled from " << p.name
    << "_weights.bin by " << p.name << "_weights.S.\n"
    << "extern \"C\" const uint8_t " << WeightsSymbol(p) << "[];\n\n"
    << "namespace sqhoi_models::" << p.name << " {\nnamespace {\n\n"
    << "constexpr char kNames[] = " << CppStringLiteral(p.names.data()) << ";\n\n"
    << tables.str()
    << "constexpr sqhoi::Plan kPlan = [] {\n"
    << "  sqhoi::Plan p;\n"
    << "  p.target = sqhoi::Target::" << TargetOf(p).enumerator << ";\n"
    << "  p.config = {.frames = " << p.config.frames << ", .window = " << p.config.window
    << ", .segments = " << p.config.segments << ", .image_height = " << p.config.image_height
    << ", .image_width = " << p.config.image_width << ", .d_model = " << p.config.d_model
    << ", .verbs = " << p.config.verbs << ", .nouns = " << p.config.nouns << ", .actions = " << p.config.actions
    << "};\n"
    << "  p.blob = " << WeightsSymbol(p) << ";\n"
    << "  p.blob_bytes = " << p.blob.size() << ";\n"
    << "  p.names = kNames;\n"
    << "  p.names_bytes = " << p.names.data().size() << ";\n"
    << "  p.arena_bytes = " << p.arena_bytes << ";\n"
    << "  p.ring_offset = " << p.ring_offset << ";\n"
    << "  p.ring_slot_bytes = " << p.ring_slot_bytes << ";\n"
    << "  p.tensors = " << tensors << ";\n"
    << op_tables
    << "  p.frame_ops = " << frame_ops << ";\n"
    << "  p.frame_input = " << p.frame_input << ";\n"
    << "  p.frame_output = " << p.frame_output << ";\n"
    << "  p.clip_ops = " << clip_ops << ";\n"
    << "  p.clip_input = " << p.clip_input << ";\n"
    << "  p.action_logits = " << p.action_logits << ";\n"
    << "  p.verb_logits = " << p.verb_logits << ";\n"
    << "  p.noun_logits = " << p.noun_logits << ";\n"
    << "  p.theta_raw = " << p.theta_raw << ";\n"
    << "  p.hand_params = " << p.hand_params << ";\n"
    << "  p.hand_model = {.rest_joints = " << Array2(h.rest_joints, f3) << ",\n"
    << "                  .parents = " << IntArray(h.parents) << ",\n"
    << "                  .rest_tips = " << Array2(h.rest_tips, f3) << ",\n"
    << "                  .tip_parents = " << IntArray(h.tip_parents) << ",\n"
    << "                  .keypoint_source = " << keypoints << ",\n"
    << "                  .shape_basis = " << Array2(h.shape_basis, f20) << "};\n"
    << "  return p;\n"
    << "}();\n\n"
    << "}  // namespace\n\n"
    << "const sqhoi::Plan& plan() { return kPlan; }\n\n"
    << "}  // namespace sqhoi_models::" << p.name << "\n";
  return o.str();
}

std::string ShapeString(const Shape& s) {
  std::string r = "[";
  for (int i = 0; i < s.rank; ++i) {
    if (i) r += ",";
    r += std::to_string(s.dims[i]);
  }
  return r + "]";
}

int64_t TotalMacs(const Package& p) {
  int64_t m = 0;
  for (const TensorFacts& f : p.facts) m += f.macs;
  return m;
}

nlohmann::ordered_json ReportJson(const Package& p, const ReportExtras& x) {
  nlohmann::ordered_json j;
  j["name"] = p.name;
  j["target"] = TargetOf(p).name;
  j["observer"] = x.observer;
  j["int16_streams"] = x.int16_streams;
  j["int16_linears"] = x.int16_linears;
  j["split_token_rows"] = x.split_token_rows;
  j["int16_backbone"] = x.int16_backbone;
  j["threads"] = x.threads;
  j["calibration"] = x.calibration;
  j["calibration_frames"] = x.calibration_frames;
  j["codegen_version"] = x.metadata.codegen_version;
  j["config_name"] = x.metadata.config_name;
  j["config_hash"] = Hex64(x.metadata.config_hash).substr(0, 18);
  j["checkpoint_hash"] = Hex64(x.metadata.checkpoint_hash).substr(0, 18);
  j["calibration_source"] = x.metadata.calibration;
  j["calibration_hash"] = Hex64(x.metadata.calibration_hash).substr(0, 18);
  j["arena_bytes"] = p.arena_bytes;
  j["arena_lower_bound"] = p.memory.lower_bound;
  j["arena_over_lower_bound"] = p.memory.lower_bound > 0
                                    ? static_cast<double>(p.arena_bytes) / static_cast<double>(p.memory.lower_bound)
                                    : 1.0;
  j["memory_strategy"] = p.memory.strategy;
  j["ring_bytes"] = p.ring_slot_bytes * p.config.frames;
  j["weights_bytes"] = p.blob.size();
  j["packed_weight_tensors"] = PackedWeightsOf(p).tensors;
  j["packed_weights_bytes"] = PackedWeightsOf(p).bytes;
  j["frame_ops"] = p.frame_ops.size();
  j["clip_ops"] = p.clip_ops.size();
  j["macs_total"] = TotalMacs(p);
  auto& tensors = j["tensors"];
  tensors = nlohmann::ordered_json::array();
  for (size_t i = 0; i < p.tensors.size(); ++i) {
    const sqhoi::TensorDesc& t = p.tensors[i];
    const TensorFacts& f = p.facts[i];
    nlohmann::ordered_json e;
    e["name"] = f.name;
    e["region"] = t.region == sqhoi::Region::kArena ? "arena" : "blob";
    e["dtype"] = DTypeName(t.dtype);
    e["shape"] = std::vector<int32_t>(t.shape.dims, t.shape.dims + t.shape.rank);
    e["bytes"] = t.bytes;
    e["layout"] = WeightLayoutEnumerator(t.layout) + 1;  // "Plain", "Vnni16x4"
    e["offset"] = t.offset;
    e["macs"] = f.macs;
    e["scale"] = t.q.scale;
    e["zero_point"] = t.q.zero_point;
    e["calibrated"] = f.calibrated;
    e["observed_range"] = {f.observed_min, f.observed_max};
    e["quant_range"] = {f.range_lo, f.range_hi};
    if (f.view_of >= 0) e["view_of"] = p.facts[f.view_of].name;
    if (f.channel_scale_max > 0.0f) e["channel_scales"] = {f.channel_scale_min, f.channel_scale_max};
    const auto err = x.errors.find(f.name);
    if (err != x.errors.end())
      e["error"] = {{"sqnr_db", err->second.sqnr_db}, {"cosine", err->second.cosine}, {"max_abs", err->second.max_abs}};
    tensors.push_back(e);
  }
  return j;
}

std::string ReportMarkdown(const Package& p, const ReportExtras& x) {
  std::ostringstream o;
  const double ratio = p.memory.lower_bound > 0 ? static_cast<double>(p.arena_bytes) / p.memory.lower_bound : 1.0;
  char buf[256];
  o << "# Model package `" << p.name << "`\n\n"
    << "| item | value |\n|---|---|\n"
    << "| target | " << TargetOf(p).name << " |\n"
    << "| observer | " << x.observer << " |\n"
    << "| int16 residual streams | " << x.int16_streams << " |\n"
    << "| int16 linear outputs | " << x.int16_linears << " |\n"
    << "| split token rows | " << (x.split_token_rows ? "yes" : "no") << " |\n"
    << "| 16x8 backbone (int16 activations) | " << (x.int16_backbone ? "yes" : "no") << " |\n"
    << "| conv scratch planned for threads | " << x.threads << " |\n"
    << "| calibration | " << x.calibration << " (" << x.calibration_frames << " frames) |\n"
    << "| codegen version | " << x.metadata.codegen_version << " |\n"
    << "| config / checkpoint / calibration FNV-1a 64 | " << Hex64(x.metadata.config_hash).substr(0, 18) << " / "
    << Hex64(x.metadata.checkpoint_hash).substr(0, 18) << " / " << Hex64(x.metadata.calibration_hash).substr(0, 18)
    << " |\n"
    << "| arena bytes (ring included) | " << p.arena_bytes << " |\n"
    << "| lower bound (peak live bytes) | " << p.memory.lower_bound << " |\n";
  std::snprintf(buf, sizeof buf, "%.4f", ratio);
  o << "| arena / lower bound | " << buf << " (" << p.memory.strategy << ") |\n"
    << "| ring bytes | " << p.ring_slot_bytes * p.config.frames << " |\n"
    << "| weights bytes | " << p.blob.size() << " |\n"
    << "| packed weights (tensors / bytes) | " << PackedWeightsOf(p).tensors << " / " << PackedWeightsOf(p).bytes
    << " |\n"
    << "| ops (frame / clip) | " << p.frame_ops.size() << " / " << p.clip_ops.size() << " |\n"
    << "| MACs (one frame + one clip) | " << TotalMacs(p) << " |\n\n"
    << "## Tensors\n\n"
    << "| # | name | region | dtype | shape | bytes | offset | MACs | scale | zp | observed | quantized range | SQNR dB |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < p.tensors.size(); ++i) {
    const sqhoi::TensorDesc& t = p.tensors[i];
    const TensorFacts& f = p.facts[i];
    const auto err = x.errors.find(f.name);
    std::string sqnr = "";
    if (err != x.errors.end()) {
      std::snprintf(buf, sizeof buf, "%.2f", err->second.sqnr_db);
      sqnr = buf;
    }
    char scale[64];
    if (f.channel_scale_max > 0.0f)
      std::snprintf(scale, sizeof scale, "per channel %.3g..%.3g", static_cast<double>(f.channel_scale_min),
                    static_cast<double>(f.channel_scale_max));
    else
      std::snprintf(scale, sizeof scale, "%.6g", static_cast<double>(t.q.scale));
    std::snprintf(buf, sizeof buf, "%s | %d | [%.4g, %.4g] | [%.4g, %.4g]", scale, t.q.zero_point, static_cast<double>(f.observed_min), static_cast<double>(f.observed_max),
                  static_cast<double>(f.range_lo), static_cast<double>(f.range_hi));
    o << "| " << i << " | " << f.name << (f.view_of >= 0 ? " (view)" : "") << " | "
      << (t.region == sqhoi::Region::kArena ? "arena" : "blob") << " | " << DTypeName(t.dtype) + 1 << " | "
      << ShapeString(t.shape) << " | " << t.bytes << " | " << t.offset << " | " << f.macs << " | " << buf
      << " | " << sqnr << " |\n";
  }
  return o.str();
}

}  // namespace

bool IsValidPackageName(const std::string& name) {
  if (name.empty() || (name[0] >= '0' && name[0] <= '9')) return false;
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

std::map<std::string, std::string> RenderPackage(const Package& p, const ReportExtras& extras) {
  if (!IsValidPackageName(p.name)) throw std::runtime_error("package name '" + p.name + "' is not a C++ identifier");
  std::map<std::string, std::string> files;
  files[p.name + "_model.hpp"] = RenderHeader(p, extras.metadata);
  files[p.name + "_model.cpp"] = RenderSource(p);
  files[p.name + "_weights.bin"] = std::string(p.blob.bytes().begin(), p.blob.bytes().end());
  files[p.name + "_weights.S"] = IncbinAssembly(WeightsSymbol(p), p.name + "_weights.bin", p.blob.size());
  files[p.name + "_report.json"] = ReportJson(p, extras).dump(2) + "\n";
  files[p.name + "_report.md"] = ReportMarkdown(p, extras);
  return files;
}

void WritePackage(const Package& p, const ReportExtras& extras, const std::filesystem::path& out_dir) {
  const auto files = RenderPackage(p, extras);
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw std::runtime_error("cannot create output directory '" + out_dir.string() + "': " + ec.message());
  for (const auto& [name, text] : files) WriteFileAtomic(out_dir / name, text);
}

}  // namespace sqhoi::codegen
