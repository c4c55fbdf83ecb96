#include "runtime/plan_check.hpp"

#include <cfloat>
#include <concepts>

#include "kernels/layernorm/layernorm_ref.hpp"
#include "runtime/target.hpp"

namespace sqhoi {
namespace {

constexpr Status Invalid(const char* msg, int64_t expected = 0, int64_t found = 0) {
  return Status::Error(StatusCode::kInvalidArgument, msg, expected, found);
}

bool ValidDType(DType t) { return DTypeBytes(t) != 0; }

inline constexpr int64_t kMaxTensorElements = int64_t{1} << 40;

// [offset, offset + bytes) inside [0, limit), without overflow for any int64 values.
bool InRange(int64_t offset, int64_t bytes, int64_t limit) {
  return offset >= 0 && bytes >= 0 && bytes <= limit && offset <= limit - bytes;
}

// The value range of an activation dtype (int32: the full range).
struct ValueRange {
  int64_t min, max;
};
constexpr ValueRange RangeOf(DType t) {
  switch (t) {
    case DType::kInt8: return {-128, 127};
    case DType::kUInt8: return {0, 255};
    case DType::kInt16: return {-32768, 32767};
    default: return {INT32_MIN, INT32_MAX};
  }
}
constexpr bool Within(int64_t v, ValueRange r) { return v >= r.min && v <= r.max; }

// A requantizer as QuantizeMultiplier makes it: multiplier 0 (a zero scale)
// or in [2^30, 2^31), shift in [-31, 30]. `signed_multiplier`: the
// multiplier may carry a sign (LayerNorm's gamma), |multiplier| >= 2^30.
constexpr bool ValidRequant(const Requantizer& r, bool signed_multiplier = false) {
  const int64_t m = r.multiplier;
  const bool magnitude = m == 0 || m >= (int64_t{1} << 30) || (signed_multiplier && m <= -(int64_t{1} << 30));
  return magnitude && r.shift >= -31 && r.shift <= 30;
}
Status CheckRequant(const Requantizer& r, const char* what) {
  if (!ValidRequant(r)) return Invalid(what, int64_t{1} << 30, r.multiplier);
  return Status::Ok();
}

// `n` requantizers at a blob offset (range checked first), each valid.
Status CheckRequantTable(const Plan& p, int64_t offset, int64_t n, bool signed_multiplier, const char* what) {
  if (!InRange(offset, n * int64_t{sizeof(Requantizer)}, p.blob_bytes) || offset % 4 != 0)
    return Invalid(what, p.blob_bytes, offset);
  for (int64_t i = 0; i < n; ++i) {
    Requantizer r;
    const uint8_t* at = p.blob + offset + i * int64_t{sizeof(Requantizer)};
    for (size_t b = 0; b < sizeof(Requantizer); ++b) reinterpret_cast<uint8_t*>(&r)[b] = at[b];  // any alignment
    if (!ValidRequant(r, signed_multiplier)) return Invalid(what, i, r.multiplier);  // expected = the entry
  }
  return Status::Ok();
}

// A fused activation clamp inside the output's dtype, min <= max.
Status CheckAct(const ActRange& a, DType output, const char* what) {
  if (a.min > a.max || !Within(a.min, RangeOf(output)) || !Within(a.max, RangeOf(output)))
    return Invalid(what, a.min, a.max);
  return Status::Ok();
}

// Weights in a packed layout: the plan's target's layout, int8 in the blob,
// 64-byte aligned, exactly the layout's bytes for the shape.
Status CheckPackedTensor(const Plan& p, const TensorDesc& t) {
  if (t.layout != WeightLayout::kVnni16x4 && t.layout != WeightLayout::kNeonDot16x4) return Invalid("plan: tensor layout unknown", 0, static_cast<int64_t>(t.layout));
  const TargetInfo* target = FindTarget(p.target);
  if (target == nullptr || target->int8_input_layout != t.layout)
    return Invalid("plan: packed weights in a layout the plan's target does not use",
                   target != nullptr ? static_cast<int64_t>(target->int8_input_layout) : 0, static_cast<int64_t>(t.layout));
  if (t.region != Region::kBlob || t.dtype != DType::kInt8 || (t.shape.rank != 2 && t.shape.rank != 4))
    return Invalid("plan: packed weights must be int8 conv [O,KH,KW,C] or linear [N,K] weights in the blob");
  if (t.offset % kPlanAlignment != 0) return Invalid("plan: packed weights not 64-byte aligned in the blob", 0, t.offset);
  const int64_t need = WeightLayoutBytes(t.layout, t.shape);
  if (need == 0) return Invalid("plan: the packed layout has no form for this weights shape (PackedConv2dFilterBytes 0)");
  if (t.bytes != need) return Invalid("plan: packed weights bytes != PackedConv2dFilterBytes(layout, shape)", need, t.bytes);
  return Status::Ok();
}

Status CheckTensor(const Plan& p, const TensorDesc& t) {
  if (!ValidDType(t.dtype)) return Invalid("plan: tensor dtype unknown");
  if (t.shape.rank < 1 || t.shape.rank > kMaxRank) return Invalid("plan: tensor rank not in 1..4", 1, t.shape.rank);
  int64_t elements = 1;
  for (int i = 0; i < t.shape.rank; ++i) {
    if (t.shape.dims[i] <= 0) return Invalid("plan: tensor dimension not positive", 1, t.shape.dims[i]);
    if (elements > kMaxTensorElements / t.shape.dims[i]) return Invalid("plan: tensor elements above 2^40", kMaxTensorElements, t.shape.dims[i]);
    elements *= t.shape.dims[i];
  }
  if (t.layout != WeightLayout::kPlain) {
    SQHOI_RETURN_IF_ERROR(CheckPackedTensor(p, t));
  } else if (t.bytes != t.shape.elements() * DTypeBytes(t.dtype)) {
    return Invalid("plan: tensor bytes != elements * dtype size", t.shape.elements() * DTypeBytes(t.dtype), t.bytes);
  }
  // Views (a row of a token set) may start anywhere naturally aligned.
  if (t.offset < 0 || t.offset % DTypeBytes(t.dtype) != 0) return Invalid("plan: tensor offset not aligned to its dtype", 0, t.offset);
  const int64_t limit = t.region == Region::kArena ? p.arena_bytes : p.blob_bytes;
  if (t.region != Region::kArena && t.region != Region::kBlob) return Invalid("plan: tensor region unknown");
  if (!InRange(t.offset, t.bytes, limit)) return Invalid("plan: tensor outside its region", limit, t.offset);
  if (t.name < 0 || (t.name > 0 && t.name >= p.names_bytes)) return Invalid("plan: tensor name offset outside names", p.names_bytes, t.name);
  if (!(t.q.scale > 0.0f) || !(t.q.scale <= FLT_MAX)) return Invalid("plan: tensor scale not positive and finite");
  if (!Within(t.q.zero_point, RangeOf(t.dtype))) return Invalid("plan: tensor zero point outside its dtype", 0, t.q.zero_point);
  return Status::Ok();
}

// A tensor index that must exist; `arena` demands a writable tensor.
Status CheckIndex(const Plan& p, int16_t index, bool arena, DType dtype, const char* what) {
  if (index < 0 || index >= p.tensors.size) return Invalid(what, p.tensors.size, index);
  const TensorDesc& t = p.tensors[index];
  if (arena && t.region != Region::kArena) return Invalid("plan: op output is not an arena tensor", 0, index);
  if (t.layout != WeightLayout::kPlain)
    return Invalid("plan: packed weights read as a plain tensor (only conv / linear weights may be packed)", 0, index);
  if (t.dtype != dtype) return Invalid("plan: op tensor has the wrong dtype", static_cast<int64_t>(dtype), static_cast<int64_t>(t.dtype));
  return Status::Ok();
}

const TensorDesc& T(const Plan& p, int16_t i) { return p.tensors[i]; }

// An index that is valid with either dtype (int8 op, or int16 residual stream).
Status CheckIndex8or16(const Plan& p, int16_t index, bool arena, const char* what) {
  if (index >= 0 && index < p.tensors.size && p.tensors[index].dtype == DType::kInt16)
    return CheckIndex(p, index, arena, DType::kInt16, what);
  return CheckIndex(p, index, arena, DType::kInt8, what);
}

// A conv's or linear's int8 weights, plain or packed; packed weights need
// an int8 input (16x8 ops have no packed layout).
Status CheckWeights(const Plan& p, int16_t weights, int16_t input, const char* what) {
  if (weights < 0 || weights >= p.tensors.size || p.tensors[weights].layout == WeightLayout::kPlain)
    return CheckIndex(p, weights, false, DType::kInt8, what);
  if (p.tensors[input].dtype != DType::kInt8)
    return Invalid("plan: packed weights need an int8 input (16x8 ops have no packed layout)", 0, weights);
  return Status::Ok();  // CheckPackedTensor checked the rest
}

// Rows/cols of a tensor used as [rows, cols] (rank 1 is one row).
int64_t Cols(const TensorDesc& t) { return t.shape.dims[t.shape.rank - 1]; }
int64_t Rows(const TensorDesc& t) { return t.shape.elements() / Cols(t); }

// An optional int32 bias of `n` entries (kNoTensor: none).
Status CheckBias(const Plan& p, int16_t bias, int64_t n, const char* what) {
  if (bias == kNoTensor) return Status::Ok();
  SQHOI_RETURN_IF_ERROR(CheckIndex(p, bias, false, DType::kInt32, what));
  if (p.tensors[bias].shape.elements() != n) return Invalid(what, n, p.tensors[bias].shape.elements());
  return Status::Ok();
}

Status CheckBlobRange(const Plan& p, int64_t offset, int64_t bytes, const char* what) {
  if (offset % 4 != 0 || !InRange(offset, bytes, p.blob_bytes)) return Invalid(what, p.blob_bytes, offset);
  return Status::Ok();
}

// A fused residual: same shape as the output, and either exactly the
// output's bytes (in place) or disjoint from them; the input never overlaps.
Status CheckConvResidual(const Plan& p, const ConvOp& c) {
  if (c.residual == kNoTensor) return Status::Ok();
  const TensorDesc &r = T(p, c.residual), &out = T(p, c.output), &in = T(p, c.input);
  // The residual has the output's type (an int16 output: 16x8).
  SQHOI_RETURN_IF_ERROR(CheckIndex(p, c.residual, false, out.dtype, "conv: residual index (the output's dtype)"));
  if (!(r.shape == out.shape)) return Invalid("conv: residual shape differs from output", out.bytes, r.bytes);
  if (c.residual_left_shift < 0 || c.residual_left_shift > 24)
    return Invalid("conv: residual left_shift not in 0..24", 20, c.residual_left_shift);
  if (out.dtype == DType::kInt16 ? c.conv_zero_point != 0 : (c.conv_zero_point < -128 || c.conv_zero_point > 127))
    return Invalid("conv: conv_zero_point outside int8 (or not 0 for an int16 output)", 0, c.conv_zero_point);
  SQHOI_RETURN_IF_ERROR(CheckRequant(c.conv_scale, "conv: residual conv_scale multiplier or shift invalid"));
  SQHOI_RETURN_IF_ERROR(CheckRequant(c.residual_scale, "conv: residual_scale multiplier or shift invalid"));
  SQHOI_RETURN_IF_ERROR(CheckRequant(c.sum_scale, "conv: residual sum_scale multiplier or shift invalid"));
  const auto overlap = [](const TensorDesc& a, const TensorDesc& b) {
    return a.region == b.region && a.offset < b.offset + b.bytes && b.offset < a.offset + a.bytes;
  };
  if (overlap(r, out) && !(r.region == out.region && r.offset == out.offset))
    return Invalid("conv: residual partly overlaps the output", out.offset, r.offset);
  if (overlap(in, out)) return Invalid("conv: input overlaps the output of a fused residual conv", out.offset, in.offset);
  return Status::Ok();
}

Status CheckOp(const Plan& p, const ConvOp& c) {
  // int8 or int16 (16x8) input and output; int16 tensors are symmetric.
  SQHOI_RETURN_IF_ERROR(CheckIndex8or16(p, c.input, false, "conv: input index"));
  SQHOI_RETURN_IF_ERROR(CheckIndex8or16(p, c.output, true, "conv: output index"));
  if (T(p, c.input).dtype == DType::kInt16 && (T(p, c.input).q.zero_point != 0 || c.pad_values_offset != -1))
    return Invalid("conv: an int16 input needs zero point 0 and no pad values", 0, T(p, c.input).q.zero_point);
  if (T(p, c.output).dtype == DType::kInt16 && T(p, c.output).q.zero_point != 0)
    return Invalid("conv: an int16 output needs zero point 0", 0, T(p, c.output).q.zero_point);
  SQHOI_RETURN_IF_ERROR(CheckWeights(p, c.weights, c.input, "conv: weights index"));
  const Shape& in = T(p, c.input).shape;
  const Shape& w = T(p, c.weights).shape;
  const Shape& out = T(p, c.output).shape;
  if (in.rank != 3 || w.rank != 4 || out.rank != 3) return Invalid("conv: shapes must be [H,W,C], [O,KH,KW,C], [H,W,O]");
  if (w[3] != in[2]) return Invalid("conv: weight input channels", in[2], w[3]);
  if (out[2] != w[0]) return Invalid("conv: output channels", w[0], out[2]);
  SQHOI_RETURN_IF_ERROR(CheckBias(p, c.bias, w[0], "conv: bias index or length"));
  if (c.pad_values_offset != -1 && !InRange(c.pad_values_offset, in[2], p.blob_bytes))
    return Invalid("conv: pad values outside blob", p.blob_bytes, c.pad_values_offset);
  if (c.stride_h < 1 || c.stride_w < 1 || c.pad_top < 0 || c.pad_left < 0) return Invalid("conv: stride or padding");
  if (c.pad_top >= w[1] || c.pad_left >= w[2]) return Invalid("conv: padding not below kernel size");
  // PyTorch's symmetric padding: out = (in + 2 pad - kernel) / stride + 1.
  // In int64: in + 2 pad overflows int32 for pads near INT32_MAX.
  int64_t out_h = (int64_t{in[0]} + 2 * int64_t{c.pad_top} - w[1]) / c.stride_h + 1;
  int64_t out_w = (int64_t{in[1]} + 2 * int64_t{c.pad_left} - w[2]) / c.stride_w + 1;
  if (c.pool_kernel_h != 0) {  // a fused max pool: the output is pooled
    if (out_h < 1 || out_w < 1) return Invalid("conv: filter larger than the padded input");
    if (c.residual != kNoTensor) return Invalid("conv: a fused max pool and a fused residual together");
    if (c.pool_kernel_h < 1 || c.pool_kernel_w < 1 || c.pool_stride_h < 1 || c.pool_stride_w < 1 ||
        c.pool_pad_top < 0 || c.pool_pad_left < 0 || c.pool_pad_top >= c.pool_kernel_h ||
        c.pool_pad_left >= c.pool_kernel_w)
      return Invalid("conv: fused max pool kernel, stride or padding");
    if (out_h + 2 * c.pool_pad_top < c.pool_kernel_h || out_w + 2 * c.pool_pad_left < c.pool_kernel_w)
      return Invalid("conv: fused max pool larger than the padded conv result");
    out_h = (out_h + 2 * int64_t{c.pool_pad_top} - c.pool_kernel_h) / c.pool_stride_h + 1;
    out_w = (out_w + 2 * int64_t{c.pool_pad_left} - c.pool_kernel_w) / c.pool_stride_w + 1;
    if (c.pool_stripe_rows < 1 || c.pool_stripe_rows > out_h)
      return Invalid("conv: fused max pool stripe rows not in [1, pooled height]", out_h, c.pool_stripe_rows);
  }
  if (out[0] != out_h) return Invalid("conv: output height", out_h, out[0]);
  if (out[1] != out_w) return Invalid("conv: output width", out_w, out[1]);
  SQHOI_RETURN_IF_ERROR(CheckRequantTable(p, c.requant_offset, w[0], false,
                                          "conv: requantizers outside blob, or an entry's multiplier or shift invalid"));
  SQHOI_RETURN_IF_ERROR(CheckAct(c.act, T(p, c.output).dtype, "conv: activation range outside the output dtype or min > max"));
  return CheckConvResidual(p, c);
}

Status CheckOp(const Plan& p, const MaxPoolOp& m) {
  SQHOI_RETURN_IF_ERROR(CheckIndex8or16(p, m.input, false, "max_pool: input index"));
  SQHOI_RETURN_IF_ERROR(CheckIndex(p, m.output, true, T(p, m.input).dtype, "max_pool: output index (the input's dtype)"));
  const Shape& in = T(p, m.input).shape;
  const Shape& out = T(p, m.output).shape;
  if (in.rank != 3 || out.rank != 3 || in[2] != out[2]) return Invalid("max_pool: shapes must be [H,W,C] with equal C");
  if (m.kernel_h < 1 || m.kernel_w < 1 || m.stride_h < 1 || m.stride_w < 1 || m.pad_top < 0 || m.pad_left < 0 ||
      m.pad_top >= m.kernel_h || m.pad_left >= m.kernel_w)
    return Invalid("max_pool: kernel, stride or padding");
  const int64_t out_h = (int64_t{in[0]} + 2 * int64_t{m.pad_top} - m.kernel_h) / m.stride_h + 1;
  const int64_t out_w = (int64_t{in[1]} + 2 * int64_t{m.pad_left} - m.kernel_w) / m.stride_w + 1;
  if (out[0] != out_h) return Invalid("max_pool: output height", out_h, out[0]);
  if (out[1] != out_w) return Invalid("max_pool: output width", out_w, out[1]);
  return Status::Ok();
}

Status CheckOp(const Plan& p, const AddOp& a) {
  SQHOI_RETURN_IF_ERROR(CheckIndex8or16(p, a.input1, false, "add: input1 index"));
  SQHOI_RETURN_IF_ERROR(CheckIndex8or16(p, a.input2, false, "add: input2 index"));
  SQHOI_RETURN_IF_ERROR(CheckIndex8or16(p, a.output, true, "add: output index"));
  const DType d1 = T(p, a.input1).dtype, d2 = T(p, a.input2).dtype, out = T(p, a.output).dtype;
  if (out == DType::kInt8 && (d1 != DType::kInt8 || d2 != DType::kInt8))
    return Invalid("add: an int8 output needs int8 inputs");
  if (out == DType::kInt16 && d1 == DType::kInt8 && d2 == DType::kInt16)
    return Invalid("add: int8 + int16 must list the int16 input first");
  const int64_t n = T(p, a.output).shape.elements();
  if (T(p, a.input1).shape.elements() != n) return Invalid("add: input1 elements", n, T(p, a.input1).shape.elements());
  if (T(p, a.input2).shape.elements() != n) return Invalid("add: input2 elements", n, T(p, a.input2).shape.elements());
  if (a.left_shift < 0 || a.left_shift > 24) return Invalid("add: left_shift not in 0..24", 20, a.left_shift);
  SQHOI_RETURN_IF_ERROR(CheckRequant(a.input1_scale, "add: input1_scale multiplier or shift invalid"));
  SQHOI_RETURN_IF_ERROR(CheckRequant(a.input2_scale, "add: input2_scale multiplier or shift invalid"));
  SQHOI_RETURN_IF_ERROR(CheckRequant(a.output_scale, "add: output_scale multiplier or shift invalid"));
  return CheckAct(a.act, out, "add: activation range outside the output dtype or min > max");
}

Status CheckOp(const Plan& p, const MeanRowsOp& m) {
  SQHOI_RETURN_IF_ERROR(CheckIndex8or16(p, m.input, false, "mean: input index"));
  SQHOI_RETURN_IF_ERROR(CheckIndex8or16(p, m.output, true, "mean: output index"));
  if (T(p, m.input).dtype == DType::kInt8 && T(p, m.output).dtype == DType::kInt16)
    return Invalid("mean: an int8 input needs an int8 output");
  if (T(p, m.output).shape.elements() != Cols(T(p, m.input)))
    return Invalid("mean: output length != input columns", Cols(T(p, m.input)), T(p, m.output).shape.elements());
  return CheckRequant(m.scale, "mean: scale multiplier or shift invalid");
}

Status CheckOp(const Plan& p, const LinearOp& l) {
  SQHOI_RETURN_IF_ERROR(CheckIndex8or16(p, l.input, false, "linear: input index"));
  if (T(p, l.input).dtype == DType::kInt16 && T(p, l.input).q.zero_point != 0)
    return Invalid("linear: an int16 input needs zero point 0", 0, T(p, l.input).q.zero_point);
  SQHOI_RETURN_IF_ERROR(CheckIndex8or16(p, l.output, true, "linear: output index"));
  SQHOI_RETURN_IF_ERROR(CheckWeights(p, l.weights, l.input, "linear: weights index"));
  const Shape& w = T(p, l.weights).shape;
  if (w.rank != 2) return Invalid("linear: weights must be [out, in]", 2, w.rank);
  if (Cols(T(p, l.input)) != w[1]) return Invalid("linear: input width", w[1], Cols(T(p, l.input)));
  if (Cols(T(p, l.output)) != w[0]) return Invalid("linear: output width", w[0], Cols(T(p, l.output)));
  if (Rows(T(p, l.output)) != Rows(T(p, l.input))) return Invalid("linear: rows", Rows(T(p, l.input)), Rows(T(p, l.output)));
  SQHOI_RETURN_IF_ERROR(CheckBias(p, l.bias, w[0], "linear: bias index or length"));
  SQHOI_RETURN_IF_ERROR(CheckRequantTable(p, l.requant_offset, w[0], false,
                                          "linear: requantizers outside blob, or an entry's multiplier or shift invalid"));
  return CheckAct(l.act, T(p, l.output).dtype, "linear: activation range outside the output dtype or min > max");
}

Status CheckOp(const Plan& p, const LayerNormOp& l) {
  SQHOI_RETURN_IF_ERROR(CheckIndex8or16(p, l.input, false, "layer_norm: input index"));
  SQHOI_RETURN_IF_ERROR(CheckIndex(p, l.output, true, DType::kInt8, "layer_norm: output index"));
  const int64_t cols = Cols(T(p, l.input));
  if (!(T(p, l.output).shape == T(p, l.input).shape)) return Invalid("layer_norm: output shape != input shape");
  if (cols > ref::kLayerNormMaxChannels) return Invalid("layer_norm: too many channels", ref::kLayerNormMaxChannels, cols);
  SQHOI_RETURN_IF_ERROR(CheckRequantTable(p, l.channel_scale_offset, cols, true,
                                          "layer_norm: channel scales outside blob, or an entry's multiplier or shift invalid"));
  SQHOI_RETURN_IF_ERROR(CheckBlobRange(p, l.channel_bias_offset, cols * 4, "layer_norm: channel biases outside blob"));
  if (l.eps_term < 0 || l.eps_term > (int64_t{1} << 62)) return Invalid("layer_norm: eps_term not in [0, 2^62]", 0, l.eps_term);
  if (l.gamma != kNoTensor && (l.gamma < 0 || l.gamma >= p.tensors.size || T(p, l.gamma).offset != l.channel_scale_offset))
    return Invalid("layer_norm: gamma tensor is not the channel scale entry", l.channel_scale_offset, l.gamma);
  if (l.beta != kNoTensor && (l.beta < 0 || l.beta >= p.tensors.size || T(p, l.beta).offset != l.channel_bias_offset))
    return Invalid("layer_norm: beta tensor is not the channel bias entry", l.channel_bias_offset, l.beta);
  return Status::Ok();
}

Status CheckOp(const Plan& p, const AttentionOp& a) {
  SQHOI_RETURN_IF_ERROR(CheckIndex(p, a.q, false, DType::kInt8, "attention: q index"));
  SQHOI_RETURN_IF_ERROR(CheckIndex(p, a.k, false, DType::kInt8, "attention: k index"));
  SQHOI_RETURN_IF_ERROR(CheckIndex(p, a.v, false, DType::kInt8, "attention: v index"));
  SQHOI_RETURN_IF_ERROR(CheckIndex(p, a.output, true, DType::kInt8, "attention: output index"));
  SQHOI_RETURN_IF_ERROR(CheckIndex(p, a.scratch, true, DType::kUInt8, "attention: scratch index"));
  const TensorDesc &q = T(p, a.q), &k = T(p, a.k), &v = T(p, a.v), &o = T(p, a.output);
  const int64_t d = Cols(q);
  if (Cols(k) != d || Cols(v) != d || Cols(o) != d) return Invalid("attention: q, k, v, output widths differ", d);
  if (Rows(k) != Rows(v)) return Invalid("attention: k and v rows differ", Rows(k), Rows(v));
  if (Rows(o) != Rows(q)) return Invalid("attention: output rows != q rows", Rows(q), Rows(o));
  if (a.heads < 1 || d % a.heads != 0) return Invalid("attention: heads must divide d", d, a.heads);
  if (a.probs != DType::kUInt8 && a.probs != DType::kInt16) return Invalid("attention: probs must be uint8 or int16");
  if (a.scores != DType::kInt8 && a.scores != DType::kInt16) return Invalid("attention: scores must be int8 or int16");
  const int64_t need =
      AttentionScratchBytes(static_cast<int32_t>(Rows(q)), static_cast<int32_t>(Rows(k)), a.scores, a.probs);
  if (T(p, a.scratch).bytes < need) return Invalid("attention: scratch too small", need, T(p, a.scratch).bytes);
  if (T(p, a.scratch).offset % 2 != 0) return Invalid("attention: scratch not 2-byte aligned");
  if (a.mask.kind > MaskKind::kSegmentPadding) return Invalid("attention: mask kind unknown");
  if (a.mask.offset < 0 || a.mask.window < 1) return Invalid("attention: mask offset or window");
  if (a.mask.kind == MaskKind::kBlock && a.mask.offset != 0) return Invalid("attention: block mask needs offset 0", 0, a.mask.offset);
  if (a.mask.offset > Rows(k) || a.mask.window > Rows(k))
    return Invalid("attention: mask offset or window above the key count", Rows(k), a.mask.offset > Rows(k) ? a.mask.offset : a.mask.window);
  if (!Within(a.score_zero_point, RangeOf(a.scores)) || (a.scores == DType::kInt16 && a.score_zero_point != 0))
    return Invalid("attention: score_zero_point outside the scores dtype (int16 scores: 0)", 0, a.score_zero_point);
  SQHOI_RETURN_IF_ERROR(CheckRequant(a.score_scale, "attention: score_scale multiplier or shift invalid"));
  SQHOI_RETURN_IF_ERROR(CheckRequant(a.output_scale, "attention: output_scale multiplier or shift invalid"));
  const Requantizer& ls = a.softmax_logit_scale;
  if (ls.multiplier < (int32_t{1} << 30) || !ValidRequant(ls))  // QuantizeMultiplier of a positive scale
    return Invalid("attention: softmax_logit_scale needs multiplier in [2^30, 2^31) and shift in [-31, 30]",
                   int64_t{1} << 30, ls.multiplier);
  return Status::Ok();
}

Status CheckOp(const Plan& p, const ConcatOp& c) {
  SQHOI_RETURN_IF_ERROR(CheckIndex8or16(p, c.output, true, "concat: output index"));
  const bool wide = T(p, c.output).dtype == DType::kInt16;
  int64_t total = 0;
  int used = 0;
  while (used < kConcatMaxInputs && c.inputs[used] != kNoTensor) ++used;
  for (int i = 0; i < used; ++i) {
    SQHOI_RETURN_IF_ERROR(wide ? CheckIndex8or16(p, c.inputs[i], false, "concat: input index")
                               : CheckIndex(p, c.inputs[i], false, DType::kInt8, "concat: input index"));
    SQHOI_RETURN_IF_ERROR(CheckRequant(c.input_scales[i], "concat: an input scale's multiplier or shift invalid"));
    total += T(p, c.inputs[i]).shape.elements();
  }
  for (int i = used; i < kConcatMaxInputs; ++i)
    if (c.inputs[i] != kNoTensor) return Invalid("concat: an input after an unused (kNoTensor) one", kNoTensor, c.inputs[i]);
  if (total != T(p, c.output).shape.elements())
    return Invalid("concat: input elements != output elements", T(p, c.output).shape.elements(), total);
  return Status::Ok();
}

Status CheckOp(const Plan& p, const LutOp& l) {
  SQHOI_RETURN_IF_ERROR(CheckIndex8or16(p, l.input, false, "lut: input index"));
  if (T(p, l.input).dtype == DType::kInt16 && T(p, l.input).q.zero_point != 0)
    return Invalid("lut: an int16 input must be symmetric", 0, T(p, l.input).q.zero_point);
  SQHOI_RETURN_IF_ERROR(CheckIndex(p, l.output, true, DType::kInt8, "lut: output index"));
  if (T(p, l.output).shape.elements() != T(p, l.input).shape.elements()) return Invalid("lut: output elements != input");
  if (l.channels < 1 || Cols(T(p, l.input)) % l.channels != 0 || (l.channels > 1 && Cols(T(p, l.input)) != l.channels))
    return Invalid("lut: channels must be 1 or the last dimension", Cols(T(p, l.input)), l.channels);
  if (!InRange(l.table_offset, int64_t{l.channels} * 256, p.blob_bytes)) return Invalid("lut: table outside blob", p.blob_bytes, l.table_offset);
  return Status::Ok();
}

// The checks every row gets from its schema, before the per-kind CheckOp:
// each tensor-role field is kNoTensor or a tensor, and a written one
// (kWrite, kScratch) an arena tensor; each blob offset -1 or inside the
// blob; each name offset inside the names. CheckOp then demands the
// tensors its kind needs and checks their dtypes and shapes.
template <typename Row>
Status CheckFields(const Plan& p, const Row& row) {
  Status status = Status::Ok();
  const auto fail = [&](const Status& s) {
    if (status.ok()) status = s;
  };
  ForEachField(row, [&](auto field, const auto& value) {
    constexpr FieldRole role = decltype(field)::role;
    if constexpr (IsTensorRole(role)) {
      ForEachTensorIndex(value, [&](int16_t t) {
        if (t == kNoTensor) return;
        if (t < 0 || t >= p.tensors.size) return fail(Invalid("plan: op tensor index outside the tensor table", p.tensors.size, t));
        if (role != FieldRole::kRead && p.tensors[t].region != Region::kArena)
          fail(Invalid("plan: op output is not an arena tensor", 0, t));
      });
    } else if constexpr (role == FieldRole::kBlobOffset) {
      if (value < -1 || value > p.blob_bytes) fail(Invalid("plan: op blob offset outside the blob", p.blob_bytes, value));
    } else if constexpr (role == FieldRole::kName) {
      if (value < 0 || (value > 0 && value >= p.names_bytes)) fail(Invalid("plan: name offset outside names", p.names_bytes, value));
    }
  });
  return status;
}

// One row of T's table: its schema's field checks, then its kind's CheckOp.
template <typename T>
Status CheckRow(const Plan& p, const T& row) {
  static_assert(requires { { CheckOp(p, row) } -> std::same_as<Status>; },
                "every op kind of runtime/op_schema.hpp needs Status CheckOp(const Plan&, const Params&)");
  SQHOI_RETURN_IF_ERROR(CheckFields(p, row));
  return CheckOp(p, row);
}

int32_t TableSize(const Plan& p, OpKind kind) {
  return VisitOpKind(kind, -1, [&]<typename T>(KindTag<T>) { return PlanTable<T>(p).size; });
}

// Each kind's table present. With `rows`, every row checked too, also one
// no op runs (CheckOps has already named the op of any row an op runs).
Status CheckTables(const Plan& p, bool rows) {
  Status status = Status::Ok();
  ForEachOpKind([&]<typename T>(KindTag<T>) {
    const Table<T>& table = PlanTable<T>(p);
    if (status.ok() && (table.size < 0 || (table.size > 0 && table.data == nullptr)))
      status = Invalid("plan: op table missing", 0, static_cast<int64_t>(OpTraits<T>::kind));
    for (int32_t i = 0; rows && status.ok() && i < table.size; ++i) status = CheckRow(p, table[i]);
  });
  return status;
}

// Each op of a list (`first` = its position in frame ops then clip ops) and
// the row it runs; an error names the op (Status::AtOp).
Status CheckOps(const Plan& p, const Table<Op>& ops, int32_t first) {
  if (ops.size < 0 || (ops.size > 0 && ops.data == nullptr)) return Invalid("plan: op list missing");
  for (int32_t i = 0; i < ops.size; ++i) {
    const Op& op = ops[i];
    const auto at = [&](const Status& s) {
      const bool named = op.name >= 0 && op.name < p.names_bytes;
      return s.AtOp(first + i, named ? p.names + op.name : nullptr);
    };
    const int32_t n = TableSize(p, op.kind);
    if (n < 0) return at(Invalid("plan: op kind unknown", 0, static_cast<int64_t>(op.kind)));
    if (op.index < 0 || op.index >= n) return at(Invalid("plan: op index outside its kind's table", n, op.index));
    Status s = CheckFields(p, op);  // scratch: an arena tensor
    if (s.ok() && op.scratch != kNoTensor) {
      s = CheckIndex(p, op.scratch, true, DType::kUInt8, "plan: op scratch index (arena uint8)");
      if (s.ok() && T(p, op.scratch).offset % kPlanAlignment != 0)
        s = Invalid("plan: op scratch not 64-byte aligned", 0, T(p, op.scratch).offset);
    }
    if (s.ok()) s = VisitOp(p, op, Invalid("plan: op kind unknown"), [&](const auto& row) { return CheckRow(p, row); });
    if (!s.ok()) return at(s);
  }
  return Status::Ok();
}

bool Overlap(int64_t a, int64_t a_bytes, int64_t b, int64_t b_bytes) { return a < b + b_bytes && b < a + a_bytes; }

Status CheckIo(const Plan& p) {
  const ModelConfig& c = p.config;
  SQHOI_RETURN_IF_ERROR(CheckIndex(p, p.frame_input, true, DType::kInt8, "plan: frame_input index"));
  // Frame features int8, or int16 (16x8 backbone, symmetric); the clip input has their type.
  SQHOI_RETURN_IF_ERROR(CheckIndex8or16(p, p.frame_output, true, "plan: frame_output index"));
  SQHOI_RETURN_IF_ERROR(CheckIndex(p, p.clip_input, true, T(p, p.frame_output).dtype, "plan: clip_input index (frame_output's dtype)"));
  if (T(p, p.frame_output).dtype == DType::kInt16 && T(p, p.frame_output).q.zero_point != 0)
    return Invalid("plan: int16 frame features need zero point 0", 0, T(p, p.frame_output).q.zero_point);
  if (!(T(p, p.frame_input).shape == MakeShape(c.image_height, c.image_width, 3)))
    // In pixels: H * W * 3 overflows int64 for a config's sizes near INT32_MAX (found by fuzz_plan).
    return Invalid("plan: frame_input must be [H, W, 3] (expected, found: pixels)", int64_t{c.image_height} * c.image_width,
                   T(p, p.frame_input).bytes / 3);
  if (T(p, p.frame_output).shape.elements() != c.d_model)
    return Invalid("plan: frame_output must be [d]", c.d_model, T(p, p.frame_output).shape.elements());
  if (!(T(p, p.clip_input).shape == MakeShape(c.frames, c.d_model))) return Invalid("plan: clip_input must be [T, d]");
  const QuantParams &fq = T(p, p.frame_output).q, &cq = T(p, p.clip_input).q;
  if (fq.scale != cq.scale || fq.zero_point != cq.zero_point) return Invalid("plan: clip_input quant != frame_output quant");
  struct Output { int16_t index; int64_t elements; const char* what; };
  const Output outputs[] = {
      {p.action_logits, c.actions, "plan: action_logits index or length"},
      {p.verb_logits, c.verbs, "plan: verb_logits index or length"},
      {p.noun_logits, c.nouns, "plan: noun_logits index or length"},
      {p.theta_raw, kThetaSize, "plan: theta_raw index or length"},  // int8 or int16
      {p.hand_params, int64_t{c.frames} * 2 * kHandParamsPerHand, "plan: hand_params index or length"},
  };
  for (const Output& o : outputs) {
    SQHOI_RETURN_IF_ERROR(o.index == p.hand_params || o.index == p.theta_raw ? CheckIndex8or16(p, o.index, true, o.what)
                                                   : CheckIndex(p, o.index, true, DType::kInt8, o.what));
    if (T(p, o.index).shape.elements() != o.elements) return Invalid(o.what, o.elements, T(p, o.index).shape.elements());
  }
  return Status::Ok();
}

Status CheckRing(const Plan& p) {
  if (p.ring_offset < 0 || p.ring_offset % kPlanAlignment != 0) return Invalid("plan: ring offset not 64-byte aligned", 0, p.ring_offset);
  const int64_t feature_bytes = p.frame_output >= 0 && p.frame_output < p.tensors.size ? T(p, p.frame_output).bytes : 0;
  if (p.ring_slot_bytes < feature_bytes || p.ring_slot_bytes < p.config.d_model)
    return Invalid("plan: ring slot bytes below the frame feature's bytes", feature_bytes, p.ring_slot_bytes);
  if (p.ring_slot_bytes > p.arena_bytes / p.config.frames)  // frames >= 1 (ValidatePlan)
    return Invalid("plan: ring outside the arena", p.arena_bytes, p.ring_slot_bytes);
  const int64_t ring_bytes = int64_t{p.config.frames} * p.ring_slot_bytes;
  if (!InRange(p.ring_offset, ring_bytes, p.arena_bytes)) return Invalid("plan: ring outside the arena", p.arena_bytes, p.ring_offset);
  for (int32_t i = 0; i < p.tensors.size; ++i) {
    const TensorDesc& t = p.tensors[i];
    if (t.region == Region::kArena && Overlap(t.offset, t.bytes, p.ring_offset, ring_bytes))
      return Invalid("plan: an arena tensor overlaps the ring", p.ring_offset, i);
  }
  return Status::Ok();
}

}  // namespace

Status ValidatePlan(const Plan& p) {
  if (p.version != kPlanVersion) return Invalid("plan: version mismatch", kPlanVersion, p.version);
  if (FindTarget(p.target) == nullptr) return Invalid("plan: target unknown", 0, static_cast<int64_t>(p.target));
  const ModelConfig& c = p.config;
  if (c.frames < 1 || c.window < 1 || int64_t{c.segments} * c.window != c.frames)
    return Invalid("plan: config frames != segments * window", c.frames, int64_t{c.segments} * c.window);
  if (c.image_height < 1 || c.image_width < 1 || c.d_model < 1) return Invalid("plan: config image size or d_model");
  if (c.verbs < 1 || c.verbs > kMaxClasses) return Invalid("plan: config verbs not in 1..kMaxClasses", kMaxClasses, c.verbs);
  if (c.nouns < 1 || c.nouns > kMaxClasses) return Invalid("plan: config nouns not in 1..kMaxClasses", kMaxClasses, c.nouns);
  if (c.actions < 1 || c.actions > kMaxClasses) return Invalid("plan: config actions not in 1..kMaxClasses", kMaxClasses, c.actions);
  if (p.arena_bytes < 0 || p.blob_bytes < 0) return Invalid("plan: negative arena or blob size");
  if (p.blob_bytes > 0 && p.blob == nullptr) return Invalid("plan: blob missing");
  if (p.names_bytes < 0 || (p.names_bytes > 0 && p.names == nullptr)) return Invalid("plan: names missing");
  if (p.names_bytes > 0 && p.names[p.names_bytes - 1] != '\0') return Invalid("plan: names not NUL-terminated");
  if (p.tensors.size < 1 || p.tensors.data == nullptr || p.tensors.size > 32767) return Invalid("plan: tensor table missing or too large");
  for (int32_t i = 0; i < p.tensors.size; ++i) {
    const Status s = CheckTensor(p, p.tensors[i]);
    if (!s.ok()) return Status::Error(s.code, s.message, s.expected, i);  // found = tensor index
  }
  SQHOI_RETURN_IF_ERROR(CheckTables(p, false));
  SQHOI_RETURN_IF_ERROR(CheckOps(p, p.frame_ops, 0));
  SQHOI_RETURN_IF_ERROR(CheckOps(p, p.clip_ops, p.frame_ops.size));
  SQHOI_RETURN_IF_ERROR(CheckTables(p, true));
  SQHOI_RETURN_IF_ERROR(CheckIo(p));
  return CheckRing(p);
}

}  // namespace sqhoi
