#include "codegen/float_reference/graph_builder.hpp"

#include <algorithm>
#include <stdexcept>

#include "codegen/io/checkpoint.hpp"
#include "kernels/float/float_kernels.hpp"

namespace sqhoi::codegen {
namespace {

class Builder {
 public:
  Builder(const Config& c, const Safetensors& st, const GraphOptions& o, Graph& g) : c_(c), st_(st), o_(o), g_(g) {}

  void Backbone() {
    Subgraph& sg = g_.backbone;
    const int32_t s = c_.image_size;
    Tensor("frame", {s, s, 3}, TensorKind::kInput, DType::kU8);
    sg.inputs = {"frame"};
    Node(sg, "backbone.input", {s, s, 3}, {"frame"},
         graph::Normalize{{c_.mean.begin(), c_.mean.end()}, {c_.std.begin(), c_.std.end()}});
    Dims x{"backbone.input", s, s, 3};
    x = Conv(sg, "backbone.conv1", x, "backbone.conv1.weight", "backbone.bn1", c_.backbone_widths[0], 7, 2, 3,
             Activation::kRelu);
    const int32_t ph = (x.h + 2 - 3) / 2 + 1, pw = (x.w + 2 - 3) / 2 + 1;
    Node(sg, "backbone.maxpool", {ph, pw, x.c}, {x.name}, graph::MaxPool{3, 2, 1});
    x = {"backbone.maxpool", ph, pw, x.c};
    for (const BasicBlockSpec& b : BackboneBlocks(c_)) {
      const Dims in = x;
      Dims y = Conv(sg, b.prefix + ".conv1", in, b.prefix + ".conv1.weight", b.prefix + ".bn1", b.out_c, 3,
                    b.stride, 1, Activation::kRelu);
      y = Conv(sg, b.prefix + ".conv2", y, b.prefix + ".conv2.weight", b.prefix + ".bn2", b.out_c, 3, 1, 1,
               Activation::kNone);
      Dims residual = in;
      if (b.downsample)
        residual = Conv(sg, b.prefix + ".downsample", in, b.prefix + ".downsample.0.weight",
                        b.prefix + ".downsample.1", b.out_c, 1, b.stride, 0, Activation::kNone);
      Node(sg, b.prefix, {y.h, y.w, y.c}, {y.name, residual.name}, graph::Add{Activation::kRelu});
      x = {b.prefix, y.h, y.w, y.c};
    }
    Node(sg, "backbone.features", {x.c}, {x.name}, graph::Mean{});
    std::string feature = "backbone.features";
    if (c_.has_feat_proj()) feature = Linear(sg, "feat_proj", feature, "feat_proj", {c_.d_model});
    sg.outputs = {feature};
  }

