#include "runtime/op_runner.hpp"

#include <concepts>
#include <cstring>

#include "kernels/kernels.hpp"
#include "kernels/quant.hpp"
#include "runtime/target.hpp"

namespace sqhoi {
namespace {

const int8_t* In8(const Plan& p, const uint8_t* arena, int16_t i) {
  return reinterpret_cast<const int8_t*>(TensorBytes(p, arena, i));
}
int8_t* Out8(const Plan& p, uint8_t* arena, int16_t i) { return reinterpret_cast<int8_t*>(ArenaBytes(p, arena, i)); }
const int16_t* In16(const Plan& p, const uint8_t* arena, int16_t i) {
  return reinterpret_cast<const int16_t*>(TensorBytes(p, arena, i));
}
int16_t* Out16(const Plan& p, uint8_t* arena, int16_t i) { return reinterpret_cast<int16_t*>(ArenaBytes(p, arena, i)); }
bool Wide(const Plan& p, int16_t i) { return p.tensors[i].dtype == DType::kInt16; }
template <typename T>
const T* Blob(const Plan& p, int64_t offset) {
  return reinterpret_cast<const T*>(p.blob + offset);
}

int32_t Cols(const TensorDesc& t) { return t.shape.dims[t.shape.rank - 1]; }
int32_t Rows(const TensorDesc& t) { return static_cast<int32_t>(t.shape.elements() / Cols(t)); }
Shape Nhwc(const Shape& hwc) { return MakeShape(1, hwc[0], hwc[1], hwc[2]); }
ref::ActivationRange Act(const ActRange& a) { return {a.min, a.max}; }

// What every op's Run gets besides its params (one signature for every kind,
// so RunOp can call Run for whichever kind an op has).
struct RunArgs {
  const Plan& plan;
  int32_t index;  // of the params in their kind's table
  uint8_t* arena;
  int32_t valid;  // present frames of the clip (attention masks)
  const kernels::KernelContext& kernel;  // this op's scratch and the parallel-for
};

TensorView<const int32_t> Bias(const Plan& p, const uint8_t* arena, int16_t bias) {
  if (bias == kNoTensor) return {};
  return {reinterpret_cast<const int32_t*>(TensorBytes(p, arena, bias)), p.tensors[bias].shape};
}

bool Packed(const Plan& p, int16_t weights) { return p.tensors[weights].layout != WeightLayout::kPlain; }

// Packed weights in the blob, read in place (the plan's own bias and input
// zero point were folded in by codegen; the view carries them for validation).
Status PackedWeights(const Plan& p, const uint8_t* arena, int16_t weights, int16_t bias, int16_t input,
                     kernels::PackedConv2dFilter* out) {
  const TensorDesc& w = p.tensors[weights];
  return kernels::PackedConv2dFilterAt(LayoutVariant(w.layout), WeightsAsFilter(w.shape), Bias(p, arena, bias),
                                       p.tensors[input].q.zero_point, TensorBytes(p, arena, weights), w.bytes, out);
}

// A conv's fused max pool (ConvOp::pool_kernel_h > 0) as the kernel takes it.
kernels::MaxPoolStripes FusedPool(const ConvOp& c, bool wide_output) {
  kernels::MaxPoolStripes s;
  s.pool.filter_h = c.pool_kernel_h;
  s.pool.filter_w = c.pool_kernel_w;
  s.pool.stride_h = c.pool_stride_h;
  s.pool.stride_w = c.pool_stride_w;
  s.pool.padding = {c.pool_pad_top, c.pool_pad_left, c.pool_pad_top, c.pool_pad_left};
  s.pool.activation = wide_output ? ref::FullRange<int16_t>() : ref::FullRange<int8_t>();
  s.stripe_rows = c.pool_stripe_rows;
  return s;
}

template <typename TIn, typename TOut>
Status RunConvAs(const Plan& p, int32_t index, uint8_t* arena, const kernels::KernelContext& kernel) {
  const ConvOp& c = p.convs[index];
  const TensorDesc &in = p.tensors[c.input], &out = p.tensors[c.output], &w = p.tensors[c.weights];
  ref::Conv2dParams params;
  params.stride_h = c.stride_h;
  params.stride_w = c.stride_w;
  params.padding = {c.pad_top, c.pad_left, c.pad_top, c.pad_left};
  params.activation = Act(c.act);
  ref::Conv2dQuant quant;
  quant.input_zero_point = in.q.zero_point;
  quant.output_zero_point = c.residual != kNoTensor ? c.conv_zero_point : out.q.zero_point;
  quant.output_requant = Blob<Requantizer>(p, c.requant_offset);
  quant.pad_values = c.pad_values_offset >= 0 ? Blob<int8_t>(p, c.pad_values_offset) : nullptr;
  const TensorView<const TIn> input{reinterpret_cast<const TIn*>(TensorBytes(p, arena, c.input)), Nhwc(in.shape)};
  const TensorView<TOut> output{reinterpret_cast<TOut*>(ArenaBytes(p, arena, c.output)), Nhwc(out.shape)};
  ref::Conv2dResidualT<TOut> residual;
  const ref::Conv2dResidualT<TOut>* fused = nullptr;
  if (c.residual != kNoTensor) {
    const TensorDesc& r = p.tensors[c.residual];
    residual.input = {reinterpret_cast<const TOut*>(TensorBytes(p, arena, c.residual)), Nhwc(r.shape)};
    residual.quant = {c.conv_zero_point, r.q.zero_point, out.q.zero_point, c.residual_left_shift,
                      c.conv_scale, c.residual_scale, c.sum_scale};
    fused = &residual;
  }
  const bool pooled = c.pool_kernel_h != 0;  // a fused max pool (never with a residual)
  const kernels::MaxPoolStripes stripes = FusedPool(c, sizeof(TOut) == 2);
  if (Packed(p, c.weights)) {
    kernels::PackedConv2dFilter filter;
    SQHOI_RETURN_IF_ERROR(PackedWeights(p, arena, c.weights, c.bias, c.input, &filter));
    return pooled ? kernels::Conv2dMaxPool(kernel, params, quant, input, filter, stripes, output)
                  : kernels::Conv2dPacked(kernel, params, quant, input, filter, fused, output);
  }
  const TensorView<const int8_t> filter{In8(p, arena, c.weights), w.shape};
  const TensorView<const int32_t> bias = Bias(p, arena, c.bias);
  return pooled ? kernels::Conv2dMaxPool(kernel, params, quant, input, filter, bias, stripes, output)
                : kernels::Conv2d(kernel, params, quant, input, filter, bias, fused, output);
}

// int8 -> int8, or 16x8 (ValidatePlan allows int8 -> int16, int16 -> int16, int16 -> int8).
Status Run(const ConvOp& c, const RunArgs& args) {
  const Plan& p = args.plan;
  uint8_t* arena = args.arena;
  const int32_t index = args.index;
  const kernels::KernelContext& kernel = args.kernel;
  const bool in16 = Wide(p, c.input), out16 = Wide(p, c.output);
  if (in16) return out16 ? RunConvAs<int16_t, int16_t>(p, index, arena, kernel)
                         : RunConvAs<int16_t, int8_t>(p, index, arena, kernel);
  return out16 ? RunConvAs<int8_t, int16_t>(p, index, arena, kernel)
               : RunConvAs<int8_t, int8_t>(p, index, arena, kernel);
}

Status Run(const MaxPoolOp& m, const RunArgs& args) {
  const Plan& p = args.plan;
  uint8_t* arena = args.arena;
  ref::MaxPool2dParams params;
  params.filter_h = m.kernel_h;
  params.filter_w = m.kernel_w;
  params.stride_h = m.stride_h;
  params.stride_w = m.stride_w;
  params.padding = {m.pad_top, m.pad_left, m.pad_top, m.pad_left};
  const Shape in = Nhwc(p.tensors[m.input].shape), out = Nhwc(p.tensors[m.output].shape);
  if (Wide(p, m.input)) {
    params.activation = ref::FullRange<int16_t>();
    return kernels::MaxPool2d(args.kernel, params, {In16(p, arena, m.input), in}, {Out16(p, arena, m.output), out});
  }
  return kernels::MaxPool2d(args.kernel, params, {In8(p, arena, m.input), in}, {Out8(p, arena, m.output), out});
}

Status Run(const AddOp& a, const RunArgs& args) {
  const Plan& p = args.plan;
  uint8_t* arena = args.arena;
  const TensorDesc &x = p.tensors[a.input1], &y = p.tensors[a.input2], &out = p.tensors[a.output];
  const ref::AddQuant quant{x.q.zero_point, y.q.zero_point, out.q.zero_point, a.left_shift,
                            a.input1_scale, a.input2_scale, a.output_scale};
  if (!Wide(p, a.output))
    return kernels::Add(args.kernel, quant, Act(a.act), {In8(p, arena, a.input1), out.shape}, {In8(p, arena, a.input2), out.shape},
                        {Out8(p, arena, a.output), out.shape});
  // int16 residual stream (ValidatePlan allows exactly these input pairs).
  const TensorView<int16_t> o{Out16(p, arena, a.output), out.shape};
  if (Wide(p, a.input1) && Wide(p, a.input2))
    return kernels::Add(args.kernel, quant, Act(a.act), {In16(p, arena, a.input1), out.shape}, {In16(p, arena, a.input2), out.shape}, o);
  if (Wide(p, a.input1))
    return kernels::AddMixed(args.kernel, quant, Act(a.act), {In16(p, arena, a.input1), out.shape},
                             {In8(p, arena, a.input2), out.shape}, o);
  return kernels::AddMixed(args.kernel, quant, Act(a.act), {In8(p, arena, a.input1), out.shape},
                           {In8(p, arena, a.input2), out.shape}, o);
}

Status Run(const MeanRowsOp& m, const RunArgs& args) {
  const Plan& p = args.plan;
  uint8_t* arena = args.arena;
  const TensorDesc &in = p.tensors[m.input], &out = p.tensors[m.output];
  const Shape in4 = in.shape.rank == 3 ? Nhwc(in.shape) : MakeShape(1, Rows(in), 1, Cols(in));
  const ref::MeanQuant quant{in.q.zero_point, out.q.zero_point, m.scale};
  const Shape out2 = MakeShape(1, Cols(in));
  if (Wide(p, m.input) && Wide(p, m.output))
    return kernels::GlobalAveragePool(args.kernel, quant, {In16(p, arena, m.input), in4}, {Out16(p, arena, m.output), out2});
  if (Wide(p, m.input))
    return kernels::GlobalAveragePool(args.kernel, quant, {In16(p, arena, m.input), in4}, {Out8(p, arena, m.output), out2});
  return kernels::GlobalAveragePool(args.kernel, quant, {In8(p, arena, m.input), in4}, {Out8(p, arena, m.output), out2});
}

Status Run(const LinearOp& l, const RunArgs& args) {
  const Plan& p = args.plan;
  uint8_t* arena = args.arena;
  const kernels::KernelContext& kernel = args.kernel;
  const TensorDesc &in = p.tensors[l.input], &out = p.tensors[l.output], &w = p.tensors[l.weights];
  const ref::FullyConnectedQuant quant{in.q.zero_point, out.q.zero_point, Blob<Requantizer>(p, l.requant_offset)};
  const Shape out2 = MakeShape(Rows(out), Cols(out));
  if (Wide(p, l.input)) {  // 16x8
    const TensorView<const int16_t> x{In16(p, arena, l.input), MakeShape(Rows(in), Cols(in))};
    if (Wide(p, l.output))
      return kernels::FullyConnected(kernel, {Act(l.act)}, quant, x, {In8(p, arena, l.weights), w.shape},
                                     Bias(p, arena, l.bias), {Out16(p, arena, l.output), out2});
    return kernels::FullyConnected(kernel, {Act(l.act)}, quant, x, {In8(p, arena, l.weights), w.shape},
                                   Bias(p, arena, l.bias), {Out8(p, arena, l.output), out2});
  }
  const TensorView<const int8_t> x{In8(p, arena, l.input), MakeShape(Rows(in), Cols(in))};
  if (Packed(p, l.weights)) {
    kernels::PackedConv2dFilter weights;
    SQHOI_RETURN_IF_ERROR(PackedWeights(p, arena, l.weights, l.bias, l.input, &weights));
    if (Wide(p, l.output))  // an int16 head (hand parameters, theta_raw)
      return kernels::FullyConnectedPacked(kernel, {Act(l.act)}, quant, x, weights,
                                           {Out16(p, arena, l.output), out2});
    return kernels::FullyConnectedPacked(kernel, {Act(l.act)}, quant, x, weights,
                                         {Out8(p, arena, l.output), out2});
  }
  if (Wide(p, l.output))  // an int16 head (hand parameters, theta_raw)
    return kernels::FullyConnected(kernel, {Act(l.act)}, quant, x, {In8(p, arena, l.weights), w.shape},
                                   Bias(p, arena, l.bias), {Out16(p, arena, l.output), out2});
  return kernels::FullyConnected(kernel, {Act(l.act)}, quant, x, {In8(p, arena, l.weights), w.shape},
                                 Bias(p, arena, l.bias), {Out8(p, arena, l.output), out2});
}

Status Run(const LayerNormOp& l, const RunArgs& args) {
  const Plan& p = args.plan;
  uint8_t* arena = args.arena;
  const TensorDesc& in = p.tensors[l.input];
  ref::LayerNormParams params;
  params.channels = Cols(in);
  params.eps_term = l.eps_term;
  params.channel_scale = Blob<Requantizer>(p, l.channel_scale_offset);
  params.channel_bias = Blob<int32_t>(p, l.channel_bias_offset);
  if (Wide(p, l.input))
    return kernels::LayerNorm(args.kernel, params, {Rows(in), Cols(in)}, In16(p, arena, l.input), Out8(p, arena, l.output));
  return kernels::LayerNorm(args.kernel, params, {Rows(in), Cols(in)}, In8(p, arena, l.input), Out8(p, arena, l.output));
}

// One head at a time so scratch is one [Lq, Lk] score and probability matrix.
template <typename Score, typename Prob>
Status RunAttentionHeads(const Plan& p, const AttentionOp& a, uint8_t* arena, int32_t valid,
                         const kernels::KernelContext& kc) {
  const TensorDesc &q = p.tensors[a.q], &k = p.tensors[a.k], &v = p.tensors[a.v], &out = p.tensors[a.output];
  const int32_t lq = Rows(q), lk = Rows(k), d = Cols(q), dh = d / a.heads;
  uint8_t* scratch = ArenaBytes(p, arena, a.scratch);
  Score* scores = reinterpret_cast<Score*>(scratch);
  const int64_t scores_count = int64_t{lq} * lk;
  Prob* probs = reinterpret_cast<Prob*>(scratch + (scores_count * int64_t{sizeof(Score)} + 1) / 2 * 2);

  ref::SoftmaxMask mask;
  mask.valid_keys = VisibleKeys(a.mask, valid, lk);
  mask.window = a.mask.kind == MaskKind::kBlock ? a.mask.window : 0;
  const ref::SoftmaxParams softmax{a.softmax_logit_scale};
  for (int32_t h = 0; h < a.heads; ++h) {
    const ref::MatrixSlices<const int8_t> qh{In8(p, arena, a.q) + h * dh, q.shape.elements() - h * dh, d, 0, q.q.zero_point};
    const ref::MatrixSlices<const int8_t> kh{In8(p, arena, a.k) + h * dh, k.shape.elements() - h * dh, d, 0, k.q.zero_point};
    const ref::MatrixSlices<Score> sc{scores, scores_count, lk, 0, a.score_zero_point};
    SQHOI_RETURN_IF_ERROR((kernels::MatMulABt<int8_t, Score>(kc, {1, lq, lk, dh}, {a.score_scale, ref::FullRange<Score>()}, qh, kh, sc)));
    SQHOI_RETURN_IF_ERROR(kernels::Softmax(kc, softmax, mask, {1, lq, lk}, scores, probs));
    const ref::MatrixSlices<const Prob> ph{probs, scores_count, lk, 0, 0};
    const ref::MatrixSlices<const int8_t> vh{In8(p, arena, a.v) + h * dh, v.shape.elements() - h * dh, d, 0, v.q.zero_point};
    const ref::MatrixSlices<int8_t> oh{Out8(p, arena, a.output) + h * dh, out.shape.elements() - h * dh, d, 0, out.q.zero_point};
    SQHOI_RETURN_IF_ERROR((kernels::MatMulAB<Prob, int8_t>(kc, {1, lq, dh, lk}, {a.output_scale, {}}, ph, vh, oh)));
  }
  return Status::Ok();
}

Status Run(const AttentionOp& a, const RunArgs& args) {
  const Plan& p = args.plan;
  uint8_t* arena = args.arena;
  const int32_t valid = args.valid;
  const bool wide_scores = a.scores == DType::kInt16, wide_probs = a.probs == DType::kInt16;
  if (wide_scores) {
    return wide_probs ? RunAttentionHeads<int16_t, int16_t>(p, a, arena, valid, args.kernel)
                      : RunAttentionHeads<int16_t, uint8_t>(p, a, arena, valid, args.kernel);
  }
  return wide_probs ? RunAttentionHeads<int8_t, int16_t>(p, a, arena, valid, args.kernel)
                    : RunAttentionHeads<int8_t, uint8_t>(p, a, arena, valid, args.kernel);
}

// Requantizes (or copies) one concat input of type TIn into TOut elements at dst.
template <typename TIn, typename TOut>
Status ConcatInput(const kernels::KernelContext& kernel, const TensorDesc& in, const TensorDesc& out,
                   const Requantizer& scale, const uint8_t* src, uint8_t* dst) {
  const Shape flat = MakeShape(static_cast<int32_t>(in.shape.elements()));
  if (sizeof(TIn) == sizeof(TOut) && in.q.scale == out.q.scale && in.q.zero_point == out.q.zero_point) {
    std::memmove(dst, src, static_cast<size_t>(in.bytes));
    return Status::Ok();
  }
  return kernels::Requantize<TIn, TOut>(kernel, {in.q.zero_point, out.q.zero_point, scale},
                                        {reinterpret_cast<const TIn*>(src), flat}, {reinterpret_cast<TOut*>(dst), flat});
}

Status Run(const ConcatOp& c, const RunArgs& args) {
  const Plan& p = args.plan;
  uint8_t* arena = args.arena;
  const TensorDesc& out = p.tensors[c.output];
  uint8_t* dst = ArenaBytes(p, arena, c.output);
  for (int i = 0; i < kConcatMaxInputs && c.inputs[i] != kNoTensor; ++i) {
    const TensorDesc& in = p.tensors[c.inputs[i]];
    const uint8_t* src = TensorBytes(p, arena, c.inputs[i]);
    const Requantizer& s = c.input_scales[i];
    if (!Wide(p, c.output))
      SQHOI_RETURN_IF_ERROR((ConcatInput<int8_t, int8_t>(args.kernel, in, out, s, src, dst)));
    else if (Wide(p, c.inputs[i]))
      SQHOI_RETURN_IF_ERROR((ConcatInput<int16_t, int16_t>(args.kernel, in, out, s, src, dst)));
    else
      SQHOI_RETURN_IF_ERROR((ConcatInput<int8_t, int16_t>(args.kernel, in, out, s, src, dst)));
    dst += in.shape.elements() * DTypeBytes(out.dtype);
  }
  return Status::Ok();
}

template <typename TIn>
Status RunLutOf(const Plan& p, const LutOp& l, const TIn* in, uint8_t* arena, const kernels::KernelContext& kernel) {
  const int8_t* table = Blob<int8_t>(p, l.table_offset);
  int8_t* out = Out8(p, arena, l.output);
  const int32_t n = static_cast<int32_t>(p.tensors[l.output].shape.elements());
  if (l.channels == 1) return kernels::TableLookup(kernel, table, {in, MakeShape(n)}, {out, MakeShape(n)});
  return kernels::TableLookupPerChannel<TIn>(kernel, table, l.channels, {in, MakeShape(n)}, {out, MakeShape(n)});
}

Status Run(const LutOp& l, const RunArgs& args) {
  const Plan& p = args.plan;
  uint8_t* arena = args.arena;
  if (Wide(p, l.input)) return RunLutOf(p, l, In16(p, arena, l.input), arena, args.kernel);
  return RunLutOf(p, l, In8(p, arena, l.input), arena, args.kernel);
}

}  // namespace

// The first kWrite field of the op's params.
int16_t OpOutput(const Plan& p, const Op& op) {
  return VisitOp(p, op, kNoTensor, [](const auto& params) {
    int16_t output = kNoTensor;
    ForEachField(params, [&](auto field, const auto& value) {
      if constexpr (decltype(field)::role == FieldRole::kWrite)
        ForEachTensorIndex(value, [&](int16_t t) { output = output == kNoTensor ? t : output; });
    });
    return output;
  });
}

Status RunOp(const Plan& p, const Op& op, uint8_t* arena, int32_t valid, const OpResources& resources) {
  kernels::KernelContext kernel;
  if (op.scratch != kNoTensor)
    kernel.scratch = ArenaBytes(p, arena, op.scratch), kernel.scratch_bytes = p.tensors[op.scratch].bytes;
  kernel.parallel = resources.parallel;
  const RunArgs args{p, op.index, arena, valid, kernel};
  return VisitOp(p, op, Status::Error(StatusCode::kInvalidArgument, "dispatch: op kind unknown"),
                 [&](const auto& params) {
                   static_assert(requires { { Run(params, args) } -> std::same_as<Status>; },
                                 "every op kind of runtime/op_schema.hpp needs Status Run(const Params&, const RunArgs&)");
                   return Run(params, args);
                 });
}

namespace {

// What every op's ScratchBytes gets besides its params (like RunArgs).
struct ScratchArgs {
  const Plan& plan;
  kernels::KernelVariant variant;
  int32_t tasks;  // parallel conv tasks to plan a slice for
};

kernels::ActivationType TypeOf(const Plan& p, int16_t t) {
  return Wide(p, t) ? kernels::ActivationType::kInt16 : kernels::ActivationType::kInt8;
}

// A fused max pool's: the stripe's conv rows, then the conv's scratch over
// one stripe, which the pool's shares (kernels/conv2d/conv2d_max_pool.hpp).
int64_t ScratchBytes(const ConvOp& c, const ScratchArgs& a) {
  const Plan& p = a.plan;
  const Shape result = ConvResultShape(p, c);
  const kernels::MaxPoolStripes stripes = FusedPool(c, Wide(p, c.output));
  const bool pooled = c.pool_kernel_h != 0;
  const int64_t one = kernels::Conv2dPackedScratchBytes(
      p.tensors[c.weights].shape, pooled ? kernels::Conv2dMaxPoolStripeShape(result, stripes) : result,
      TypeOf(p, c.input), a.variant);  // packed or not: the max
  // A task's slice never exceeds the whole range's (the kernels round each slice up).
  const int64_t conv = a.tasks > 1 && one > 0 ? int64_t{a.tasks} * kernels::RoundUpScratch(one) : one;
  if (!pooled) return conv;
  const int64_t pool = kernels::PoolScratchBytes(a.variant);
  return kernels::RoundUpScratch(kernels::Conv2dMaxPoolStripeBytes(result, TypeOf(p, c.output), stripes)) +
         (conv > pool ? conv : pool);
}

int64_t ScratchBytes(const LinearOp& l, const ScratchArgs& a) {
  const Plan& p = a.plan;
  const TensorDesc& in = p.tensors[l.input];
  const Shape& w = p.tensors[l.weights].shape;
  // An int16 head runs packed only from packed weights (an x86-avx512vnni package).
  if (Wide(p, l.input) || (Wide(p, l.output) && !Packed(p, l.weights)))
    return kernels::FullyConnectedScratchBytes(w, TypeOf(p, l.input), a.variant);
  return kernels::FullyConnectedPackedScratchBytes(MakeShape(Rows(in), Cols(in)), w, a.variant);  // or unpacked
}

int64_t ScratchBytes(const AttentionOp& at, const ScratchArgs& a) {  // per head: q k^T, softmax, probs v
  const Plan& p = a.plan;
  const int32_t lq = Rows(p.tensors[at.q]), lk = Rows(p.tensors[at.k]), dh = Cols(p.tensors[at.q]) / at.heads;
  const int64_t scores = kernels::MatMulABtScratchBytes({1, lq, lk, dh}, a.variant);
  const int64_t softmax = kernels::SoftmaxScratchBytes({1, lq, lk}, a.variant);
  const int64_t out = kernels::MatMulABScratchBytes({1, lq, dh, lk}, a.variant);
  return scores > softmax ? (scores > out ? scores : out) : (softmax > out ? softmax : out);
}

int64_t ScratchBytes(const LayerNormOp& n, const ScratchArgs& a) {
  const TensorDesc& in = a.plan.tensors[n.input];
  return kernels::LayerNormScratchBytes({Rows(in), Cols(in)}, a.variant);
}

int64_t ScratchBytes(const AddOp&, const ScratchArgs& a) { return kernels::AddScratchBytes(a.variant); }
int64_t ScratchBytes(const MaxPoolOp&, const ScratchArgs& a) { return kernels::PoolScratchBytes(a.variant); }
int64_t ScratchBytes(const MeanRowsOp&, const ScratchArgs& a) { return kernels::PoolScratchBytes(a.variant); }
// No scratch on any variant (kernels/elementwise/elementwise.hpp).
int64_t ScratchBytes(const ConcatOp&, const ScratchArgs&) { return 0; }
int64_t ScratchBytes(const LutOp&, const ScratchArgs&) { return 0; }

}  // namespace

Shape ConvResultShape(const Plan& p, const ConvOp& c) {
  const Shape &in = p.tensors[c.input].shape, &w = p.tensors[c.weights].shape;
  const int64_t h = (int64_t{in[0]} + 2 * int64_t{c.pad_top} - w[1]) / c.stride_h + 1;
  const int64_t wd = (int64_t{in[1]} + 2 * int64_t{c.pad_left} - w[2]) / c.stride_w + 1;
  return MakeShape(1, static_cast<int32_t>(h), static_cast<int32_t>(wd), w[0]);
}

int64_t OpScratchBytes(const Plan& p, const Op& op, kernels::KernelVariant v, int32_t tasks) {
  const ScratchArgs args{p, v, tasks};
  return VisitOp(p, op, int64_t{0}, [&](const auto& params) -> int64_t {
    static_assert(requires { { ScratchBytes(params, args) } -> std::same_as<int64_t>; },
                  "every op kind of runtime/op_schema.hpp needs int64_t ScratchBytes(const Params&, const ScratchArgs&)");
    return ScratchBytes(params, args);
  });
}

}  // namespace sqhoi
