// AArch64 NEON dot-product convolution over a packed filter (PackedConvJob,
// the kNeonDot layout), bit-exact with ref::Conv2d. Microkernel: 4 output
// pixels x 16 output channels = 16 int32x4 accumulators, started at the
// packed bias_corr (bias - zp_in * sum w). Per 16 depth bytes it loads one
// activation vector per pixel and 16 weight vectors (4 depth steps x 4
// vectors of 4 channels x 4 bytes) and issues 64 lane-indexed sdot: no
// horizontal sums, no widening.
//
// Windows: with C_in % 4 == 0 every tap of a window is read in place (4
// bytes at a time divide each tap's run); a tile whose 4 windows are all
// inside the input adds the per-tap offsets to 4 base pointers, a border tile
// builds a pointer per tap and pixel (the pad pixel outside). Otherwise (the
// RGB stem) the 4 windows are gathered into rows. 1x1 convs (stride 2
// included) and linears are the one-tap case, read in place.
//
// Epilogue: TFLite's integer requantization (fixedpoint_neon.hpp), then for
// an int8 output without residual the zero point and clamp on saturating
// narrows (exact: every clamp bound is within int8); residual adds and int16
// outputs clamp in int32 first.
// Built with -march=armv8.2-a+dotprod; conv2d.cpp runs it only where
// kNeonDot is detected.
#include <arm_neon.h>

#include <cstring>

#include "kernels/conv2d/conv2d_job.hpp"
#include "kernels/fixedpoint/fixedpoint_neon.hpp"

