// The model package contract: what sqhoi-codegen emits as const tables and
// what sqhoi::Runtime executes. Plain aggregates, constexpr-friendly. Tables
// hold no pointers: tensors live at offsets into the caller's arena or into
// the package's one read-only weights blob; names are offsets into one string
// table. Only the top-level Plan points at its tables. See docs/plan.md.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/quant.hpp"
#include "kernels/tensor.hpp"
#include "runtime/geometry/hand_model.hpp"

namespace sqhoi {

// Bumped on every incompatible change; Runtime rejects other versions.
inline constexpr uint32_t kPlanVersion = 6;
// Every planned arena buffer, the ring and every blob entry start on this
// boundary; views into them (rows of a token set) need only dtype alignment.
inline constexpr int64_t kPlanAlignment = 64;
inline constexpr int kHandParamsPerHand = 61;  // axis-angle 16x3, shape 10, translation 3
inline constexpr int kThetaSize = 11;

// A read-only table: pointer to a static const array plus its length.
template <typename T>
struct Table {
  const T* data = nullptr;
  int32_t size = 0;
  constexpr const T& operator[](int32_t i) const { return data[i]; }
};

enum class DType : uint8_t { kInt8, kUInt8, kInt16, kInt32, kFloat32 };

constexpr int64_t DTypeBytes(DType t) {
  switch (t) {
    case DType::kInt8:
    case DType::kUInt8: return 1;
    case DType::kInt16: return 2;
    case DType::kInt32:
    case DType::kFloat32: return 4;
  }
  return 0;
}

// Where a tensor's bytes live.
enum class Region : uint8_t {
  kArena,  // offset from the arena base (caller memory, written by ops)
  kBlob,   // offset from Plan::blob (read-only: weights, biases, constants)
};

// One tensor. Activations are row-major: images [H, W, C], token sets [L, d],
// vectors [n]. Weights: conv [Cout, KH, KW, Cin], linear [out, in].
struct TensorDesc {
  int32_t name = 0;  // offset into Plan::names (NUL-terminated), e.g. "app_encoder.out"
  Region region = Region::kArena;
  DType dtype = DType::kInt8;
  int64_t offset = 0;  // bytes from the region base; multiple of the dtype size
  int64_t bytes = 0;   // shape.elements() * DTypeBytes(dtype)
  Shape shape;
  QuantParams q;       // per-tensor activation quantization (weights: see the op)
};

inline constexpr int16_t kNoTensor = -1;

// Fused activation as the int8 clamp range of the output (ReLU: [zp, 127]).
struct ActRange {
  int32_t min = -128;
  int32_t max = 127;
};

// ---- per-kind op parameters (indices are into Plan::tensors) ----

// 2-D convolution, NHWC without batch, symmetric padding (PyTorch):
// out = (in + 2 pad - kernel) / stride + 1. Weights int8 symmetric per output
// channel (zero point 0); bias int32 [Cout] at s_in*s_w[c]; per-channel
// Requantizer[Cout] in the blob at `requant_offset`. bias may be kNoTensor
// (zero). Runs kernels/conv2d/conv2d_ref.hpp.
// With `residual` (a fused residual block, plan v4): the conv result is
// requantized to `conv_zero_point` (the unfused conv output's scale), clamped
// to [-128, 127], then out = TFLite int8 ADD(conv result, residual) as AddOp
// (conv_scale / residual_scale / sum_scale, `residual_left_shift`) clamped to
// `act`; `output` holds the sum's quant params. `output` may be the residual's
// bytes (in place: element i is read before it is written), never the input's.
struct ConvOp {
  int16_t input = kNoTensor, output = kNoTensor, weights = kNoTensor, bias = kNoTensor;
  int64_t requant_offset = 0;
  int32_t stride_h = 1, stride_w = 1;
  int32_t pad_top = 0, pad_left = 0;  // bottom/right equal top/left
  ActRange act;
  // Blob offset of int8[Cin] per-input-channel pad values (conv1: the folded
  // normalization's zero); -1: pad with the input zero point.
  int64_t pad_values_offset = -1;
  int16_t residual = kNoTensor;  // int8, output's shape; kNoTensor: plain conv
  int32_t conv_zero_point = 0;   // of the conv result before the residual add
  int32_t residual_left_shift = 20;
  Requantizer conv_scale, residual_scale, sum_scale;
};

// Max pooling over [H, W, C]; padded positions never win.
struct MaxPoolOp {
  int16_t input = kNoTensor, output = kNoTensor;
  int32_t kernel_h = 3, kernel_w = 3, stride_h = 2, stride_w = 2, pad_top = 1, pad_left = 1;
};

// Elementwise add of two same-shape tensors (either may be a blob constant
// such as a positional encoding), TFLite Add numerics: each input
// (q - zp) << left_shift, rescaled by its Requantizer, summed, rescaled by
// `output`, plus output zero point, clamped to `act`. Dtypes (input1, input2
// -> output): int8 + int8 -> int8 (left_shift 20), or for an int16 residual
// stream int16 + int16, int16 + int8 or int8 + int8 -> int16 (left_shift 15,
// int16 zero points 0).
struct AddOp {
  int16_t input1 = kNoTensor, input2 = kNoTensor, output = kNoTensor;
  int32_t left_shift = 20;
  Requantizer input1_scale, input2_scale, output_scale;
  ActRange act;
};

// Mean over rows: input [rows, cols] (an image [H, W, C] is rows = H*W) ->
// output [cols]. kernels/pool/pool_ref.hpp GlobalAveragePool: acc = sum(q - zp_in),
// acc = Requant(acc) with `scale` = s_in / s_out, rounded division by rows.
struct MeanRowsOp {
  int16_t input = kNoTensor, output = kNoTensor;
  Requantizer scale;  // s_in / s_out (the kernel divides by rows itself)
};

// Linear layer over each row: input [rows, in] -> output [rows, out], int8
// or int16 (a head that needs the range, e.g. hand parameters).
// Weights int8 [out, in] per output channel symmetric; bias int32 [out];
// per-channel Requantizer[out] at `requant_offset`. bias may be kNoTensor.
struct LinearOp {
  int16_t input = kNoTensor, output = kNoTensor, weights = kNoTensor, bias = kNoTensor;
  int64_t requant_offset = 0;
  ActRange act;
};

// LayerNorm over the last axis of [rows, cols], kernels/layernorm/layernorm_ref.hpp
// (integer statistics, integer inverse sqrt); input int8 or int16 (a residual
// stream), output int8. Parameters from
// kernels/layernorm/layernorm_params.hpp MakeLayerNormParams: Requantizer[cols]
// channel_scale and int32[cols] channel_bias in the blob (gamma, beta and
// the output quantization folded in), eps_term = round(cols^2 eps / s_in^2).
// `gamma` / `beta` optionally name those blob entries as tensors (int32
// [cols, 2] and int32 [cols]) for reports; the kernel reads the offsets.
struct LayerNormOp {
  int16_t input = kNoTensor, output = kNoTensor, gamma = kNoTensor, beta = kNoTensor;
  int64_t channel_scale_offset = 0;
  int64_t channel_bias_offset = 0;
  int64_t eps_term = 0;
};

// Which keys a query may see; `valid` is the number of present frames.
enum class MaskKind : uint8_t {
  kNone,            // every key visible
  kKeyPadding,      // key j visible iff j < offset or j - offset < valid
  kBlock,           // query i sees key j iff j / window == i and j < valid (offset must be 0)
  kSegmentPadding,  // key j visible iff j < offset or (j - offset) * window < valid
};

struct MaskSpec {
  MaskKind kind = MaskKind::kNone;
  int32_t offset = 0;  // leading keys that are never masked (e.g. a class token)
  int32_t window = 1;  // frames per segment (t) for kBlock / kSegmentPadding
};

// Multi-head scaled dot-product attention on projected inputs, before
// out_proj: q [Lq, d], k and v [Lk, d] -> output [Lq, d]; heads split d into
// contiguous d/heads chunks (1/sqrt(d_head) folded into q's scale). Per head,
// with the kernels of kernels/ref:
//   scores = MatMulABt(q_h, k_h): `scores` dtype int8 or int16 [Lq, Lk],
//            `score_scale` = s_q s_k / s_score, zero point `score_zero_point`;
//   probs  = Softmax(scores) over visible keys (`softmax` from
//            MakeSoftmaxParams(s_score, 1)), `probs` dtype uint8 at 1/256 or
//            int16 at 1/32768, zero point 0;
//   out_h  = MatMulAB(probs, v_h) with `output_scale` = s_p s_v / s_out.
// A query with no visible key has all-zero probabilities, so it outputs the
// output zero point (real 0). `scratch` (uint8 arena tensor) holds one head's
// scores and probs: AttentionScratchBytes(Lq, Lk, scores, probs) bytes.
struct AttentionOp {
  int16_t q = kNoTensor, k = kNoTensor, v = kNoTensor, output = kNoTensor, scratch = kNoTensor;
  int32_t heads = 1;
  MaskSpec mask;
  Requantizer score_scale;
  int32_t score_zero_point = 0;
  DType scores = DType::kInt8;      // kInt8 or kInt16
  Requantizer softmax_logit_scale;  // ref::SoftmaxParams::logit_scale
  DType probs = DType::kUInt8;      // kUInt8 or kInt16
  Requantizer output_scale;
};

constexpr int64_t AttentionScratchBytes(int32_t queries, int32_t keys, DType scores, DType probs) {
  const int64_t count = int64_t{queries} * keys;
  const int64_t aligned = (count * DTypeBytes(scores) + 1) / 2 * 2;  // int16 probabilities start 2-byte aligned
  return aligned + count * DTypeBytes(probs);
}

// Flat concatenation of up to 4 inputs into `output` (concatenating rows of
// [L_i, d] or elements of vectors). Output int8 with int8 inputs, or int16
// (the start of a residual stream) with int8 or int16 inputs. Each input is
// mapped to the output scale by its Requantizer (s_in / s_out, kernels/ref
// Requantize) unless its dtype and quant params equal the output's (then it
// is copied).
struct ConcatOp {
  static constexpr int kMaxInputs = 4;
  int16_t inputs[kMaxInputs] = {kNoTensor, kNoTensor, kNoTensor, kNoTensor};
  int16_t output = kNoTensor;
  Requantizer input_scales[kMaxInputs];
};

// int8 -> int8 elementwise table, 256 entries indexed by q + 128 (an int16
// symmetric input indexes by its value rounded to 1/256 of its resolution,
// ref::LutIndexOfInt16; the table is built at 256x the input scale). With
// channels > 1 the input is [.., channels] and channel c uses table c
// (e.g. decoding theta_raw into theta per parameter).
struct LutOp {
  int16_t input = kNoTensor, output = kNoTensor;
  int32_t channels = 1;
  int64_t table_offset = 0;  // blob offset of int8[channels][256]
};

enum class OpKind : uint8_t { kConv, kMaxPool, kAdd, kMeanRows, kLinear, kLayerNorm, kAttention, kConcat, kLut };

// One step of a plan: the kernel kind and the index into that kind's table.
// `scratch` (plan v6): a uint8 arena tensor, 64-byte aligned, live at this
// step only, holding the kernels' working buffers (the KernelContext
// scratch, OpScratchBytes in runtime/op_runner.hpp); kNoTensor: none needed.
struct Op {
  OpKind kind = OpKind::kConv;
  int32_t index = 0;
  int32_t name = 0;  // offset into Plan::names, e.g. "backbone.layer1.0.conv1"
  int16_t scratch = kNoTensor;
};

// Numbers of config.json the runtime needs.
struct ModelConfig {
  int32_t frames = 0;         // T (ring slots)
  int32_t window = 0;         // t
  int32_t segments = 0;       // N = T / t
  int32_t image_height = 0, image_width = 0;
  int32_t d_model = 0;
  int32_t verbs = 0, nouns = 0, actions = 0;
};

// The project hand model (models/hand/hand_model.json) the package carries
// for FK at the edge: geometry's type, so the runtime and tools share it.
using HandModelTable = geometry::HandModel;

struct Plan {
  uint32_t version = kPlanVersion;
  ModelConfig config;

