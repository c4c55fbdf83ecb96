#include "codegen/lower/lower.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <variant>

#include "codegen/quantize/quantize.hpp"
#include "kernels/float/float_kernels.hpp"
#include "kernels/layernorm/layernorm_params.hpp"
#include "kernels/params.hpp"
#include "kernels/softmax/softmax_params.hpp"
#include "kernels/variant.hpp"
#include "runtime/op_runner.hpp"
#include "runtime/target.hpp"

namespace sqhoi::codegen {


const std::vector<std::string>& TemporalModules() {
  static const std::vector<std::string> modules{"app_encoder", "geo_decoder", "hand_encoder", "inter_decoder"};
  return modules;
}

namespace {

Shape ToShape(const std::vector<int32_t>& dims, const std::string& name) {
  if (dims.empty() || dims.size() > static_cast<size_t>(kMaxRank))
    throw std::runtime_error("lower: tensor '" + name + "' has rank " + std::to_string(dims.size()) +
                             "; expected 1..4");
  Shape s;
  s.rank = static_cast<int32_t>(dims.size());
  for (size_t i = 0; i < dims.size(); ++i) s.dims[i] = dims[i];
  return s;
}

// The module path of a weight ("backbone.conv1.weight" -> "backbone.conv1").
std::string ModuleOf(const std::string& weight) {
  const auto dot = weight.rfind('.');
  return dot == std::string::npos ? weight : weight.substr(0, dot);
}

sqhoi::ActRange ActFor(Activation act, const QuantParams& out, sqhoi::DType dtype = sqhoi::DType::kInt8) {
  if (dtype == sqhoi::DType::kInt16) return {act == Activation::kRelu ? out.zero_point : -32768, 32767};
  return act == Activation::kRelu ? sqhoi::ActRange{out.zero_point, 127} : sqhoi::ActRange{};
}

struct InPlaceCandidate {
  int16_t output, input1, input2;  // input2 may be kNoTensor
  int32_t step;
};

// A residual Add folded into the conv that produces its input `conv_input`.
struct FusedAdd {
  const Node* add = nullptr;
  size_t conv_input = 0;  // 0 or 1: which Add input is the conv's result
};

class Lowerer {
 public:
  Lowerer(const Graph& g, const Observations& obs, const LowerOptions& opt) : g_(g), obs_(obs), opt_(opt) {}

  Package Run() {
    p_.name = opt_.name;
    if (FindTarget(opt_.target) == nullptr) throw std::runtime_error("lower: target unknown");
    p_.target = opt_.target;
    p_.config = opt_.config;
    p_.hand_model = opt_.hand_model;
    for (const std::string& m : opt_.int16_streams)
      if (std::find(TemporalModules().begin(), TemporalModules().end(), m) == TemporalModules().end())
        throw std::runtime_error("lower: int16 stream module '" + m +
                                 "' unknown; expected app_encoder, geo_decoder, hand_encoder or inter_decoder");
    for (const std::string& l : opt_.int16_linears) {
      const auto it = std::find_if(g_.temporal.nodes.begin(), g_.temporal.nodes.end(),
                                   [&](const Node& n) { return n.output == l; });
      if (it == g_.temporal.nodes.end() || !std::holds_alternative<graph::Linear>(it->op))
        throw std::runtime_error("lower: int16 linear '" + l + "' is not a linear node of the temporal subgraph");
    }
    if (opt_.int16_backbone && !opt_.fuse_residuals)
      throw std::runtime_error("lower: --int16-backbone needs fused residuals (the backbone's Adds carry a ReLU)");
    if (opt_.int16_backbone && !(opt_.int16_backbone_headroom >= 1.0f))
      throw std::runtime_error("lower: int16 backbone headroom must be >= 1");
    LowerBackbone();
    PlanInt16Streams();
    LowerTemporal();
    PlanScratch();
    PlanArena();
    return std::move(p_);
  }

 private:
  // ---- tensors ----
  int16_t NewTensor(const std::string& name, Region region, sqhoi::DType dt, const Shape& shape, QuantParams q) {
    if (p_.tensors.size() >= 32767) throw std::runtime_error("lower: more than 32767 tensors");
    TensorDesc d;
    d.name = p_.names.Add(name);
    d.region = region;
    d.dtype = dt;
    d.shape = shape;
    d.bytes = shape.elements() * DTypeBytes(dt);
    d.q = q;
    p_.tensors.push_back(d);
    TensorFacts f;
    f.name = name;
    p_.facts.push_back(f);
    first_.push_back(-1);
    last_.push_back(-1);
    view_offset_.push_back(0);
    return static_cast<int16_t>(p_.tensors.size() - 1);
  }

  int16_t Blob(const std::string& name, sqhoi::DType dt, const Shape& shape, const void* data, int64_t bytes,
               QuantParams q = {}) {
    const int16_t t = NewTensor(name, Region::kBlob, dt, shape, q);
    if (bytes != p_.tensors[t].bytes)
      throw std::runtime_error("lower: blob tensor '" + name + "' has " + std::to_string(bytes) +
                               " bytes for its shape's " + std::to_string(p_.tensors[t].bytes));
    p_.tensors[t].offset = p_.blob.Append(data, bytes);
    return t;
  }

  // Conv / linear weights (OHWI or [N, K]) in the layout the target gives an
  // op reading `input`: plain, or packed by kernels::PackConv2dFilter with
  // the bias and the input zero point folded in (the blob holds only that).
  int16_t Weights(const std::string& name, const Shape& shape, const std::vector<int8_t>& values,
                  const std::vector<int32_t>& bias, int16_t input) {
    const sqhoi::TensorDesc in = p_.tensors[input];
    const WeightLayout layout = WeightLayoutFor(*FindTarget(opt_.target), in.dtype, shape);
    if (layout == WeightLayout::kPlain)
      return Blob(name, sqhoi::DType::kInt8, shape, values.data(), static_cast<int64_t>(values.size()));
    const Shape filter = WeightsAsFilter(shape);
    const int64_t bytes = WeightLayoutBytes(layout, shape);
    std::vector<uint8_t> buffer(static_cast<size_t>(bytes) + 64);
    uint8_t* aligned = buffer.data() + (64 - reinterpret_cast<uintptr_t>(buffer.data()) % 64) % 64;
    kernels::PackedConv2dFilter packed;
    const Status s = kernels::PackConv2dFilter(LayoutVariant(layout), {values.data(), filter},
                                               {bias.data(), MakeShape(filter[0])}, in.q.zero_point, aligned, bytes,
                                               &packed);
    if (!s.ok())
      throw std::runtime_error("lower: packing weights '" + name + "' for target " + FindTarget(opt_.target)->name +
                               ": " + s.message);
    const int16_t t = NewTensor(name, Region::kBlob, sqhoi::DType::kInt8, shape, {});
    p_.tensors[t].layout = layout;
    p_.tensors[t].bytes = bytes;
    p_.tensors[t].offset = p_.blob.Append(aligned, bytes);
    return t;
  }

