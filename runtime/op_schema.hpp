// The op schema: the one description of every plan op kind and of every
// field of the plan's row types. Everything that lists op kinds or fields is
// generated from here: the structs of runtime/plan.hpp, the `OpKind` enum,
// the `Plan` tables, codegen's `Package` vectors and `View()`, emission of
// every table row, the generic tensor-index checks and the per-kind check and
// run calls of `ValidatePlan` / `RunOp`, the dataflow reads and writes, and
// `OpKindName`.
//
// Shape (X-macros, the only way C++20 can define a struct from a list):
//   SQHOI_OP_KINDS(X)       X(Kind, Struct, plan_table, "printable_name"), one
//                           row per op kind, in OpKind order;
//   SQHOI_FIELDS_<Struct>(X) X(role, type, name, default...), one row per
//                           field, in declaration order (a default may
//                           contain commas: it is the rest of the row).
// Field roles (FieldRole): kRead / kWrite / kScratch hold tensor indices
// (int16_t, or a fixed array of them; kNoTensor where unused), kBlobOffset a
// byte offset into Plan::blob (-1 where unused), kName an offset into
// Plan::names, kParam any other value. Comments inside a field list are
// /* */: a // comment would swallow the line continuation.
//
// Adding a field: one row in its list (then bump kPlanVersion). Emission,
// the tensor-index checks (tensor roles) and the dataflow pick it up.
// Adding an op kind: one row in SQHOI_OP_KINDS, its SQHOI_FIELDS_ list, plus
//   Status CheckOp(const Plan&, const NewOp&)          (runtime/plan_check.cpp)
//   Status Run(const NewOp&, const RunArgs&)           (runtime/op_runner.cpp)
//   int64_t ScratchBytes(const NewOp&, const ScratchArgs&)   (op_runner.cpp)
//   int64_t Macs(const NewOp&, const MacArgs&)   (tools/bench/sqhoi_bench/profile.cpp)
// (all required: a kind without them does not compile), its kernel, and its
// lowering in codegen/lower. See docs/plan.md for the semantics.
#pragma once

#include <cstdint>

namespace sqhoi {

enum class FieldRole : uint8_t {
  kRead,        // index of a tensor the op reads (kNoTensor: none)
  kWrite,       // index of an arena tensor the op writes
  kScratch,     // index of an arena tensor the op uses as scratch (written, dead after)
  kBlobOffset,  // byte offset into Plan::blob (-1: none)
  kName,        // byte offset into Plan::names
  kParam,       // any other value the kernel or runtime reads
};

}  // namespace sqhoi

// ---- op kinds ----

#define SQHOI_OP_KINDS(X)                                      \
  X(kConv, ConvOp, convs, "conv")                              \
  X(kMaxPool, MaxPoolOp, max_pools, "max_pool")                \
  X(kAdd, AddOp, adds, "add")                                  \
  X(kMeanRows, MeanRowsOp, means, "mean_rows")                 \
  X(kLinear, LinearOp, linears, "linear")                      \
  X(kLayerNorm, LayerNormOp, layer_norms, "layer_norm")        \
  X(kAttention, AttentionOp, attentions, "attention")          \
  X(kConcat, ConcatOp, concats, "concat")                      \
  X(kLut, LutOp, luts, "lut")

// ---- row types that are not op kinds ----

// One tensor. Activations are row-major: images [H, W, C], token sets [L, d],
// vectors [n]. Weights: conv [Cout, KH, KW, Cin], linear [out, in].
#define SQHOI_FIELDS_TensorDesc(X)                                                       \
  X(kName, int32_t, name, 0) /* e.g. "app_encoder.out" */                                \
  X(kParam, Region, region, Region::kArena)                                              \
  X(kParam, DType, dtype, DType::kInt8)                                                  \
  X(kParam, int64_t, offset, 0) /* bytes from the region base; multiple of dtype size */ \
  X(kParam, int64_t, bytes, 0)  /* shape.elements() * DTypeBytes(dtype); a packed layout's own */ \
  X(kParam, Shape, shape, {})                                                            \
  X(kParam, QuantParams, q, {}) /* per-tensor activation quantization (weights: the op) */ \
  X(kParam, WeightLayout, layout, WeightLayout::kPlain) /* conv / linear weights only may be packed */

// One step of a plan: the kernel kind and the index into that kind's table.
// `scratch` (plan v6): a uint8 arena tensor, 64-byte aligned, live at this
// step only, holding the kernels' working buffers (the KernelContext
// scratch, OpScratchBytes in runtime/op_runner.hpp); kNoTensor: none needed.
#define SQHOI_FIELDS_Op(X)                                       \
  X(kParam, OpKind, kind, OpKind::kConv)                         \
  X(kParam, int32_t, index, 0)                                   \
  X(kName, int32_t, name, 0) /* e.g. "backbone.layer1.0.conv1" */ \
  X(kScratch, int16_t, scratch, kNoTensor)

