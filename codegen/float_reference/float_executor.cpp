#include "codegen/float_reference/float_executor.hpp"

#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "kernels/float/float_kernels.hpp"
#include "runtime/geometry/hand_model.hpp"

namespace sqhoi::codegen {
namespace {

[[noreturn]] void Fail(const std::string& node, const std::string& problem) {
  throw std::invalid_argument("float executor: node '" + node + "': " + problem);
}

class NodeRunner {
 public:
  NodeRunner(const Graph& g, TensorMap& values, int32_t valid) : g_(g), values_(values), valid_(valid) {}

  void Run(const Node& n) {
    const TensorInfo& out_info = g_.tensor(n.output);
    std::vector<float> out(static_cast<size_t>(out_info.elements()));
    std::visit([&](const auto& op) { Exec(n, op, out); }, n.op);
    values_[n.output] = std::move(out);
  }

 private:
  const std::vector<float>& Data(const Node& n, size_t i) const {
    if (i >= n.inputs.size()) Fail(n.output, "missing input " + std::to_string(i));
    const std::string& name = n.inputs[i];
    auto it = values_.find(name);
    if (it != values_.end()) return it->second;
    const TensorInfo& t = g_.tensor(name);
    if (t.kind != TensorKind::kWeight && t.kind != TensorKind::kConstant)
      Fail(n.output, "input '" + name + "' has not been computed");
    return t.data;
  }
  const TensorInfo& Info(const Node& n, size_t i) const { return g_.tensor(n.inputs[i]); }