  // The observer's params for an activation (int16: symmetric); records its facts.
  QuantParams Calibrated(const std::string& name, sqhoi::DType dtype = sqhoi::DType::kInt8) {
    const auto it = obs_.find(name);
    if (it == obs_.end() || it->second.count() == 0)
      throw std::runtime_error("lower: no calibration observations for tensor '" + name + "'");
    const auto [lo, hi] = it->second.Range(opt_.observer);
    return dtype == sqhoi::DType::kInt16 ? ChooseInt16Params(lo, hi) : ChooseInt8Params(lo, hi);
  }

  void RecordFacts(int16_t t, const std::string& name, bool calibrated) {
    TensorFacts& f = p_.facts[t];
    const auto it = obs_.find(name);
    if (it != obs_.end() && it->second.count() > 0) {
      f.observed_min = it->second.min();
      f.observed_max = it->second.max();
      const auto r = it->second.Range(opt_.observer);
      f.range_lo = r.first;
      f.range_hi = r.second;
    }
    f.calibrated = calibrated;
  }

  // Per-channel weights: float range and the spread of channel scales, for the report.
  void RecordWeightFacts(int16_t t, const std::vector<float>& w, const ChannelQuantized& cq) {
    TensorFacts& f = p_.facts[t];
    f.observed_min = f.range_lo = *std::min_element(w.begin(), w.end());
    f.observed_max = f.range_hi = *std::max_element(w.begin(), w.end());
    f.channel_scale_min = *std::min_element(cq.scales.begin(), cq.scales.end());
    f.channel_scale_max = *std::max_element(cq.scales.begin(), cq.scales.end());
  }

  // An arena activation written by the op at the current step.
  int16_t Output(const std::string& name, QuantParams q, bool calibrated, int64_t macs = 0,
                 sqhoi::DType dtype = sqhoi::DType::kInt8) {
    const TensorInfo& info = g_.tensor(name);
    const int16_t t = NewTensor(name, Region::kArena, dtype, ToShape(info.shape, name), q);
    index_[name] = t;
    RecordFacts(t, name, calibrated);
    p_.facts[t].macs = macs;
    first_[t] = last_[t] = step_;
    return t;
  }

  int16_t View(const std::string& name, int16_t parent, int64_t byte_offset) {
    const int16_t root = p_.facts[parent].view_of >= 0 ? static_cast<int16_t>(p_.facts[parent].view_of) : parent;
    const int64_t offset = view_offset_[parent] + byte_offset;
    if (offset % DTypeBytes(p_.tensors[parent].dtype) != 0)
      throw std::runtime_error("lower: view '" + name + "' is not aligned to its dtype");
    const TensorInfo& info = g_.tensor(name);
    const int16_t t =
        NewTensor(name, Region::kArena, p_.tensors[parent].dtype, ToShape(info.shape, name), p_.tensors[parent].q);
    p_.facts[t].view_of = root;
    RecordFacts(t, name, false);
    view_offset_[t] = offset;
    index_[name] = t;
    return t;
  }

  // An input of `node`; only ops that accept int16 (Add, Concat, LayerNorm,
  // views) pass allow_int16.
  int16_t In(const Node& node, size_t i, bool allow_int16 = false) {
    const std::string& name = node.inputs.at(i);
    const auto it = index_.find(name);
    if (it != index_.end()) {
      if (!allow_int16 && p_.tensors[it->second].dtype == sqhoi::DType::kInt16)
        throw std::runtime_error("lower: node '" + node.output + "' reads the int16 stream tensor '" + name +
                                 "', but its op takes int8 only");
      Read(it->second);
      return it->second;
    }
    const TensorInfo& t = g_.tensor(name);
    if (t.kind == TensorKind::kConstant || t.kind == TensorKind::kWeight) return ConstantTensor(t);
    throw std::runtime_error("lower: node '" + node.output + "' reads '" + name + "', which is not lowered yet");
  }

  void Read(int16_t t) {
    const int32_t r = p_.facts[t].view_of >= 0 ? p_.facts[t].view_of : t;
    if (p_.tensors[r].region == Region::kArena) last_[r] = std::max(last_[r], step_);
  }

  const std::vector<float>& Data(const Node& node, size_t i) {
    const TensorInfo& t = g_.tensor(node.inputs.at(i));
    if (t.kind != TensorKind::kWeight && t.kind != TensorKind::kConstant)
      throw std::runtime_error("lower: node '" + node.output + "' input " + std::to_string(i) + " ('" +
                               t.name + "') must be a weight");
    return t.data;
  }

  // Appends the op (its params to its kind's table) to the current plan.
  template <typename Params>
  void EmitOp(const Params& params, const std::string& name) {
    p_.AppendOp(params, p_.names.Add(name), in_frame_);
    ++step_;
  }

  // ---- subgraphs ----
  void LowerBackbone() {
    in_frame_ = true;
    const Subgraph& sg = g_.backbone;
    if (sg.inputs.size() != 1) throw std::runtime_error("lower: backbone must have one input (the frame)");
    const TensorInfo& frame = g_.tensor(sg.inputs[0]);
    if (frame.shape.size() != 3 || frame.shape[2] != 3)
      throw std::runtime_error("lower: frame input '" + frame.name + "' must be [H, W, 3]");
    p_.frame_input = NewTensor(frame.name, Region::kArena, sqhoi::DType::kInt8, ToShape(frame.shape, frame.name),
                               {1.0f / 255.0f, -128});
    index_[frame.name] = p_.frame_input;
    first_[p_.frame_input] = last_[p_.frame_input] = step_;
    PlanResidualFusions(sg);
    PlanPoolFusions(sg);
    for (const Node& n : sg.nodes) LowerNode(n);
    if (!normalized_.empty() && !normalize_folded_)
      throw std::runtime_error("lower: the normalize output '" + normalized_ + "' must feed a conv");
    if (sg.outputs.empty()) throw std::runtime_error("lower: backbone has no output");
    p_.frame_output = Find(sg.outputs[0]);
    last_[Root(p_.frame_output)] = step_ - 1;  // read by the ring copy after the last frame op
  }

