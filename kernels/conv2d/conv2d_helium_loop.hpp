// The Cortex-M55 Helium (MVE) convolution loop (conv2d_s8_helium.cpp: int8
// inputs, VMLADAVA.S8; conv2d_s16_helium.cpp: int16 inputs, 16x8, VLDRB.S16
// widening the weights into VMLADAVA.S16), bit-exact with ref::Conv2d, over
// an element policy P: its element type, elements per vector (kStep), the
// loads (full and predicated), the dot product and whether the zero-point
// correction applies (int8: windows keep the raw x, bias_corr takes out
// zp_in * sum(w); int16 inputs have zero point 0). All in an anonymous
// namespace, included by those two files only.
//
// Its own loop, not conv2d_driver.hpp's: on the M55 every instruction
// outside the dot products counts in full, so the loop is shaped for MVE
// (8 q registers; VMLADAVA's sums in general registers):
//   - output pixels in pairs, output channels in pairs: a 2x2 block is 4
//     loads + 4 VMLADAVA + the loop branch per vector of depth, and a pair of
//     pixels walks every channel of the block in one call (an odd last pixel:
//     1x4 blocks);
//   - a 1x1 conv (and so FC) reads its rows in place (the input pixel or
//     the pad row); other convs gather each window once per pixel with
//     16-byte copies (a run's last vector overlaps the one before it), the
//     padding copied from a pre-expanded pad row;
//   - the requant constants of 4 channels sit side by side (ChannelQuad),
//     loaded once for the pair's two pixels, and the epilogue is specialized
//     on its output / residual types.
// Scratch: ConvScratch(P::kRows, ...) as the shared driver's (rows 0 and 1
// the pair's windows, row 2 the pad row; the accumulators; the constants).
#pragma once

#include <arm_mve.h>

#include <cstdint>

#include "kernels/conv2d/conv2d_helium.hpp"
#include "kernels/conv2d/conv2d_job.hpp"

