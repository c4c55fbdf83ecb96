// Workload: every SIMD kernel of this build (on the Cortex-M55: Helium)
// against the scalar reference, on seeded random cases biased to the edges
// (zero points -128 / 127, inputs at the type's extremes, saturating
// requantizers, tails that are no multiple of the vector width) and on the
// entry points the runtime calls. Each case runs once on kScalar and once on
// the best variant; the checksum is over the SIMD outputs, the expected value
// over the scalar ones, and any differing case is an error naming its op.
// The host's per-variant GoogleTest suites (tests/kernels) are the full
// tests; this image runs the same contract where Helium exists: on qemu's
// MPS3 AN547. No heap: static buffers; float only to pick requantizers.
#include <cstdint>
#include <cstring>

#include "cross/board/board.h"
#include "cross/firmware/pipeline.hpp"
#include "cross/firmware/workload.hpp"
#include "kernels/fixedpoint/fixed_point_math.hpp"
#include "kernels/kernels.hpp"
#if defined(__ARM_FEATURE_MVE)
#include "kernels/fixedpoint/fixedpoint_helium.hpp"
#endif

namespace sqhoi::firmware {
namespace {

using kernels::KernelVariant;

// xorshift64*: the same cases on every run.
struct Rng {
  uint64_t s = 0x9E3779B97F4A7C15ull;
  uint32_t Next() {
    s ^= s >> 12, s ^= s << 25, s ^= s >> 27;
    return static_cast<uint32_t>((s * 2685821657736338717ull) >> 32);
  }
  int32_t Uniform(int32_t lo, int32_t hi) {  // [lo, hi]
    return lo + static_cast<int32_t>(Next() % static_cast<uint32_t>(int64_t{hi} - lo + 1));
  }
  // One time in four an extreme of [lo, hi].
  int32_t Edgy(int32_t lo, int32_t hi) {
    const int32_t r = Uniform(0, 7);
    return r == 0 ? lo : r == 1 ? hi : Uniform(lo, hi);
  }
  int32_t ZeroPoint() { return Edgy(-128, 127); }
};

template <typename T>
void Fill(Rng& rng, T* v, int64_t n) {
  const int32_t lo = sizeof(T) == 1 ? -128 : -32768, hi = sizeof(T) == 1 ? 127 : 32767;
  for (int64_t i = 0; i < n; ++i) v[i] = static_cast<T>(rng.Edgy(lo, hi));
}

// A requantizer mapping |acc| ~ typical onto ~steps output steps, times 2^[-3, 3].
Requantizer RandomRequantizer(Rng& rng, float typical, float steps) {
  float factor = 1.0f;
  for (int32_t e = rng.Uniform(-3, 3); e != 0; e += e > 0 ? -1 : 1) factor = e > 0 ? factor * 2.0f : factor * 0.5f;
  return QuantizeMultiplier(steps / typical * factor * (0.5f + static_cast<float>(rng.Uniform(0, 1000)) / 1000.0f));
}

// TFLite ADD parameters for scales s1, s2 -> s_out (MakeAddParams of the host tests, in float).
ref::AddQuant RandomAddQuant(Rng& rng, int32_t zp1, bool int16) {
  const float s1 = 1.0f / static_cast<float>(rng.Uniform(8, 4096));
  const float s2 = 1.0f / static_cast<float>(rng.Uniform(8, 4096));
  const float s_out = (s1 > s2 ? s1 : s2) * static_cast<float>(rng.Uniform(5, 40)) / 10.0f;
  const int32_t left_shift = int16 ? 15 : 20;
  const float twice_max = 2.0f * (s1 > s2 ? s1 : s2);
  ref::AddQuant q;
  q.input1_zero_point = zp1;
  q.input2_zero_point = int16 ? 0 : rng.ZeroPoint();
  q.output_zero_point = int16 ? 0 : rng.ZeroPoint();
  q.left_shift = left_shift;
  q.input1 = QuantizeMultiplier(s1 / twice_max);
  q.input2 = QuantizeMultiplier(s2 / twice_max);
  q.output = QuantizeMultiplier(twice_max / (static_cast<float>(1 << left_shift) * s_out));
  return q;
}

template <typename T>
ref::ActivationRange RandomActivation(Rng& rng, int32_t zp) {
  const int32_t lo = sizeof(T) == 1 ? -128 : -32768, hi = sizeof(T) == 1 ? 127 : 32767;
  switch (rng.Uniform(0, 2)) {
    case 0: return {lo, hi};
    case 1: return {zp, hi};  // fused ReLU
    default: {
      const int32_t a = rng.Uniform(lo, hi), b = rng.Uniform(lo, hi);
      return {a < b ? a : b, a < b ? b : a};
    }
  }
}

// The buffers of one case (the largest shapes below fit).
constexpr int64_t kMaxElems = 16 * 1024;
alignas(64) int16_t g_input[kMaxElems];
alignas(64) int16_t g_residual[kMaxElems];
alignas(64) int8_t g_weights[kMaxElems];
alignas(64) int32_t g_bias[512];
alignas(64) int8_t g_pad_values[512];
Requantizer g_requant[512];
int32_t g_bias_wide[4096];  // LayerNorm's per-channel arrays (up to its 4096 channels)
Requantizer g_requant_wide[4096];
uint8_t g_key_present[512];  // softmax's per-key mask bytes
alignas(64) int16_t g_out_scalar[kMaxElems];
alignas(64) int16_t g_out_simd[kMaxElems];
alignas(64) uint8_t g_scratch[256 * 1024];

struct Tally {
  const char* op;
  int32_t cases = 0, ran = 0, differ = 0;
};

struct Totals {
  uint32_t hash_simd = kFnvOffsetBasis, hash_scalar = kFnvOffsetBasis;
  int32_t cases = 0;
  Status status;
};

void WriteDecimal(int32_t v) {
  char text[12];
  int n = 11;
  text[n] = '\0';
  const bool negative = v < 0;
  uint32_t u = negative ? 0u - static_cast<uint32_t>(v) : static_cast<uint32_t>(v);
  do {
    text[--n] = static_cast<char>('0' + u % 10);
    u /= 10;
  } while (u != 0);
  if (negative) text[--n] = '-';
  sqhoi_board_write(text + n);
}

// Runs `run` (a Status(KernelContext, output)) on both variants into the two
// output buffers (the same poison first: strided outputs leave gaps, which
// must stay untouched on both) and compares.
template <typename TOut, class Run>
void Compare(Tally& t, Totals& totals, KernelVariant simd, int64_t out_elems, Run run) {
  ++t.cases, ++totals.cases;
  const kernels::KernelContext context{g_scratch, sizeof g_scratch, nullptr};
  TOut* const outs[2] = {reinterpret_cast<TOut*>(g_out_scalar), reinterpret_cast<TOut*>(g_out_simd)};
  std::memset(g_out_scalar, 0x5A, sizeof g_out_scalar);
  std::memset(g_out_simd, 0x5A, sizeof g_out_simd);
  Status s[2];
  (void)kernels::SetKernelVariant(KernelVariant::kScalar);
  s[0] = run(context, outs[0]);
  (void)kernels::SetKernelVariant(simd);
  s[1] = run(context, outs[1]);
  kernels::ResetKernelVariant();
  const size_t bytes = static_cast<size_t>(out_elems) * sizeof(TOut);
  bool same = s[0].code == s[1].code;
  if (s[0].ok() && s[1].ok()) {
    ++t.ran;
    same = same && std::memcmp(outs[0], outs[1], bytes) == 0;
    totals.hash_scalar = Fnv1a(reinterpret_cast<const int8_t*>(outs[0]), bytes, totals.hash_scalar);
    totals.hash_simd = Fnv1a(reinterpret_cast<const int8_t*>(outs[1]), bytes, totals.hash_simd);
  }
  if (!same) {
    ++t.differ;
    if (totals.status.ok())
      totals.status = Status::Error(StatusCode::kFailedPrecondition, "a SIMD kernel differs from the scalar reference",
                                    t.cases, static_cast<int64_t>(s[1].code));
  }
}

void Report(const Tally& t) {
  sqhoi_board_write("  ");
  sqhoi_board_write(t.op);
  sqhoi_board_write(": ");
  WriteDecimal(t.cases);
  sqhoi_board_write(" cases, ");
  WriteDecimal(t.ran);
  sqhoi_board_write(" valid, ");
  WriteDecimal(t.differ);
  sqhoi_board_write(t.differ == 0 ? " differ\n" : " differ  <-- MISMATCH\n");
}

// ---- conv2d (and the 1x1 / fully connected path) ---------------------------

// kSmall: kernels 1..3, strides 1..2, "same" padding or none; kOneByOne:
// 1x1 stride 1 (and FullyConnected); kWide: kernels 1..7 (the 7x7 stem),
// strides 1..3 and pads 0..3 per side, larger images (windows wholly in the
// padding, odd pixel counts, border runs of every length).
enum class ConvGeometry { kSmall, kOneByOne, kWide };

template <typename TIn, typename TOut>
void ConvCases(const char* name, int32_t count, ConvGeometry geometry, Rng& rng, KernelVariant simd, Totals& totals) {
  Tally t{name};
  constexpr bool kIn16 = sizeof(TIn) == 2, kOut16 = sizeof(TOut) == 2;
  const bool one_by_one = geometry == ConvGeometry::kOneByOne, wide = geometry == ConvGeometry::kWide;
  for (int32_t i = 0; i < count; ++i) {
    int32_t kh = one_by_one ? 1 : rng.Uniform(1, 3), kw = one_by_one ? 1 : rng.Uniform(1, 3);
    int32_t stride = one_by_one ? 1 : rng.Uniform(1, 2), stride_w = stride;
    int32_t cin = rng.Uniform(0, 3) == 0 ? rng.Uniform(1, 4) : rng.Uniform(1, 70);
    int32_t cout = rng.Uniform(0, 3) == 0 ? rng.Uniform(1, 5) : rng.Uniform(1, 300);
    int32_t h = rng.Uniform(1, 7), w = rng.Uniform(1, 7);
    const int32_t n = rng.Uniform(1, 2);
    ref::Padding pad;
    if (wide) {
      kh = rng.Uniform(1, 7), kw = rng.Uniform(0, 2) == 0 ? kh : rng.Uniform(1, 7);
      stride = rng.Uniform(1, 3), stride_w = rng.Uniform(0, 2) == 0 ? stride : rng.Uniform(1, 3);
      pad = {rng.Uniform(0, 3), rng.Uniform(0, 3), rng.Uniform(0, 3), rng.Uniform(0, 3)};
      h = rng.Uniform(1, 16), w = rng.Uniform(1, 16);
      cin = rng.Uniform(0, 1) == 0 ? rng.Uniform(1, 4) : rng.Uniform(1, 40);
      cout = rng.Uniform(1, 40);
    } else if (!one_by_one && rng.Uniform(0, 1)) {
      pad = {kh / 2, kw / 2, kh / 2, kw / 2};
    }
    if (wide && (h + pad.top + pad.bottom < kh || w + pad.left + pad.right < kw)) {
      --i;
      continue;
    }
    const int32_t oh = (h + pad.top + pad.bottom - kh) / stride + 1, ow = (w + pad.left + pad.right - kw) / stride_w + 1;
    const int64_t depth = int64_t{kh} * kw * cin;
    if (oh < 1 || ow < 1 || int64_t{n} * h * w * cin > kMaxElems || cout * depth > kMaxElems ||
        int64_t{n} * oh * ow * cout > kMaxElems) {
      --i;
      continue;
    }
    TIn* in = reinterpret_cast<TIn*>(g_input);
    Fill(rng, in, int64_t{n} * h * w * cin);
    Fill(rng, g_weights, cout * depth);
    const int32_t zp_in = kIn16 ? 0 : rng.ZeroPoint(), zp_out = kOut16 ? 0 : rng.ZeroPoint();
    int32_t root = 1;  // |acc| of random data grows with sqrt(depth)
    while ((root + 1) * (root + 1) <= depth) ++root;
    const float typical = static_cast<float>(root) * (kIn16 ? 700000.0f : 5000.0f);
    for (int32_t c = 0; c < cout; ++c) {
      const int32_t b = typical < 5e8f ? static_cast<int32_t>(typical) : 500000000;
      g_bias[c] = rng.Uniform(-b, b);
      g_requant[c] = RandomRequantizer(rng, typical, kOut16 ? 12800.0f : 50.0f);
      int8_t* wc = g_weights + c * depth;  // int16 inputs: halve weights until the bound holds
      while (kIn16 && ref::Int16InputAccumulatorBound(wc, depth, g_bias[c]) > ref::kAccumulatorMax)
        for (int64_t k = 0; k < depth; ++k) wc[k] = static_cast<int8_t>(wc[k] / 2);
    }
    const bool pad_values = !kIn16 && rng.Uniform(0, 3) == 0;
    if (pad_values) Fill(rng, g_pad_values, cin);
    const bool residual = !one_by_one && rng.Uniform(0, 2) == 0;
    ref::Conv2dResidualT<TOut> res;
    ref::Conv2dParams params;
    params.stride_h = stride, params.stride_w = stride_w;
    params.padding = pad;
    params.activation = RandomActivation<TOut>(rng, zp_out);
    if (residual) {
      res.input = {reinterpret_cast<const TOut*>(g_residual), MakeShape(n, oh, ow, cout)};
      Fill(rng, reinterpret_cast<TOut*>(g_residual), int64_t{n} * oh * ow * cout);
      res.quant = RandomAddQuant(rng, zp_out, kOut16);
      params.activation = RandomActivation<TOut>(rng, res.quant.output_zero_point);
    }
    const ref::Conv2dQuant quant{zp_in, zp_out, g_requant, pad_values ? g_pad_values : nullptr};
    const TensorView<const TIn> input{in, MakeShape(n, h, w, cin)};
    const TensorView<const int8_t> filter{g_weights, MakeShape(cout, kh, kw, cin)};
    const TensorView<const int32_t> bias{g_bias, MakeShape(cout)};
    const Shape out_shape = MakeShape(n, oh, ow, cout);
    if (one_by_one && n == 1 && h == 1) {  // the same numbers through FullyConnected ([M][K] x [N][K])
      const ref::FullyConnectedParams fc{params.activation};
      const ref::FullyConnectedQuant fq{zp_in, zp_out, g_requant};
      Compare<TOut>(t, totals, simd, int64_t{w} * cout, [&](const kernels::KernelContext& ctx, TOut* out) {
        return kernels::FullyConnected(ctx, fc, fq, TensorView<const TIn>{in, MakeShape(w, cin)},
                                       TensorView<const int8_t>{g_weights, MakeShape(cout, cin)}, bias,
                                       TensorView<TOut>{out, MakeShape(w, cout)});
      });
      continue;
    }
    Compare<TOut>(t, totals, simd, out_shape.elements(), [&](const kernels::KernelContext& ctx, TOut* out) {
      return kernels::Conv2d(ctx, params, quant, input, filter, bias, residual ? &res : nullptr,
                             TensorView<TOut>{out, out_shape});
    });
  }
  Report(t);
}

// ---- attention matmuls --------------------------------------------------------

template <typename TA, typename TC>
void MatMulCases(const char* name, int32_t count, Rng& rng, KernelVariant simd, Totals& totals) {
  Tally t{name};
  constexpr bool kA16 = sizeof(TA) == 2, kAUnsigned = static_cast<TA>(-1) > 0, kC16 = sizeof(TC) == 2;
  for (int32_t i = 0; i < count; ++i) {
    const bool transposed = rng.Uniform(0, 1) == 1;
    ref::MatMulShape sh{rng.Uniform(1, 3), rng.Uniform(1, 9), rng.Uniform(1, 40), rng.Uniform(1, kA16 ? 200 : 90)};
    if (rng.Uniform(0, 3) == 0) sh.k = rng.Uniform(1, 9);
    const int32_t a_cols = sh.k, b_rows = transposed ? sh.n : sh.k, b_cols = transposed ? sh.k : sh.n;
    const int32_t a_row = a_cols + rng.Uniform(0, 3), b_row = b_cols + rng.Uniform(0, 3);
    const int32_t c_row = sh.n + rng.Uniform(0, 3);
    const int32_t a_head = sh.m * a_row + rng.Uniform(0, 5), b_head = b_rows * b_row + rng.Uniform(0, 5);
    const int32_t c_head = sh.m * c_row + rng.Uniform(0, 5);
    const int64_t a_size = int64_t{sh.heads} * a_head, b_size = int64_t{sh.heads} * b_head;
    const int64_t c_size = int64_t{sh.heads} * c_head;
    if (a_size > kMaxElems || b_size > kMaxElems || c_size > kMaxElems) {
      --i;
      continue;
    }
    TA* a = reinterpret_cast<TA*>(g_input);
    if constexpr (kAUnsigned)
      for (int64_t e = 0; e < a_size; ++e) a[e] = static_cast<TA>(rng.Edgy(0, 255));
    else
      Fill(rng, a, a_size);
    Fill(rng, g_weights, b_size);
    // int16 A: zero point 0 (a nonzero one, rarely, takes the reference path on both).
    const int32_t zp_a = kA16 ? (rng.Uniform(0, 9) == 0 ? rng.Uniform(-5, 5) : 0)
                         : kAUnsigned ? rng.Edgy(0, 255) : rng.ZeroPoint();
    const int32_t zp_b = rng.ZeroPoint(), zp_c = kC16 ? 0 : rng.ZeroPoint();
    int32_t root = 1;
    while ((root + 1) * (root + 1) <= sh.k) ++root;
    const float typical = static_cast<float>(root) * (kA16 ? 32768.0f : 128.0f) * 128.0f;
    ref::MatMulQuant q{RandomRequantizer(rng, typical, kC16 ? 12800.0f : 50.0f), RandomActivation<TC>(rng, zp_c)};
    const ref::MatrixSlices<const TA> as{a, a_size, a_row, a_head, zp_a};
    const ref::MatrixSlices<const int8_t> bs{g_weights, b_size, b_row, b_head, zp_b};
    Compare<TC>(t, totals, simd, c_size, [&](const kernels::KernelContext& ctx, TC* out) {
      const ref::MatrixSlices<TC> cs{out, c_size, c_row, c_head, zp_c};
      return transposed ? kernels::MatMulABt<TA, TC>(ctx, sh, q, as, bs, cs)
                        : kernels::MatMulAB<TA, TC>(ctx, sh, q, as, bs, cs);
    });
  }
  Report(t);
}

// ---- ADD (int8, and the int16 streams' mixed forms) -------------------------

// T1 x int8 -> TOut: int8 x int8 -> int8 (Add) or T1 x int8 -> int16 (AddMixed).
template <typename T1, typename TOut>
void AddCases(const char* name, int32_t count, Rng& rng, KernelVariant simd, Totals& totals) {
  Tally t{name};
  constexpr bool kOut16 = sizeof(TOut) == 2;
  for (int32_t i = 0; i < count; ++i) {
    const int32_t n = rng.Uniform(0, 2) == 0 ? rng.Uniform(1, 9) : rng.Uniform(1, 3000);
    T1* a = reinterpret_cast<T1*>(g_input);
    int8_t* b = g_weights;
    Fill(rng, a, n);
    Fill(rng, b, n);
    ref::AddQuant q = RandomAddQuant(rng, sizeof(T1) == 2 ? 0 : rng.ZeroPoint(), kOut16);
    if (kOut16) q.input2_zero_point = rng.ZeroPoint();  // int8 input2 of a mixed add keeps its zero point
    const ref::ActivationRange act = RandomActivation<TOut>(rng, q.output_zero_point);
    const Shape shape = MakeShape(n);
    const bool in_place = kOut16 == (sizeof(T1) == 2) && rng.Uniform(0, 3) == 0;  // output = input1
    Compare<TOut>(t, totals, simd, n, [&](const kernels::KernelContext& ctx, TOut* out) {
      const T1* in1 = a;
      if (in_place) {  // a fresh copy of input1 in the output buffer each run
        std::memcpy(out, a, sizeof(T1) * static_cast<size_t>(n));
        in1 = reinterpret_cast<const T1*>(out);
      }
      if constexpr (kOut16)
        return kernels::AddMixed(ctx, q, act, TensorView<const T1>{in1, shape}, TensorView<const int8_t>{b, shape},
                                 TensorView<int16_t>{out, shape});
      else
        return kernels::Add(ctx, q, act, TensorView<const int8_t>{in1, shape}, TensorView<const int8_t>{b, shape},
                            TensorView<int8_t>{out, shape});
    });
  }
  Report(t);
}

// ---- max pool --------------------------------------------------------------

template <typename T>
void MaxPoolCases(const char* name, int32_t count, Rng& rng, KernelVariant simd, Totals& totals) {
  Tally t{name};
  for (int32_t i = 0; i < count; ++i) {
    ref::MaxPool2dParams p;
    p.filter_h = rng.Uniform(1, 3), p.filter_w = rng.Uniform(1, 3);
    p.stride_h = rng.Uniform(1, 2), p.stride_w = rng.Uniform(1, 2);
    if (rng.Uniform(0, 1)) p.padding = {rng.Uniform(0, p.filter_h - 1), rng.Uniform(0, p.filter_w - 1),
                                        rng.Uniform(0, p.filter_h - 1), rng.Uniform(0, p.filter_w - 1)};
    const int32_t n = rng.Uniform(1, 2), h = rng.Uniform(1, 9), w = rng.Uniform(1, 9);
    const int32_t c = rng.Uniform(0, 2) == 0 ? rng.Uniform(1, 5) : rng.Uniform(1, 70);
    const int32_t ph = h + p.padding.top + p.padding.bottom, pw = w + p.padding.left + p.padding.right;
    if (ph < p.filter_h || pw < p.filter_w || int64_t{n} * h * w * c > kMaxElems) {
      --i;
      continue;
    }
    const int32_t oh = (ph - p.filter_h) / p.stride_h + 1, ow = (pw - p.filter_w) / p.stride_w + 1;
    T* in = reinterpret_cast<T*>(g_input);
    Fill(rng, in, int64_t{n} * h * w * c);
    p.activation = RandomActivation<T>(rng, rng.Edgy(sizeof(T) == 1 ? -128 : -32768, sizeof(T) == 1 ? 127 : 32767));
    const Shape out_shape = MakeShape(n, oh, ow, c);
    Compare<T>(t, totals, simd, out_shape.elements(), [&](const kernels::KernelContext& ctx, T* out) {
      return kernels::MaxPool2d(ctx, p, TensorView<const T>{in, MakeShape(n, h, w, c)}, TensorView<T>{out, out_shape});
    });
  }
  Report(t);
}

// ---- LayerNorm --------------------------------------------------------------

// Rows of every width class (1.., off the vector widths, the 4096 limit),
// inputs at the extremes, constant rows and single outliers (|n| at its
// bound sqrt(d - 1)), per-channel scales of either sign (INT32_MIN too) with
// left and right shifts, biases at the int32 ends and on rounding ties,
// eps 0 to 2^62, and rows whose V is 4^k exactly (1/sqrt(V) a power of two:
// exact ties of the normalization's 64-bit rounding, at e = 31, 32, 33, on
// small n scaled up so that its last bit reaches the output).
template <typename TIn, typename TOut>
void LayerNormCases(const char* name, int32_t count, Rng& rng, KernelVariant simd, Totals& totals) {
  Tally t{name};
  constexpr int32_t kWidths[] = {1, 2, 3, 4, 5, 7, 8, 9, 15, 16, 17, 31, 33, 64, 100, 512, 4096};
  constexpr int32_t lo = sizeof(TIn) == 1 ? -128 : -32768, hi = sizeof(TIn) == 1 ? 127 : 32767;
  int32_t* bias = g_bias_wide;
  for (int32_t i = 0; i < count; ++i) {
    const int32_t mode = rng.Uniform(0, 9);
    const bool ties = mode >= 4 && mode <= 6;
    const int32_t rows = ties ? 1 : rng.Uniform(1, 3), d = kWidths[rng.Uniform(0, i % 8 == 0 ? 16 : 15)];
    TIn* in = reinterpret_cast<TIn*>(g_input);
    for (int32_t k = 0; k < rows * d; ++k)
      in[k] = static_cast<TIn>(mode == 0 || ties ? rng.Uniform(-3, 3) : rng.Edgy(lo, hi));
    if (mode == 1) for (int32_t k = 0; k < rows * d; ++k) in[k] = in[0];  // constant rows: V = eps
    if (mode == 2 || mode == 3)  // one outlier per row
      for (int32_t k = 0; k < rows * d; ++k) in[k] = static_cast<TIn>((k % d == 0) == (mode == 2) ? hi : lo);
    for (int32_t c = 0; c < d; ++c) {
      const int32_t magnitude = rng.Uniform(1 << 30, INT32_MAX);
      const int32_t shift = ties ? rng.Uniform(8, 20)  // n is small there: its last bit reaches the output
                            : rng.Uniform(0, 9) == 0 ? rng.Uniform(1, 30)
                                                     : rng.Uniform(-31, -10);
      g_requant_wide[c] = {rng.Uniform(0, 1) ? magnitude : -magnitude, shift};
      if (rng.Uniform(0, 19) == 0) g_requant_wide[c].multiplier = INT32_MIN;
      const int32_t b = rng.Uniform(0, 9);
      bias[c] = b == 0 ? INT32_MAX - rng.Uniform(0, 300)
                : b == 1 ? INT32_MIN + rng.Uniform(0, 300)
                : b == 2 ? rng.Uniform(-1000, 1000) * 256 + 128  // ties of the final rounding by 2^8
                         : rng.Uniform(-(1 << 24), 1 << 24);
    }
    ref::LayerNormParams p;
    p.channels = d;
    const int32_t e = rng.Uniform(0, 3);
    p.eps_term = e == 0 ? 0
                 : e == 1 ? static_cast<int64_t>((uint64_t{rng.Next()} << 32 | rng.Next()) >> rng.Uniform(1, 63))
                 : e == 2 ? int64_t{1} << 62
                          : rng.Uniform(0, 100);
    if (ties) {  // V = d * sum_sq - sum^2 + eps = 4^k
      int64_t sum = 0, sum_sq = 0;
      for (int32_t c = 0; c < d; ++c) sum += in[c], sum_sq += int64_t{in[c]} * in[c];
      p.eps_term = (int64_t{1} << (2 * rng.Uniform(26, 28))) - (int64_t{d} * sum_sq - sum * sum);
      if (p.eps_term < 0) p.eps_term = 0;
    }
    p.channel_scale = g_requant_wide;
    p.channel_bias = bias;
    const ref::LayerNormDims dims{rows, d};
    Compare<TOut>(t, totals, simd, int64_t{rows} * d, [&](const kernels::KernelContext& ctx, TOut* out) {
      return kernels::LayerNorm(ctx, p, dims, in, out);
    });
  }
  Report(t);
}

// ---- softmax -----------------------------------------------------------------

// Rows of 1.. keys (off the 4-lane step, past 256), inputs at the extremes
// and constant rows, every mask rule (valid keys, block window, key bytes,
// rows that see nothing), logit scales from tiny to saturating (diffs far
// below -32 logits: exp 0) and tie-prone ones (multiplier 2^30 with shifts
// 0, -1, -2: exact ties of the 64-bit rounding of diff * multiplier), each
// output type.
template <typename TIn, typename TOut>
void SoftmaxCases(const char* name, int32_t count, Rng& rng, KernelVariant simd, Totals& totals) {
  Tally t{name};
  constexpr int32_t kKeys[] = {1, 2, 3, 4, 5, 7, 8, 9, 15, 16, 17, 31, 64, 100, 257, 300};
  constexpr int32_t lo = sizeof(TIn) == 1 ? -128 : -32768, hi = sizeof(TIn) == 1 ? 127 : 32767;
  for (int32_t i = 0; i < count; ++i) {
    const ref::SoftmaxDims dims{rng.Uniform(1, 2), rng.Uniform(1, 6), kKeys[rng.Uniform(0, 15)]};
    const int64_t n = int64_t{dims.batches} * dims.queries * dims.keys;
    TIn* in = reinterpret_cast<TIn*>(g_input);
    const int32_t spread = rng.Uniform(0, 3);  // narrow rows keep several keys near the max
    for (int64_t k = 0; k < n; ++k)
      in[k] = static_cast<TIn>(spread == 0 ? rng.Uniform(-4, 4) : rng.Edgy(lo, hi));
    if (rng.Uniform(0, 9) == 0)
      for (int64_t k = 0; k < n; ++k) in[k] = in[0];
    ref::SoftmaxMask mask;
    if (rng.Uniform(0, 2) == 0) mask.valid_keys = rng.Uniform(0, dims.keys + 2);
    if (rng.Uniform(0, 3) == 0) mask.window = rng.Uniform(0, dims.keys / dims.queries);
    if (rng.Uniform(0, 2) == 0) {
      for (int32_t k = 0; k < dims.keys; ++k) g_key_present[k] = static_cast<uint8_t>(rng.Uniform(0, 3) == 0 ? 0 : rng.Uniform(1, 255));
      mask.key_present = g_key_present;
    }
    ref::SoftmaxParams params;
    switch (rng.Uniform(0, 3)) {
      case 0: params.logit_scale = {int32_t{1} << 30, -rng.Uniform(0, 2)}; break;  // ties
      case 1: params.logit_scale = {rng.Uniform(1, INT32_MAX), rng.Uniform(-31, 30)}; break;
      case 2: params.logit_scale = {rng.Edgy(1, INT32_MAX), rng.Edgy(-31, 30)}; break;
      default: {  // a realistic beta * s_in * 2^26
        const float scale = (sizeof(TIn) == 1 ? 8.0f / 127.0f : 8.0f / 32767.0f) * 67108864.0f;
        params.logit_scale = QuantizeMultiplier(scale * (0.25f + static_cast<float>(rng.Uniform(0, 1000)) / 250.0f));
      }
    }
    Compare<TOut>(t, totals, simd, n, [&](const kernels::KernelContext& ctx, TOut* out) {
      return kernels::Softmax(ctx, params, mask, dims, in, out);
    });
  }
  Report(t);
}

// The softmax exp (kernels::SoftmaxExpOfDiffForTest) against ref's ExpOfDiff
// on every shift: exact ties of RoundingDivideByPOT64(diff * m, 31 - shift)
// of both signs' rule (diff = -odd * 2^j with m = 1 or 2^30), diffs from 0
// to INT32_MIN (results below -32 logits are 0), random multipliers. The
// softmax outputs alone could not show a tie: one Q5.26 step of the exp's
// argument is below their resolution.
void SoftmaxExpCases(Rng& rng, KernelVariant simd, Totals& totals) {
  Tally t{"softmax exp of diff (x4 lanes, ties and boundaries)"};
  constexpr int32_t kEdges[] = {0, -1, -2, -3, -65535, -65536, INT32_MIN + 1, INT32_MIN};
  (void)kernels::SetKernelVariant(simd);
  for (int32_t shift = -31; shift <= 30; ++shift)
    for (int32_t i = 0; i < 16; ++i) {
      const int32_t e = 31 - shift;
      const int32_t r = rng.Uniform(0, 3);
      Requantizer scale{r == 0 ? (e > 31 ? int32_t{1} << 30 : 1) : rng.Edgy(1, INT32_MAX), shift};
      int64_t diff[8];
      for (int32_t l = 0; l < 8; ++l) {
        const int32_t j = e > 31 ? e - 31 : e - 1;  // diff * m = odd * 2^(e-1): a tie
        const int64_t tie = -((2 * int64_t{rng.Uniform(0, 3)} + 1) << j);
        const int32_t k = rng.Uniform(0, 2);
        diff[l] = k == 0 && r == 0 && tie >= INT32_MIN ? tie
                  : k == 1                             ? kEdges[rng.Uniform(0, 7)]
                                                       : -int64_t{rng.Uniform(0, INT32_MAX)} >> rng.Uniform(0, 30);
      }
      int32_t want[8], got[8];
      for (int32_t l = 0; l < 8; ++l) {
        const int64_t scaled = ref::RoundingDivideByPOT64(diff[l] * scale.multiplier, e);
        want[l] = scaled < INT32_MIN ? 0 : ref::ExpOnNegativeValues(static_cast<int32_t>(scaled));
      }
      ++t.cases, ++totals.cases;
      const bool ran = kernels::SoftmaxExpOfDiffForTest(diff, 8, scale, got);
      t.ran += ran ? 1 : 0;
      totals.hash_scalar = Fnv1a(reinterpret_cast<const int8_t*>(want), sizeof want, totals.hash_scalar);
      if (ran) totals.hash_simd = Fnv1a(reinterpret_cast<const int8_t*>(got), sizeof got, totals.hash_simd);
      if (!ran || std::memcmp(want, got, sizeof want) != 0) {
        ++t.differ;
        if (totals.status.ok())
          totals.status = Status::Error(StatusCode::kFailedPrecondition, "the SIMD softmax exp differs from ref's",
                                        t.cases, shift);
      }
    }
  kernels::ResetKernelVariant();
  Report(t);
}

// ---- fixed-point primitives -------------------------------------------------

#if defined(__ARM_FEATURE_MVE)
// fixedpoint_helium.hpp against quant.hpp lane by lane: every shift, exact
// rounding ties of both roundings (x = odd * 2^(s-1)), INT32_MIN / INT32_MAX,
// left-shift saturation and the INT32_MIN * INT32_MIN high multiply.
void FixedPointCases(Rng& rng, Totals& totals) {
  Tally t{"fixed-point MultiplyByQuantizedMultiplier / RoundingDivideByPOT (x4 lanes)"};
  constexpr int32_t kEdges[] = {INT32_MIN, INT32_MIN + 1, -1, 0, 1, INT32_MAX, 1 << 30, -(1 << 30)};
  for (int32_t shift = -31; shift <= 30; ++shift)
    for (int32_t i = 0; i < 24; ++i) {
      int32_t x[4], m[4];
      for (int32_t l = 0; l < 4; ++l) {
        const int32_t r = rng.Uniform(0, 3);
        const int32_t s = shift < 0 ? (-shift < 16 ? -shift : 16) : 1;  // odd << (s - 1): a rounding tie
        const int64_t tie = (2 * int64_t{rng.Uniform(-30000, 30000)} + 1) << (s - 1);
        x[l] = r == 0   ? kEdges[rng.Uniform(0, 7)]
               : r == 1 ? static_cast<int32_t>(tie)
                        : static_cast<int32_t>(rng.Next());
        m[l] = rng.Uniform(0, 3) == 0 ? kEdges[rng.Uniform(0, 7)] : static_cast<int32_t>(rng.Next() | 0x40000000u);
        if (m[l] < 0 && rng.Uniform(0, 1)) m[l] = INT32_MIN;  // the one saturating high multiply
      }
      ++t.cases, ++t.ran, ++totals.cases;
      int32_t want[12], got[12];
      const int32x4_t xv = vld1q_s32(x), mv = vld1q_s32(m);
      vst1q_s32(got, simd::MultiplyByQuantizedMultiplier(xv, mv, vdupq_n_s32(shift > 0 ? shift : 0),
                                                          vdupq_n_s32(shift > 0 ? 0 : shift)));
      vst1q_s32(got + 4, simd::RoundingDivideByPOT(xv, vdupq_n_s32(shift < 0 ? shift : 0)));
      vst1q_s32(got + 8, simd::MultiplyByQuantizedMultiplier(xv, m[0], shift));  // one multiplier, general registers
      for (int32_t l = 0; l < 4; ++l) {
        const int32_t high = SaturatingRoundingDoublingHighMul(SaturatingLeftShift(x[l], shift > 0 ? shift : 0), m[l]);
        want[l] = RoundingDivideByPOT(high, shift > 0 ? 0 : -shift);
        want[4 + l] = RoundingDivideByPOT(x[l], shift < 0 ? -shift : 0);
        want[8 + l] = MultiplyByQuantizedMultiplier(x[l], m[0], shift);
      }
      totals.hash_scalar = Fnv1a(reinterpret_cast<const int8_t*>(want), sizeof want, totals.hash_scalar);
      totals.hash_simd = Fnv1a(reinterpret_cast<const int8_t*>(got), sizeof got, totals.hash_simd);
      if (std::memcmp(want, got, sizeof want) != 0) {
        ++t.differ;
        if (totals.status.ok())
          totals.status = Status::Error(StatusCode::kFailedPrecondition,
                                        "a fixed-point primitive differs from quant.hpp", t.cases, shift);
      }
    }
  Report(t);
}
#endif

}  // namespace

WorkloadResult RunWorkload() {
  WorkloadResult out;
  out.name = "every SIMD kernel against the scalar reference";
  const KernelVariant simd = kernels::BestKernelVariant();
  sqhoi_board_write("  variant: ");
  sqhoi_board_write(kernels::KernelVariantName(simd));
  sqhoi_board_write("\n");
  if (simd == KernelVariant::kScalar) {
    out.status = Status::Error(StatusCode::kUnsupported, "no SIMD variant is built into this image");
    return out;
  }
  Rng rng;
  Totals totals;
#if defined(__ARM_FEATURE_MVE)
  FixedPointCases(rng, totals);
#endif
  ConvCases<int8_t, int8_t>("conv2d s8->s8", 160, ConvGeometry::kSmall, rng, simd, totals);
  ConvCases<int8_t, int16_t>("conv2d s8->s16", 60, ConvGeometry::kSmall, rng, simd, totals);
  ConvCases<int16_t, int16_t>("conv2d s16->s16", 60, ConvGeometry::kSmall, rng, simd, totals);
  ConvCases<int16_t, int8_t>("conv2d s16->s8", 40, ConvGeometry::kSmall, rng, simd, totals);
  ConvCases<int8_t, int8_t>("conv2d 1x1 / fully connected s8->s8", 80, ConvGeometry::kOneByOne, rng, simd, totals);
  ConvCases<int8_t, int16_t>("conv2d 1x1 / fully connected s8->s16", 40, ConvGeometry::kOneByOne, rng, simd, totals);
  ConvCases<int16_t, int16_t>("conv2d 1x1 / fully connected s16->s16", 40, ConvGeometry::kOneByOne, rng, simd,
                              totals);
  ConvCases<int16_t, int8_t>("conv2d 1x1 / fully connected s16->s8", 40, ConvGeometry::kOneByOne, rng, simd, totals);
  MatMulCases<int8_t, int8_t>("matmul ABt / AB s8 x s8 -> s8", 80, rng, simd, totals);
  MatMulCases<int8_t, int16_t>("matmul ABt / AB s8 x s8 -> s16", 40, rng, simd, totals);
  MatMulCases<uint8_t, int8_t>("matmul ABt / AB u8 x s8 -> s8", 60, rng, simd, totals);
  MatMulCases<uint8_t, int16_t>("matmul ABt / AB u8 x s8 -> s16", 40, rng, simd, totals);
  MatMulCases<int16_t, int8_t>("matmul ABt / AB s16 x s8 -> s8", 40, rng, simd, totals);
  MatMulCases<int16_t, int16_t>("matmul ABt / AB s16 x s8 -> s16", 60, rng, simd, totals);
  AddCases<int8_t, int8_t>("add s8 + s8 -> s8", 80, rng, simd, totals);
  AddCases<int16_t, int16_t>("add mixed s16 + s8 -> s16", 60, rng, simd, totals);
  AddCases<int8_t, int16_t>("add mixed s8 + s8 -> s16", 40, rng, simd, totals);
  MaxPoolCases<int8_t>("max pool s8", 80, rng, simd, totals);
  MaxPoolCases<int16_t>("max pool s16", 60, rng, simd, totals);
  // Appended (the cases above keep their random streams): kernels to 7x7, strides to 3, pads to 3.
  ConvCases<int8_t, int8_t>("conv2d wide geometry s8->s8", 200, ConvGeometry::kWide, rng, simd, totals);
  ConvCases<int8_t, int16_t>("conv2d wide geometry s8->s16", 60, ConvGeometry::kWide, rng, simd, totals);
  ConvCases<int16_t, int16_t>("conv2d wide geometry s16->s16", 60, ConvGeometry::kWide, rng, simd, totals);
  LayerNormCases<int8_t, int8_t>("layernorm s8->s8", 160, rng, simd, totals);
  LayerNormCases<int16_t, int8_t>("layernorm s16->s8", 80, rng, simd, totals);
  LayerNormCases<int8_t, int16_t>("layernorm s8->s16", 80, rng, simd, totals);
  LayerNormCases<int16_t, int16_t>("layernorm s16->s16", 160, rng, simd, totals);
  SoftmaxExpCases(rng, simd, totals);
  SoftmaxCases<int8_t, uint8_t>("softmax s8->u8", 160, rng, simd, totals);
  SoftmaxCases<int8_t, int16_t>("softmax s8->s16", 120, rng, simd, totals);
  SoftmaxCases<int16_t, uint8_t>("softmax s16->u8", 120, rng, simd, totals);
  SoftmaxCases<int16_t, int16_t>("softmax s16->s16", 160, rng, simd, totals);
#ifdef SQHOI_FIRMWARE_WRONG_GOLDEN
  totals.hash_scalar ^= 1u;
#endif
  out.status = totals.status;
  out.checksum = totals.hash_simd;
  out.expected = totals.hash_scalar;
  out.frames = totals.cases;
  out.arena_bytes = sizeof g_scratch;
  return out;
}

}  // namespace sqhoi::firmware