  const uint8_t* blob = nullptr;  // 64-byte aligned, read-only
  int64_t blob_bytes = 0;
  const char* names = nullptr;    // NUL-separated strings, offset 0 is ""
  int32_t names_bytes = 0;

  int64_t arena_bytes = 0;        // whole arena the caller provides, ring included
  int64_t ring_offset = 0;        // ring: frames slots of ring_slot_bytes each
  int64_t ring_slot_bytes = 0;    // slot stride >= d (one int8 feature [d], may be padded for alignment)

  Table<TensorDesc> tensors;
  Table<ConvOp> convs;
  Table<MaxPoolOp> max_pools;
  Table<AddOp> adds;
  Table<MeanRowsOp> means;
  Table<LinearOp> linears;
  Table<LayerNormOp> layer_norms;
  Table<AttentionOp> attentions;
  Table<ConcatOp> concats;
  Table<LutOp> luts;

  // Frame plan: image -> feature. The runtime writes the frame into
  // frame_input as int8 q = pixel - 128 (scale 1/255, zero point -128;
  // mean/std are folded into conv1), runs frame_ops, then copies
  // frame_output into ring slot count mod T.
  Table<Op> frame_ops;
  int16_t frame_input = kNoTensor;   // int8 [H, W, 3]
  int16_t frame_output = kNoTensor;  // int8 [d]

  // Clip plan: the runtime copies the last valid = min(count, T) ring slots
  // in temporal order into rows 0..valid-1 of clip_input, fills the other
  // rows with its zero point, then runs clip_ops (masks read `valid`).
  // clip_input must have frame_output's quant params.
  Table<Op> clip_ops;
  int16_t clip_input = kNoTensor;      // int8 [T, d]
  int16_t action_logits = kNoTensor;   // int8 [actions]
  int16_t verb_logits = kNoTensor;     // int8 [verbs]
  int16_t noun_logits = kNoTensor;     // int8 [nouns]
  int16_t theta_raw = kNoTensor;       // int8 or int16 [11], before decode
  int16_t hand_params = kNoTensor;     // int8 or int16 [N, t*2*61] = [T, 2, 61] in memory

  HandModelTable hand_model = {};  // must pass geometry::validate
};

constexpr const char* PlanName(const Plan& p, int32_t offset) {
  return (offset >= 0 && offset < p.names_bytes) ? p.names + offset : "";
}

}  // namespace sqhoi
