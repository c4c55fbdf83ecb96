#include "codegen/emit/emit.hpp"

#include <cinttypes>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "codegen/io/output_files.hpp"

namespace sqhoi::codegen {
namespace {

// Exact float literal (hex float): the emitted scale is bit-identical.
std::string F(float v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%af", static_cast<double>(v));
  return buf;
}
std::string I(int64_t v) { return std::to_string(v); }

std::string Req(const Requantizer& r) {
  return "{.multiplier = " + I(r.multiplier) + ", .shift = " + I(r.shift) + "}";
}
std::string Act(const sqhoi::ActRange& a) { return "{.min = " + I(a.min) + ", .max = " + I(a.max) + "}"; }
std::string Quant(const QuantParams& q) { return "{.scale = " + F(q.scale) + ", .zero_point = " + I(q.zero_point) + "}"; }
std::string ShapeText(const Shape& s) {
  return "{.rank = " + I(s.rank) + ", .dims = {" + I(s.dims[0]) + ", " + I(s.dims[1]) + ", " + I(s.dims[2]) +
         ", " + I(s.dims[3]) + "}}";
}

const char* RegionName(sqhoi::Region r) { return r == sqhoi::Region::kArena ? "kArena" : "kBlob"; }
const char* DTypeName(sqhoi::DType t) {
  switch (t) {
    case sqhoi::DType::kInt8: return "kInt8";
    case sqhoi::DType::kUInt8: return "kUInt8";
    case sqhoi::DType::kInt16: return "kInt16";
    case sqhoi::DType::kInt32: return "kInt32";
    case sqhoi::DType::kFloat32: return "kFloat32";
  }
  return "?";
}
const char* OpKindName(sqhoi::OpKind k) {
  switch (k) {
    case sqhoi::OpKind::kConv: return "kConv";
    case sqhoi::OpKind::kMaxPool: return "kMaxPool";
    case sqhoi::OpKind::kAdd: return "kAdd";
    case sqhoi::OpKind::kMeanRows: return "kMeanRows";
    case sqhoi::OpKind::kLinear: return "kLinear";
    case sqhoi::OpKind::kLayerNorm: return "kLayerNorm";
    case sqhoi::OpKind::kAttention: return "kAttention";
    case sqhoi::OpKind::kConcat: return "kConcat";
    case sqhoi::OpKind::kLut: return "kLut";
  }
  return "?";
}
const char* MaskName(sqhoi::MaskKind k) {
  switch (k) {
    case sqhoi::MaskKind::kNone: return "kNone";
    case sqhoi::MaskKind::kKeyPadding: return "kKeyPadding";
    case sqhoi::MaskKind::kBlock: return "kBlock";
    case sqhoi::MaskKind::kSegmentPadding: return "kSegmentPadding";
  }
  return "?";
}

std::string Row(const sqhoi::TensorDesc& t) {
  return "{.name = " + I(t.name) + ", .region = sqhoi::Region::" + RegionName(t.region) +
         ", .dtype = sqhoi::DType::" + DTypeName(t.dtype) + ", .offset = " + I(t.offset) +
         ", .bytes = " + I(t.bytes) + ", .shape = " + ShapeText(t.shape) + ", .q = " + Quant(t.q) + "}";
}
std::string Row(const sqhoi::ConvOp& c) {
  return "{.input = " + I(c.input) + ", .output = " + I(c.output) + ", .weights = " + I(c.weights) +
         ", .bias = " + I(c.bias) + ", .requant_offset = " + I(c.requant_offset) + ", .stride_h = " +
         I(c.stride_h) + ", .stride_w = " + I(c.stride_w) + ", .pad_top = " + I(c.pad_top) +
         ", .pad_left = " + I(c.pad_left) + ", .act = " + Act(c.act) + ", .pad_values_offset = " +
         I(c.pad_values_offset) + ", .residual = " + I(c.residual) + ", .conv_zero_point = " + I(c.conv_zero_point) +
         ", .residual_left_shift = " + I(c.residual_left_shift) + ", .conv_scale = " + Req(c.conv_scale) +
         ", .residual_scale = " + Req(c.residual_scale) + ", .sum_scale = " + Req(c.sum_scale) + "}";
}
std::string Row(const sqhoi::MaxPoolOp& m) {
  return "{.input = " + I(m.input) + ", .output = " + I(m.output) + ", .kernel_h = " + I(m.kernel_h) +
         ", .kernel_w = " + I(m.kernel_w) + ", .stride_h = " + I(m.stride_h) + ", .stride_w = " +
         I(m.stride_w) + ", .pad_top = " + I(m.pad_top) + ", .pad_left = " + I(m.pad_left) + "}";
}
std::string Row(const sqhoi::AddOp& a) {
  return "{.input1 = " + I(a.input1) + ", .input2 = " + I(a.input2) + ", .output = " + I(a.output) +
         ", .left_shift = " + I(a.left_shift) + ", .input1_scale = " + Req(a.input1_scale) +
         ", .input2_scale = " + Req(a.input2_scale) + ", .output_scale = " + Req(a.output_scale) +
         ", .act = " + Act(a.act) + "}";
}
std::string Row(const sqhoi::MeanRowsOp& m) {
  return "{.input = " + I(m.input) + ", .output = " + I(m.output) + ", .scale = " + Req(m.scale) + "}";
}
std::string Row(const sqhoi::LinearOp& l) {
  return "{.input = " + I(l.input) + ", .output = " + I(l.output) + ", .weights = " + I(l.weights) +
         ", .bias = " + I(l.bias) + ", .requant_offset = " + I(l.requant_offset) + ", .act = " + Act(l.act) + "}";
}
std::string Row(const sqhoi::LayerNormOp& l) {
  return "{.input = " + I(l.input) + ", .output = " + I(l.output) + ", .gamma = " + I(l.gamma) +
         ", .beta = " + I(l.beta) + ", .channel_scale_offset = " + I(l.channel_scale_offset) + ", .channel_bias_offset = " +
         I(l.channel_bias_offset) + ", .eps_term = " + I(l.eps_term) + "}";
}
std::string Row(const sqhoi::AttentionOp& a) {
  return "{.q = " + I(a.q) + ", .k = " + I(a.k) + ", .v = " + I(a.v) + ", .output = " + I(a.output) +
         ", .scratch = " + I(a.scratch) + ", .heads = " + I(a.heads) + ", .mask = {.kind = sqhoi::MaskKind::" +
         MaskName(a.mask.kind) + ", .offset = " + I(a.mask.offset) + ", .window = " + I(a.mask.window) +
         "}, .score_scale = " + Req(a.score_scale) + ", .score_zero_point = " + I(a.score_zero_point) +
         ", .scores = sqhoi::DType::" + DTypeName(a.scores) +
         ", .softmax_logit_scale = " + Req(a.softmax_logit_scale) + ", .probs = sqhoi::DType::" +
         DTypeName(a.probs) + ", .output_scale = " + Req(a.output_scale) + "}";
}
std::string Row(const sqhoi::ConcatOp& c) {
  std::string in, sc;
  for (int i = 0; i < sqhoi::ConcatOp::kMaxInputs; ++i) {
    if (i) in += ", ", sc += ", ";
    in += I(c.inputs[i]);
    sc += Req(c.input_scales[i]);
  }
  return "{.inputs = {" + in + "}, .output = " + I(c.output) + ", .input_scales = {" + sc + "}}";
}
std::string Row(const sqhoi::LutOp& l) {
  return "{.input = " + I(l.input) + ", .output = " + I(l.output) + ", .channels = " + I(l.channels) +
         ", .table_offset = " + I(l.table_offset) + "}";
}
std::string Row(const sqhoi::Op& o) {
  return "{.kind = sqhoi::OpKind::" + std::string(OpKindName(o.kind)) + ", .index = " + I(o.index) +
         ", .name = " + I(o.name) + ", .scratch = " + I(o.scratch) + "}";
}

// `constexpr T kName[] = {...};` (or nothing for an empty table) and the
// Table expression that refers to it.
template <typename T>
std::string TableDef(std::ostringstream& out, const char* type, const char* name, const std::vector<T>& rows) {
  if (rows.empty()) return "{nullptr, 0}";
  out << "constexpr sqhoi::" << type << " " << name << "[] = {\n";
  for (const T& r : rows) out << "    " << Row(r) << ",\n";
  out << "};\n\n";
  return std::string("{") + name + ", " + std::to_string(rows.size()) + "}";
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

std::string RenderHeader(const Package& p) {
  const auto& t = p.tensors;
  const auto q = [&](int16_t i) { return "sqhoi::QuantParams" + Quant(t[i].q); };
  std::ostringstream o;
  o << "// Generated by sqhoi-codegen. Do not edit. Model package '" << p.name << "'.\n"
    << "#pragma once\n\n#include <cstdint>\n\n#include \"runtime/plan.hpp\"\n\n"
    << "namespace sqhoi_models::" << p.name << " {\n\n"
    << "// One caller-provided arena of this size, 64-byte aligned (ring included).\n"
    << "inline constexpr int64_t kArenaBytes = " << p.arena_bytes << ";\n"
    << "inline constexpr int64_t kArenaLowerBound = " << p.memory.lower_bound << ";  // peak live bytes\n"
    << "inline constexpr int64_t kRingBytes = " << p.ring_slot_bytes * p.config.frames << ";\n"
    << "inline constexpr int64_t kWeightsBytes = " << p.blob.size() << ";\n\n"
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
    << "// The plan (constant-initialized, read-only).\n"
    << "const sqhoi::Plan& plan();\n\n"
    << "}  // namespace sqhoi_models::" << p.name << "\n";
  return o.str();
}

std::string RenderSource(const Package& p) {
  std::ostringstream o, tables;
  const std::string tensors = TableDef(tables, "TensorDesc", "kTensors", p.tensors);
  const std::string convs = TableDef(tables, "ConvOp", "kConvs", p.convs);
  const std::string pools = TableDef(tables, "MaxPoolOp", "kMaxPools", p.max_pools);
  const std::string adds = TableDef(tables, "AddOp", "kAdds", p.adds);
  const std::string means = TableDef(tables, "MeanRowsOp", "kMeans", p.means);
  const std::string linears = TableDef(tables, "LinearOp", "kLinears", p.linears);
  const std::string lns = TableDef(tables, "LayerNormOp", "kLayerNorms", p.layer_norms);
  const std::string atts = TableDef(tables, "AttentionOp", "kAttentions", p.attentions);
  const std::string concats = TableDef(tables, "ConcatOp", "kConcats", p.concats);
  const std::string luts = TableDef(tables, "LutOp", "kLuts", p.luts);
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
    << "  p.convs = " << convs << ";\n"
    << "  p.max_pools = " << pools << ";\n"
    << "  p.adds = " << adds << ";\n"
    << "  p.means = " << means << ";\n"
    << "  p.linears = " << linears << ";\n"
    << "  p.layer_norms = " << lns << ";\n"
    << "  p.attentions = " << atts << ";\n"
    << "  p.concats = " << concats << ";\n"
    << "  p.luts = " << luts << ";\n"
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
  j["observer"] = x.observer;
  j["int16_streams"] = x.int16_streams;
  j["int16_linears"] = x.int16_linears;
  j["split_token_rows"] = x.split_token_rows;
  j["int16_backbone"] = x.int16_backbone;
  j["calibration"] = x.calibration;
  j["calibration_frames"] = x.calibration_frames;
  j["arena_bytes"] = p.arena_bytes;
  j["arena_lower_bound"] = p.memory.lower_bound;
  j["arena_over_lower_bound"] = p.memory.lower_bound > 0
                                    ? static_cast<double>(p.arena_bytes) / static_cast<double>(p.memory.lower_bound)
                                    : 1.0;
  j["memory_strategy"] = p.memory.strategy;
  j["ring_bytes"] = p.ring_slot_bytes * p.config.frames;
  j["weights_bytes"] = p.blob.size();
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
    << "| observer | " << x.observer << " |\n"
    << "| int16 residual streams | " << x.int16_streams << " |\n"
    << "| int16 linear outputs | " << x.int16_linears << " |\n"
    << "| split token rows | " << (x.split_token_rows ? "yes" : "no") << " |\n"
    << "| 16x8 backbone (int16 activations) | " << (x.int16_backbone ? "yes" : "no") << " |\n"
    << "| calibration | " << x.calibration << " (" << x.calibration_frames << " frames) |\n"
    << "| arena bytes (ring included) | " << p.arena_bytes << " |\n"
    << "| lower bound (peak live bytes) | " << p.memory.lower_bound << " |\n";
  std::snprintf(buf, sizeof buf, "%.4f", ratio);
  o << "| arena / lower bound | " << buf << " (" << p.memory.strategy << ") |\n"
    << "| ring bytes | " << p.ring_slot_bytes * p.config.frames << " |\n"
    << "| weights bytes | " << p.blob.size() << " |\n"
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
  files[p.name + "_model.hpp"] = RenderHeader(p);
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