  void LowerTemporal() {
    in_frame_ = false;
    const Subgraph& sg = g_.temporal;
    if (sg.inputs.empty()) throw std::runtime_error("lower: temporal subgraph has no input");
    const TensorInfo& clip = g_.tensor(sg.inputs[0]);
    p_.clip_input = NewTensor(clip.name, Region::kArena, p_.tensors[p_.frame_output].dtype,
                              ToShape(clip.shape, clip.name), p_.tensors[p_.frame_output].q);  // ring rows are copied verbatim
    RecordFacts(p_.clip_input, clip.name, false);
    index_[clip.name] = p_.clip_input;
    first_[p_.clip_input] = last_[p_.clip_input] = step_;
    PlanResidualFusions(sg);
    for (const Node& n : sg.nodes) LowerNode(n);
    p_.action_logits = Find("action_logits");
    p_.verb_logits = Find("verb_logits");
    p_.noun_logits = Find("noun_logits");
    p_.hand_params = Find("hand_params");
    if (p_.theta_raw == kNoTensor) throw std::runtime_error("lower: no superquadric decode node (theta_raw)");
    for (int16_t t : {p_.action_logits, p_.verb_logits, p_.noun_logits, p_.hand_params, p_.theta_raw})
      last_[Root(t)] = step_ - 1;  // read by the runtime after the last clip op
  }

  int16_t Find(const std::string& name) const {
    const auto it = index_.find(name);
    if (it == index_.end()) throw std::runtime_error("lower: graph has no lowered tensor '" + name + "'");
    return it->second;
  }
  int32_t Root(int16_t t) const { return p_.facts[t].view_of >= 0 ? p_.facts[t].view_of : t; }

  // The int16 residual-stream tensors of opt_.int16_streams (see lower.hpp).
  void PlanInt16Streams() {
    for (const Node& n : g_.temporal.nodes)
      for (const std::string& in : n.inputs) readers_[in].push_back(&n);
    if (opt_.int16_streams.empty()) return;
    const auto& readers = readers_;
    std::set<std::string> outputs(g_.temporal.outputs.begin(), g_.temporal.outputs.end());
    for (const Node& n : g_.temporal.nodes) {
      if (!std::holds_alternative<graph::Add>(n.op) && !std::holds_alternative<graph::Concat>(n.op)) continue;
      if (!opt_.int16_streams.count(n.output.substr(0, n.output.find('.'))) || outputs.count(n.output)) continue;
      const auto r = readers.find(n.output);
      if (r == readers.end()) continue;
      const bool stream = std::all_of(r->second.begin(), r->second.end(), [](const Node* reader) {
        return std::holds_alternative<graph::Add>(reader->op) || std::holds_alternative<graph::LayerNorm>(reader->op);
      });
      if (stream) int16_outputs_.insert(n.output);
    }
  }

  // int16 for a residual stream, and for an Add or Concat that reads an int16
  // tensor (the 16x8 backbone's int16 frame features and their sums with the PE).
  sqhoi::DType OutputType(const Node& n) const {
    if (int16_outputs_.count(n.output)) return sqhoi::DType::kInt16;
    if (std::holds_alternative<graph::Add>(n.op) || std::holds_alternative<graph::Concat>(n.op))
      for (const std::string& in : n.inputs) {
        const auto it = index_.find(in);
        if (it != index_.end() && p_.tensors[it->second].dtype == sqhoi::DType::kInt16) return sqhoi::DType::kInt16;
      }
    return sqhoi::DType::kInt8;
  }

  // conv (no activation) -> Add(+ReLU) becomes one ConvOp with the residual
  // when the Add is the conv output's only reader and the Add's other input
  // exists before the conv runs; of two such convs, the later one (a
  // downsample block: the downsample, with conv2 as the residual).
  // How many nodes (and subgraph outputs) read each tensor, over both subgraphs.
  std::map<std::string, int32_t> ReaderCounts() const {
    std::map<std::string, int32_t> readers;
    for (const Subgraph* s : {&g_.backbone, &g_.temporal}) {
      for (const Node& n : s->nodes)
        for (const std::string& in : n.inputs) ++readers[in];
      for (const std::string& out : s->outputs) ++readers[out];
    }
    return readers;
  }

  void PlanResidualFusions(const Subgraph& sg) {
    if (!opt_.fuse_residuals) return;
    std::map<std::string, int32_t> readers = ReaderCounts();
    std::map<std::string, size_t> position;  // node output -> index in sg.nodes
    for (size_t i = 0; i < sg.nodes.size(); ++i) position[sg.nodes[i].output] = i;
    const auto fusable_conv = [&](const std::string& name) {
      const auto it = position.find(name);
      if (it == position.end() || readers[name] != 1) return false;
      const auto* conv = std::get_if<graph::Conv2d>(&sg.nodes[it->second].op);
      return conv != nullptr && conv->act == Activation::kNone;
    };
    for (const Node& n : sg.nodes) {
      if (!std::holds_alternative<graph::Add>(n.op) || n.inputs.size() != 2 || n.inputs[0] == n.inputs[1]) continue;
      int best = -1;
      for (int k = 0; k < 2; ++k) {
        if (!fusable_conv(n.inputs[k])) continue;
        const auto other = position.find(n.inputs[1 - k]);  // absent: a subgraph input or constant
        if (other != position.end() && other->second > position[n.inputs[k]]) continue;
        if (best < 0 || position[n.inputs[k]] > position[n.inputs[best]]) best = k;
      }
      if (best < 0) continue;
      fused_[n.inputs[best]] = {&n, static_cast<size_t>(best)};
      fused_adds_.insert(n.output);
    }
  }