  void Exec(const Node& n, const graph::Normalize& op, std::vector<float>& out) {
    const std::vector<float>& x = Data(n, 0);  // the u8 frame, held as exact floats
    const int32_t ch = static_cast<int32_t>(op.mean.size());
    const int64_t pixels = static_cast<int64_t>(x.size()) / ch;
    std::vector<uint8_t> bytes(x.begin(), x.end());
    fref::NormalizeImage(bytes.data(), pixels, ch, op.mean.data(), op.std.data(), out.data());
  }
  void Exec(const Node& n, const graph::Conv2d& op, std::vector<float>& out) {
    const TensorInfo& in = Info(n, 0);
    const TensorInfo& w = Info(n, 1);
    fref::ConvShape s{in.shape[0], in.shape[1], in.shape[2], w.shape[0], op.kernel_h, op.kernel_w, op.stride, op.pad};
    fref::Conv2dNhwc(Data(n, 0).data(), s, Data(n, 1).data(), Data(n, 2).data(), op.act == Activation::kRelu,
                     out.data());
  }
  void Exec(const Node& n, const graph::MaxPool& op, std::vector<float>& out) {
    const TensorInfo& in = Info(n, 0);
    fref::MaxPool2dNhwc(Data(n, 0).data(), in.shape[0], in.shape[1], in.shape[2], op.kernel, op.stride, op.pad,
                        out.data());
  }
  void Exec(const Node& n, const graph::Mean&, std::vector<float>& out) {
    const int32_t cols = static_cast<int32_t>(out.size());
    fref::MeanRows(Data(n, 0).data(), static_cast<int64_t>(Data(n, 0).size()) / cols, cols, out.data());
  }
  void Exec(const Node& n, const graph::Linear& op, std::vector<float>& out) {
    const TensorInfo& w = Info(n, 1);
    const int32_t out_dim = w.shape[0], in_dim = w.shape[1];
    const auto& x = Data(n, 0);
    if (x.size() % in_dim != 0) Fail(n.output, "input size not a multiple of the weight's in-dimension");
    const int32_t rows = static_cast<int32_t>(x.size() / in_dim);
    if (out.size() != static_cast<size_t>(rows) * out_dim) Fail(n.output, "output size mismatch");
    fref::Linear(x.data(), rows, in_dim, Data(n, 1).data(), Data(n, 2).data(), out_dim, op.act == Activation::kRelu,
                 out.data());
  }
  void Exec(const Node& n, const graph::LayerNorm& op, std::vector<float>& out) {
    const int32_t d = Info(n, 1).shape[0];
    fref::LayerNorm(Data(n, 0).data(), static_cast<int32_t>(Data(n, 0).size() / d), d, Data(n, 1).data(),
                    Data(n, 2).data(), op.eps, out.data());
  }
  void Exec(const Node& n, const graph::Attention& op, std::vector<float>& out) {
    const TensorInfo& q = Info(n, 0);
    const TensorInfo& k = Info(n, 1);
    const int32_t lq = q.shape[0], d = q.shape[1], lk = k.shape[0];
    const std::vector<uint8_t> mask = AttentionMask(op, lq, lk, valid_);
    fref::Attention(Data(n, 0).data(), Data(n, 1).data(), Data(n, 2).data(), lq, lk, d, op.heads, mask.data(),
                    out.data());
  }
  void Exec(const Node& n, const graph::Add& op, std::vector<float>& out) {
    const auto& a = Data(n, 0);
    const auto& b = Data(n, 1);
    if (a.size() != out.size() || b.size() != out.size()) Fail(n.output, "add of mismatched sizes");
    fref::Add(a.data(), b.data(), static_cast<int64_t>(out.size()), op.act == Activation::kRelu, out.data());
  }
  void Exec(const Node& n, const graph::Concat&, std::vector<float>& out) {
    size_t at = 0;
    for (size_t i = 0; i < n.inputs.size(); ++i) {
      const auto& x = Data(n, i);
      if (at + x.size() > out.size()) Fail(n.output, "concat inputs exceed the output");
      std::copy(x.begin(), x.end(), out.begin() + static_cast<std::ptrdiff_t>(at));
      at += x.size();
    }
    if (at != out.size()) Fail(n.output, "concat inputs do not fill the output");
  }
  void Exec(const Node& n, const graph::SliceRows& op, std::vector<float>& out) {
    const auto& x = Data(n, 0);
    const int64_t cols = Info(n, 0).shape.back();
    if ((op.begin + op.count) * cols > static_cast<int64_t>(x.size()) || op.count * cols != static_cast<int64_t>(out.size()))
      Fail(n.output, "slice out of range");
    std::copy(x.begin() + op.begin * cols, x.begin() + (op.begin + op.count) * cols, out.begin());
  }
  void Exec(const Node& n, const graph::Reshape&, std::vector<float>& out) {
    const auto& x = Data(n, 0);
    if (x.size() != out.size()) Fail(n.output, "reshape changes the element count");
    out = x;
  }
  void Exec(const Node& n, const graph::SuperquadricDecode&, std::vector<float>& out) {
    if (Data(n, 0).size() != 11 || out.size() != 11) Fail(n.output, "superquadric decode needs 11 values");
    fref::DecodeSuperquadric(Data(n, 0).data(), out.data());
  }