  void Temporal() {
    Subgraph& sg = g_.temporal;
    const int32_t T = c_.frames, t = c_.window, N = c_.segments(), d = c_.d_model;
    Tensor("clip.features", {T, d}, TensorKind::kInput, DType::kF32);
    sg.inputs = {"clip.features"};

    // 1. Appearance encoder over [T_img; x_1..x_T], padding frames masked as keys.
    Weight("app_encoder.token", {1, d});
    Encoder(sg, "app_encoder", "app_encoder.token", "clip.features", T, "t_img", "x_app",
            graph::Attention{c_.heads, MaskKind::kKeyPadding, 1, 1});
    std::string x;

    // 2. Geometric decoder: N learned queries, memory = clip features, block mask.
    Weight("geo_decoder.query", {N, d});
    Node(sg, "geo_decoder.memory_pe", {T, d}, {"clip.features", Pe(1, T)}, graph::Add{});
    x = "geo_decoder.query";
    for (int32_t i = 0; i < c_.layers; ++i)
      x = DecoderLayer(sg, "geo_decoder.layers." + std::to_string(i), x, N, Pe(0, N), "clip.features",
                       "geo_decoder.memory_pe", T, graph::Attention{c_.heads, MaskKind::kBlock, 0, t});
    LayerNorm(sg, "t_geo", x, "geo_decoder.norm", N);

    // 3. Superquadric head.
    Node(sg, "sq_head.input", {N * d}, {"t_geo"}, graph::Reshape{});
    Linear(sg, "theta_raw", "sq_head.input", "sq_head", {11});
    Node(sg, "theta", {11}, {"theta_raw"}, graph::SuperquadricDecode{});

    // 4. Hand-pose encoder over [T_verb; T*_geo] and the hand MLP per segment.
    Weight("hand_encoder.token", {1, d});
    Encoder(sg, "hand_encoder", "hand_encoder.token", "t_geo", N, "t_verb", "x_geo",
            graph::Attention{c_.heads, MaskKind::kNone, 0, 1});
    x = Linear(sg, "hand_mlp.fc1", "x_geo", "hand_mlp.fc1", {N, d}, Activation::kRelu);
    x = Linear(sg, "hand_mlp.fc2", x, "hand_mlp.fc2", {N, d}, Activation::kRelu);
    x = Linear(sg, "hand_mlp.fc3", x, "hand_mlp.fc3", {N, t * 2 * 61});
    Node(sg, "hand_params", {T, 2, 61}, {x}, graph::Reshape{});

    // 5. Noun and verb heads.
    Node(sg, "noun_head.input", {11 + d}, {"theta", "t_img"}, graph::Concat{});
    Linear(sg, "noun_logits", "noun_head.input", "noun_head", {static_cast<int32_t>(c_.nouns.size())});
    Node(sg, "verb_head.input", {2 * d}, {"t_verb", "t_img"}, graph::Concat{});
    Linear(sg, "verb_logits", "verb_head.input", "verb_head", {static_cast<int32_t>(c_.verbs.size())});

    // 6. Interaction decoder: queries x_geo, memory x_app with padding mask; mean; action MLP.
    Node(sg, "inter_decoder.memory_pe", {T, d}, {"x_app", Pe(1, T)}, graph::Add{});
    x = "x_geo";
    for (int32_t i = 0; i < c_.layers; ++i)
      x = DecoderLayer(sg, "inter_decoder.layers." + std::to_string(i), x, N, Pe(0, N), "x_app",
                       "inter_decoder.memory_pe", T, graph::Attention{c_.heads, MaskKind::kKeyPadding, 0, 1});
    LayerNorm(sg, "inter_decoder.out", x, "inter_decoder.norm", N);
    Node(sg, "inter_decoder.mean", {d}, {"inter_decoder.out"}, graph::Mean{});
    x = Linear(sg, "action_mlp.fc1", "inter_decoder.mean", "action_mlp.fc1", {d}, Activation::kRelu);
    x = Linear(sg, "action_mlp.fc2", x, "action_mlp.fc2", {d}, Activation::kRelu);
    Linear(sg, "action_logits", x, "action_mlp.fc3", {static_cast<int32_t>(c_.actions.size())});

    sg.outputs = {"action_logits", "verb_logits", "noun_logits", "theta", "hand_params"};
  }

 private:
  struct Dims {
    std::string name;
    int32_t h, w, c;
  };

  TensorInfo& Tensor(const std::string& name, std::vector<int32_t> shape, TensorKind kind, DType dtype) {
    if (g_.tensors.count(name)) throw std::logic_error("graph builder: tensor '" + name + "' defined twice");
    TensorInfo& t = g_.tensors[name];
    t.name = name;
    t.shape = std::move(shape);
    t.kind = kind;
    t.dtype = dtype;
    return t;
  }

  // Checkpoint tensor copied as a graph weight (shape as in the checkpoint).
  const std::string& Weight(const std::string& name, std::vector<int32_t> shape) {
    if (!g_.tensors.count(name)) Tensor(name, std::move(shape), TensorKind::kWeight, DType::kF32).data = st_.f32(name);
    return name;
  }

  void Node(Subgraph& sg, const std::string& out, std::vector<int32_t> shape, std::vector<std::string> inputs,
            OpParams op) {
    Tensor(out, std::move(shape), TensorKind::kActivation, DType::kF32);
    sg.nodes.push_back({out, std::move(inputs), std::move(op)});
  }