  // conv -> MaxPool becomes one ConvOp with the pool (streamed in stripes,
  // kernels::Conv2dMaxPool) when the pool is the conv output's only reader,
  // the conv has no fused residual, and a stripe is less than the whole conv
  // result (else streaming saves nothing).
  void PlanPoolFusions(const Subgraph& sg) {
    if (!opt_.fuse_pools) return;
    std::map<std::string, int32_t> readers = ReaderCounts();
    std::map<std::string, const Node*> convs;
    for (const Node& n : sg.nodes)
      if (std::holds_alternative<graph::Conv2d>(n.op)) convs[n.output] = &n;
    for (const Node& n : sg.nodes) {
      if (!std::holds_alternative<graph::MaxPool>(n.op) || n.inputs.size() != 1) continue;
      const std::string& conv = n.inputs[0];
      if (convs.count(conv) == 0 || readers[conv] != 1 || fused_.count(conv) != 0) continue;
      const graph::MaxPool& pool = std::get<graph::MaxPool>(n.op);
      const std::vector<int32_t>& conv_shape = g_.tensor(conv).shape;  // [H, W, C]
      const int32_t rows = PoolStripeRows(int64_t{conv_shape.at(1)} * conv_shape.at(2) * sqhoi::DTypeBytes(BackboneType()),
                                          pool, g_.tensor(n.output).shape.at(0));
      if (int64_t{rows - 1} * pool.stride + pool.kernel >= conv_shape.at(0)) continue;
      pooled_[conv] = {&n, rows};
      fused_pools_.insert(n.output);
    }
  }

  // Pool output rows per stripe of a fused conv + max pool: as many as keep
  // the stripe's conv rows ((rows - 1) * stride + kernel) within
  // opt_.pool_stripe_bytes, at least one.
  int32_t PoolStripeRows(int64_t conv_row_bytes, const graph::MaxPool& pool, int32_t pooled_h) const {
    int32_t rows = 1;
    while (rows < pooled_h && (int64_t{rows} * pool.stride + pool.kernel) * conv_row_bytes <= opt_.pool_stripe_bytes)
      ++rows;
    return rows;
  }

  void LowerNode(const Node& n) {
    std::visit([&](const auto& op) { Lower(n, op); }, n.op);
  }

  void Lower(const Node& n, const graph::Normalize& op) {
    if (n.inputs.size() != 1 || index_.at(n.inputs[0]) != p_.frame_input)
      throw std::runtime_error("lower: normalize node '" + n.output + "' must read the frame input");
    normalized_ = n.output;
    normalize_ = op;
  }

  void Lower(const Node& n, const graph::Conv2d& op) {
    const TensorInfo& w = g_.tensor(n.inputs.at(1));
    if (w.shape.size() != 4) throw std::runtime_error("lower: conv weight '" + w.name + "' must be OHWI");
    const int32_t out_c = w.shape[0], in_c = w.shape[3];
    std::vector<float> wf = Data(n, 1);
    std::vector<float> bf = n.inputs.size() > 2 ? Data(n, 2) : std::vector<float>(out_c, 0.0f);
    int16_t x;
    int64_t pad_values_offset = -1;
    if (n.inputs[0] == normalized_) {
      // Fold (p/255 - mean_c)/std_c: input real p/255, weights / std_c, bias - sum w mean_c / std_c.
      if (normalize_.mean.size() != static_cast<size_t>(in_c) || normalize_.std.size() != static_cast<size_t>(in_c))
        throw std::runtime_error("lower: normalize mean/std do not match conv '" + n.output + "' input channels");
      for (int32_t o = 0; o < out_c; ++o)
        for (size_t k = 0; k < wf.size() / out_c; ++k) {
          const size_t c = k % static_cast<size_t>(in_c);
          float& v = wf[static_cast<size_t>(o) * (wf.size() / out_c) + k];
          bf[o] -= v * normalize_.mean[c] / normalize_.std[c];
          v /= normalize_.std[c];
        }
      std::vector<int8_t> pad(static_cast<size_t>(in_c));
      for (int32_t c = 0; c < in_c; ++c)
        pad[c] = static_cast<int8_t>(std::clamp(std::lround(255.0 * normalize_.mean[c]) - 128, -128L, 127L));
      pad_values_offset = p_.blob.AppendVector(pad);
      x = p_.frame_input;
      Read(x);
      normalize_folded_ = true;
    } else {
      x = In(n, 0, opt_.int16_backbone);
    }
    const QuantParams in_q = p_.tensors[x].q;
    const sqhoi::DType out_type = BackboneType();
    const auto fused = fused_.find(n.output);
    const QuantParams out_q = BackboneCalibrated(n.output);
    ChannelQuantized cq = QuantizeWeightsPerChannel(wf, out_c);
    if (p_.tensors[x].dtype == sqhoi::DType::kInt16) FitInt16InputBound(wf, bf, in_q.scale, cq);
    const std::string module = ModuleOf(w.name);
    sqhoi::ConvOp c;
    c.input = x;
    const std::vector<int32_t> bias = QuantizeBias(bf, in_q.scale, cq.scales);
    c.weights = Weights(w.name, ToShape(w.shape, w.name), cq.values, bias, x);
    RecordWeightFacts(c.weights, wf, cq);
    c.bias = Blob(n.inputs.size() > 2 ? n.inputs[2] : module + ".bias", sqhoi::DType::kInt32, MakeShape(out_c), bias.data(), out_c * 4);
    c.requant_offset = p_.blob.AppendVector(ChannelRequantizers(in_q.scale, cq.scales, out_q.scale));
    c.stride_h = c.stride_w = op.stride;
    c.pad_top = c.pad_left = op.pad;
    if (p_.tensors[x].dtype == sqhoi::DType::kInt16) CheckInt16InputBound(cq.values, bias, out_c, n.output);
    c.act = ActFor(op.act, out_q, out_type);
    c.pad_values_offset = pad_values_offset;
    const TensorInfo& out = g_.tensor(n.output);
    const int64_t macs = out.elements() * op.kernel_h * op.kernel_w * in_c;
    const auto pooled = pooled_.find(n.output);
    if (pooled != pooled_.end()) {
      const graph::MaxPool& pool = std::get<graph::MaxPool>(pooled->second.pool->op);
      c.pool_kernel_h = c.pool_kernel_w = pool.kernel;
      c.pool_stride_h = c.pool_stride_w = pool.stride;
      c.pool_pad_top = c.pool_pad_left = pool.pad;
      c.pool_stripe_rows = pooled->second.stripe_rows;
      const TensorInfo& pooled_out = g_.tensor(pooled->second.pool->output);
      // Max keeps the conv's scale, as Lower(graph::MaxPool) does.
      c.output = Output(pooled_out.name, out_q, false, macs, out_type);
    } else if (fused == fused_.end()) {
      c.output = Output(n.output, out_q, true, macs, out_type);
    } else {
      FuseResidual(*fused->second.add, fused->second.conv_input, out_q, c);
      c.output = Output(fused->second.add->output, BackboneCalibrated(fused->second.add->output), true, macs, out_type);
      // In place over the residual, never over the conv's own input.
      if (Root(c.residual) != Root(c.input)) in_place_.push_back({c.output, c.residual, kNoTensor, step_});
    }
    EmitOp(c, module);
  }

