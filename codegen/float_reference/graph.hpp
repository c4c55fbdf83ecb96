// The network as data: a small float IR that codegen lowers to int8 and the
// float executor runs. Two subgraphs: `backbone` (one frame -> one feature)
// and `temporal` (T features + `valid` -> every head). Every node writes one
// named tensor (its tap); weights are named tensors too. Desktop only.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace sqhoi::codegen {

enum class DType : uint8_t { kF32, kU8 };

enum class TensorKind : uint8_t {
  kInput,       // fed by the caller (frame, clip features)
  kActivation,  // written by exactly one node
  kWeight,      // parameter from the checkpoint (BN already folded)
  kConstant,    // derived constant (sine PE tables)
};

struct TensorInfo {
  std::string name;
  std::vector<int32_t> shape;  // row-major; activations NHWC / [rows, cols]
  DType dtype = DType::kF32;
  TensorKind kind = TensorKind::kActivation;
  std::vector<float> data;  // kWeight / kConstant only
  int64_t elements() const {
    int64_t n = 1;
    for (int32_t d : shape) n *= d;
    return n;
  }
};

enum class Activation : uint8_t { kNone, kRelu };

// Which keys a query may see, given the clip's `valid` frame count.
enum class MaskKind : uint8_t {
  kNone,        // every key
  kKeyPadding,  // key j visible iff j < key_offset or j - key_offset < valid
  kBlock,       // query n sees key j iff n*block <= j < (n+1)*block and j < valid
};

// The parameters of each graph node kind (Node::op). Their own names, apart
// from the plan's op structs of runtime/plan.hpp (sqhoi::ConvOp, ...), which
// lowering turns them into.
namespace graph {

// inputs: [u8 image HWC]; out = (x / 255 - mean[c]) / std[c]. Kept explicit
// (not folded into conv1) so the float zero padding of conv1 matches PyTorch.
struct Normalize {
  std::vector<float> mean, std;
};
// inputs: [x HWC, weight OHWI, bias O]; symmetric zero padding.
struct Conv2d {
  int32_t kernel_h = 1, kernel_w = 1, stride = 1, pad = 0;
  Activation act = Activation::kNone;
};
// inputs: [x HWC]; padding cells are -inf (never chosen).
struct MaxPool {
  int32_t kernel = 3, stride = 2, pad = 1;
};
// inputs: [x]; mean over every axis but the last: [..., C] -> [C].
struct Mean {};
// inputs: [x [rows, in], weight [out, in], bias [out]]; y = x W^T + b per row.
struct Linear {
  Activation act = Activation::kNone;
};
// inputs: [x [rows, d], gamma [d], beta [d]]; normalizes each row.
struct LayerNorm {
  float eps = 1e-5f;
};

// inputs: [q [Lq, d], k [Lk, d], v [Lk, d]] (already projected). Per head h
// (contiguous d/heads columns): softmax(q_h k_h^T / sqrt(d_head)) v_h, heads
// concatenated back to [Lq, d]. A query with every key masked outputs 0.
struct Attention {
  int32_t heads = 1;
  MaskKind mask = MaskKind::kNone;
  int32_t key_offset = 0;  // kKeyPadding: leading keys never masked (tokens)
  int32_t block = 1;       // kBlock: window t
};
// inputs: [a, b] same element count (b may be a kConstant, e.g. a PE table).
struct Add {
  Activation act = Activation::kNone;
};
// inputs: [a, b, ...]; output = their data back to back (row-major, so
// [r1, c] ++ [r2, c] is a row concat and [n] ++ [m] is a vector concat).
struct Concat {};
// inputs: [x [rows, cols]]; output = rows [begin, begin + count).
struct SliceRows {
  int32_t begin = 0, count = 1;
};
// inputs: [x]; same data, the output TensorInfo carries the new shape.
struct Reshape {};
// inputs: [theta_raw [11]] -> theta [11]: e = 0.1 + 1.8 sigmoid, a = 0.005 +
// softplus (PyTorch threshold 20), rotation and translation unchanged.
struct SuperquadricDecode {};

}  // namespace graph

using OpParams = std::variant<graph::Normalize, graph::Conv2d, graph::MaxPool, graph::Mean, graph::Linear,
                              graph::LayerNorm, graph::Attention, graph::Add, graph::Concat, graph::SliceRows,
                              graph::Reshape, graph::SuperquadricDecode>;

struct Node {
  std::string output;               // tensor written (the tap name)
  std::vector<std::string> inputs;  // activations first, then weights
  OpParams op;
};

// Nodes in execution order (every input is an input, weight, constant or an
// earlier node's output).
struct Subgraph {
  std::vector<std::string> inputs;   // kInput tensor names
  std::vector<std::string> outputs;  // tensors the caller reads (every node output is a tap too)
  std::vector<Node> nodes;
};

struct Graph {
  std::map<std::string, TensorInfo> tensors;  // activations, inputs, weights, constants
  // input "frame" u8 [H, W, 3]; outputs[0] is the d_model feature
  // ("feat_proj" if widths[3] != d_model, else "backbone.features").
  Subgraph backbone;
  // input "clip.features" [T, d_model] (+ the runtime count `valid`); outputs
  // action_logits, verb_logits, noun_logits, theta, hand_params.
  Subgraph temporal;
  int32_t frames = 0, window = 0, d_model = 0;

  const TensorInfo& tensor(const std::string& name) const;  // throws if missing
};

// The mask of an attention node for a clip with `valid` present frames:
// [lq * lk], 1 = query i may see key j. Shared by the float executor and codegen.
std::vector<uint8_t> AttentionMask(const graph::Attention& op, int32_t lq, int32_t lk, int32_t valid);

// One line per node: "<subgraph> <op> <output> [shape] <- <inputs>", then
// totals (nodes, weight floats). Deterministic; for reports, diffs and debugging.
std::string DescribeGraph(const Graph& g);

// Human-readable op name ("conv2d", "attention", ...) for reports and errors.
const char* OpName(const OpParams& op);

}  // namespace sqhoi::codegen
