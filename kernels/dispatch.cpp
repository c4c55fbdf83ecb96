#include "kernels/dispatch.hpp"

#include <atomic>
#include <cstdint>
#include <type_traits>

#include "kernels/simd/add_job.hpp"
#include "kernels/simd/conv_job.hpp"
#include "kernels/simd/matmul_job.hpp"
#include "kernels/simd/softmax_job.hpp"
#include "kernels/simd/layernorm_job.hpp"
#include "kernels/ref/fixed_point_math.hpp"

#if defined(__x86_64__)
#include <cpuid.h>
#endif
#if defined(__aarch64__) && defined(__linux__)
#include <sys/auxv.h>
#endif

namespace sqhoi::kernels {
namespace {

static_assert(sizeof(Requantizer) == 2 * sizeof(int32_t) && std::is_standard_layout_v<Requantizer>,
              "ConvJob reads Requantizer arrays as {multiplier, shift} pairs");

#if defined(SQHOI_X86_KERNELS)
uint64_t ReadXcr0() {
  uint32_t lo = 0, hi = 0;
  __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
  return (uint64_t{hi} << 32) | lo;
}

// cpuid for the instructions, xgetbv for the OS saving the registers.
bool CpuHas(KernelVariant v) {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
  const bool osxsave = (c >> 27) & 1u, avx = (c >> 28) & 1u;
  if (!osxsave || !avx) return false;
  const uint64_t xcr0 = ReadXcr0();
  if (__get_cpuid_max(0, nullptr) < 7) return false;
  __cpuid_count(7, 0, a, b, c, d);
  const bool ymm_state = (xcr0 & 0x6) == 0x6;
  const bool zmm_state = (xcr0 & 0xE6) == 0xE6;  // SSE, AVX, opmask, ZMM_Hi256, Hi16_ZMM
  const bool avx2 = (b >> 5) & 1u;
  if (v == KernelVariant::kAvx2) return ymm_state && avx2;
  if (v == KernelVariant::kAvx512Vnni) {
    const bool f = (b >> 16) & 1u, dq = (b >> 17) & 1u, bw = (b >> 30) & 1u, vl = (b >> 31) & 1u;
    const bool vnni = (c >> 11) & 1u;
    return zmm_state && f && dq && bw && vl && vnni;
  }
  return false;
}
#endif

bool Detect(KernelVariant v) {
  switch (v) {
    case KernelVariant::kScalar: return true;
#if defined(SQHOI_X86_KERNELS)
    case KernelVariant::kAvx2:
    case KernelVariant::kAvx512Vnni: return CpuHas(v);
#endif
#if defined(SQHOI_NEON_KERNELS)
    case KernelVariant::kNeonDot:
#if defined(__linux__) && defined(HWCAP_ASIMDDP)
      return (getauxval(AT_HWCAP) & HWCAP_ASIMDDP) != 0;
#else
      return true;  // built with +dotprod for a target that has it
#endif
#endif
    default: return false;
  }
}

KernelVariant DetectBest() {
  constexpr KernelVariant kPreference[] = {KernelVariant::kAvx512Vnni, KernelVariant::kNeonDot, KernelVariant::kAvx2};
  for (KernelVariant v : kPreference)
    if (Detect(v)) return v;
  return KernelVariant::kScalar;
}

// -1: not chosen yet. Constant-initialized, trivially destructible.
std::atomic<int32_t> g_best{-1};
std::atomic<int32_t> g_active{-1};

using ConvFn = void (*)(const simd::ConvJob&, int64_t pixel_begin, int64_t pixel_end);

ConvFn ConvFor(KernelVariant v) {
  switch (v) {
#if defined(SQHOI_X86_KERNELS)
    case KernelVariant::kAvx2: return simd::Conv2dAvx2;
    case KernelVariant::kAvx512Vnni: return simd::Conv2dAvx512Vnni;
#endif
#if defined(SQHOI_NEON_KERNELS)
    case KernelVariant::kNeonDot: return simd::Conv2dNeonDot;
#endif
    default: return nullptr;
  }
}

// The variant that reads an int16 input (16x8), or nullptr: the reference.
ConvFn Int16InputConvFor(KernelVariant v) {
  switch (v) {
#if defined(SQHOI_X86_KERNELS)
    case KernelVariant::kAvx2: return simd::Conv2dInt16Avx2;
    case KernelVariant::kAvx512Vnni: return simd::Conv2dInt16Avx512Vnni;
#endif
#if defined(SQHOI_NEON_KERNELS)
    case KernelVariant::kNeonDot: return simd::Conv2dInt16NeonDot;
#endif
    default: return nullptr;
  }
}

template <typename T>
ConvFn ConvForInput(KernelVariant v) {
  return sizeof(T) == 1 ? ConvFor(v) : Int16InputConvFor(v);
}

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

template <typename T>
void SetInput(const T* input, simd::ConvJob& job) {
  if constexpr (sizeof(T) == 1)
    job.input = input;
  else
    job.input16 = input;
}

template <typename T>
void SetOutput(T* output, simd::ConvJob& job) {
  if constexpr (sizeof(T) == 1)
    job.output = output;
  else
    job.output16 = output;
}

// Output pixels split into at most `threads` contiguous ranges of whole
// `granule`-pixel tiles: every pixel is computed exactly as on one thread.
struct PixelTasks {
  ConvFn conv = nullptr;  // unpacked variant, or
  void (*packed)(const simd::PackedConvJob&, int64_t, int64_t) = nullptr;
  const simd::ConvJob* job = nullptr;
  const simd::PackedConvJob* packed_job = nullptr;
  int64_t pixels = 0, per_task = 0;
};

void RunPixelTask(void* arg, int32_t index) {
  const PixelTasks& t = *static_cast<const PixelTasks*>(arg);
  const int64_t begin = index * t.per_task, end = begin + t.per_task < t.pixels ? begin + t.per_task : t.pixels;
  if (begin >= end) return;
  if (t.conv != nullptr)
    t.conv(*t.job, begin, end);
  else
    t.packed(*t.packed_job, begin, end);
}

void RunOverPixels(const ParallelFor* parallel, int64_t pixels, int64_t granule, PixelTasks& t) {
  int64_t tasks = parallel != nullptr && parallel->run != nullptr && parallel->threads > 1 ? parallel->threads : 1;
  const int64_t tiles = (pixels + granule - 1) / granule;
  if (tasks > tiles) tasks = tiles;
  t.pixels = pixels;
  t.per_task = (tiles + tasks - 1) / tasks * granule;
  RunTasks(parallel, static_cast<int32_t>((pixels + t.per_task - 1) / t.per_task), RunPixelTask, &t);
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

}  // namespace

const char* KernelVariantName(KernelVariant variant) {
  switch (variant) {
    case KernelVariant::kScalar: return "scalar";
    case KernelVariant::kAvx2: return "avx2";
    case KernelVariant::kAvx512Vnni: return "avx512vnni";
    case KernelVariant::kNeonDot: return "neon-dot";
  }
  return "unknown";
}

bool KernelVariantSupported(KernelVariant variant) { return Detect(variant); }

KernelVariant BestKernelVariant() {
  int32_t best = g_best.load(std::memory_order_relaxed);
  if (best < 0) {  // racing first calls compute the same value
    best = static_cast<int32_t>(DetectBest());
    g_best.store(best, std::memory_order_relaxed);
  }
  return static_cast<KernelVariant>(best);
}

KernelVariant ActiveKernelVariant() {
  const int32_t active = g_active.load(std::memory_order_relaxed);
  return active < 0 ? BestKernelVariant() : static_cast<KernelVariant>(active);
}

Status SetKernelVariant(KernelVariant variant) {
  if (!Detect(variant))
    return Status::Error(StatusCode::kUnsupported, "SetKernelVariant: variant not built in or not supported by this CPU",
                         static_cast<int64_t>(BestKernelVariant()), static_cast<int64_t>(variant));
  g_active.store(static_cast<int32_t>(variant), std::memory_order_relaxed);
  return Status::Ok();
}

void ResetKernelVariant() { g_active.store(-1, std::memory_order_relaxed); }

namespace {

template <typename TIn, typename TOut>
Status Conv2dOn(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const TIn> input,
                TensorView<const int8_t> filter, TensorView<const int32_t> bias,
                const ref::Conv2dResidualT<TOut>* residual, TensorView<TOut> output, const ParallelFor* parallel) {
  const ConvFn fn = ConvForInput<TIn>(ActiveKernelVariant());
  const int64_t depth = int64_t{filter.shape[1]} * filter.shape[2] * filter.shape[3];
  if (fn == nullptr || filter.shape.rank != 4 || depth > simd::kMaxDepth)
    return ref::Conv2d(params, quant, input, filter, bias, residual, output);
  SQHOI_RETURN_IF_ERROR(ref::ValidateConv2d(params, quant, input, filter, bias, residual, output));
  const simd::ConvJob job = MakeConvJob(params, quant, input, filter, bias, residual, output);
  PixelTasks tasks;
  tasks.conv = fn, tasks.job = &job;
  RunOverPixels(parallel, int64_t{output.shape[0]} * output.shape[1] * output.shape[2], 4, tasks);
  return Status::Ok();
}

}  // namespace

Status Conv2d(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const int8_t> input,
              TensorView<const int8_t> filter, TensorView<const int32_t> bias, const Conv2dResidual* residual,
              TensorView<int8_t> output, const ParallelFor* parallel) {
  return Conv2dOn(params, quant, input, filter, bias, residual, output, parallel);
}
Status Conv2d(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const int8_t> input,
              TensorView<const int8_t> filter, TensorView<const int32_t> bias, const Conv2dResidual16* residual,
              TensorView<int16_t> output, const ParallelFor* parallel) {
  return Conv2dOn(params, quant, input, filter, bias, residual, output, parallel);
}
Status Conv2d(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const int16_t> input,
              TensorView<const int8_t> filter, TensorView<const int32_t> bias, const Conv2dResidual16* residual,
              TensorView<int16_t> output, const ParallelFor* parallel) {
  return Conv2dOn(params, quant, input, filter, bias, residual, output, parallel);
}
Status Conv2d(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const int16_t> input,
              TensorView<const int8_t> filter, TensorView<const int32_t> bias, const Conv2dResidual* residual,
              TensorView<int8_t> output, const ParallelFor* parallel) {
  return Conv2dOn(params, quant, input, filter, bias, residual, output, parallel);
}

namespace {

// Both output types: a 1x1 convolution over a [1][1][M][K] input on the active
// SIMD variant, or the reference.
template <typename TIn, typename TOut>
Status FullyConnectedOn(const FullyConnectedParams& params, const FullyConnectedQuant& quant,
                        const TensorView<const TIn>& input, const TensorView<const int8_t>& weights,
                        const TensorView<const int32_t>& bias, const TensorView<TOut>& output) {
  const ConvFn fn = ConvForInput<TIn>(ActiveKernelVariant());
  if (fn == nullptr || input.shape.rank != 2 || input.shape[1] > simd::kMaxDepth)
    return ref::FullyConnected(params, quant, input, weights, bias, output);
  SQHOI_RETURN_IF_ERROR(ref::ValidateFullyConnected(params, quant, input, weights, bias, output));
  simd::ConvJob job;
  SetInput(input.data, job);
  job.in_w = input.shape[0], job.in_c = input.shape[1];
  job.filter = weights.data;
  job.out_c = weights.shape[0];
  job.bias = bias.data;
  job.out_w = input.shape[0];
  job.input_zero_point = quant.input_zero_point, job.output_zero_point = quant.output_zero_point;
  job.requant = &quant.output_requant[0].multiplier;
  job.min = params.activation.min, job.max = params.activation.max;
  SetOutput(output.data, job);
  fn(job, 0, input.shape[0]);
  return Status::Ok();
}

}  // namespace

Status FullyConnected(const FullyConnectedParams& params, const FullyConnectedQuant& quant,
                      TensorView<const int8_t> input, TensorView<const int8_t> weights,
                      TensorView<const int32_t> bias, TensorView<int8_t> output) {
  return FullyConnectedOn(params, quant, input, weights, bias, output);
}

Status FullyConnected(const FullyConnectedParams& params, const FullyConnectedQuant& quant,
                      TensorView<const int8_t> input, TensorView<const int8_t> weights,
                      TensorView<const int32_t> bias, TensorView<int16_t> output) {
  return FullyConnectedOn(params, quant, input, weights, bias, output);
}

Status FullyConnected(const FullyConnectedParams& params, const FullyConnectedQuant& quant,
                      TensorView<const int16_t> input, TensorView<const int8_t> weights,
                      TensorView<const int32_t> bias, TensorView<int16_t> output) {
  return FullyConnectedOn(params, quant, input, weights, bias, output);
}

Status FullyConnected(const FullyConnectedParams& params, const FullyConnectedQuant& quant,
                      TensorView<const int16_t> input, TensorView<const int8_t> weights,
                      TensorView<const int32_t> bias, TensorView<int8_t> output) {
  return FullyConnectedOn(params, quant, input, weights, bias, output);
}

// ---- Packed filters ---------------------------------------------------------

namespace {

struct VnniPackedSize {
  int64_t blocks = 0, steps = 0;
  int64_t WeightBytes() const { return blocks * steps * simd::kPackLanes * simd::kPackDepthStep; }
  int64_t Bytes() const { return WeightBytes() + blocks * simd::kPackLanes * int64_t{sizeof(int32_t)}; }
};

VnniPackedSize VnniSize(const Shape& filter) {
  const int64_t depth = int64_t{filter[1]} * filter[2] * filter[3];
  return {(filter[0] + simd::kPackLanes - 1) / simd::kPackLanes,
          (depth + simd::kPackDepthStep - 1) / simd::kPackDepthStep};
}

bool ValidFilterShape(const Shape& filter) {
  if (filter.rank != 4) return false;
  for (int i = 0; i < 4; ++i)
    if (filter[i] < 1) return false;
  return true;
}

// [block][step][lane][4] <- filter[block * 16 + lane][step * 4 + byte], zero-padded.
void PackVnniWeights(const int8_t* filter, int32_t out_c, int64_t depth, const VnniPackedSize& size, int8_t* out) {
  for (int64_t b = 0; b < size.blocks; ++b)
    for (int64_t s = 0; s < size.steps; ++s)
      for (int32_t lane = 0; lane < simd::kPackLanes; ++lane)
        for (int32_t i = 0; i < simd::kPackDepthStep; ++i) {
          const int64_t c = b * simd::kPackLanes + lane, k = s * simd::kPackDepthStep + i;
          *out++ = c < out_c && k < depth ? filter[c * depth + k] : int8_t{0};
        }
}

}  // namespace

int64_t PackedConv2dFilterBytes(KernelVariant variant, const Shape& filter) {
  if (variant != KernelVariant::kAvx512Vnni || !ValidFilterShape(filter)) return 0;
  // Deeper filters have no packed microkernel (they run the reference).
  if (int64_t{filter[1]} * filter[2] * filter[3] > simd::kMaxDepth) return 0;
  return VnniSize(filter).Bytes();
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
                            reinterpret_cast<const int32_t*>(weights + VnniSize(filter).WeightBytes())};
  return Status::Ok();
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
  const VnniPackedSize size = VnniSize(filter.shape);
  int8_t* weights = static_cast<int8_t*>(buffer);
  int32_t* bias_corr = reinterpret_cast<int32_t*>(weights + size.WeightBytes());
  const int64_t factor = 128 + int64_t{input_zero_point};  // activations run as x + 128
  for (int64_t c = 0; c < size.blocks * simd::kPackLanes; ++c) {
    int64_t corr = 0;
    if (c < out_c) {
      int64_t sum_w = 0;
      for (int64_t k = 0; k < depth; ++k) sum_w += filter.data[c * depth + k];
      corr = (bias.data != nullptr ? bias.data[c] : 0) - factor * sum_w;
    }
    // Within int32 whenever the conv's accumulator bound holds (checked per call).
    if (corr < INT32_MIN || corr > INT32_MAX)
      return Status::Error(StatusCode::kUnsupported, "PackConv2dFilter: bias - (128 + zp_in) * sum w outside int32",
                           INT32_MAX, corr);
    bias_corr[c] = static_cast<int32_t>(corr);
  }
  PackVnniWeights(filter.data, out_c, depth, size, weights);
  packed->weights = weights;
  packed->bias_corr = bias_corr;
  return Status::Ok();
}

namespace {

#if defined(SQHOI_X86_KERNELS)
// The layout fixes the variant: a VNNI-packed filter runs its microkernel
// wherever the CPU has VNNI, whatever ActiveKernelVariant() says. VNNI is
// detection's first choice, so the cached best variant answers without cpuid.
bool PackedLayoutRunsHere(const PackedConv2dFilter& filter, int64_t depth) {
  return filter.weights != nullptr && filter.variant == KernelVariant::kAvx512Vnni &&
         BestKernelVariant() == KernelVariant::kAvx512Vnni && depth <= simd::kMaxDepth;
}
#endif

constexpr Status NoOriginalFilter(const char* what) { return Status::Error(StatusCode::kUnsupported, what); }

// The VNNI packed microkernel for an int8 input (int8 or int16 output: the 16x8
// stem); int16 inputs have no packed layout yet and run the unpacked variants
// on the original filter, as does a CPU without VNNI (with no original filter,
// e.g. a package's in-place weights: kUnsupported).
template <typename TIn, typename TOut>
Status Conv2dPackedOn(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const TIn> input,
                      const PackedConv2dFilter& filter, const ref::Conv2dResidualT<TOut>* residual,
                      TensorView<TOut> output, const ParallelFor* parallel) {
  if (quant.input_zero_point != filter.input_zero_point)
    return Status::Error(StatusCode::kInvalidArgument, "conv2d packed: input zero point differs from the packed one",
                         filter.input_zero_point, quant.input_zero_point);
#if defined(SQHOI_X86_KERNELS)
  if constexpr (sizeof(TIn) == 1) {
    const int64_t depth = int64_t{filter.filter.shape[1]} * filter.filter.shape[2] * filter.filter.shape[3];
    if (PackedLayoutRunsHere(filter, depth)) {
      // An int8 input's validation reads the filter's shape and only its data pointer's nullness.
      const TensorView<const int8_t> shape_only{filter.weights, filter.filter.shape};
      SQHOI_RETURN_IF_ERROR(ref::ValidateConv2d(params, quant, input, shape_only, filter.bias, residual, output));
      simd::PackedConvJob job;
      job.conv = MakeConvJob(params, quant, input, filter.filter, filter.bias, residual, output);
      job.weights = filter.weights;
      job.bias_corr = filter.bias_corr;
      PixelTasks tasks;
      tasks.packed = simd::Conv2dAvx512VnniPacked, tasks.packed_job = &job;
      constexpr int64_t kTile = 6;  // the microkernel's pixel tile: ranges stay whole tiles
      RunOverPixels(parallel, int64_t{output.shape[0]} * output.shape[1] * output.shape[2], kTile, tasks);
      return Status::Ok();
    }
  }
#endif
  if (filter.filter.data == nullptr)
    return NoOriginalFilter("conv2d packed: this CPU cannot run the packed layout and there is no original filter");
  return kernels::Conv2d(params, quant, input, filter.filter, filter.bias, residual, output, parallel);
}

}  // namespace

Status Conv2dPacked(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const int8_t> input,
                    const PackedConv2dFilter& filter, const Conv2dResidual* residual, TensorView<int8_t> output,
                    const ParallelFor* parallel) {
  return Conv2dPackedOn(params, quant, input, filter, residual, output, parallel);
}
Status Conv2dPacked(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const int8_t> input,
                    const PackedConv2dFilter& filter, const Conv2dResidual16* residual, TensorView<int16_t> output,
                    const ParallelFor* parallel) {
  return Conv2dPackedOn(params, quant, input, filter, residual, output, parallel);
}
Status Conv2dPacked(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const int16_t> input,
                    const PackedConv2dFilter& filter, const Conv2dResidual16* residual, TensorView<int16_t> output,
                    const ParallelFor* parallel) {
  return Conv2dPackedOn(params, quant, input, filter, residual, output, parallel);
}
Status Conv2dPacked(const Conv2dParams& params, const Conv2dQuant& quant, TensorView<const int16_t> input,
                    const PackedConv2dFilter& filter, const Conv2dResidual* residual, TensorView<int8_t> output,
                    const ParallelFor* parallel) {
  return Conv2dPackedOn(params, quant, input, filter, residual, output, parallel);
}

namespace {

template <typename TOut>
Status FullyConnectedPackedOn(const FullyConnectedParams& params, const FullyConnectedQuant& quant,
                              TensorView<const int8_t> input, const PackedConv2dFilter& weights,
                              TensorView<TOut> output) {
  const Shape& f = weights.filter.shape;
  if (f.rank != 4 || f[1] != 1 || f[2] != 1)
    return Status::Error(StatusCode::kInvalidArgument, "fully connected packed: weights must be packed as [N][1][1][K]",
                         4, f.rank);
  if (quant.input_zero_point != weights.input_zero_point)
    return Status::Error(StatusCode::kInvalidArgument,
                         "fully connected packed: input zero point differs from the packed one", weights.input_zero_point,
                         quant.input_zero_point);
  const TensorView<const int8_t> weights2d{weights.filter.data, MakeShape(f[0], f[3])};
#if defined(SQHOI_X86_KERNELS)
  if (PackedLayoutRunsHere(weights, f[3])) {
    // Validation reads the weights' shape and only their data pointer's nullness.
    const TensorView<const int8_t> shape_only{weights.weights, weights2d.shape};
    SQHOI_RETURN_IF_ERROR(ref::ValidateFullyConnected(params, quant, input, shape_only, weights.bias, output));
    simd::PackedConvJob job;  // a 1x1 convolution over a [1][1][M][K] input
    job.conv.input = input.data;
    job.conv.in_w = input.shape[0], job.conv.in_c = input.shape[1];
    job.conv.out_c = f[0];
    job.conv.out_w = input.shape[0];
    job.conv.input_zero_point = quant.input_zero_point, job.conv.output_zero_point = quant.output_zero_point;
    job.conv.requant = &quant.output_requant[0].multiplier;
    job.conv.min = params.activation.min, job.conv.max = params.activation.max;
    SetOutput(output.data, job.conv);
    job.weights = weights.weights;
    job.bias_corr = weights.bias_corr;
    simd::Conv2dAvx512VnniPacked(job, 0, input.shape[0]);
    return Status::Ok();
  }
#endif
  if (weights.filter.data == nullptr)
    return NoOriginalFilter("fully connected packed: this CPU cannot run the packed layout and there are no original weights");
  return kernels::FullyConnected(params, quant, input, weights2d, weights.bias, output);
}

}  // namespace

Status FullyConnectedPacked(const FullyConnectedParams& params, const FullyConnectedQuant& quant,
                            TensorView<const int8_t> input, const PackedConv2dFilter& weights,
                            TensorView<int8_t> output) {
  return FullyConnectedPackedOn(params, quant, input, weights, output);
}
Status FullyConnectedPacked(const FullyConnectedParams& params, const FullyConnectedQuant& quant,
                            TensorView<const int8_t> input, const PackedConv2dFilter& weights,
                            TensorView<int16_t> output) {
  return FullyConnectedPackedOn(params, quant, input, weights, output);
}

// ---- Attention matmuls -------------------------------------------------------

namespace {

template <typename T>
constexpr simd::MatElem ElemOf() {
  if constexpr (std::is_same_v<T, int8_t>) return simd::MatElem::kInt8;
  if constexpr (std::is_same_v<T, uint8_t>) return simd::MatElem::kUInt8;
  return simd::MatElem::kInt16;
}

constexpr int64_t RoundUp64(int64_t x, int64_t a) { return (x + a - 1) / a * a; }

template <typename TA, typename TC>
Status MatMulDispatch(bool b_transposed, const MatMulShape& sh, const MatMulQuant& q, const MatrixSlices<const TA>& a,
                      const MatrixSlices<const int8_t>& b, const MatrixSlices<TC>& c) {
  SQHOI_RETURN_IF_ERROR((ref::ValidateMatMul<TA, TC>(b_transposed, sh, q, a, b, c)));
  const int64_t b_elements = b_transposed ? int64_t{sh.n} * RoundUp64(sh.k, 32) : RoundUp64(sh.k, 2) * RoundUp64(sh.n, 16);
  const bool fits = sh.k <= simd::kMatMulMaxDepth && sh.n <= simd::kMatMulMaxColumns &&
                    b_elements <= simd::kMatMulMaxBElements && (!std::is_same_v<TA, int16_t> || a.zero_point == 0);
#if defined(SQHOI_X86_KERNELS)
  if (fits && ActiveKernelVariant() == KernelVariant::kAvx512Vnni) {
    simd::MatMulJob j;
    j.b_transposed = b_transposed;
    j.heads = sh.heads, j.m = sh.m, j.n = sh.n, j.k = sh.k;
    j.a = a.data, j.a_type = ElemOf<TA>(), j.a_row = a.row_stride, j.a_head = a.head_stride, j.a_zero_point = a.zero_point;
    j.b = b.data, j.b_row = b.row_stride, j.b_head = b.head_stride, j.b_zero_point = b.zero_point;
    j.c = c.data, j.c_type = ElemOf<TC>(), j.c_row = c.row_stride, j.c_head = c.head_stride, j.c_zero_point = c.zero_point;
    j.multiplier = q.output.multiplier, j.shift = q.output.shift;
    j.min = q.activation.min, j.max = q.activation.max;
    simd::MatMulAvx512(j);
    return Status::Ok();
  }
#else
  (void)fits;
#endif
  return b_transposed ? ref::MatMulABt<TA, TC>(sh, q, a, b, c) : ref::MatMulAB<TA, TC>(sh, q, a, b, c);
}

}  // namespace

template <typename TA, typename TC>
Status MatMulABt(const MatMulShape& shape, const MatMulQuant& quant, const MatrixSlices<const TA>& a,
                 const MatrixSlices<const int8_t>& b, const MatrixSlices<TC>& c) {
  return MatMulDispatch<TA, TC>(true, shape, quant, a, b, c);
}

template <typename TA, typename TC>
Status MatMulAB(const MatMulShape& shape, const MatMulQuant& quant, const MatrixSlices<const TA>& a,
                const MatrixSlices<const int8_t>& b, const MatrixSlices<TC>& c) {
  return MatMulDispatch<TA, TC>(false, shape, quant, a, b, c);
}

#define SQHOI_INSTANTIATE_MATMUL(TA, TC)                                                                 \
  template Status MatMulABt<TA, TC>(const MatMulShape&, const MatMulQuant&, const MatrixSlices<const TA>&, \
                                    const MatrixSlices<const int8_t>&, const MatrixSlices<TC>&);           \
  template Status MatMulAB<TA, TC>(const MatMulShape&, const MatMulQuant&, const MatrixSlices<const TA>&,  \
                                   const MatrixSlices<const int8_t>&, const MatrixSlices<TC>&);
SQHOI_INSTANTIATE_MATMUL(int8_t, int8_t)
SQHOI_INSTANTIATE_MATMUL(int8_t, int16_t)
SQHOI_INSTANTIATE_MATMUL(uint8_t, int8_t)
SQHOI_INSTANTIATE_MATMUL(uint8_t, int16_t)
SQHOI_INSTANTIATE_MATMUL(int16_t, int8_t)
SQHOI_INSTANTIATE_MATMUL(int16_t, int16_t)
#undef SQHOI_INSTANTIATE_MATMUL

// ---- Softmax -------------------------------------------------------------------

namespace {

template <typename In>
constexpr simd::SoftmaxInput SoftmaxInputOf() {
  if constexpr (std::is_same_v<In, int8_t>) return simd::SoftmaxInput::kInt8;
  if constexpr (std::is_same_v<In, int16_t>) return simd::SoftmaxInput::kInt16;
  return simd::SoftmaxInput::kInt32;
}

template <typename In, typename Out>
Status SoftmaxDispatch(const ref::SoftmaxParams& params, const ref::SoftmaxMask& mask, const ref::SoftmaxDims& dims,
                       const In* input, Out* output) {
  SQHOI_RETURN_IF_ERROR(ref::ValidateSoftmax(params, mask, dims, input, output));
#if defined(SQHOI_X86_KERNELS)
  if (dims.keys <= simd::kSoftmaxMaxBufferedKeys && ActiveKernelVariant() == KernelVariant::kAvx512Vnni) {
    simd::SoftmaxJob j;
    j.input = input, j.input_type = SoftmaxInputOf<In>();
    j.output = output;
    j.output_type = std::is_same_v<Out, uint8_t> ? simd::SoftmaxOutput::kUInt8 : simd::SoftmaxOutput::kInt16;
    j.batches = dims.batches, j.queries = dims.queries, j.keys = dims.keys;
    j.multiplier = params.logit_scale.multiplier, j.shift = params.logit_scale.shift;
    j.key_present = mask.key_present, j.valid_keys = mask.valid_keys, j.window = mask.window;
    simd::SoftmaxAvx512(j);
    return Status::Ok();
  }
#endif
  return ref::Softmax(params, mask, dims, input, output);
}

}  // namespace

bool SoftmaxExpOfDiffForTest(const int64_t* diff, int32_t count, const Requantizer& logit_scale, int32_t* out) {
#if defined(SQHOI_X86_KERNELS)
  if (ActiveKernelVariant() == KernelVariant::kAvx512Vnni) {
    simd::SoftmaxExpOfDiffAvx512(diff, count, logit_scale.multiplier, logit_scale.shift, out);
    return true;
  }
#endif
  (void)diff, (void)count, (void)logit_scale, (void)out;
  return false;
}

#define SQHOI_SOFTMAX_OVERLOAD(In, Out)                                                                           \
  Status Softmax(const ref::SoftmaxParams& params, const ref::SoftmaxMask& mask, const ref::SoftmaxDims& dims, \
                 const In* input, Out* output) {                                                               \
    return SoftmaxDispatch<In, Out>(params, mask, dims, input, output);                                        \
  }
SQHOI_SOFTMAX_OVERLOAD(int8_t, int16_t)
SQHOI_SOFTMAX_OVERLOAD(int16_t, int16_t)
SQHOI_SOFTMAX_OVERLOAD(int32_t, int16_t)
SQHOI_SOFTMAX_OVERLOAD(int8_t, uint8_t)
SQHOI_SOFTMAX_OVERLOAD(int16_t, uint8_t)
SQHOI_SOFTMAX_OVERLOAD(int32_t, uint8_t)
#undef SQHOI_SOFTMAX_OVERLOAD

// ---- LayerNorm -----------------------------------------------------------------

namespace {

static_assert(sizeof(Requantizer) == 2 * sizeof(int32_t), "LayerNormJob reads Requantizers as int32 pairs");

#if defined(SQHOI_X86_KERNELS)
// Generic code: the SIMD file calls ref::InvSqrt only through this pointer.
void InvSqrtForSimd(int64_t v, int32_t* multiplier, int32_t* shift) {
  const ref::InvSqrtResult r = ref::InvSqrt(v);
  *multiplier = r.multiplier;
  *shift = r.shift;
}
#endif

template <typename In, typename Out>
Status LayerNormDispatch(const ref::LayerNormParams& params, const ref::LayerNormDims& dims, const In* input,
                         Out* output) {
  SQHOI_RETURN_IF_ERROR(ref::ValidateLayerNorm(params, dims, input, output));
#if defined(SQHOI_X86_KERNELS)
  if (ActiveKernelVariant() == KernelVariant::kAvx512Vnni) {
    simd::LayerNormJob j;
    j.input = input, j.input_int16 = std::is_same_v<In, int16_t>;
    j.output = output, j.output_int16 = std::is_same_v<Out, int16_t>;
    j.rows = dims.rows, j.channels = dims.channels, j.eps_term = params.eps_term;
    j.channel_scale = &params.channel_scale[0].multiplier;
    j.channel_bias = params.channel_bias;
    j.inv_sqrt = InvSqrtForSimd;
    simd::LayerNormAvx512(j);
    return Status::Ok();
  }
#endif
  return ref::LayerNorm(params, dims, input, output);
}

}  // namespace

#define SQHOI_LAYERNORM_OVERLOAD(In, Out)                                                                    \
  Status LayerNorm(const ref::LayerNormParams& params, const ref::LayerNormDims& dims, const In* input, \
                   Out* output) {                                                                       \
    return LayerNormDispatch<In, Out>(params, dims, input, output);                                     \
  }
SQHOI_LAYERNORM_OVERLOAD(int8_t, int8_t)
SQHOI_LAYERNORM_OVERLOAD(int16_t, int8_t)
SQHOI_LAYERNORM_OVERLOAD(int8_t, int16_t)
SQHOI_LAYERNORM_OVERLOAD(int16_t, int16_t)
#undef SQHOI_LAYERNORM_OVERLOAD

// ---- Add -----------------------------------------------------------------------

#if defined(SQHOI_X86_KERNELS)
namespace {

// A validated ADD as the SIMD job's plain data (input2 is the job's `input`).
simd::ResidualAdd SimdAdd(const ref::AddQuant& quant, ref::ActivationRange activation, const int8_t* input2) {
  return {input2, quant.input1_zero_point, quant.input2_zero_point, quant.output_zero_point,
          quant.left_shift, quant.input1.multiplier, quant.input1.shift, quant.input2.multiplier,
          quant.input2.shift, quant.output.multiplier, quant.output.shift, activation.min, activation.max};
}

}  // namespace
#endif

Status Add(const ref::AddQuant& quant, ref::ActivationRange activation, TensorView<const int8_t> input1,
           TensorView<const int8_t> input2, TensorView<int8_t> output) {
#if defined(SQHOI_X86_KERNELS)
  if (ActiveKernelVariant() == KernelVariant::kAvx512Vnni) {
    SQHOI_RETURN_IF_ERROR(ref::ValidateAdd<int8_t>(quant, activation, input1, input2, output));
    simd::AddJob j;
    j.input1 = input1.data;
    j.add = SimdAdd(quant, activation, input2.data);
    j.output = output.data;
    j.count = output.size();
    simd::AddAvx512(j);
    return Status::Ok();
  }
#endif
  return ref::Add<int8_t>(quant, activation, input1, input2, output);
}

namespace {

template <typename T1>
Status AddMixedDispatch(const ref::AddQuant& quant, ref::ActivationRange activation, TensorView<const T1> input1,
                        TensorView<const int8_t> input2, TensorView<int16_t> output) {
#if defined(SQHOI_X86_KERNELS)
  if (ActiveKernelVariant() == KernelVariant::kAvx512Vnni) {
    SQHOI_RETURN_IF_ERROR((ref::ValidateAddMixed<T1, int8_t, int16_t>(quant, activation, input1, input2, output)));
    simd::AddMixedJob j;
    if constexpr (sizeof(T1) == 2)
      j.input1_int16 = input1.data;
    else
      j.input1_int8 = input1.data;
    j.add = SimdAdd(quant, activation, input2.data);
    j.output = output.data;
    j.count = output.size();
    simd::AddMixedAvx512(j);
    return Status::Ok();
  }
#endif
  return ref::AddMixed<T1, int8_t, int16_t>(quant, activation, input1, input2, output);
}

}  // namespace

Status AddMixed(const ref::AddQuant& quant, ref::ActivationRange activation, TensorView<const int16_t> input1,
                TensorView<const int8_t> input2, TensorView<int16_t> output) {
  return AddMixedDispatch<int16_t>(quant, activation, input1, input2, output);
}

Status AddMixed(const ref::AddQuant& quant, ref::ActivationRange activation, TensorView<const int8_t> input1,
                TensorView<const int8_t> input2, TensorView<int16_t> output) {
  return AddMixedDispatch<int8_t>(quant, activation, input1, input2, output);
}

}  // namespace sqhoi::kernels
