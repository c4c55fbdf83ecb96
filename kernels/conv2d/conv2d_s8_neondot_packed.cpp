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

using Acc = int32x4_t[kTile][4];

// Depth step kStep (4 bytes of each pixel's x) against its 4 weight vectors.
template <int kStep>
SQHOI_NEON_INLINE void Step(Acc& acc, const int8x16_t x[kTile], const int8_t* w) {
  const int8x16_t w0 = vld1q_s8(w + 64 * kStep), w1 = vld1q_s8(w + 64 * kStep + 16);
  const int8x16_t w2 = vld1q_s8(w + 64 * kStep + 32), w3 = vld1q_s8(w + 64 * kStep + 48);
#pragma GCC unroll 4
  for (int p = 0; p < kTile; ++p) {
    acc[p][0] = vdotq_laneq_s32(acc[p][0], w0, x[p], kStep);
    acc[p][1] = vdotq_laneq_s32(acc[p][1], w1, x[p], kStep);
    acc[p][2] = vdotq_laneq_s32(acc[p][2], w2, x[p], kStep);
    acc[p][3] = vdotq_laneq_s32(acc[p][3], w3, x[p], kStep);
  }
}

// The 4 windows of a tile: kInPlace taps at base[p] + offsets[t], else at
// pointers[t * 4 + p].
struct Windows {
  const int8_t* base[kTile];
  const int64_t* offsets;
  const int8_t* const* pointers;
};

// acc += windows x weights: `taps` runs of `chunks` 16-byte and `tail` 4-byte
// depth steps each, the weights of one 16-channel block from w.
template <bool kInPlace>
SQHOI_NEON_INLINE void Dot(Acc& acc, const Windows& win, const int8_t* w, int32_t taps, int32_t chunks, int32_t tail) {
  for (int32_t t = 0; t < taps; ++t) {
    const int8_t* a[kTile];
#pragma GCC unroll 4
    for (int p = 0; p < kTile; ++p) a[p] = kInPlace ? win.base[p] + win.offsets[t] : win.pointers[t * kTile + p];
    for (int32_t c = 0; c < chunks; ++c) {
      int8x16_t x[kTile];
#pragma GCC unroll 4
      for (int p = 0; p < kTile; ++p) {
        x[p] = vld1q_s8(a[p]);
        a[p] += 16;
      }
      Step<0>(acc, x, w);
      Step<1>(acc, x, w);
      Step<2>(acc, x, w);
      Step<3>(acc, x, w);
      w += 256;
    }
    for (int32_t c = 0; c < tail; ++c) {
      int8x16_t x[kTile];
#pragma GCC unroll 4
      for (int p = 0; p < kTile; ++p) {
        int32_t four;
        std::memcpy(&four, a[p], sizeof(four));
        x[p] = vreinterpretq_s8_s32(vdupq_n_s32(four));
        a[p] += 4;
      }
      Step<0>(acc, x, w);
      w += 64;
    }
  }
}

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

// TFLite MultiplyByQuantizedMultiplier on 4 channels (kLeft: some channel of
// the conv has a left shift; SQSHL by 0 is the identity otherwise).
template <bool kLeft>
SQHOI_NEON_INLINE int32x4_t Requantize(int32x4_t x, const Epilogue& e, int32_t c) {
  if (kLeft) x = SaturatingLeftShift(x, vld1q_s32(e.left_shift + c));
  return RoundingDivideByPOT(SaturatingRoundingDoublingHighMul(x, vld1q_s32(e.multiplier + c)),
                             vld1q_s32(e.right_neg + c));
}