namespace sqhoi::simd {
namespace {

#define SQHOI_NEON_INLINE inline __attribute__((always_inline))

constexpr int kTile = kNeonPackTilePixels;

// The microkernel is inline assembly: as intrinsics GCC 12 kept the 16
// weight vectors of a chunk live at once, spilling accumulators to the stack
// (measured: 2x the instructions). Registers: v16-v31 the accumulators
// (v16 + 4P + I = pixel P, channels 4I..4I+3), v0-v3 the 4 pixels'
// activations, v4-v7 weights, x9-x12 the 4 pixels' read pointers.
#define SQHOI_SDOT4(W, R0, R1, R2, R3, L)            \
  "sdot v" #R0 ".4s, " #W ".16b, v0.4b[" #L "]\n" \
  "sdot v" #R1 ".4s, " #W ".16b, v1.4b[" #L "]\n" \
  "sdot v" #R2 ".4s, " #W ".16b, v2.4b[" #L "]\n" \
  "sdot v" #R3 ".4s, " #W ".16b, v3.4b[" #L "]\n"
// Depth step L (bytes 4L..4L+3 of each pixel's vector) x 16 channels.
#define SQHOI_STEP(L)                                                                            \
  "ldp q4, q5, [%[w]], #32\n" SQHOI_SDOT4(v4, 16, 20, 24, 28, L) SQHOI_SDOT4(v5, 17, 21, 25, 29, L) \
  "ldp q6, q7, [%[w]], #32\n" SQHOI_SDOT4(v6, 18, 22, 26, 30, L) SQHOI_SDOT4(v7, 19, 23, 27, 31, L)
// One run per tap: `chunks` 16-byte then `tail` 4-byte depth steps.
#define SQHOI_RUN                 \
  "mov w13, %w[chunks]\n"         \
  "cbz w13, 2f\n"                 \
  "1:\n"                          \
  "ldr q0, [x9], #16\n"           \
  "ldr q1, [x10], #16\n"          \
  "ldr q2, [x11], #16\n"          \
  "ldr q3, [x12], #16\n"          \
  SQHOI_STEP(0) SQHOI_STEP(1) SQHOI_STEP(2) SQHOI_STEP(3) \
  "subs w13, w13, #1\n"           \
  "b.ne 1b\n"                     \
  "2:\n"                          \
  "mov w13, %w[tail]\n"           \
  "cbz w13, 4f\n"                 \
  "3:\n"                          \
  "ldr s0, [x9], #4\n"            \
  "ldr s1, [x10], #4\n"           \
  "ldr s2, [x11], #4\n"           \
  "ldr s3, [x12], #4\n"           \
  SQHOI_STEP(0)                   \
  "subs w13, w13, #1\n"           \
  "b.ne 3b\n"                     \
  "4:\n"
// Accumulators start at the bias (4 x 16 channels) and end in `out` [4][16].
#define SQHOI_LOAD_BIAS                              \
  "ld1 {v16.4s, v17.4s, v18.4s, v19.4s}, [%[bias]]\n" \
  "ld1 {v20.4s, v21.4s, v22.4s, v23.4s}, [%[bias]]\n" \
  "ld1 {v24.4s, v25.4s, v26.4s, v27.4s}, [%[bias]]\n" \
  "ld1 {v28.4s, v29.4s, v30.4s, v31.4s}, [%[bias]]\n"
#define SQHOI_STORE_ACC                                  \
  "st1 {v16.4s, v17.4s, v18.4s, v19.4s}, [%[out]], #64\n" \
  "st1 {v20.4s, v21.4s, v22.4s, v23.4s}, [%[out]], #64\n" \
  "st1 {v24.4s, v25.4s, v26.4s, v27.4s}, [%[out]], #64\n" \
  "st1 {v28.4s, v29.4s, v30.4s, v31.4s}, [%[out]]\n"
#define SQHOI_DOT_CLOBBERS                                                                                   \
  "v0", "v1", "v2", "v3", "v4", "v5", "v6", "v7", "v16", "v17", "v18", "v19", "v20", "v21", "v22", "v23", "v24", \
      "v25", "v26", "v27", "v28", "v29", "v30", "v31", "x9", "x10", "x11", "x12", "x13", "x14", "cc", "memory"

// The 4 windows of a tile: in place, taps at base[p] + offsets[t]; else at
// pointers[t * 4 + p].
struct Windows {
  const int8_t* base[kTile];
  const int64_t* offsets;
  const int8_t* const* pointers;
};

// acc[p][c] = bias[c] + windows x weights (16 channels from w): `taps` runs
// of `chunks` 16-byte and `tail` 4-byte depth steps each.
template <bool kInPlace>
SQHOI_NEON_INLINE void Dot(int32_t* acc, const int32_t* bias, const Windows& win, const int8_t* w, int32_t taps,
                           int32_t chunks, int32_t tail) {
  if (kInPlace) {
    const int64_t* off = win.offsets;
    asm volatile(SQHOI_LOAD_BIAS
                 "5:\n"
                 "ldr x14, [%[off]], #8\n"
                 "add x9, %[b0], x14\n"
                 "add x10, %[b1], x14\n"
                 "add x11, %[b2], x14\n"
                 "add x12, %[b3], x14\n" SQHOI_RUN
                 "subs %w[taps], %w[taps], #1\n"
                 "b.ne 5b\n" SQHOI_STORE_ACC
                 : [w] "+r"(w), [off] "+r"(off), [taps] "+r"(taps), [out] "+r"(acc)
                 : [b0] "r"(win.base[0]), [b1] "r"(win.base[1]), [b2] "r"(win.base[2]), [b3] "r"(win.base[3]),
                   [chunks] "r"(chunks), [tail] "r"(tail), [bias] "r"(bias)
                 : SQHOI_DOT_CLOBBERS);
  } else {
    const int8_t* const* ptrs = win.pointers;
    asm volatile(SQHOI_LOAD_BIAS
                 "5:\n"
                 "ldp x9, x10, [%[ptrs]], #16\n"
                 "ldp x11, x12, [%[ptrs]], #16\n" SQHOI_RUN
                 "subs %w[taps], %w[taps], #1\n"
                 "b.ne 5b\n" SQHOI_STORE_ACC
                 : [w] "+r"(w), [ptrs] "+r"(ptrs), [taps] "+r"(taps), [out] "+r"(acc)
                 : [chunks] "r"(chunks), [tail] "r"(tail), [bias] "r"(bias)
                 : SQHOI_DOT_CLOBBERS);
  }
}
#undef SQHOI_DOT_CLOBBERS
#undef SQHOI_STORE_ACC
#undef SQHOI_LOAD_BIAS
#undef SQHOI_RUN
#undef SQHOI_STEP
#undef SQHOI_SDOT4

// The job's epilogue scalars, copied once per call (int8 output stores could
// alias the job, so reading them from it would reload them after each store).
struct Epilogue {
  int32_t zp, min, max;
  int32_t out_c;
  const int8_t* residual;
  const int16_t* residual16;
  int8_t* output;
  int16_t* output16;
  ResidualAdd add;
  const int32_t* multiplier;  // scratch: [channels] each
  const int32_t* left_shift;
  const int32_t* right_neg;
  int8_t* staging;  // 64 bytes: a channel tail's lanes before the partial store
};

// The constants of the fused TFLite ADD as vectors, made once per call.
struct AddVectors {
  int32x4_t conv_zp, conv_lo, conv_hi;  // the conv result's clamp (lo/hi less its zero point)
  int32x4_t zp1, zp2, left_shift, out_zp, lo, hi;  // lo/hi: the final clamp less out_zp
  int32x4_t m1, l1, r1, m2, l2, r2, mo, lo_shift, ro;  // {multiplier, left shift, -right shift}
};

AddVectors MakeAddVectors(const ResidualAdd& ra, int32_t zp, int32_t min, int32_t max) {
  const auto left = [](int32_t shift) { return vdupq_n_s32(shift > 0 ? shift : 0); };
  const auto right = [](int32_t shift) { return vdupq_n_s32(shift > 0 ? 0 : shift); };
  AddVectors v;
  v.conv_zp = vdupq_n_s32(zp), v.conv_lo = vdupq_n_s32(min - zp), v.conv_hi = vdupq_n_s32(max - zp);
  v.zp1 = vdupq_n_s32(ra.input1_zero_point), v.zp2 = vdupq_n_s32(ra.input2_zero_point);
  v.left_shift = vdupq_n_s32(ra.left_shift), v.out_zp = vdupq_n_s32(ra.output_zero_point);
  v.lo = vdupq_n_s32(ra.min - ra.output_zero_point), v.hi = vdupq_n_s32(ra.max - ra.output_zero_point);
  v.m1 = vdupq_n_s32(ra.input1_multiplier), v.l1 = left(ra.input1_shift), v.r1 = right(ra.input1_shift);
  v.m2 = vdupq_n_s32(ra.input2_multiplier), v.l2 = left(ra.input2_shift), v.r2 = right(ra.input2_shift);
  v.mo = vdupq_n_s32(ra.output_multiplier), v.lo_shift = left(ra.output_shift), v.ro = right(ra.output_shift);
  return v;
}

// The TFLite ADD of a clamped conv result x (input1) and the residual r.
SQHOI_NEON_INLINE int32x4_t AddResidual(int32x4_t x, int32x4_t r, const AddVectors& v) {
  const int32x4_t a = vshlq_s32(vsubq_s32(x, v.zp1), v.left_shift);
  const int32x4_t b = vshlq_s32(vsubq_s32(r, v.zp2), v.left_shift);
  const int32x4_t sum = vaddq_s32(MultiplyByQuantizedMultiplier(a, v.m1, v.l1, v.r1),
                                  MultiplyByQuantizedMultiplier(b, v.m2, v.l2, v.r2));
  const int32x4_t y = MultiplyByQuantizedMultiplier(sum, v.mo, v.lo_shift, v.ro);
  return vaddq_s32(vminq_s32(vmaxq_s32(y, v.lo), v.hi), v.out_zp);
}

// Stores 16 channels (int8 lanes in v) at out, or the first n through staging.
SQHOI_NEON_INLINE void Store8(int8x16_t v, int8_t* out, int32_t n, int8_t* staging) {
  if (n >= 16) {
    vst1q_s8(out, v);
    return;
  }
  vst1q_s8(staging, v);
  std::memcpy(out, staging, static_cast<size_t>(n));
}

// The plain case (int8 output, no residual): 16 channels of one pixel with
// the block's constants in registers; clamp(x + zp) on saturating narrows
// (saturation keeps the order and every bound is within int8, so the result
// is the int32 clamp's).
template <bool kLeft>
SQHOI_NEON_INLINE void StorePlain(const int32_t* sums, const int32x4_t m[4], const int32x4_t l[4],
                                  const int32x4_t r[4], int16x8_t zp, int8x16_t lo, int8x16_t hi, int8_t* out,
                                  int32_t n, int8_t* staging) {
  int32x4_t x[4];
#pragma GCC unroll 4
  for (int i = 0; i < 4; ++i) {
    x[i] = vld1q_s32(sums + 4 * i);
    if (kLeft) x[i] = SaturatingLeftShift(x[i], l[i]);
    // RoundingDivideByPOT with its fixup as one ssra (plain add): SQRDMULH
    // never returns below -(2^31 - 1), so x - 1 cannot wrap.
    x[i] = SaturatingRoundingDoublingHighMul(x[i], m[i]);
    x[i] = vrshlq_s32(vsraq_n_s32(x[i], vandq_s32(x[i], r[i]), 31), r[i]);
  }
  const int16x8_t x01 = vqaddq_s16(vqmovn_high_s32(vqmovn_s32(x[0]), x[1]), zp);
  const int16x8_t x23 = vqaddq_s16(vqmovn_high_s32(vqmovn_s32(x[2]), x[3]), zp);
  Store8(vminq_s8(vmaxq_s8(vqmovn_high_s16(vqmovn_s16(x01), x23), lo), hi), out, n, staging);
}

// Requantizes one pixel's 16 channels from c0 and stores them at `pixel`:
// the residual add and int16 output (clamped in int32, then narrowed).
template <bool kLeft>
SQHOI_NEON_INLINE void StorePixel(const Epilogue& e, const AddVectors& add, const int32x4_t m[4],
                                  const int32x4_t l[4], const int32x4_t rs[4], const int32_t* sums, int64_t pixel,
                                  int32_t c0) {
  const int32_t n = e.out_c - c0 < 16 ? e.out_c - c0 : 16;
  const int64_t offset = pixel * e.out_c + c0;
  int32x4_t x[4];
#pragma GCC unroll 4
  for (int i = 0; i < 4; ++i) {
    x[i] = vld1q_s32(sums + 4 * i);
    if (kLeft) x[i] = SaturatingLeftShift(x[i], l[i]);
    x[i] = RoundingDivideByPOT(SaturatingRoundingDoublingHighMul(x[i], m[i]), rs[i]);
    x[i] = vaddq_s32(vminq_s32(vmaxq_s32(x[i], add.conv_lo), add.conv_hi), add.conv_zp);
  }
  if (e.residual != nullptr || e.residual16 != nullptr) {
    int32x4_t r[4];
    if (e.residual != nullptr) {
      int8x16_t rv;
      if (n >= 16) {
        rv = vld1q_s8(e.residual + offset);
      } else {
        int8_t lanes[16] = {};
        std::memcpy(lanes, e.residual + offset, static_cast<size_t>(n));
        rv = vld1q_s8(lanes);
      }
      const int16x8_t r0 = vmovl_s8(vget_low_s8(rv)), r1 = vmovl_high_s8(rv);
      r[0] = vmovl_s16(vget_low_s16(r0)), r[1] = vmovl_high_s16(r0);
      r[2] = vmovl_s16(vget_low_s16(r1)), r[3] = vmovl_high_s16(r1);
    } else {
      int16x8_t r0, r1;
      if (n >= 16) {
        r0 = vld1q_s16(e.residual16 + offset), r1 = vld1q_s16(e.residual16 + offset + 8);
      } else {
        int16_t lanes[16] = {};
        std::memcpy(lanes, e.residual16 + offset, sizeof(int16_t) * static_cast<size_t>(n));
        r0 = vld1q_s16(lanes), r1 = vld1q_s16(lanes + 8);
      }
      r[0] = vmovl_s16(vget_low_s16(r0)), r[1] = vmovl_high_s16(r0);
      r[2] = vmovl_s16(vget_low_s16(r1)), r[3] = vmovl_high_s16(r1);
    }
#pragma GCC unroll 4
    for (int i = 0; i < 4; ++i) x[i] = AddResidual(x[i], r[i], add);
  }
  // x is clamped to the output type's range: the narrows are exact.
  const int16x8_t lo = vcombine_s16(vqmovn_s32(x[0]), vqmovn_s32(x[1]));
  const int16x8_t hi = vcombine_s16(vqmovn_s32(x[2]), vqmovn_s32(x[3]));
  if (e.output16 != nullptr) {
    int16_t* out = e.output16 + offset;
    if (n >= 16) {
      vst1q_s16(out, lo);
      vst1q_s16(out + 8, hi);
    } else {
      int16_t lanes[16];
      vst1q_s16(lanes, lo);
      vst1q_s16(lanes + 8, hi);
      std::memcpy(out, lanes, sizeof(int16_t) * static_cast<size_t>(n));
    }
    return;
  }
  Store8(vcombine_s8(vqmovn_s16(lo), vqmovn_s16(hi)), e.output + offset, n, e.staging);
}

// n bytes from src to dst: 16-byte vectors, the last one overlapping (a
// window row of the RGB stem is 21 bytes: 2 loads and 2 stores, no call).
SQHOI_NEON_INLINE void CopyRun(int8_t* dst, const int8_t* src, int32_t n) {
  if (n >= 16) {
    int32_t i = 0;
    for (; i + 16 <= n; i += 16) vst1q_s8(dst + i, vld1q_s8(src + i));
    if (i < n) vst1q_s8(dst + n - 16, vld1q_s8(src + n - 16));
    return;
  }
  // Short runs (one RGB pixel at a border) inline: a memcpy call costs more.
  int32_t i = 0;
  for (; i + 4 <= n; i += 4) std::memcpy(dst + i, src + i, 4);
  if (i < n) dst[i] = src[i];
  if (i + 1 < n) dst[i + 1] = src[i + 1];
  if (i + 2 < n) dst[i + 2] = src[i + 2];
}

// A border tile's window pointers [tap][pixel]: the input where the tap is
// inside, else the pad pixel. kK: a k x k kernel unrolled (0: any).
template <int kK>
SQHOI_NEON_INLINE void BorderPointers(const int8_t** pointers, const int8_t* input, const int8_t* pad_pixel,
                                      const int64_t* offsets, const int64_t corner[kTile], const int32_t iy0[kTile],
                                      const int32_t ix0[kTile], int32_t in_h, int32_t in_w, int32_t k_h, int32_t k_w) {
  const int32_t kh = kK > 0 ? kK : k_h, kw = kK > 0 ? kK : k_w;
  for (int p = 0; p < kTile; ++p) {
    const int8_t** dst = pointers + p;
#pragma GCC unroll 4
    for (int32_t ky = 0; ky < kh; ++ky) {
      const bool row_in = static_cast<uint32_t>(iy0[p] + ky) < static_cast<uint32_t>(in_h);
#pragma GCC unroll 4
      for (int32_t kx = 0; kx < kw; ++kx, dst += kTile) {
        const bool in = row_in && static_cast<uint32_t>(ix0[p] + kx) < static_cast<uint32_t>(in_w);
        *dst = in ? input + (corner[p] + offsets[ky * kw + kx]) : pad_pixel;
      }
    }
  }
}

// The call's tile loop, one instantiation per epilogue kind so that its
// setup runs once per call, not per tile. kPlain: int8 output without
// residual (StorePlain), else StorePixel; kLeft: some channel shifts left.
template <bool kLeft, bool kPlain>
__attribute__((noinline)) void RunTiles(const PackedConvJob& pj, const Epilogue& epilogue, const NeonPackedConvScratchLayout& layout,
              uint8_t* scratch, int64_t pixel_begin, int64_t pixel_end) {
  const ConvJob& j = pj.conv;
  // Locals: int8 stores could alias the job and the epilogue, so reading
  // them there would reload them after each store.
  const int32_t in_h = j.in_h, in_w = j.in_w, in_c = j.in_c, k_h = j.k_h, k_w = j.k_w;
  const int32_t out_h = j.out_h, out_w = j.out_w, stride_h = j.stride_h, stride_w = j.stride_w;
  const int32_t pad_top = j.pad_top, pad_left = j.pad_left, out_c = j.out_c;
  const int8_t* const input = j.input;
  const int8_t* const weights = pj.weights;
  const int32_t* const bias_corr = pj.bias_corr;
  const Epilogue& e = epilogue;  // StorePixel's fields; the plain path's are locals below
  int8_t* const out_base = e.output;
  int8_t* const staging = e.staging;
  const int32_t *const mult_base = e.multiplier, *const right_base = e.right_neg, *const left_base = e.left_shift;
  const int8_t* pad_pixel = reinterpret_cast<const int8_t*>(scratch + layout.pad_pixel);
  const int8_t* pad_row = pad_pixel;  // gathered: k_w pad pixels
  const int64_t* offsets = reinterpret_cast<const int64_t*>(scratch + layout.offsets);
  const int8_t** pointers = reinterpret_cast<const int8_t**>(scratch + layout.pointers);
  int8_t* rows = reinterpret_cast<int8_t*>(scratch + layout.rows);
  const int16x8_t zp = vdupq_n_s16(static_cast<int16_t>(e.zp));
  const int8x16_t lo = vdupq_n_s8(static_cast<int8_t>(e.min)), hi = vdupq_n_s8(static_cast<int8_t>(e.max));
  static_assert(sizeof(AddVectors) <= kNeonPackAddBytes, "NeonPackedConvScratch sizes the add constants");
  AddVectors& add = *reinterpret_cast<AddVectors*>(scratch + layout.add);
  add = MakeAddVectors(e.add, e.zp, e.min, e.max);
  int32_t* const sums = reinterpret_cast<int32_t*>(scratch + layout.sums);  // [pixel][channel] of one block

  const int32_t taps = k_h * k_w, depth = taps * in_c, blocks = (out_c + 15) / 16;
  const bool in_place = in_c % 4 == 0;
  // In place: each tap is one run of C_in bytes; gathered: one run of K4.
  const int32_t run = in_place ? in_c : (depth + 3) / 4 * 4;
  const int32_t chunks = run / 16, tail = run % 16 / 4, run_taps = in_place ? taps : 1;
  const int64_t block_bytes = int64_t{16} * ((depth + 3) / 4 * 4);  // 16 channels x K4 bytes
  const int64_t in_row = int64_t{in_w} * in_c, row = int64_t{k_w} * in_c;
  const int64_t row_stride = layout.row_stride;
  Windows win{};
  win.offsets = offsets;
  win.pointers = pointers;

  // Output coordinates of the next pixel, stepped rather than divided per pixel.
  int32_t ox = static_cast<int32_t>(pixel_begin % out_w), oy = static_cast<int32_t>(pixel_begin / out_w % out_h);
  int64_t image = pixel_begin / out_w / out_h * in_h;  // first input row of the pixel's batch
  for (int64_t p0 = pixel_begin; p0 < pixel_end; p0 += kTile) {
    const int pixels = pixel_end - p0 < kTile ? static_cast<int>(pixel_end - p0) : kTile;
    int32_t iy0[kTile], ix0[kTile];
    int64_t rows0[kTile];
    bool inside;
    if (pixels == kTile && ox + kTile <= out_w) {  // one output row: the common case
      const int32_t iy = oy * stride_h - pad_top, ix = ox * stride_w - pad_left;
      for (int p = 0; p < kTile; ++p) iy0[p] = iy, ix0[p] = ix + p * stride_w, rows0[p] = image;
      inside = iy >= 0 && iy + k_h <= in_h && ix >= 0 && ix + (kTile - 1) * stride_w + k_w <= in_w;
      if ((ox += kTile) == out_w) {
        ox = 0;
        if (++oy == out_h) oy = 0, image += in_h;
      }
    } else {
      inside = true;
      for (int p = 0; p < kTile; ++p) {  // missing pixels repeat the last one, results dropped
        iy0[p] = oy * stride_h - pad_top, ix0[p] = ox * stride_w - pad_left;
        rows0[p] = image;
        inside = inside && iy0[p] >= 0 && iy0[p] + k_h <= in_h && ix0[p] >= 0 && ix0[p] + k_w <= in_w;
        if (p + 1 < pixels && ++ox == out_w) {
          ox = 0;
          if (++oy == out_h) oy = 0, image += in_h;
        }
      }
      if (pixels == kTile && ++ox == out_w) {  // the next tile's first pixel
        ox = 0;
        if (++oy == out_h) oy = 0, image += in_h;
      }
    }
    // Offsets of the windows' corners from the input, not pointers: a corner may lie outside.
    int64_t corner[kTile];
    for (int p = 0; p < kTile; ++p) corner[p] = ((rows0[p] + iy0[p]) * in_w + ix0[p]) * in_c;
    const bool in_place_tile = in_place && inside;
    if (in_place_tile) {
      for (int p = 0; p < kTile; ++p) win.base[p] = input + corner[p];
    } else if (in_place) {
      if (k_h == 3 && k_w == 3)
        BorderPointers<3>(pointers, input, pad_pixel, offsets, corner, iy0, ix0, in_h, in_w, k_h, k_w);
      else
        BorderPointers<0>(pointers, input, pad_pixel, offsets, corner, iy0, ix0, in_h, in_w, k_h, k_w);
    } else {
      for (int p = 0; p < pixels; ++p) {
        int8_t* d = rows + p * row_stride;
        const int8_t* src = input + corner[p];
        if (ix0[p] >= 0 && ix0[p] + k_w <= in_w && iy0[p] >= 0 && iy0[p] + k_h <= in_h) {  // k_h runs
          if (row >= 16 && row <= 32)  // the RGB stem's 21 bytes: two overlapping vectors
            for (int32_t ky = 0; ky < k_h; ++ky, d += row, src += in_row) {
              vst1q_s8(d, vld1q_s8(src));
              vst1q_s8(d + row - 16, vld1q_s8(src + row - 16));
            }
          else
            for (int32_t ky = 0; ky < k_h; ++ky, d += row, src += in_row) CopyRun(d, src, static_cast<int32_t>(row));
          continue;
        }
        // A border window: per row, the pad row's pixels left and right of the input's columns.
        const int32_t lo_kx = ix0[p] >= 0 ? 0 : -ix0[p] < k_w ? -ix0[p] : k_w;
        const int32_t hi_kx = in_w - ix0[p] < k_w ? in_w - ix0[p] : k_w;
        const int64_t left = int64_t{lo_kx} * in_c, right = int64_t{hi_kx > lo_kx ? hi_kx : lo_kx} * in_c;
        for (int32_t ky = 0; ky < k_h; ++ky, d += row) {
          if (static_cast<uint32_t>(iy0[p] + ky) >= static_cast<uint32_t>(in_h)) {
            CopyRun(d, pad_row, static_cast<int32_t>(row));
            continue;
          }
          const int64_t at = corner[p] + ky * in_row;
          if (left > 0) CopyRun(d, pad_row, static_cast<int32_t>(left));
          if (right > left) CopyRun(d + left, input + at + left, static_cast<int32_t>(right - left));
          if (row > right) CopyRun(d + right, pad_row, static_cast<int32_t>(row - right));
        }
      }
      for (int p = 0; p < kTile; ++p)  // missing pixels read the last row, results dropped
        pointers[p] = rows + (p < pixels ? p : pixels - 1) * row_stride;
    }

    int8_t* const output = out_base + p0 * out_c;
    for (int32_t b = 0; b < blocks; ++b) {
      const int32_t c0 = 16 * b, n = out_c - c0 < 16 ? out_c - c0 : 16;
      if (in_place_tile)
        Dot<true>(sums, bias_corr + c0, win, weights + b * block_bytes, run_taps, chunks, tail);
      else
        Dot<false>(sums, bias_corr + c0, win, weights + b * block_bytes, run_taps, chunks, tail);
      const int32_t *mult = mult_base + c0, *right = right_base + c0, *left = left_base + c0;
      const int32x4_t m[4] = {vld1q_s32(mult), vld1q_s32(mult + 4), vld1q_s32(mult + 8), vld1q_s32(mult + 12)};
      const int32x4_t r[4] = {vld1q_s32(right), vld1q_s32(right + 4), vld1q_s32(right + 8), vld1q_s32(right + 12)};
      int32x4_t l[4] = {};
      if (kLeft)
        for (int i = 0; i < 4; ++i) l[i] = vld1q_s32(left + 4 * i);
      if (kPlain) {
        int8_t* out = output + c0;
        StorePlain<kLeft>(sums, m, l, r, zp, lo, hi, out, n, staging);
        if (pixels > 1) StorePlain<kLeft>(sums + 16, m, l, r, zp, lo, hi, out + out_c, n, staging);
        if (pixels > 2) StorePlain<kLeft>(sums + 32, m, l, r, zp, lo, hi, out + 2 * out_c, n, staging);
        if (pixels > 3) StorePlain<kLeft>(sums + 48, m, l, r, zp, lo, hi, out + 3 * out_c, n, staging);
      } else {
        for (int p = 0; p < pixels; ++p) StorePixel<kLeft>(e, add, m, l, r, sums + 16 * p, p0 + p, c0);
      }
    }
  }
}

}  // namespace

void Conv2dNeonDotPacked(const PackedConvJob& pj, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch) {
  const ConvJob& j = pj.conv;
  const NeonPackedConvScratchLayout layout = NeonPackedConvScratch(j.k_h, j.k_w, j.in_c, j.out_c);
  int8_t* pad_pixel = reinterpret_cast<int8_t*>(scratch + layout.pad_pixel);
  int64_t* offsets = reinterpret_cast<int64_t*>(scratch + layout.offsets);
  int8_t* rows = reinterpret_cast<int8_t*>(scratch + layout.rows);
  int32_t* constants = reinterpret_cast<int32_t*>(scratch + layout.constants);
  const int64_t depth = int64_t{j.k_h} * j.k_w * j.in_c;
  const bool in_place = j.in_c % 4 == 0;

  for (int32_t i = 0; i < j.in_c; ++i)
    pad_pixel[i] = j.pad_values != nullptr ? j.pad_values[i] : static_cast<int8_t>(j.input_zero_point);
  if (!in_place)  // a window row of pad pixels
    for (int32_t i = j.in_c; i < j.k_w * j.in_c; ++i) pad_pixel[i] = pad_pixel[i - j.in_c];
  if (in_place)
    for (int32_t ky = 0; ky < j.k_h; ++ky)
      for (int32_t kx = 0; kx < j.k_w; ++kx) offsets[ky * j.k_w + kx] = (int64_t{ky} * j.in_w + kx) * j.in_c;
  else  // the gathered rows' depth padding meets zero weights; windows never overwrite it
    for (int p = 0; p < kTile; ++p)
      for (int64_t k = depth; k < layout.row_stride; ++k) rows[p * layout.row_stride + k] = 0;
  Epilogue e;
  e.zp = j.output_zero_point, e.min = j.min, e.max = j.max, e.out_c = j.out_c;
  e.residual = j.residual.input, e.residual16 = j.residual.input16;
  e.output = j.output, e.output16 = j.output16;
  e.add = j.residual;
  int32_t* multiplier = constants;
  int32_t* left = constants + layout.channels;
  int32_t* right_neg = constants + 2 * layout.channels;
  bool any_left = false;
  for (int32_t c = 0; c < layout.channels; ++c) {  // lanes past out_c are computed on, never stored
    const int32_t shift = c < j.out_c ? j.requant[2 * c + 1] : 0;
    multiplier[c] = c < j.out_c ? j.requant[2 * c] : 0;
    left[c] = shift > 0 ? shift : 0;
    right_neg[c] = shift > 0 ? 0 : shift;
    any_left = any_left || shift > 0;
  }
  e.multiplier = multiplier, e.left_shift = left, e.right_neg = right_neg;
  e.staging = reinterpret_cast<int8_t*>(scratch + layout.staging);
  const bool plain = e.residual == nullptr && e.residual16 == nullptr && e.output16 == nullptr;
  if (plain)
    any_left ? RunTiles<true, true>(pj, e, layout, scratch, pixel_begin, pixel_end)
             : RunTiles<false, true>(pj, e, layout, scratch, pixel_begin, pixel_end);
  else
    any_left ? RunTiles<true, false>(pj, e, layout, scratch, pixel_begin, pixel_end)
             : RunTiles<false, false>(pj, e, layout, scratch, pixel_begin, pixel_end);
}

}  // namespace sqhoi::simd