  // Sine PE rows first..first+count-1 as a shared constant.
  std::string Pe(int32_t first, int32_t count) {
    const std::string name = "pe." + std::to_string(first) + "." + std::to_string(count);
    if (!g_.tensors.count(name)) {
      TensorInfo& t = Tensor(name, {count, c_.d_model}, TensorKind::kConstant, DType::kF32);
      t.data.resize(static_cast<size_t>(count) * c_.d_model);
      fref::SinePositionalEncoding(first, count, c_.d_model, t.data.data());
    }
    return name;
  }

  // Conv (OIHW in the checkpoint) with its BatchNorm folded in; weight OHWI.
  Dims Conv(Subgraph& sg, const std::string& out, const Dims& in, const std::string& weight, const std::string& bn,
            int32_t out_c, int32_t k, int32_t stride, int32_t pad, Activation act) {
    const std::vector<float>& oihw = st_.f32(weight);
    const int32_t ic = in.c;
    TensorInfo& w = Tensor(out + ".folded_weight", {out_c, k, k, ic}, TensorKind::kWeight, DType::kF32);
    w.data.resize(oihw.size());
    for (int32_t o = 0; o < out_c; ++o)
      for (int32_t i = 0; i < ic; ++i)
        for (int32_t y = 0; y < k; ++y)
          for (int32_t x = 0; x < k; ++x)
            w.data[((static_cast<size_t>(o) * k + y) * k + x) * ic + i] =
                oihw[((static_cast<size_t>(o) * ic + i) * k + y) * k + x];
    TensorInfo& b = Tensor(out + ".folded_bias", {out_c}, TensorKind::kWeight, DType::kF32);
    b.data.resize(static_cast<size_t>(out_c));
    fref::FoldBatchNorm(w.data.data(), b.data.data(), out_c, k * k * ic, st_.f32(bn + ".weight").data(),
                        st_.f32(bn + ".bias").data(), st_.f32(bn + ".running_mean").data(),
                        st_.f32(bn + ".running_var").data(), c_.batch_norm_eps);
    const int32_t oh = (in.h + 2 * pad - k) / stride + 1, ow = (in.w + 2 * pad - k) / stride + 1;
    Node(sg, out, {oh, ow, out_c}, {in.name, out + ".folded_weight", out + ".folded_bias"},
         graph::Conv2d{k, k, stride, pad, act});
    return {out, oh, ow, out_c};
  }

  std::string Linear(Subgraph& sg, const std::string& out, const std::string& in, const std::string& module,
                     std::vector<int32_t> out_shape, Activation act = Activation::kNone) {
    const auto& ws = st_.at(module + ".weight").shape;
    Weight(module + ".weight", {static_cast<int32_t>(ws[0]), static_cast<int32_t>(ws[1])});
    Weight(module + ".bias", {static_cast<int32_t>(ws[0])});
    Node(sg, out, std::move(out_shape), {in, module + ".weight", module + ".bias"}, graph::Linear{act});
    return out;
  }

  std::string LayerNorm(Subgraph& sg, const std::string& out, const std::string& in, const std::string& module,
                        int32_t rows) {
    Weight(module + ".weight", {c_.d_model});
    Weight(module + ".bias", {c_.d_model});
    Node(sg, out, {rows, c_.d_model}, {in, module + ".weight", module + ".bias"},
         graph::LayerNorm{c_.layer_norm_eps});
    return out;
  }

  // q/k/v projections, attention core and out_proj; returns the out_proj tensor.
  std::string Attention(Subgraph& sg, const std::string& p, const std::string& q_in, int32_t lq,
                        const std::string& k_in, const std::string& v_in, int32_t lk, const graph::Attention& op) {
    const int32_t d = c_.d_model;
    const std::string q = Linear(sg, p + ".q_proj", q_in, p + ".q_proj", {lq, d});
    const std::string k = Linear(sg, p + ".k_proj", k_in, p + ".k_proj", {lk, d});
    const std::string v = Linear(sg, p + ".v_proj", v_in, p + ".v_proj", {lk, d});
    Node(sg, p + ".attention", {lq, d}, {q, k, v}, op);
    return Linear(sg, p + ".out_proj", p + ".attention", p + ".out_proj", {lq, d});
  }