// The TFLite ADD of a clamped conv result x (input1) and the residual r.
SQHOI_NEON_INLINE int32x4_t AddResidual(int32x4_t x, int32x4_t r, const ResidualAdd& ra) {
  const int32x4_t ls = vdupq_n_s32(ra.left_shift);
  const int32x4_t a = vshlq_s32(vsubq_s32(x, vdupq_n_s32(ra.input1_zero_point)), ls);
  const int32x4_t b = vshlq_s32(vsubq_s32(r, vdupq_n_s32(ra.input2_zero_point)), ls);
  const int32x4_t sum = vaddq_s32(MultiplyByQuantizedMultiplier(a, ra.input1_multiplier, ra.input1_shift),
                                  MultiplyByQuantizedMultiplier(b, ra.input2_multiplier, ra.input2_shift));
  return ClampAddZeroPoint(MultiplyByQuantizedMultiplier(sum, ra.output_multiplier, ra.output_shift),
                           ra.output_zero_point, ra.min, ra.max);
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

// Requantizes pixel p's 16 channels from c0 and stores them at pixel `pixel`.
template <bool kLeft>
SQHOI_NEON_INLINE void StorePixel(const Epilogue& e, const int32x4_t acc[4], int64_t pixel, int32_t c0) {
  const int32_t n = e.out_c - c0 < 16 ? e.out_c - c0 : 16;
  const int64_t offset = pixel * e.out_c + c0;
  int32x4_t x[4];
#pragma GCC unroll 4
  for (int i = 0; i < 4; ++i) x[i] = Requantize<kLeft>(acc[i], e, c0 + 4 * i);
  if (e.residual == nullptr && e.residual16 == nullptr && e.output16 == nullptr) {
    // clamp(x + zp) on saturating narrows: saturation keeps the order and
    // every bound is within int8, so the result is the int32 clamp's.
    const int16x8_t zp = vdupq_n_s16(static_cast<int16_t>(e.zp));
    const int16x8_t lo = vqaddq_s16(vcombine_s16(vqmovn_s32(x[0]), vqmovn_s32(x[1])), zp);
    const int16x8_t hi = vqaddq_s16(vcombine_s16(vqmovn_s32(x[2]), vqmovn_s32(x[3])), zp);
    int8x16_t v = vcombine_s8(vqmovn_s16(lo), vqmovn_s16(hi));
    v = vminq_s8(vmaxq_s8(v, vdupq_n_s8(static_cast<int8_t>(e.min))), vdupq_n_s8(static_cast<int8_t>(e.max)));
    Store8(v, e.output + offset, n, e.staging);
    return;
  }
#pragma GCC unroll 4
  for (int i = 0; i < 4; ++i) x[i] = ClampAddZeroPoint(x[i], e.zp, e.min, e.max);
  if (e.residual != nullptr || e.residual16 != nullptr) {
    int32x4_t r[4];
    if (e.residual != nullptr) {
      int8x16_t rv;
      if (n >= 16) {
        rv = vld1q_s8(e.residual + offset);
      } else {
        std::memset(e.staging, 0, 16);
        std::memcpy(e.staging, e.residual + offset, static_cast<size_t>(n));
        rv = vld1q_s8(e.staging);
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
    for (int i = 0; i < 4; ++i) x[i] = AddResidual(x[i], r[i], e.add);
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

// One tile: `pixels` (<= 4) real pixels from p0, every 16-channel block.
template <bool kInPlace, bool kLeft>
__attribute__((noinline)) void Tile(const PackedConvJob& pj, const Epilogue& epilogue, const Windows& win,
                                    int64_t p0, int pixels, int32_t taps, int32_t chunks, int32_t tail) {
  const Epilogue e = epilogue;  // local: not reloaded after each store
  const int32_t blocks = (e.out_c + 15) / 16;
  const int64_t block_bytes = (int64_t{taps} * (16 * chunks + 4 * tail)) * 16;  // 16 channels x K4 bytes
  for (int32_t b = 0; b < blocks; ++b) {
    const int32_t* bias = pj.bias_corr + 16 * b;
    const int32x4_t b0 = vld1q_s32(bias), b1 = vld1q_s32(bias + 4), b2 = vld1q_s32(bias + 8), b3 = vld1q_s32(bias + 12);
    Acc acc;
#pragma GCC unroll 4
    for (int p = 0; p < kTile; ++p) acc[p][0] = b0, acc[p][1] = b1, acc[p][2] = b2, acc[p][3] = b3;
    Dot<kInPlace>(acc, win, pj.weights + b * block_bytes, taps, chunks, tail);
    for (int p = 0; p < pixels; ++p) StorePixel<kLeft>(e, acc[p], p0 + p, 16 * b);
  }
}

}  // namespace

void Conv2dNeonDotPacked(const PackedConvJob& pj, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch) {
  const ConvJob& j = pj.conv;
  const NeonPackedConvScratchLayout layout = NeonPackedConvScratch(j.k_h, j.k_w, j.in_c, j.out_c);
  int8_t* pad_pixel = reinterpret_cast<int8_t*>(scratch + layout.pad_pixel);
  int64_t* offsets = reinterpret_cast<int64_t*>(scratch + layout.offsets);
  const int8_t** pointers = reinterpret_cast<const int8_t**>(scratch + layout.pointers);
  int8_t* rows = reinterpret_cast<int8_t*>(scratch + layout.rows);
  int32_t* constants = reinterpret_cast<int32_t*>(scratch + layout.constants);
  const int32_t taps = j.k_h * j.k_w, depth = taps * j.in_c;
  const bool in_place = j.in_c % 4 == 0;

  for (int32_t i = 0; i < j.in_c; ++i)
    pad_pixel[i] = j.pad_values != nullptr ? j.pad_values[i] : static_cast<int8_t>(j.input_zero_point);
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

  // In place: each tap is one run of C_in bytes; gathered: one run of K4.
  const int32_t run = in_place ? j.in_c : (depth + 3) / 4 * 4;
  const int32_t chunks = run / 16, tail = run % 16 / 4;
  const int32_t run_taps = in_place ? taps : 1;
  if (in_place)
    for (int32_t ky = 0; ky < j.k_h; ++ky)
      for (int32_t kx = 0; kx < j.k_w; ++kx) offsets[ky * j.k_w + kx] = (int64_t{ky} * j.in_w + kx) * j.in_c;
  Windows win{};
  win.offsets = offsets;
  win.pointers = pointers;

  for (int64_t p0 = pixel_begin; p0 < pixel_end; p0 += kTile) {
    const int pixels = pixel_end - p0 < kTile ? static_cast<int>(pixel_end - p0) : kTile;
    bool inside = true;
    int32_t iy0[kTile], ix0[kTile];
    int64_t image[kTile];
    for (int p = 0; p < kTile; ++p) {  // missing pixels repeat the last one, results dropped
      const int64_t q = p0 + (p < pixels ? p : pixels - 1);
      const int64_t t = q / j.out_w;
      const int32_t ox = static_cast<int32_t>(q - t * j.out_w);
      const int64_t b = t / j.out_h;
      const int32_t oy = static_cast<int32_t>(t - b * j.out_h);
      iy0[p] = oy * j.stride_h - j.pad_top, ix0[p] = ox * j.stride_w - j.pad_left;
      image[p] = b * j.in_h;
      inside = inside && iy0[p] >= 0 && iy0[p] + j.k_h <= j.in_h && ix0[p] >= 0 && ix0[p] + j.k_w <= j.in_w;
    }
    const auto at = [&](int p, int32_t iy, int32_t ix) {
      return j.input + ((image[p] + iy) * j.in_w + ix) * j.in_c;
    };
    bool in_place_tile = false;
    if (in_place && inside) {
      for (int p = 0; p < kTile; ++p) win.base[p] = at(p, iy0[p], ix0[p]);
      in_place_tile = true;
    } else if (in_place) {
      for (int32_t ky = 0; ky < j.k_h; ++ky)
        for (int32_t kx = 0; kx < j.k_w; ++kx)
          for (int p = 0; p < kTile; ++p) {
            const int32_t iy = iy0[p] + ky, ix = ix0[p] + kx;
            const bool in = iy >= 0 && iy < j.in_h && ix >= 0 && ix < j.in_w;
            pointers[(ky * j.k_w + kx) * kTile + p] = in ? at(p, iy, ix) : pad_pixel;
          }
    } else {
      const int32_t stride = static_cast<int32_t>(layout.row_stride), row = j.k_w * j.in_c;
      for (int p = 0; p < pixels; ++p) {
        int8_t* d = rows + int64_t{p} * stride;
        for (int32_t ky = 0; ky < j.k_h; ++ky, d += row) {
          const int32_t iy = iy0[p] + ky;
          if (iy >= 0 && iy < j.in_h && ix0[p] >= 0 && ix0[p] + j.k_w <= j.in_w) {  // the window row in one run
            std::memcpy(d, at(p, iy, ix0[p]), static_cast<size_t>(row));
            continue;
          }
          for (int32_t kx = 0; kx < j.k_w; ++kx) {
            const int32_t ix = ix0[p] + kx;
            const bool in = iy >= 0 && iy < j.in_h && ix >= 0 && ix < j.in_w;
            std::memcpy(d + int64_t{kx} * j.in_c, in ? at(p, iy, ix) : pad_pixel, static_cast<size_t>(j.in_c));
          }
        }
        for (int32_t k = depth; k < stride; ++k) rows[int64_t{p} * stride + k] = 0;  // meets zero weights
      }
      for (int p = 0; p < kTile; ++p)  // missing pixels read the last row, results dropped
        pointers[p] = rows + int64_t{p < pixels ? p : pixels - 1} * stride;
    }
    if (in_place_tile)
      any_left ? Tile<true, true>(pj, e, win, p0, pixels, run_taps, chunks, tail)
               : Tile<true, false>(pj, e, win, p0, pixels, run_taps, chunks, tail);
    else
      any_left ? Tile<false, true>(pj, e, win, p0, pixels, run_taps, chunks, tail)
               : Tile<false, false>(pj, e, win, p0, pixels, run_taps, chunks, tail);
  }
}

}  // namespace sqhoi::simd