  // The Add's numerics exactly as Lower(graph::Add) computes them; ADD is
  // symmetric, so the conv result may be either of its inputs.
  void FuseResidual(const Node& add, size_t conv_input, const QuantParams& conv_q, sqhoi::ConvOp& c) {
    c.residual = In(add, 1 - conv_input, opt_.int16_backbone);
    const QuantParams res_q = p_.tensors[c.residual].q;
    if (p_.tensors[c.residual].shape.elements() != g_.tensor(add.output).elements())
      throw std::runtime_error("lower: add '" + add.output + "' inputs differ in size");
    if (p_.tensors[c.residual].dtype != BackboneType())
      throw std::runtime_error("lower: add '" + add.output + "' adds tensors of different types");
    const QuantParams out_q = BackboneCalibrated(add.output);
    const float s1 = conv_input == 0 ? conv_q.scale : res_q.scale;
    const float s2 = conv_input == 0 ? res_q.scale : conv_q.scale;
    const bool wide = BackboneType() == sqhoi::DType::kInt16;
    const AddRequantizers r = MakeAddRequantizers(s1, s2, out_q.scale, "add '" + add.output + "'",
                                                  wide ? kAddLeftShiftInt16 : kAddLeftShiftInt8);
    c.conv_zero_point = conv_q.zero_point;
    c.residual_left_shift = r.left_shift;
    c.conv_scale = conv_input == 0 ? r.input1 : r.input2;
    c.residual_scale = conv_input == 0 ? r.input2 : r.input1;
    c.sum_scale = r.output;
    c.act = ActFor(std::get<graph::Add>(add.op).act, out_q, BackboneType());
  }

  // The backbone's activation type (16x8 or int8) and its quantization.
  sqhoi::DType BackboneType() const { return opt_.int16_backbone ? sqhoi::DType::kInt16 : sqhoi::DType::kInt8; }
  QuantParams BackboneCalibrated(const std::string& name) {
    QuantParams q = Calibrated(name, BackboneType());
    if (opt_.int16_backbone) q.scale *= opt_.int16_backbone_headroom;
    return q;
  }

  // 16x8: codegen proves each output channel's int32 accumulator bound
  // (kernels/params.hpp) before emitting the layer.
  static void CheckInt16InputBound(const std::vector<int8_t>& w, const std::vector<int32_t>& bias, int32_t out_c,
                                   const std::string& layer) {
    const int64_t depth = static_cast<int64_t>(w.size()) / out_c;
    for (int32_t c = 0; c < out_c; ++c) {
      const int64_t bound = sqhoi::ref::Int16InputAccumulatorBound(w.data() + c * depth, depth, bias[c]);
      if (bound > sqhoi::ref::kAccumulatorMax)
        throw std::runtime_error("lower: '" + layer + "' output channel " + std::to_string(c) +
                                 ": 32768 * sum|w| + |bias| = " + std::to_string(bound) +
                                 " exceeds int32, so it cannot take an int16 input");
    }
  }

  void Lower(const Node& n, const graph::MaxPool& op) {
    if (fused_pools_.count(n.output)) return;  // computed by its conv
    sqhoi::MaxPoolOp m;
    m.input = In(n, 0, opt_.int16_backbone);
    m.kernel_h = m.kernel_w = op.kernel;
    m.stride_h = m.stride_w = op.stride;
    m.pad_top = m.pad_left = op.pad;
    m.output = Output(n.output, p_.tensors[m.input].q, false, 0, p_.tensors[m.input].dtype);  // max keeps the scale
    EmitOp(m, n.output);
  }

  void Lower(const Node& n, const graph::Mean&) {
    sqhoi::MeanRowsOp m;
    m.input = In(n, 0, opt_.int16_backbone);  // 16x8: int16 pixels -> int16 frame features
    const Shape& s = p_.tensors[m.input].shape;
    const int64_t cols = s.dims[s.rank - 1];
    const int64_t rows = s.elements() / cols;
    // A backbone mean (the frame features) has the backbone's type; others are int8.
    const bool backbone = in_frame_;
    const QuantParams out_q = backbone ? BackboneCalibrated(n.output) : Calibrated(n.output);
    // The kernel divides the sum by rows itself (plan v2).
    m.scale = MakeRequantizer(static_cast<double>(p_.tensors[m.input].q.scale) / out_q.scale, "mean '" + n.output + "'");
    m.output = Output(n.output, out_q, true, rows * cols, backbone ? BackboneType() : sqhoi::DType::kInt8);
    EmitOp(m, n.output);
  }

