#include "codegen/float_reference/graph.hpp"

#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace sqhoi::codegen {

const TensorInfo& Graph::tensor(const std::string& name) const {
  auto it = tensors.find(name);
  if (it == tensors.end()) throw std::out_of_range("graph: no tensor named '" + name + "'");
  return it->second;
}

std::vector<uint8_t> AttentionMask(const graph::Attention& op, int32_t lq, int32_t lk, int32_t valid) {
  std::vector<uint8_t> mask(static_cast<size_t>(lq) * lk, 1);
  for (int32_t i = 0; i < lq; ++i)
    for (int32_t j = 0; j < lk; ++j) {
      bool visible = true;
      if (op.mask == MaskKind::kKeyPadding)
        visible = j < op.key_offset || j - op.key_offset < valid;
      else if (op.mask == MaskKind::kBlock)
        visible = j >= i * op.block && j < (i + 1) * op.block && j < valid;
      mask[static_cast<size_t>(i) * lk + j] = visible ? 1 : 0;
    }
  return mask;
}

const char* OpName(const OpParams& op) {
  return std::visit(
      [](const auto& p) -> const char* {
        using T = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<T, graph::Normalize>) return "normalize";
        else if constexpr (std::is_same_v<T, graph::Conv2d>) return "conv2d";
        else if constexpr (std::is_same_v<T, graph::MaxPool>) return "maxpool";
        else if constexpr (std::is_same_v<T, graph::Mean>) return "mean";
        else if constexpr (std::is_same_v<T, graph::Linear>) return "linear";
        else if constexpr (std::is_same_v<T, graph::LayerNorm>) return "layernorm";
        else if constexpr (std::is_same_v<T, graph::Attention>) return "attention";
        else if constexpr (std::is_same_v<T, graph::Add>) return "add";
        else if constexpr (std::is_same_v<T, graph::Concat>) return "concat";
        else if constexpr (std::is_same_v<T, graph::SliceRows>) return "slice_rows";
        else if constexpr (std::is_same_v<T, graph::Reshape>) return "reshape";
        else return "superquadric_decode";
      },
      op);
}

std::string DescribeGraph(const Graph& g) {
  std::ostringstream out;
  const std::pair<const char*, const Subgraph*> subgraphs[] = {{"backbone", &g.backbone}, {"temporal", &g.temporal}};
  for (const auto& [name, sg] : subgraphs) {
    for (const Node& n : sg->nodes) {
      out << name << " " << OpName(n.op) << " " << n.output << " [";
      const TensorInfo& t = g.tensor(n.output);
      for (size_t i = 0; i < t.shape.size(); ++i) out << (i ? "," : "") << t.shape[i];
      out << "] <-";
      for (const std::string& in : n.inputs) out << " " << in;
      out << "\n";
    }
  }
  int64_t weights = 0;
  for (const auto& [name, t] : g.tensors)
    if (t.kind == TensorKind::kWeight) weights += t.elements();
  out << "nodes " << g.backbone.nodes.size() << " + " << g.temporal.nodes.size() << ", weight floats " << weights
      << "\n";
  return out.str();
}

}  // namespace sqhoi::codegen