  std::string Ffn(Subgraph& sg, const std::string& p, const std::string& in, int32_t rows) {
    const std::string h = Linear(sg, p + ".ffn.fc1", in, p + ".ffn.fc1", {rows, c_.ffn}, Activation::kRelu);
    return Linear(sg, p + ".ffn.fc2", h, p + ".ffn.fc2", {rows, c_.d_model});
  }

  // Encoder over [token; rows] -> token output `token_out` [d] and `rows_out` [rows, d].
  void Encoder(Subgraph& sg, const std::string& m, const std::string& token, const std::string& rows_in, int32_t rows,
               const std::string& token_out, const std::string& rows_out, const graph::Attention& op) {
    const int32_t d = c_.d_model;
    const std::string pe = Pe(0, rows + 1);
    if (!o_.split_token_rows) {
      Node(sg, m + ".input", {rows + 1, d}, {token, rows_in}, graph::Concat{});
      std::string x = m + ".input";
      for (int32_t i = 0; i < c_.layers; ++i) x = EncoderLayer(sg, m + ".layers." + std::to_string(i), x, rows + 1, pe, op);
      LayerNorm(sg, m + ".out", x, m + ".norm", rows + 1);
      Node(sg, token_out, {d}, {m + ".out"}, graph::SliceRows{0, 1});
      Node(sg, rows_out, {rows, d}, {m + ".out"}, graph::SliceRows{1, rows});
      return;
    }
    Stream x{token, rows_in};
    for (int32_t i = 0; i < c_.layers; ++i) x = SplitEncoderLayer(sg, m + ".layers." + std::to_string(i), x, rows, pe, op);
    LayerNorm(sg, m + ".out.token", x.token, m + ".norm", 1);
    LayerNorm(sg, rows_out, x.rows, m + ".norm", rows);
    Node(sg, token_out, {d}, {m + ".out.token"}, graph::Reshape{});
  }

  struct Stream {
    std::string token, rows;  // [1, d] and [rows, d]
  };

  // LN of both parts (same module weights), concatenated back into `out` [rows + 1, d].
  std::string SplitNorm(Subgraph& sg, const std::string& out, const Stream& x, int32_t rows) {
    LayerNorm(sg, out + ".token", x.token, out, 1);
    LayerNorm(sg, out + ".rows", x.rows, out, rows);
    Node(sg, out, {rows + 1, c_.d_model}, {out + ".token", out + ".rows"}, graph::Concat{});
    return out;
  }

  // x + y per part; y [rows + 1, d] is sliced into its token row and the rest.
  Stream SplitAdd(Subgraph& sg, const std::string& out, const Stream& x, const std::string& y, int32_t rows) {
    const int32_t d = c_.d_model;
    Node(sg, y + ".token", {1, d}, {y}, graph::SliceRows{0, 1});
    Node(sg, y + ".rows", {rows, d}, {y}, graph::SliceRows{1, rows});
    Node(sg, out + ".token", {1, d}, {x.token, y + ".token"}, graph::Add{});
    Node(sg, out + ".rows", {rows, d}, {x.rows, y + ".rows"}, graph::Add{});
    return {out + ".token", out + ".rows"};
  }

  // EncoderLayer on a split stream: the same float math, per-part LN and adds.
  Stream SplitEncoderLayer(Subgraph& sg, const std::string& p, const Stream& x, int32_t rows, const std::string& pe,
                           const graph::Attention& op) {
    const int32_t d = c_.d_model;
    const std::string n1 = SplitNorm(sg, p + ".norm1", x, rows);
    Node(sg, p + ".norm1_pe", {rows + 1, d}, {n1, pe}, graph::Add{});
    const std::string a = Attention(sg, p + ".self_attn", p + ".norm1_pe", rows + 1, p + ".norm1_pe", n1, rows + 1, op);
    const Stream r1 = SplitAdd(sg, p + ".residual1", x, a, rows);
    const std::string f = Ffn(sg, p, SplitNorm(sg, p + ".norm2", r1, rows), rows + 1);
    return SplitAdd(sg, p + ".out", r1, f, rows);
  }