  void Lower(const Node& n, const graph::Linear& op) {
    const TensorInfo& w = g_.tensor(n.inputs.at(1));
    if (w.shape.size() != 2) throw std::runtime_error("lower: linear weight '" + w.name + "' must be [out, in]");
    const int32_t out_f = w.shape[0];
    sqhoi::LinearOp l;
    l.input = In(n, 0, true);  // int16: 16x8 (the int16 frame features)
    const bool int16_input = p_.tensors[l.input].dtype == sqhoi::DType::kInt16;
    const QuantParams in_q = p_.tensors[l.input].q;
    const sqhoi::DType out_type = opt_.int16_linears.count(n.output) ? sqhoi::DType::kInt16 : sqhoi::DType::kInt8;
    const QuantParams out_q = Calibrated(n.output, out_type);
    ChannelQuantized cq = QuantizeWeightsPerChannel(Data(n, 1), out_f);
    const std::vector<float> bf = n.inputs.size() > 2 ? Data(n, 2) : std::vector<float>(out_f, 0.0f);
    if (int16_input) FitInt16InputBound(Data(n, 1), bf, in_q.scale, cq);
    const std::string module = ModuleOf(w.name);
    const std::vector<int32_t> bias = QuantizeBias(bf, in_q.scale, cq.scales);
    l.weights = Weights(w.name, ToShape(w.shape, w.name), cq.values, bias, l.input);
    RecordWeightFacts(l.weights, Data(n, 1), cq);
    if (int16_input) CheckInt16InputBound(cq.values, bias, out_f, n.output);
    l.bias = Blob(n.inputs.size() > 2 ? n.inputs[2] : module + ".bias", sqhoi::DType::kInt32, MakeShape(out_f), bias.data(), out_f * 4);
    l.requant_offset = p_.blob.AppendVector(ChannelRequantizers(in_q.scale, cq.scales, out_q.scale));
    l.act = out_type == sqhoi::DType::kInt16
                ? ActRange{op.act == Activation::kRelu ? 0 : -32768, 32767}
                : ActFor(op.act, out_q);
    const int64_t rows = p_.tensors[l.input].shape.elements() / w.shape[1];
    l.output = Output(n.output, out_q, true, rows * w.shape[0] * w.shape[1], out_type);
    EmitOp(l, module);
  }

  void Lower(const Node& n, const graph::LayerNorm& op) {
    sqhoi::LayerNormOp ln;
    ln.input = In(n, 0, true);
    const std::vector<float>& gamma = Data(n, 1);
    const std::vector<float>& beta = Data(n, 2);
    const auto cols = static_cast<int32_t>(gamma.size());
    const QuantParams in_q = p_.tensors[ln.input].q;
    // A part of a split token stream whose only reader is the concat that joins
    // the parts takes the concat's params, so the concat is a copy.
    const auto r = readers_.find(n.output);
    const bool joined = r != readers_.end() && r->second.size() == 1 &&
                        std::holds_alternative<graph::Concat>(r->second[0]->op) &&
                        OutputType(*r->second[0]) == sqhoi::DType::kInt8;
    const QuantParams out_q = Calibrated(joined ? r->second[0]->output : n.output);
    std::vector<Requantizer> scale(static_cast<size_t>(cols));
    std::vector<int32_t> bias(static_cast<size_t>(cols));
    ref::LayerNormParams params;
    const Status s = ref::MakeLayerNormParams(gamma.data(), beta.data(), cols, op.eps, in_q.scale, out_q.scale,
                                              out_q.zero_point, scale.data(), bias.data(), &params);
    if (!s.ok()) throw std::runtime_error("lower: layer norm '" + n.output + "': " + s.message);
    // Split token streams run one module's LayerNorm twice: name the second by its output.
    const std::string module = blob_names_.insert(ModuleOf(n.inputs.at(1))).second ? ModuleOf(n.inputs.at(1)) : n.output;
    ln.gamma = Blob(module + ".channel_scale", sqhoi::DType::kInt32, MakeShape(cols, 2), scale.data(), cols * 8);
    ln.beta = Blob(module + ".channel_bias", sqhoi::DType::kInt32, MakeShape(cols), bias.data(), cols * 4);
    ln.channel_scale_offset = p_.tensors[ln.gamma].offset;
    ln.channel_bias_offset = p_.tensors[ln.beta].offset;
    ln.eps_term = params.eps_term;
    ln.output = Output(n.output, out_q, true, p_.tensors[ln.input].shape.elements());
    EmitOp(ln, module);
  }

  void Lower(const Node& n, const graph::Attention& op) {
    sqhoi::AttentionOp a;
    a.q = In(n, 0);
    a.k = In(n, 1);
    a.v = In(n, 2);
    a.heads = op.heads;
    const Shape& qs = p_.tensors[a.q].shape;
    const Shape& ks = p_.tensors[a.k].shape;
    const int32_t d = qs.dims[qs.rank - 1];
    if (op.heads <= 0 || d % op.heads != 0)
      throw std::runtime_error("lower: attention '" + n.output + "': d " + std::to_string(d) +
                               " is not divisible by heads " + std::to_string(op.heads));
    const int32_t lq = static_cast<int32_t>(qs.elements() / d), lk = static_cast<int32_t>(ks.elements() / d);
    a.mask.kind = op.mask == codegen::MaskKind::kKeyPadding ? sqhoi::MaskKind::kKeyPadding
                  : op.mask == codegen::MaskKind::kBlock    ? sqhoi::MaskKind::kBlock
                                                            : sqhoi::MaskKind::kNone;
    a.mask.offset = op.mask == codegen::MaskKind::kKeyPadding ? op.key_offset : 0;
    a.mask.window = op.mask == codegen::MaskKind::kBlock ? op.block : 1;
    // 1/sqrt(d_head) folded into the Q x K scale. Scores are int16 at a calibrated
    // symmetric scale and probabilities int16 at 1/32768: trained attention can be
    // near one-hot with scores in the thousands (the edge geo decoder reaches 1e4),
    // which int8 cannot span at the softmax's <16 logits per unit, and uint8
    // probabilities cost 1-12% relative error of P*V where int16 cost 1e-4..1e-3
    // (tests/kernels/test_softmax_accuracy.cpp).
    const double qk_scale = static_cast<double>(p_.tensors[a.q].q.scale) * p_.tensors[a.k].q.scale /
                            std::sqrt(static_cast<double>(d / op.heads));
    const auto it = obs_.find(ScoresTapName(n.output));
    if (it == obs_.end() || it->second.count() == 0)
      throw std::runtime_error("lower: no calibration observations for '" + ScoresTapName(n.output) + "'");
    const auto [lo, hi] = it->second.Range(opt_.observer);
    const double score_scale = std::max<double>(std::max(std::fabs(lo), std::fabs(hi)), 1e-6) / 32767.0;
    a.scores = sqhoi::DType::kInt16;
    a.score_scale = MakeRequantizer(qk_scale / score_scale, "attention '" + n.output + "' score");
    a.score_zero_point = 0;
    ref::SoftmaxParams sp;
    const Status s = ref::MakeSoftmaxParams(static_cast<float>(score_scale), 1.0f, &sp);
    if (!s.ok())
      throw std::runtime_error("lower: attention '" + n.output + "': " + s.message + " (calibrated scores in [" +
                               std::to_string(lo) + ", " + std::to_string(hi) + "])");
    a.softmax_logit_scale = sp.logit_scale;
    a.probs = sqhoi::DType::kInt16;  // probabilities at 1/32768
    const QuantParams out_q = Calibrated(n.output);
    a.output_scale = MakeRequantizer(static_cast<double>(p_.tensors[a.v].q.scale) / (32768.0 * out_q.scale),
                                     "attention '" + n.output + "' output");
    a.scratch = NewTensor(n.output + ".scratch", Region::kArena, sqhoi::DType::kUInt8,
                          MakeShape(static_cast<int32_t>(AttentionScratchBytes(lq, lk, a.scores, a.probs))), {});
    first_[a.scratch] = last_[a.scratch] = step_;
    a.output = Output(n.output, out_q, true, int64_t{2} * lq * lk * d);
    EmitOp(a, n.output);
  }

