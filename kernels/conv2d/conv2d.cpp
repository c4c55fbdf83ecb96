#include "kernels/conv2d/conv2d.hpp"

#include <cstdint>
#include <type_traits>

#include "kernels/conv2d/conv2d_job.hpp"
#include "kernels/conv2d/conv2d_variants.hpp"

namespace sqhoi::kernels {

static_assert(sizeof(Requantizer) == 2 * sizeof(int32_t) && std::is_standard_layout_v<Requantizer>,
              "ConvJob reads Requantizer arrays as {multiplier, shift} pairs");

namespace conv_detail {

ConvFn ConvFor(KernelVariant v, ActivationType input) {
  const bool s16 = input == ActivationType::kInt16;
  switch (v) {
#if defined(SQHOI_X86_KERNELS)
    case KernelVariant::kAvx2: return s16 ? simd::Conv2dS16Avx2 : simd::Conv2dS8Avx2;
    case KernelVariant::kAvx512Vnni: return s16 ? simd::Conv2dS16Avx512Vnni : simd::Conv2dS8Avx512Vnni;
#endif
#if defined(SQHOI_NEON_KERNELS)
    case KernelVariant::kNeonDot: return s16 ? simd::Conv2dS16Neon : simd::Conv2dS8NeonDot;
#endif
#if defined(SQHOI_HELIUM_KERNELS)
    case KernelVariant::kHelium: return s16 ? simd::Conv2dS16Helium : simd::Conv2dS8Helium;
#endif
    default: return nullptr;
  }
  (void)s16;
}

int64_t ConvTaskScratchBytes(KernelVariant v, ActivationType input, int64_t depth, int32_t in_c, int32_t out_c) {
  if (depth < 1 || depth > simd::kMaxDepth || in_c < 1 || out_c < 1) return 0;
  const bool s16 = input == ActivationType::kInt16;
  simd::ConvRowFormat rows;
  switch (v) {
    case KernelVariant::kScalar: return 0;
    case KernelVariant::kAvx2: rows = simd::kAvx2Rows; break;
    case KernelVariant::kAvx512Vnni: rows = s16 ? simd::kAvx512VnniS16Rows : simd::kAvx512VnniS8Rows; break;
    case KernelVariant::kNeonDot: rows = s16 ? simd::kNeonS16Rows : simd::kNeonDotS8Rows; break;
    case KernelVariant::kHelium: rows = s16 ? simd::kHeliumS16Rows : simd::kHeliumS8Rows; break;
    default: return 0;
  }
  return simd::ConvScratch(rows, static_cast<int32_t>(depth), in_c, out_c).bytes;
}

}  // namespace conv_detail

namespace {

using conv_detail::ConvFn;
using conv_detail::PackedConvFn;
using conv_detail::SetInput;
using conv_detail::SetOutput;

int64_t FilterDepth(const Shape& filter) { return int64_t{filter[1]} * filter[2] * filter[3]; }

template <typename T>
void SetResidual(const ref::Conv2dResidualT<T>* residual, const ref::ActivationRange& act, simd::ConvJob& job) {
  if (residual == nullptr) return;
  const ref::AddQuant& q = residual->quant;
  job.residual = {nullptr, q.input1_zero_point, q.input2_zero_point, q.output_zero_point,
                  q.left_shift, q.input1.multiplier, q.input1.shift, q.input2.multiplier, q.input2.shift,
                  q.output.multiplier, q.output.shift, act.min, act.max};
  if constexpr (sizeof(T) == 1)
    job.residual.input = residual->input.data;
  else
    job.residual.input16 = residual->input.data;
}

// Output pixels split into at most `threads` contiguous ranges of whole
// `granule`-pixel tiles, each task with its own `slice` bytes of scratch:
// every pixel is computed exactly as on one thread.
struct PixelTasks {
  ConvFn conv = nullptr;  // unpacked variant, or
  PackedConvFn packed = nullptr;
  const simd::ConvJob* job = nullptr;
  const simd::PackedConvJob* packed_job = nullptr;
  int64_t pixels = 0, per_task = 0;
  uint8_t* scratch = nullptr;
  int64_t slice = 0;
};

void RunPixelTask(void* arg, int32_t index) {
  const PixelTasks& t = *static_cast<const PixelTasks*>(arg);
  const int64_t begin = index * t.per_task, end = begin + t.per_task < t.pixels ? begin + t.per_task : t.pixels;
  if (begin >= end) return;
  uint8_t* scratch = t.scratch + index * t.slice;
  if (t.conv != nullptr)
    t.conv(*t.job, begin, end, scratch);
  else
    t.packed(*t.packed_job, begin, end, scratch);
}

// As many tasks as threads, tiles and per-task scratch slices allow (a
// scratch sized for one task runs on the calling thread); `task_bytes(n)` is
// one task's scratch over n pixels.
template <class TaskBytes>
Status RunOverPixels(const KernelContext& context, int64_t pixels, int64_t granule, TaskBytes task_bytes,
                     const char* scratch_message, PixelTasks& t) {
  const ParallelFor* parallel = context.parallel;
  const int64_t tiles = (pixels + granule - 1) / granule;
  SQHOI_RETURN_IF_ERROR(CheckScratch(context, task_bytes(tiles * granule), scratch_message));
  int64_t tasks = parallel != nullptr && parallel->run != nullptr && parallel->threads > 1 ? parallel->threads : 1;
  if (tasks > tiles) tasks = tiles;
  for (; tasks > 1; --tasks) {
    const int64_t per_task = (tiles + tasks - 1) / tasks * granule;
    if (tasks * RoundUpScratch(task_bytes(per_task)) <= context.scratch_bytes) break;
  }
  t.pixels = pixels;
  t.per_task = (tiles + tasks - 1) / tasks * granule;
  t.scratch = static_cast<uint8_t*>(context.scratch);
  t.slice = RoundUpScratch(task_bytes(t.per_task));
  RunTasks(parallel, static_cast<int32_t>((pixels + t.per_task - 1) / t.per_task), RunPixelTask, &t);
  return Status::Ok();
}

template <typename TIn, typename TOut>
simd::ConvJob MakeConvJob(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const TIn> input,
                          TensorView<const int8_t> filter, TensorView<const int32_t> bias,
                          const ref::Conv2dResidualT<TOut>* residual, TensorView<TOut> output) {
  simd::ConvJob job;
  SetInput(input.data, job);
  job.batches = input.shape[0], job.in_h = input.shape[1], job.in_w = input.shape[2], job.in_c = input.shape[3];
  job.filter = filter.data;
  job.k_h = filter.shape[1], job.k_w = filter.shape[2], job.out_c = filter.shape[0];
  job.bias = bias.data;
  job.stride_h = params.stride_h, job.stride_w = params.stride_w;
  job.pad_top = params.padding.top, job.pad_left = params.padding.left;
  job.out_h = output.shape[1], job.out_w = output.shape[2];
  job.input_zero_point = quant.input_zero_point, job.output_zero_point = quant.output_zero_point;
  job.requant = &quant.output_requant[0].multiplier;
  job.pad_values = quant.pad_values;
  const ref::ActivationRange conv_range = residual != nullptr ? ref::FullRange<TOut>() : params.activation;
  job.min = conv_range.min, job.max = conv_range.max;
  SetResidual(residual, params.activation, job);
  SetOutput(output.data, job);
  return job;
}

template <typename TIn, typename TOut>
Status Conv2dOn(const KernelContext& context, const Conv2dParams& params, const Conv2dQuant& quant,
                TensorView<const TIn> input, TensorView<const int8_t> filter, TensorView<const int32_t> bias,
                const ref::Conv2dResidualT<TOut>* residual, TensorView<TOut> output) {
  const KernelVariant variant = ActiveKernelVariant();
  const ConvFn fn = conv_detail::ConvFor(variant, ActivationTypeOf<TIn>());
  if (fn == nullptr || filter.shape.rank != 4 || FilterDepth(filter.shape) > simd::kMaxDepth) {
    NoteRan(KernelVariant::kScalar);
    return ref::Conv2d(params, quant, input, filter, bias, residual, output);
  }
  SQHOI_RETURN_IF_ERROR(ref::ValidateConv2d(params, quant, input, filter, bias, residual, output));
  NoteRan(variant);
  const simd::ConvJob job = MakeConvJob(params, quant, input, filter, bias, residual, output);
  const int64_t bytes =
      conv_detail::ConvTaskScratchBytes(variant, ActivationTypeOf<TIn>(), FilterDepth(filter.shape), filter.shape[3],
                                        filter.shape[0]);
  PixelTasks tasks;
  tasks.conv = fn, tasks.job = &job;
  return RunOverPixels(context, int64_t{output.shape[0]} * output.shape[1] * output.shape[2], 4,
                       [bytes](int64_t) { return bytes; }, "conv2d: scratch smaller than Conv2dScratchBytes", tasks);
}

bool ValidFilterShape(const Shape& filter) {
  if (filter.rank != 4) return false;
  for (int i = 0; i < 4; ++i)
    if (filter[i] < 1) return false;
  return true;
}

}  // namespace

int64_t Conv2dScratchBytes(const Shape& filter, ActivationType input, KernelVariant variant) {
  if (!ValidFilterShape(filter)) return 0;
  return conv_detail::ConvTaskScratchBytes(variant, input, FilterDepth(filter), filter[3], filter[0]);
}

#define SQHOI_CONV2D_DEFINE(TIn, TOut)                                                                      \
  Status Conv2d(const KernelContext& context, const Conv2dParams& params, const Conv2dQuant& quant,          \
                TensorView<const TIn> input, TensorView<const int8_t> filter, TensorView<const int32_t> bias, \
                const ref::Conv2dResidualT<TOut>* residual, TensorView<TOut> output) {                       \
    return Conv2dOn(context, params, quant, input, filter, bias, residual, output);                           \
  }
SQHOI_CONV2D_TYPES(SQHOI_CONV2D_DEFINE)
#undef SQHOI_CONV2D_DEFINE

// ---- Packed filters ---------------------------------------------------------

namespace {

struct PackedSize {
  int64_t blocks = 0, steps = 0;
  int64_t WeightBytes() const { return blocks * steps * simd::kPackLanes * simd::kPackDepthStep; }
  int64_t Bytes() const { return WeightBytes() + blocks * simd::kPackLanes * int64_t{sizeof(int32_t)}; }
};

PackedSize PackedSizeOf(const Shape& filter) {
  const int64_t depth = int64_t{filter[1]} * filter[2] * filter[3];
  return {(filter[0] + simd::kPackLanes - 1) / simd::kPackLanes,
          (depth + simd::kPackDepthStep - 1) / simd::kPackDepthStep};
}

// [block][step][lane][4] <- filter[block * 16 + lane][step * 4 + byte], zero-padded.
void PackWeights16x4(const int8_t* filter, int32_t out_c, int64_t depth, const PackedSize& size, int8_t* out) {
  for (int64_t b = 0; b < size.blocks; ++b)
    for (int64_t s = 0; s < size.steps; ++s)
      for (int32_t lane = 0; lane < simd::kPackLanes; ++lane)
        for (int32_t i = 0; i < simd::kPackDepthStep; ++i) {
          const int64_t c = b * simd::kPackLanes + lane, k = s * simd::kPackDepthStep + i;
          *out++ = c < out_c && k < depth ? filter[c * depth + k] : int8_t{0};
        }
}

// The variants with a packed layout: both [block][step][16][4] with bias_corr.
bool HasPackedLayout(KernelVariant variant) {
  return variant == KernelVariant::kAvx512Vnni || variant == KernelVariant::kNeonDot;
}

// What bias_corr takes out per unit of sum w: VNNI runs x + 128 (u8), sdot the raw x.
int64_t PackedCorrectionFactor(KernelVariant variant, int32_t input_zero_point) {
  return (variant == KernelVariant::kAvx512Vnni ? 128 : 0) + int64_t{input_zero_point};
}

}  // namespace

int64_t PackedConv2dFilterBytes(KernelVariant variant, const Shape& filter) {
  if (!HasPackedLayout(variant) || !ValidFilterShape(filter)) return 0;
  if (FilterDepth(filter) > simd::kMaxDepth) return 0;  // deeper filters have no packed microkernel
  return PackedSizeOf(filter).Bytes();
}

Status PackedConv2dFilterAt(KernelVariant variant, const Shape& filter, TensorView<const int32_t> bias,
                            int32_t input_zero_point, const void* packed, int64_t bytes, PackedConv2dFilter* out) {
  if (out == nullptr) return Status::Error(StatusCode::kInvalidArgument, "PackedConv2dFilterAt: null output");
  const int64_t need = PackedConv2dFilterBytes(variant, filter);
  if (need == 0)
    return Status::Error(StatusCode::kInvalidArgument, "PackedConv2dFilterAt: the variant has no packed layout for this shape");
  if (bytes != need)
    return Status::Error(StatusCode::kInvalidArgument, "PackedConv2dFilterAt: bytes != PackedConv2dFilterBytes", need, bytes);
  if (packed == nullptr || reinterpret_cast<uintptr_t>(packed) % 64 != 0)
    return Status::Error(StatusCode::kInvalidArgument, "PackedConv2dFilterAt: packed bytes null or not 64-byte aligned");
  const int8_t* weights = static_cast<const int8_t*>(packed);
  *out = PackedConv2dFilter{variant, {nullptr, filter}, bias, input_zero_point, weights,
                            reinterpret_cast<const int32_t*>(weights + PackedSizeOf(filter).WeightBytes())};
  return Status::Ok();
}

// The layout fixes the variant: VNNI (x86) and NEON dot (aarch64) are
// detection's first choice, so the cached best variant says whether this CPU
// has it (no cpuid per call).
bool PackedConv2dFilterRunsHere(const PackedConv2dFilter& filter) {
  return filter.weights != nullptr && HasPackedLayout(filter.variant) && BestKernelVariant() == filter.variant &&
         FilterDepth(filter.filter.shape) <= simd::kMaxDepth;
}

Status PackConv2dFilter(KernelVariant variant, TensorView<const int8_t> filter, TensorView<const int32_t> bias,
                        int32_t input_zero_point, void* buffer, int64_t buffer_bytes, PackedConv2dFilter* packed) {
  if (packed == nullptr) return Status::Error(StatusCode::kInvalidArgument, "PackConv2dFilter: null output");
  if (!ValidFilterShape(filter.shape) || filter.data == nullptr)
    return Status::Error(StatusCode::kInvalidArgument, "PackConv2dFilter: filter must be OHWI with every dimension >= 1",
                         4, filter.shape.rank);
  if (bias.data != nullptr && !(bias.shape == MakeShape(filter.shape[0])))
    return Status::Error(StatusCode::kInvalidArgument, "PackConv2dFilter: bias shape must be [C_out]", filter.shape[0],
                         bias.shape[0]);
  SQHOI_RETURN_IF_ERROR(ref::CheckZeroPoint<int8_t>(input_zero_point, "PackConv2dFilter: input zero point outside int8"));
  *packed = PackedConv2dFilter{variant, filter, bias, input_zero_point, nullptr, nullptr};
  const int64_t bytes = PackedConv2dFilterBytes(variant, filter.shape);
  if (bytes == 0) return Status::Ok();  // no packed layout: the original is used
  if (buffer == nullptr || reinterpret_cast<uintptr_t>(buffer) % 64 != 0)
    return Status::Error(StatusCode::kInvalidArgument, "PackConv2dFilter: buffer null or not 64-byte aligned");
  if (buffer_bytes < bytes)
    return Status::Error(StatusCode::kBufferTooSmall, "PackConv2dFilter: buffer smaller than PackedConv2dFilterBytes",
                         bytes, buffer_bytes);
  const int32_t out_c = filter.shape[0];
  const int64_t depth = int64_t{filter.shape[1]} * filter.shape[2] * filter.shape[3];
  const PackedSize size = PackedSizeOf(filter.shape);
  int8_t* weights = static_cast<int8_t*>(buffer);
  int32_t* bias_corr = reinterpret_cast<int32_t*>(weights + size.WeightBytes());
  const int64_t factor = PackedCorrectionFactor(variant, input_zero_point);
  for (int64_t c = 0; c < size.blocks * simd::kPackLanes; ++c) {
    int64_t corr = 0;
    if (c < out_c) {
      int64_t sum_w = 0;
      for (int64_t k = 0; k < depth; ++k) sum_w += filter.data[c * depth + k];
      corr = (bias.data != nullptr ? bias.data[c] : 0) - factor * sum_w;
    }
    // Within int32 whenever the conv's accumulator bound holds (checked per call).
    if (corr < INT32_MIN || corr > INT32_MAX)
      return Status::Error(StatusCode::kUnsupported, "PackConv2dFilter: bias - factor * sum w outside int32",
                           INT32_MAX, corr);
    bias_corr[c] = static_cast<int32_t>(corr);
  }
  PackWeights16x4(filter.data, out_c, depth, size, weights);
  packed->weights = weights;
  packed->bias_corr = bias_corr;
  return Status::Ok();
}

namespace {

int64_t PackedTaskScratchBytes(KernelVariant variant, const Shape& filter, int64_t pixels) {
  if (variant == KernelVariant::kNeonDot)  // whatever the pixel count
    return simd::NeonPackedConvScratch(filter[1], filter[2], filter[3], filter[0]).bytes;
  return simd::PackedConvScratch(static_cast<int32_t>(FilterDepth(filter)), filter[3], filter[0], pixels).bytes;
}

// The packed microkernel (VNNI on x86, NEON dot on aarch64) for an int8
// input (int8 or int16 output: the 16x8 stem) wherever the CPU has the
// layout's variant, whatever variant is active; int16 inputs have no packed
// layout yet and run the unpacked variants on the original filter, as does a
// CPU without it (no original filter: kUnsupported).
template <typename TIn, typename TOut>
Status Conv2dPackedOn(const KernelContext& context, const Conv2dParams& params, const Conv2dQuant& quant,
                      TensorView<const TIn> input, const PackedConv2dFilter& filter,
                      const ref::Conv2dResidualT<TOut>* residual, TensorView<TOut> output) {
  if (quant.input_zero_point != filter.input_zero_point)
    return Status::Error(StatusCode::kInvalidArgument, "conv2d packed: input zero point differs from the packed one",
                         filter.input_zero_point, quant.input_zero_point);
#if defined(SQHOI_X86_KERNELS) || defined(SQHOI_NEON_KERNELS)
  if constexpr (sizeof(TIn) == 1) {
    if (PackedConv2dFilterRunsHere(filter)) {
      // An int8 input's validation reads the filter's shape and only its data pointer's nullness.
      const TensorView<const int8_t> shape_only{filter.weights, filter.filter.shape};
      SQHOI_RETURN_IF_ERROR(ref::ValidateConv2d(params, quant, input, shape_only, filter.bias, residual, output));
      simd::PackedConvJob job;
      job.conv = MakeConvJob(params, quant, input, filter.filter, filter.bias, residual, output);
      job.weights = filter.weights;
      job.bias_corr = filter.bias_corr;
      PixelTasks tasks;
#if defined(SQHOI_X86_KERNELS)
      tasks.packed = simd::Conv2dAvx512VnniPacked;
      constexpr int64_t kTile = simd::kPackTilePixels;
#else
      tasks.packed = simd::Conv2dNeonDotPacked;
      constexpr int64_t kTile = simd::kNeonPackTilePixels;
#endif
      tasks.packed_job = &job;
      NoteRan(filter.variant);
      const Shape& f = filter.filter.shape;
      const KernelVariant v = filter.variant;
      return RunOverPixels(context, int64_t{output.shape[0]} * output.shape[1] * output.shape[2],
                           kTile,  // ranges stay whole microkernel tiles
                           [&f, v](int64_t pixels) { return PackedTaskScratchBytes(v, f, pixels); },
                           "conv2d packed: scratch smaller than Conv2dPackedScratchBytes", tasks);
    }
  }
#endif
  if (filter.filter.data == nullptr)
    return Status::Error(StatusCode::kUnsupported,
                         "conv2d packed: this CPU cannot run the packed layout and there is no original filter");
  return kernels::Conv2d(context, params, quant, input, filter.filter, filter.bias, residual, output);
}

}  // namespace

int64_t Conv2dPackedScratchBytes(const Shape& filter, const Shape& output, ActivationType input,
                                 KernelVariant variant) {
  const int64_t unpacked = Conv2dScratchBytes(filter, input, variant);
  if (!HasPackedLayout(variant) || input != ActivationType::kInt8 || !ValidFilterShape(filter) ||
      FilterDepth(filter) > simd::kMaxDepth || output.rank != 4)
    return unpacked;
  const int64_t packed = PackedTaskScratchBytes(variant, filter, int64_t{output[0]} * output[1] * output[2]);
  // kNeonDot active means the CPU has it, so a kNeonDot-packed call runs packed.
  if (variant == KernelVariant::kNeonDot) return packed;
  return packed > unpacked ? packed : unpacked;
}

#define SQHOI_CONV2D_PACKED_DEFINE(TIn, TOut)                                                                 \
  Status Conv2dPacked(const KernelContext& context, const Conv2dParams& params, const Conv2dQuant& quant,     \
                      TensorView<const TIn> input, const PackedConv2dFilter& filter,                         \
                      const ref::Conv2dResidualT<TOut>* residual, TensorView<TOut> output) {                 \
    return Conv2dPackedOn(context, params, quant, input, filter, residual, output);                           \
  }
SQHOI_CONV2D_TYPES(SQHOI_CONV2D_PACKED_DEFINE)
#undef SQHOI_CONV2D_PACKED_DEFINE

}  // namespace sqhoi::kernels