  // x += MHA(LN(x)+PE, LN(x)+PE, LN(x)); x += FFN(LN(x)).
  std::string EncoderLayer(Subgraph& sg, const std::string& p, const std::string& x, int32_t rows,
                           const std::string& pe, const graph::Attention& op) {
    const int32_t d = c_.d_model;
    LayerNorm(sg, p + ".norm1", x, p + ".norm1", rows);
    Node(sg, p + ".norm1_pe", {rows, d}, {p + ".norm1", pe}, graph::Add{});
    const std::string a = Attention(sg, p + ".self_attn", p + ".norm1_pe", rows, p + ".norm1_pe", p + ".norm1",
                                    rows, op);
    Node(sg, p + ".residual1", {rows, d}, {x, a}, graph::Add{});
    LayerNorm(sg, p + ".norm2", p + ".residual1", p + ".norm2", rows);
    const std::string f = Ffn(sg, p, p + ".norm2", rows);
    Node(sg, p + ".out", {rows, d}, {p + ".residual1", f}, graph::Add{});
    return p + ".out";
  }

  // q += MHA(LN(q)+PEq) self; q += MHA(LN(q)+PEq, mem+PEm, mem); q += FFN(LN(q)).
  std::string DecoderLayer(Subgraph& sg, const std::string& p, const std::string& q, int32_t rows,
                           const std::string& pe_q, const std::string& memory, const std::string& memory_pe,
                           int32_t mem_rows, const graph::Attention& cross) {
    const int32_t d = c_.d_model;
    LayerNorm(sg, p + ".norm1", q, p + ".norm1", rows);
    Node(sg, p + ".norm1_pe", {rows, d}, {p + ".norm1", pe_q}, graph::Add{});
    const std::string a = Attention(sg, p + ".self_attn", p + ".norm1_pe", rows, p + ".norm1_pe", p + ".norm1",
                                    rows, graph::Attention{c_.heads, MaskKind::kNone, 0, 1});
    Node(sg, p + ".residual1", {rows, d}, {q, a}, graph::Add{});
    LayerNorm(sg, p + ".norm2", p + ".residual1", p + ".norm2", rows);
    Node(sg, p + ".norm2_pe", {rows, d}, {p + ".norm2", pe_q}, graph::Add{});
    const std::string ca = Attention(sg, p + ".cross_attn", p + ".norm2_pe", rows, memory_pe, memory, mem_rows, cross);
    Node(sg, p + ".residual2", {rows, d}, {p + ".residual1", ca}, graph::Add{});
    LayerNorm(sg, p + ".norm3", p + ".residual2", p + ".norm3", rows);
    const std::string f = Ffn(sg, p, p + ".norm3", rows);
    Node(sg, p + ".out", {rows, d}, {p + ".residual2", f}, graph::Add{});
    return p + ".out";
  }

  const Config& c_;
  const Safetensors& st_;
  const GraphOptions& o_;
  Graph& g_;
};

}  // namespace

Graph BuildGraph(const Config& config, const Safetensors& checkpoint, const GraphOptions& options) {
  ValidateCheckpoint(checkpoint, config);
  Graph g;
  g.frames = config.frames;
  g.window = config.window;
  g.d_model = config.d_model;
  Builder b(config, checkpoint, options, g);
  b.Backbone();
  b.Temporal();
  return g;
}

GraphOptions GraphOptionsOfTensors(const std::vector<std::string>& tensor_names) {
  GraphOptions o;
  o.split_token_rows =
      std::find(tensor_names.begin(), tensor_names.end(), "app_encoder.out.token") != tensor_names.end();
  return o;
}

}  // namespace sqhoi::codegen