// Fused activation as the int8 clamp range of the output (ReLU: [zp, 127]).
#define SQHOI_FIELDS_ActRange(X) \
  X(kParam, int32_t, min, -128)  \
  X(kParam, int32_t, max, 127)

// Which keys a query may see; `valid` is the number of present frames.
#define SQHOI_FIELDS_MaskSpec(X)                                                           \
  X(kParam, MaskKind, kind, MaskKind::kNone)                                               \
  X(kParam, int32_t, offset, 0) /* leading keys that are never masked (e.g. a class token) */ \
  X(kParam, int32_t, window, 1) /* frames per segment (t) for kBlock / kSegmentPadding */

// ---- per-kind op parameters (tensor indices are into Plan::tensors) ----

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
#define SQHOI_FIELDS_ConvOp(X)                                                              \
  X(kRead, int16_t, input, kNoTensor)                                                       \
  X(kWrite, int16_t, output, kNoTensor)                                                     \
  X(kRead, int16_t, weights, kNoTensor)                                                     \
  X(kRead, int16_t, bias, kNoTensor)                                                        \
  X(kBlobOffset, int64_t, requant_offset, 0)                                                \
  X(kParam, int32_t, stride_h, 1)                                                           \
  X(kParam, int32_t, stride_w, 1)                                                           \
  X(kParam, int32_t, pad_top, 0) /* bottom equals top */                                    \
  X(kParam, int32_t, pad_left, 0) /* right equals left */                                   \
  X(kParam, ActRange, act, {})                                                              \
  /* int8[Cin] per-input-channel pad values (conv1: the folded normalization's zero); */    \
  /* -1: pad with the input zero point */                                                   \
  X(kBlobOffset, int64_t, pad_values_offset, -1)                                            \
  X(kRead, int16_t, residual, kNoTensor) /* the output's dtype and shape; none: plain conv */ \
  X(kParam, int32_t, conv_zero_point, 0) /* of the conv result before the residual add */   \
  X(kParam, int32_t, residual_left_shift, 20)                                               \
  X(kParam, Requantizer, conv_scale, {})                                                    \
  X(kParam, Requantizer, residual_scale, {})                                                \
  X(kParam, Requantizer, sum_scale, {})                                                     \
  /* A fused max pool (plan v8; pool_kernel_h 0: none): `output` is the pooled result and */ \
  /* the conv result never exists whole: kernels::Conv2dMaxPool streams it in stripes of */  \
  /* pool_stripe_rows output rows through the scratch. No residual then. */                  \
  X(kParam, int32_t, pool_kernel_h, 0)                                                      \
  X(kParam, int32_t, pool_kernel_w, 0)                                                      \
  X(kParam, int32_t, pool_stride_h, 1)                                                      \
  X(kParam, int32_t, pool_stride_w, 1)                                                      \
  X(kParam, int32_t, pool_pad_top, 0) /* bottom equals top */                               \
  X(kParam, int32_t, pool_pad_left, 0) /* right equals left */                              \
  X(kParam, int32_t, pool_stripe_rows, 1)

// Max pooling over [H, W, C]; padded positions never win.
#define SQHOI_FIELDS_MaxPoolOp(X)    \
  X(kRead, int16_t, input, kNoTensor)   \
  X(kWrite, int16_t, output, kNoTensor) \
  X(kParam, int32_t, kernel_h, 3)       \
  X(kParam, int32_t, kernel_w, 3)       \
  X(kParam, int32_t, stride_h, 2)       \
  X(kParam, int32_t, stride_w, 2)       \
  X(kParam, int32_t, pad_top, 1)        \
  X(kParam, int32_t, pad_left, 1)

// Elementwise add of two same-shape tensors (either may be a blob constant
// such as a positional encoding), TFLite Add numerics: each input
// (q - zp) << left_shift, rescaled by its Requantizer, summed, rescaled by
// `output`, plus output zero point, clamped to `act`. Dtypes (input1, input2
// -> output): int8 + int8 -> int8 (left_shift 20), or for an int16 residual
// stream int16 + int16, int16 + int8 or int8 + int8 -> int16 (left_shift 15,
// int16 zero points 0).
#define SQHOI_FIELDS_AddOp(X)                   \
  X(kRead, int16_t, input1, kNoTensor)          \
  X(kRead, int16_t, input2, kNoTensor)          \
  X(kWrite, int16_t, output, kNoTensor)         \
  X(kParam, int32_t, left_shift, 20)            \
  X(kParam, Requantizer, input1_scale, {})      \
  X(kParam, Requantizer, input2_scale, {})      \
  X(kParam, Requantizer, output_scale, {})      \
  X(kParam, ActRange, act, {})

// Mean over rows: input [rows, cols] (an image [H, W, C] is rows = H*W) ->
// output [cols]. kernels/pool/pool_ref.hpp GlobalAveragePool: acc = sum(q - zp_in),
// acc = Requant(acc) with `scale` = s_in / s_out, rounded division by rows.
#define SQHOI_FIELDS_MeanRowsOp(X)      \
  X(kRead, int16_t, input, kNoTensor)   \
  X(kWrite, int16_t, output, kNoTensor) \
  X(kParam, Requantizer, scale, {}) /* s_in / s_out (the kernel divides by rows itself) */