  const Graph& g_;
  TensorMap& values_;
  int32_t valid_;
};

}  // namespace

void FloatExecutor::Run(const Subgraph& sg, TensorMap& values, int32_t valid, const TapFn& tap) const {
  NodeRunner runner(graph_, values, valid);
  for (const Node& n : sg.nodes) {
    runner.Run(n);
    if (tap) tap(graph_.tensor(n.output), values[n.output].data());
  }
}

std::vector<float> FloatExecutor::RunFrame(const uint8_t* frame, size_t bytes, const TapFn& tap) const {
  const TensorInfo& in = graph_.tensor("frame");
  if (bytes != static_cast<size_t>(in.elements()))
    throw std::invalid_argument("float executor: frame has " + std::to_string(bytes) + " bytes, expected " +
                                std::to_string(in.elements()) + " (" + std::to_string(in.shape[0]) + "x" +
                                std::to_string(in.shape[1]) + "x3 RGB u8)");
  TensorMap values;
  values["frame"].assign(frame, frame + bytes);
  Run(graph_.backbone, values, 0, tap);
  return values.at(graph_.backbone.outputs[0]);
}

TensorMap FloatExecutor::RunTemporal(const std::vector<float>& features, int32_t valid, const TapFn& tap) const {
  const TensorInfo& in = graph_.tensor("clip.features");
  if (features.size() != static_cast<size_t>(in.elements()))
    throw std::invalid_argument("float executor: clip.features has " + std::to_string(features.size()) +
                                " values, expected " + std::to_string(in.elements()));
  if (valid < 1 || valid > graph_.frames)
    throw std::invalid_argument("float executor: valid = " + std::to_string(valid) + " outside 1.." +
                                std::to_string(graph_.frames));
  TensorMap values;
  values["clip.features"] = features;
  Run(graph_.temporal, values, valid, tap);
  if (hand_model_ != nullptr) {
    using namespace geometry;
    const std::vector<float>& params = values.at("hand_params");
    std::vector<float>& joints = values["joints"];
    joints.resize(static_cast<size_t>(graph_.frames) * kHands * kHandKeypoints * 3);
    for (int32_t f = 0; f < graph_.frames; ++f) {
      const Status s = hands_forward_kinematics(
          *hand_model_, reinterpret_cast<const float(*)[kHandParams]>(params.data() + f * kHands * kHandParams),
          reinterpret_cast<float(*)[kHandKeypoints][3]>(joints.data() + f * kHands * kHandKeypoints * 3));
      if (!s.ok()) throw std::runtime_error(std::string("float executor: hand FK: ") + s.message);
    }
  }
  return values;
}

TensorMap FloatExecutor::RunClip(const uint8_t* clip, size_t bytes, int32_t valid) const {
  const size_t frame_bytes = static_cast<size_t>(graph_.tensor("frame").elements());
  const size_t T = static_cast<size_t>(graph_.frames);
  if (bytes != frame_bytes * T)
    throw std::invalid_argument("float executor: clip has " + std::to_string(bytes) + " bytes, expected " +
                                std::to_string(frame_bytes * T) + " (T frames)");
  const bool proj = graph_.tensors.count("feat_proj") != 0;
  std::vector<float> features, pooled, projected;
  for (size_t f = 0; f < T; ++f) {
    auto tap = [&](const TensorInfo& info, const float* data) {
      if (info.name == "backbone.features") pooled.insert(pooled.end(), data, data + info.elements());
      if (proj && info.name == "feat_proj") projected.insert(projected.end(), data, data + info.elements());
    };
    const std::vector<float> feature = RunFrame(clip + f * frame_bytes, frame_bytes, tap);
    features.insert(features.end(), feature.begin(), feature.end());
  }
  TensorMap out = RunTemporal(features, valid);
  out["backbone.features"] = std::move(pooled);
  if (proj) out["feat_proj"] = std::move(projected);
  return out;
}

FloatStream::FloatStream(const FloatExecutor& executor)
    : executor_(executor), ring_(static_cast<size_t>(executor.graph().tensor("clip.features").elements()), 0.0f) {}

void FloatStream::PushFrame(const uint8_t* frame, size_t bytes) {
  const std::vector<float> feature = executor_.RunFrame(frame, bytes);
  const int64_t slot = count_ % executor_.graph().frames;
  std::copy(feature.begin(), feature.end(), ring_.begin() + slot * static_cast<int64_t>(feature.size()));
  ++count_;
}

TensorMap FloatStream::Infer() const {
  if (count_ == 0) throw std::logic_error("float stream: infer before the first frame");
  const int64_t T = executor_.graph().frames, d = executor_.graph().d_model;
  const int32_t valid = static_cast<int32_t>(std::min(count_, T));
  const int64_t oldest = count_ < T ? 0 : count_ % T;
  std::vector<float> clip(ring_.size(), 0.0f);
  for (int64_t p = 0; p < valid; ++p) {
    const int64_t slot = (oldest + p) % T;
    std::copy(ring_.begin() + slot * d, ring_.begin() + (slot + 1) * d, clip.begin() + p * d);
  }
  return executor_.RunTemporal(clip, valid);
}

}  // namespace sqhoi::codegen