  // A weight or constant read as an activation (PE tables, learned tokens and
  // queries): int8 per tensor over its own min/max, in the blob. Shared by readers.
  int16_t ConstantTensor(const TensorInfo& t) {
    float lo = 0.0f, hi = 0.0f;
    for (float v : t.data) lo = std::min(lo, v), hi = std::max(hi, v);
    const QuantParams q = ChooseInt8Params(lo, hi);
    std::vector<int8_t> values(t.data.size());
    for (size_t k = 0; k < values.size(); ++k) values[k] = QuantizeValue(t.data[k], q);
    const int16_t b = Blob(t.name, sqhoi::DType::kInt8, ToShape(t.shape, t.name), values.data(),
                           static_cast<int64_t>(values.size()), q);
    p_.facts[b].observed_min = p_.facts[b].range_lo = lo;
    p_.facts[b].observed_max = p_.facts[b].range_hi = hi;
    index_[t.name] = b;
    return b;
  }

  void Lower(const Node& n, const graph::Add& op) {
    if (fused_adds_.count(n.output)) return;  // computed by its conv
    sqhoi::AddOp a;
    const sqhoi::DType out_type = OutputType(n);
    const bool wide = out_type == sqhoi::DType::kInt16;
    a.input1 = In(n, 0, wide);
    a.input2 = In(n, 1, wide);
    if (p_.tensors[a.input1].shape.elements() != p_.tensors[a.input2].shape.elements())
      throw std::runtime_error("lower: add '" + n.output + "' inputs differ in size");
    // ADD is symmetric; the plan lists an int16 operand first (int16 + int8).
    if (p_.tensors[a.input2].dtype == sqhoi::DType::kInt16) std::swap(a.input1, a.input2);
    const QuantParams out_q = Calibrated(n.output, out_type);
    const AddRequantizers r =
        MakeAddRequantizers(p_.tensors[a.input1].q.scale, p_.tensors[a.input2].q.scale, out_q.scale,
                            "add '" + n.output + "'", wide ? kAddLeftShiftInt16 : kAddLeftShiftInt8);
    a.left_shift = r.left_shift;
    a.input1_scale = r.input1;
    a.input2_scale = r.input2;
    a.output_scale = r.output;
    a.act = wide ? ActRange{-32768, 32767} : ActFor(op.act, out_q);
    if (wide && op.act != Activation::kNone)
      throw std::runtime_error("lower: int16 stream add '" + n.output + "' has a fused activation");
    a.output = Output(n.output, out_q, true, 0, out_type);
    in_place_.push_back({a.output, a.input1, a.input2, step_});
    EmitOp(a, n.output);
  }

  void Lower(const Node& n, const graph::Concat&) {
    if (n.inputs.empty() || n.inputs.size() > static_cast<size_t>(sqhoi::kConcatMaxInputs))
      throw std::runtime_error("lower: concat '" + n.output + "' has " + std::to_string(n.inputs.size()) +
                               " inputs; expected 1..4");
    sqhoi::ConcatOp c;
    const sqhoi::DType out_type = OutputType(n);
    const QuantParams out_q = Calibrated(n.output, out_type);
    for (size_t i = 0; i < n.inputs.size(); ++i) {
      c.inputs[i] = In(n, i, out_type == sqhoi::DType::kInt16);
      c.input_scales[i] = MakeRequantizer(static_cast<double>(p_.tensors[c.inputs[i]].q.scale) / out_q.scale,
                                          "concat '" + n.output + "' input " + std::to_string(i));
    }
    c.output = Output(n.output, out_q, true, 0, out_type);
    EmitOp(c, n.output);
  }

  void Lower(const Node& n, const graph::SliceRows& op) {
    const int16_t x = In(n, 0, true);
    const Shape& s = p_.tensors[x].shape;
    const int64_t cols = s.rank == 1 ? 1 : s.elements() / s.dims[0];
    View(n.output, x, int64_t{op.begin} * cols * DTypeBytes(p_.tensors[x].dtype));
  }

  void Lower(const Node& n, const graph::Reshape&) { View(n.output, In(n, 0, true), 0); }

  void Lower(const Node& n, const graph::SuperquadricDecode&) {
    sqhoi::LutOp l;
    l.input = In(n, 0, true);
    p_.theta_raw = l.input;
    if (p_.tensors[l.input].shape.elements() != kThetaSize)
      throw std::runtime_error("lower: superquadric decode input must have 11 values");
    // An int16 theta_raw (--int16-linears theta_raw) keeps its bits for the runtime's
    // float decode; the table sees it at 1/256 of its resolution (LutIndexOfInt16).
    QuantParams in_q = p_.tensors[l.input].q;
    if (p_.tensors[l.input].dtype == sqhoi::DType::kInt16) in_q.scale *= 256.0f;
    const QuantParams out_q = Calibrated(n.output);
    std::vector<int8_t> table(static_cast<size_t>(kThetaSize) * 256);
    for (int q = -128; q < 128; ++q) {
      float raw[kThetaSize], theta[kThetaSize];
      std::fill(raw, raw + kThetaSize, in_q.scale * static_cast<float>(q - in_q.zero_point));
      fref::DecodeSuperquadric(raw, theta);
      for (int c = 0; c < kThetaSize; ++c) table[static_cast<size_t>(c) * 256 + (q + 128)] = QuantizeValue(theta[c], out_q);
    }
    l.channels = kThetaSize;
    l.table_offset = p_.blob.AppendVector(table);
    l.output = Output(n.output, out_q, true);
    EmitOp(l, n.output);
  }