// Linear layer over each row: input [rows, in] -> output [rows, out], int8
// or int16 (a head that needs the range, e.g. hand parameters).
// Weights int8 [out, in] per output channel symmetric; bias int32 [out];
// per-channel Requantizer[out] at `requant_offset`. bias may be kNoTensor.
#define SQHOI_FIELDS_LinearOp(X)                \
  X(kRead, int16_t, input, kNoTensor)           \
  X(kWrite, int16_t, output, kNoTensor)         \
  X(kRead, int16_t, weights, kNoTensor)         \
  X(kRead, int16_t, bias, kNoTensor)            \
  X(kBlobOffset, int64_t, requant_offset, 0)    \
  X(kParam, ActRange, act, {})

// LayerNorm over the last axis of [rows, cols], kernels/layernorm/layernorm_ref.hpp
// (integer statistics, integer inverse sqrt); input int8 or int16 (a residual
// stream), output int8. Parameters from
// kernels/layernorm/layernorm_params.hpp MakeLayerNormParams: Requantizer[cols]
// channel_scale and int32[cols] channel_bias in the blob (gamma, beta and
// the output quantization folded in), eps_term = round(cols^2 eps / s_in^2).
// `gamma` / `beta` optionally name those blob entries as tensors (int32
// [cols, 2] and int32 [cols]) for reports; the kernel reads the offsets.
#define SQHOI_FIELDS_LayerNormOp(X)                   \
  X(kRead, int16_t, input, kNoTensor)                 \
  X(kWrite, int16_t, output, kNoTensor)               \
  X(kRead, int16_t, gamma, kNoTensor)                 \
  X(kRead, int16_t, beta, kNoTensor)                  \
  X(kBlobOffset, int64_t, channel_scale_offset, 0)    \
  X(kBlobOffset, int64_t, channel_bias_offset, 0)     \
  X(kParam, int64_t, eps_term, 0)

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
#define SQHOI_FIELDS_AttentionOp(X)                                            \
  X(kRead, int16_t, q, kNoTensor)                                              \
  X(kRead, int16_t, k, kNoTensor)                                              \
  X(kRead, int16_t, v, kNoTensor)                                              \
  X(kWrite, int16_t, output, kNoTensor)                                        \
  X(kScratch, int16_t, scratch, kNoTensor)                                     \
  X(kParam, int32_t, heads, 1)                                                 \
  X(kParam, MaskSpec, mask, {})                                                \
  X(kParam, Requantizer, score_scale, {})                                      \
  X(kParam, int32_t, score_zero_point, 0)                                      \
  X(kParam, DType, scores, DType::kInt8) /* kInt8 or kInt16 */                 \
  X(kParam, Requantizer, softmax_logit_scale, {}) /* ref::SoftmaxParams::logit_scale */ \
  X(kParam, DType, probs, DType::kUInt8) /* kUInt8 or kInt16 */                \
  X(kParam, Requantizer, output_scale, {})

// Flat concatenation of up to kConcatMaxInputs inputs into `output`
// (concatenating rows of [L_i, d] or elements of vectors); the used inputs
// come first, the rest are kNoTensor. Output int8 with int8 inputs, or int16
// (the start of a residual stream) with int8 or int16 inputs. Each input is
// mapped to the output scale by its Requantizer (s_in / s_out, kernels/<op>/<op>_ref
// Requantize) unless its dtype and quant params equal the output's (then it
// is copied).
#define SQHOI_FIELDS_ConcatOp(X)                                                   \
  X(kRead, ConcatInputs, inputs, {kNoTensor, kNoTensor, kNoTensor, kNoTensor})     \
  X(kWrite, int16_t, output, kNoTensor)                                            \
  X(kParam, ConcatScales, input_scales, {})

// int8 -> int8 elementwise table, 256 entries indexed by q + 128 (an int16
// symmetric input indexes by its value rounded to 1/256 of its resolution,
// ref::LutIndexOfInt16; the table is built at 256x the input scale). With
// channels > 1 the input is [.., channels] and channel c uses table c
// (e.g. decoding theta_raw into theta per parameter).
#define SQHOI_FIELDS_LutOp(X)                                              \
  X(kRead, int16_t, input, kNoTensor)                                      \
  X(kWrite, int16_t, output, kNoTensor)                                    \
  X(kParam, int32_t, channels, 1)                                          \
  X(kBlobOffset, int64_t, table_offset, 0) /* int8[channels][256] */

// ---- expansion helpers (used by runtime/plan.hpp) ----

#define SQHOI_SCHEMA_DECLARE_FIELD(role, type, name, ...) type name = __VA_ARGS__;
// struct Struct { <every field of SQHOI_FIELDS_Struct, with its default> };
#define SQHOI_SCHEMA_DEFINE_STRUCT(Struct) \
  struct Struct {                          \
    SQHOI_FIELDS_##Struct(SQHOI_SCHEMA_DECLARE_FIELD)  \
  };