namespace sqhoi::simd {
namespace {

// The constants of 4 output channels in the order the epilogue reads them.
struct ChannelQuad {
  int32_t bias_corr[4];  // bias - zp_in * sum w
  int32_t multiplier[4];
  int32_t left_shift[4];
  int32_t right_neg[4];  // -right shift (VRSHL's convention)
};
static_assert(sizeof(ChannelQuad) == 4 * 4 * sizeof(int32_t), "ConvScratch's block holds 4 int32 per lane");

template <class P>
void PrepareQuads(const ConvJob& j, int32_t depth, int32_t c0, int32_t cb, int32_t lanes, ChannelQuad* q) {
  const int32_t zp = P::kZeroPointCorrection ? j.input_zero_point : 0;
  for (int32_t i = 0; i < lanes; ++i) {
    ChannelQuad& d = q[i / 4];
    const int32_t l = i % 4;
    if (i >= cb) {
      d.bias_corr[l] = d.multiplier[l] = d.left_shift[l] = d.right_neg[l] = 0;
      continue;
    }
    int32_t sum_w = 0;  // VADDVA.S8, then the tail predicated (|sum| <= 128 * kMaxDepth)
    if constexpr (P::kZeroPointCorrection) {
      const int8_t* w = j.filter + int64_t{c0 + i} * depth;
      int32_t k = depth;
      for (; k >= 16; k -= 16, w += 16) sum_w = vaddvaq_s8(sum_w, vld1q_s8(w));
      if (k > 0) sum_w = vaddvaq_s8(sum_w, vldrbq_z_s8(w, vctp8q(static_cast<uint32_t>(k))));
    }
    const int64_t bias = j.bias != nullptr ? j.bias[c0 + i] : 0;
    // |bias| + |zp * sum_w| <= the validated accumulator bound < 2^31.
    d.bias_corr[l] = static_cast<int32_t>(bias - int64_t{zp} * sum_w);
    const int32_t shift = j.requant[2 * (c0 + i) + 1];
    d.multiplier[l] = j.requant[2 * (c0 + i)];
    d.left_shift[l] = shift > 0 ? shift : 0;
    d.right_neg[l] = shift > 0 ? 0 : shift;
  }
}

// n bytes from src to dst: whole vectors, then the last 16 bytes again
// (overlapping, no predicate) or, below 16 bytes, one predicated copy.
inline void CopyBytes(uint8_t* __restrict dst, const uint8_t* __restrict src, int32_t n) {
  if (n < 16) {
    const mve_pred16_t p = vctp8q(static_cast<uint32_t>(n));
    vstrbq_p_u8(dst, vldrbq_z_u8(src, p), p);
    return;
  }
  for (; n >= 16; n -= 16, src += 16, dst += 16) vst1q_u8(dst, vld1q_u8(src));
  if (n > 0) vst1q_u8(dst + n - 16, vld1q_u8(src + n - 16));
}

// n elements (int8 or int16) from src to dst, as bytes.
template <typename T>
inline void Copy(T* __restrict dst, const T* __restrict src, int32_t n) {
  CopyBytes(reinterpret_cast<uint8_t*>(dst), reinterpret_cast<const uint8_t*>(src), n * static_cast<int32_t>(sizeof(T)));
}

// The geometry the pixel loop reads, copied out of the job (int8 stores
// could alias it, which would make the compiler re-read every field).
template <typename Elem>
struct Geometry {
  const Elem* input;
  int32_t in_h, in_w, c, k_h, k_w, stride_h, stride_w, pad_top, pad_left, out_h, out_w;
  int32_t depth, full, tail;  // depth = K, full = K / (elements per vector), tail = the rest
};

// Output pixel (b, oy, ox), advanced one pixel at a time (no divisions).
struct Pixel {
  int32_t b, oy, ox;
  template <class G>
  void Next(const G& g) {
    if (++ox < g.out_w) return;
    ox = 0;
    if (++oy < g.out_h) return;
    oy = 0, ++b;
  }
};

// Window's general case: rows or columns in the padding.
template <typename Elem>
__attribute__((noinline)) const Elem* WindowAtBorder(const Geometry<Elem>& g, const Pixel& px, const Elem* pad_row,
                                                     Elem* __restrict dst) {
  const int32_t iy0 = px.oy * g.stride_h - g.pad_top, ix0 = px.ox * g.stride_w - g.pad_left, c = g.c;
  // Columns of the window left of / right of the input (pad) and inside.
  int32_t left = ix0 < 0 ? -ix0 : 0, right = ix0 + g.k_w > g.in_w ? ix0 + g.k_w - g.in_w : 0;
  if (left > g.k_w) left = g.k_w;
  int32_t inside = g.k_w - left - right;
  if (inside < 0) inside = 0, right = g.k_w - left;
  const int32_t row = g.k_w * c, in_row = g.in_w * c;
  int32_t src = ((px.b * g.in_h + iy0) * g.in_w + ix0 + left) * c;  // offset of the first input byte of a row
  Elem* d = dst;
  for (int32_t ky = 0; ky < g.k_h; ++ky, d += row, src += in_row) {
    const int32_t iy = iy0 + ky;
    if (iy < 0 || iy >= g.in_h) {
      Copy(d, pad_row, row);
      continue;
    }
    if (left > 0) Copy(d, pad_row, left * c);
    if (inside > 0) Copy(d + left * c, g.input + src, inside * c);
    if (right > 0) Copy(d + (left + inside) * c, pad_row, right * c);
  }
  return dst;
}

// Pixel px's window row for the dot products: in place for a 1x1 conv
// (the input pixel or the pad row), else gathered into dst.
template <typename Elem>
const Elem* Window(const Geometry<Elem>& g, const Pixel& px, const Elem* pad_row, Elem* __restrict dst) {
  const int32_t iy0 = px.oy * g.stride_h - g.pad_top, ix0 = px.ox * g.stride_w - g.pad_left, c = g.c;
  if (g.k_h == 1 && g.k_w == 1) {
    if (iy0 < 0 || iy0 >= g.in_h || ix0 < 0 || ix0 >= g.in_w) return pad_row;
    return g.input + ((px.b * g.in_h + iy0) * g.in_w + ix0) * c;
  }
  const int32_t row = g.k_w * c, in_row = g.in_w * c;
  if (iy0 >= 0 && iy0 + g.k_h <= g.in_h && ix0 >= 0 && ix0 + g.k_w <= g.in_w) {  // inside: k_h runs
    const Elem* src = g.input + ((px.b * g.in_h + iy0) * g.in_w + ix0) * c;
    Elem* d = dst;
    for (int32_t ky = 0; ky < g.k_h; ++ky, d += row, src += in_row) Copy(d, src, row);
    return dst;
  }
  return WindowAtBorder(g, px, pad_row, dst);
}

// s[0..3] = {a0.w0, a0.w1, a1.w0, a1.w1} over the depth: whole vectors with
// post-increment loads, then one predicated tail (all four loads
// predicated: a row read in place ends at the depth).
template <class P>
__attribute__((always_inline)) inline void Dot2x2(const typename P::Elem* a0, const typename P::Elem* a1,
                                                  const int8_t* w0, const int8_t* w1, int32_t full, int32_t tail,
                                                  int32_t* s0, int32_t* s1) {
  constexpr int32_t n = P::kStep;
  int32_t s00 = 0, s01 = 0, s10 = 0, s11 = 0;
  for (int32_t i = full; i > 0; --i, a0 += n, a1 += n, w0 += n, w1 += n) {
    const auto x0 = P::LoadA(a0), x1 = P::LoadA(a1);
    const auto v0 = P::LoadW(w0), v1 = P::LoadW(w1);
    s00 = P::Dot(s00, x0, v0);
    s01 = P::Dot(s01, x0, v1);
    s10 = P::Dot(s10, x1, v0);
    s11 = P::Dot(s11, x1, v1);
  }
  if (tail > 0) {
    const mve_pred16_t p = P::Tail(tail);
    const auto x0 = P::LoadA(a0, p), x1 = P::LoadA(a1, p);
    const auto v0 = P::LoadW(w0, p), v1 = P::LoadW(w1, p);
    s00 = P::Dot(s00, x0, v0);
    s01 = P::Dot(s01, x0, v1);
    s10 = P::Dot(s10, x1, v0);
    s11 = P::Dot(s11, x1, v1);
  }
  s0[0] = s00, s0[1] = s01, s1[0] = s10, s1[1] = s11;
}

// s[0..3] = {a.w0, a.w1, a.w2, a.w3}: one row against 4 channels (5 loads
// + 4 VMLADAVA per vector of depth), the odd last pixel of a range.
template <class P>
__attribute__((always_inline)) inline void Dot1x4(const typename P::Elem* a, const int8_t* const w_in[4],
                                                  int32_t full, int32_t tail, int32_t* s) {
  constexpr int32_t n = P::kStep;
  const int8_t *w0 = w_in[0], *w1 = w_in[1], *w2 = w_in[2], *w3 = w_in[3];
  int32_t s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  for (int32_t i = full; i > 0; --i, a += n, w0 += n, w1 += n, w2 += n, w3 += n) {
    const auto x = P::LoadA(a);
    s0 = P::Dot(s0, x, P::LoadW(w0));
    s1 = P::Dot(s1, x, P::LoadW(w1));
    s2 = P::Dot(s2, x, P::LoadW(w2));
    s3 = P::Dot(s3, x, P::LoadW(w3));
  }
  if (tail > 0) {
    const mve_pred16_t p = P::Tail(tail);
    const auto x = P::LoadA(a, p);
    s0 = P::Dot(s0, x, P::LoadW(w0, p));
    s1 = P::Dot(s1, x, P::LoadW(w1, p));
    s2 = P::Dot(s2, x, P::LoadW(w2, p));
    s3 = P::Dot(s3, x, P::LoadW(w3, p));
  }
  s[0] = s0, s[1] = s1, s[2] = s2, s[3] = s3;
}

// One row against every channel of the block (acc: [cb rounded up to 4]; a
// channel past cb repeats the last one, the rows have lanes >= that).
template <class P, bool kTail>
__attribute__((noinline)) void DotBlock1(const typename P::Elem* a, const int8_t* w, int32_t cb,
                                         const Geometry<typename P::Elem>& g, int32_t* __restrict acc) {
  const int32_t depth = g.depth, full = g.full, tail = kTail ? g.tail : 0;
  for (int32_t c = 0; c < cb; c += 4, acc += 4) {
    const int8_t* wq[4];
    for (int32_t i = 0; i < 4; ++i) wq[i] = w + int64_t{c + i < cb ? c + i : cb - 1} * depth;
    Dot1x4<P>(a, wq, full, tail, acc);
  }
}

// The sums of the pair's two rows against every channel of the block
// (acc0 / acc1: [cb rounded up to 2]); an odd last channel is paired with
// itself into the lane after cb (the rows have lanes >= cb + 1 then).
template <class P, bool kTail>
__attribute__((noinline)) void DotBlock(const typename P::Elem* a0, const typename P::Elem* a1, const int8_t* w,
                                        int32_t cb, const Geometry<typename P::Elem>& g, int32_t* __restrict acc0,
                                        int32_t* __restrict acc1) {
  const int32_t depth = g.depth, full = g.full, tail = kTail ? g.tail : 0;
  for (int32_t i = cb / 2; i > 0; --i, w += 2 * depth, acc0 += 2, acc1 += 2)
    Dot2x2<P>(a0, a1, w, w + depth, full, tail, acc0, acc1);
  if (cb % 2 != 0) Dot2x2<P>(a0, a1, w, w, full, tail, acc0, acc1);
}

enum class Residual { kNone, kInt8, kInt16 };

// Requantizes, clamps, adds the residual and stores the pair's two pixels
// (acc0 / acc1, out0 / out1: a single pixel passes the same pointers twice,
// computing and storing the same values; both residuals are read before
// either store, so a residual that is the output stays correct).
template <typename TOut, Residual kRes>
__attribute__((noinline)) void EpiloguePair(const ConvJob& j, const ChannelQuad* q, int32_t cb, const int32_t* acc0,
                                            const int32_t* acc1, int64_t offset0, int64_t offset1) {
  TOut* out;
  if constexpr (sizeof(TOut) == 2)
    out = j.output16;
  else
    out = j.output;
  TOut* out0 = out + offset0;
  TOut* out1 = out + offset1;
  const int8_t* res8_0 = nullptr;
  const int8_t* res8_1 = nullptr;
  const int16_t* res16_0 = nullptr;
  const int16_t* res16_1 = nullptr;
  if constexpr (kRes == Residual::kInt8) res8_0 = j.residual.input + offset0, res8_1 = j.residual.input + offset1;
  if constexpr (kRes == Residual::kInt16)
    res16_0 = j.residual.input16 + offset0, res16_1 = j.residual.input16 + offset1;
  const ResidualAdd ra = j.residual;
  const int32_t zp = j.output_zero_point;
  const int32x4_t lo = vdupq_n_s32(j.min - zp), hi = vdupq_n_s32(j.max - zp);
  for (int32_t c = 0; c < cb; c += 4, ++q) {
    const int32x4_t bias = vld1q_s32(q->bias_corr), left = vld1q_s32(q->left_shift);
    const int32x4_t mult = vld1q_s32(q->multiplier), right = vld1q_s32(q->right_neg);
    int32x4_t x0 = vaddq_s32(vld1q_s32(acc0 + c), bias), x1 = vaddq_s32(vld1q_s32(acc1 + c), bias);
    x0 = MultiplyByQuantizedMultiplier(x0, mult, left, right);
    x1 = MultiplyByQuantizedMultiplier(x1, mult, left, right);
    x0 = vaddq_n_s32(vminq_s32(vmaxq_s32(x0, lo), hi), zp);
    x1 = vaddq_n_s32(vminq_s32(vmaxq_s32(x1, lo), hi), zp);
    const mve_pred16_t n = vctp32q(static_cast<uint32_t>(cb - c));
    if constexpr (kRes == Residual::kInt8) {
      const int32x4_t r0 = vldrbq_z_s32(res8_0 + c, n), r1 = vldrbq_z_s32(res8_1 + c, n);
      x0 = ResidualAddLanes(ra, x0, r0), x1 = ResidualAddLanes(ra, x1, r1);
    } else if constexpr (kRes == Residual::kInt16) {
      const int32x4_t r0 = vldrhq_z_s32(res16_0 + c, n), r1 = vldrhq_z_s32(res16_1 + c, n);
      x0 = ResidualAddLanes(ra, x0, r0), x1 = ResidualAddLanes(ra, x1, r1);
    }
    // Narrowing stores of the lanes left (values already in the output type's range).
    if constexpr (sizeof(TOut) == 2) {
      vstrhq_p_s32(out0 + c, x0, n);
      vstrhq_p_s32(out1 + c, x1, n);
    } else {
      vstrbq_p_s32(out0 + c, x0, n);
      vstrbq_p_s32(out1 + c, x1, n);
    }
  }
}

using EpilogueFn = void (*)(const ConvJob&, const ChannelQuad*, int32_t, const int32_t*, const int32_t*, int64_t,
                           int64_t);

template <typename TOut>
EpilogueFn EpilogueFor(const ConvJob& j) {
  if (j.residual.input16 != nullptr) return EpiloguePair<TOut, Residual::kInt16>;
  if (j.residual.input != nullptr) return EpiloguePair<TOut, Residual::kInt8>;
  return EpiloguePair<TOut, Residual::kNone>;
}


// The loop over a pixel range (see the top of the file) for the element
// policy P (conv2d_s8_helium.cpp, conv2d_s16_helium.cpp).
template <class P>
void RunHeliumConv(const ConvJob& j, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch) {
  using Elem = typename P::Elem;
  const EpilogueFn epilogue = j.output16 != nullptr ? EpilogueFor<int16_t>(j) : EpilogueFor<int8_t>(j);
  Geometry<Elem> g{P::Input(j), j.in_h, j.in_w, j.in_c, j.k_h, j.k_w, j.stride_h, j.stride_w, j.pad_top, j.pad_left,
                   j.out_h, j.out_w, j.k_h * j.k_w * j.in_c, 0, 0};
  g.full = g.depth / P::kStep, g.tail = g.depth % P::kStep;
  const ConvScratchLayout layout = ConvScratch(P::kRows, g.depth, g.c, j.out_c);
  const int64_t stride = layout.row_stride;
  const int32_t lanes = static_cast<int32_t>(layout.block_channels);
  Elem* rows = reinterpret_cast<Elem*>(scratch + layout.rows);
  Elem* pad_row = rows + 2 * stride;  // the pad pixel k_w times
  int32_t* acc0 = reinterpret_cast<int32_t*>(scratch + layout.acc);
  int32_t* acc1 = acc0 + lanes;
  ChannelQuad* quads = reinterpret_cast<ChannelQuad*>(scratch + layout.block);
  for (int32_t i = 0; i < g.c; ++i) pad_row[i] = P::PadValue(j, i);
  for (int32_t kx = 1; kx < g.k_w; ++kx) Copy(pad_row + kx * g.c, pad_row, g.c);

  Pixel start;  // pixel_begin as (b, oy, ox): the only divisions
  {
    const int64_t t = pixel_begin / g.out_w;
    start.ox = static_cast<int32_t>(pixel_begin % g.out_w);
    start.oy = static_cast<int32_t>(t % g.out_h), start.b = static_cast<int32_t>(t / g.out_h);
  }
  for (int32_t c0 = 0; c0 < j.out_c; c0 += kChannelBlock) {
    const int32_t cb = j.out_c - c0 < kChannelBlock ? j.out_c - c0 : kChannelBlock;
    PrepareQuads<P>(j, g.depth, c0, cb, lanes, quads);
    const int8_t* w = j.filter + int64_t{c0} * g.depth;
    Pixel px = start;
    for (int64_t p = pixel_begin; p < pixel_end; p += 2) {
      const bool two = p + 1 < pixel_end;
      const Elem* a0 = Window(g, px, pad_row, rows);
      px.Next(g);
      const Elem* a1 = nullptr;
      if (two) {
        a1 = Window(g, px, pad_row, rows + stride);
        px.Next(g);
      }
      if (!two)
        g.tail > 0 ? DotBlock1<P, true>(a0, w, cb, g, acc0) : DotBlock1<P, false>(a0, w, cb, g, acc0);
      else if (g.tail > 0)
        DotBlock<P, true>(a0, a1, w, cb, g, acc0, acc1);
      else
        DotBlock<P, false>(a0, a1, w, cb, g, acc0, acc1);
      const int64_t offset0 = p * j.out_c + c0;
      epilogue(j, quads, cb, acc0, two ? acc1 : acc0, offset0, two ? offset0 + j.out_c : offset0);
    }
  }
}

}  // namespace
}  // namespace sqhoi::simd