  // ---- memory ----
  // Each op's kernel scratch (runtime OpScratchBytes): a "<op>.scratch" uint8
  // arena tensor live only at its step, so the memory plan shares scratch
  // space between ops like any tensors. Sized for every variant the target
  // runs (TargetInfo::runs: all of them for a portable package).
  void PlanScratch() {
    const KernelVariantSet runs = FindTarget(opt_.target)->runs;
    std::vector<int64_t> need;  // per step, frame ops first (EmitOp's order)
    {
      const sqhoi::Plan view = p_.View();
      for (const std::vector<sqhoi::Op>* ops : {&p_.frame_ops, &p_.clip_ops})
        for (const sqhoi::Op& op : *ops) {
          int64_t bytes = 0;
          for (int32_t v = 0; v < kernels::kKernelVariantCount; ++v) {
            const auto variant = static_cast<kernels::KernelVariant>(v);
            if ((runs & VariantBit(variant)) != 0)
              bytes = std::max(bytes, OpScratchBytes(view, op, variant, opt_.threads));
          }
          need.push_back(bytes);
        }
    }
    int32_t step = 0;
    for (std::vector<sqhoi::Op>* ops : {&p_.frame_ops, &p_.clip_ops})
      for (sqhoi::Op& op : *ops) {
        const int64_t bytes = need[static_cast<size_t>(step)];
        if (bytes > 0) {
          if (bytes > INT32_MAX) throw std::runtime_error("lower: op scratch above 2 GiB");
          const std::string name = p_.names.data().c_str() + op.name;  // NUL-terminated at its offset
          op.scratch = NewTensor(name + ".scratch", Region::kArena, sqhoi::DType::kUInt8,
                                 MakeShape(static_cast<int32_t>(bytes)), {});
          first_[op.scratch] = last_[op.scratch] = step;
        }
        ++step;
      }
  }

  void PlanArena() {
    const int32_t last_step = std::max(step_ - 1, 0);
    // Residual adds write over an input that dies at that step.
    std::vector<int32_t> reused(p_.tensors.size(), 0);
    std::vector<int32_t> reuse_of(p_.tensors.size(), -1);
    for (const InPlaceCandidate& c : in_place_) {
      for (int16_t in : {c.input1, c.input2}) {
        if (in == kNoTensor) continue;
        const int16_t other = in == c.input1 ? c.input2 : c.input1;
        if (p_.tensors[in].region != Region::kArena || p_.facts[in].view_of >= 0 || has_views_(in)) continue;
        if ((other != kNoTensor && Root(other) == in) || last_[in] != c.step || first_[in] >= c.step || reused[in]) continue;
        if (p_.tensors[in].bytes < p_.tensors[c.output].bytes) continue;
        reuse_of[c.output] = in;
        reused[in] = 1;
        break;
      }
    }
    std::vector<int32_t> lifetime_of(p_.tensors.size(), -1);
    for (size_t t = 0; t < p_.tensors.size(); ++t) {
      if (p_.tensors[t].region != Region::kArena || p_.facts[t].view_of >= 0) continue;
      PlanTensor pt;
      pt.name = p_.facts[t].name;
      pt.bytes = p_.tensors[t].bytes;
      pt.first = std::max(first_[t], 0);
      pt.last = std::max(last_[t], pt.first);
      pt.reuse_of = reuse_of[t] >= 0 ? lifetime_of[reuse_of[t]] : -1;
      lifetime_of[t] = static_cast<int32_t>(p_.lifetimes.size());
      p_.lifetimes.push_back(pt);
      p_.lifetime_tensor.push_back(static_cast<int16_t>(t));
    }
    p_.ring_slot_bytes = AlignUp(p_.tensors[p_.frame_output].bytes, kPlanAlignment);
    p_.lifetimes.push_back({"ring", p_.ring_slot_bytes * opt_.config.frames, 0, last_step, -1});
    p_.lifetime_tensor.push_back(kNoTensor);
    if (const auto err = ValidateTensors(p_.lifetimes)) throw std::runtime_error("lower: " + *err);
    p_.memory = PlanMemory(p_.lifetimes);
    if (const auto err = VerifyPlan(p_.lifetimes, p_.memory)) throw std::runtime_error("lower: " + *err);
    for (size_t i = 0; i < p_.lifetimes.size(); ++i) {
      if (p_.lifetime_tensor[i] == kNoTensor)
        p_.ring_offset = p_.memory.offsets[i];
      else
        p_.tensors[p_.lifetime_tensor[i]].offset = p_.memory.offsets[i];
    }
    for (size_t t = 0; t < p_.tensors.size(); ++t)
      if (p_.facts[t].view_of >= 0) p_.tensors[t].offset = p_.tensors[p_.facts[t].view_of].offset + view_offset_[t];
    p_.arena_bytes = p_.memory.arena_bytes;
  }

  bool has_views_(int16_t t) const {
    for (const TensorFacts& f : p_.facts)
      if (f.view_of == t) return true;
    return false;
  }


  const Graph& g_;
  const Observations& obs_;
  const LowerOptions& opt_;
  Package p_;
  std::map<std::string, int16_t> index_;
  std::vector<int32_t> first_, last_;
  std::vector<int64_t> view_offset_;
  std::vector<InPlaceCandidate> in_place_;
  std::map<std::string, FusedAdd> fused_;  // conv output -> the Add it computes
  std::set<std::string> fused_adds_;
  struct FusedPool {
    const Node* pool = nullptr;
    int32_t stripe_rows = 1;
  };
  std::map<std::string, FusedPool> pooled_;  // conv output -> the MaxPool fused into it
  std::set<std::string> fused_pools_;
  std::set<std::string> int16_outputs_;  // int16 residual-stream tensors
  std::map<std::string, std::vector<const Node*>> readers_;  // temporal tensor -> its reader nodes
  std::set<std::string> blob_names_;      // LayerNorm modules already in the blob
  int32_t step_ = 0;
  bool in_frame_ = true;
  std::string normalized_;
  graph::Normalize normalize_;
  bool normalize_folded_ = false;
};

}  // namespace

Package Lower(const Graph& graph, const Observations& observations, const LowerOptions& options) {
  return Lowerer(graph, observations, options).Run();
}

}  // namespace sqhoi::codegen
