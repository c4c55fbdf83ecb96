// The loop structure every SIMD convolution variant shares, over an ISA
// policy `Isa` that supplies the element encoding, a 4x4 dot-product tile and
// the vectorized requantization epilogue. Included by the translation
// units of one ISA; everything is in an anonymous namespace so each copy is
// compiled with its own -m flags and never merged with another (no ODR link).
// Every buffer lives in the caller's scratch (ConvScratch, conv2d_job.hpp).
//
// Per block of <= kChannelBlock output channels and group of 4 output pixels
// of the range [pixel_begin, pixel_end):
//   1. gather each pixel's K = K_h*K_w*C_in window into a contiguous row
//      (OHWI makes a filter row contiguous in the same order), encoded by
//      Isa::Encode and padded with the encoded pad pixel;
//   2. S[p][c] = sum_k row_p[k] * w_c[k] with Isa::Tile4x4 (or Isa::TileAcc,
//      which stores into the accumulator rows itself);
//   3. acc = S + bias[c] - Isa::CorrectionFactor(zp_in) * sum_k w_c[k]
//      (exact: the encoded row differs from x - zp_in by that constant);
//   4. Isa::Epilogue requantizes, clamps, optionally adds the residual (int8
//      or int16), and stores int8 (out) or int16 (out16, the job's output16).
// RunConv<Isa, int16_t> reads the job's int16 input (16x8) and needs an
// Isa::Encode(int16_t) overload; only int16-element ISAs have one.
#pragma once

#include <cstdint>
#include <cstring>

#include "kernels/conv2d/conv2d_job.hpp"

namespace sqhoi::simd {
namespace {

// Per-channel constants of one channel block (arrays of block_channels
// lanes in the scratch, 64-byte aligned, padded to the vector width).
struct ChannelBlock {
  int32_t* bias_corr;
  int32_t* multiplier;
  int32_t* left_shift;
  int32_t* right_shift;
};

template <class Isa>
void PrepareBlock(const ConvJob& j, int32_t depth, int32_t c0, int32_t cb, int32_t block_channels,
                  const ChannelBlock& blk) {
  const int64_t factor = Isa::CorrectionFactor(j.input_zero_point);
  for (int32_t i = 0; i < block_channels; ++i) {
    if (i >= cb) {
      blk.bias_corr[i] = blk.multiplier[i] = blk.left_shift[i] = blk.right_shift[i] = 0;
      continue;
    }
    int64_t sum_w = 0;
    if (factor != 0) {  // ISAs that store x - zp (AVX2, int16 inputs) need no correction
      const int8_t* w = j.filter + int64_t{c0 + i} * depth;
      if constexpr (requires { Isa::SumWeights(w, depth); })
        sum_w = Isa::SumWeights(w, depth);  // the ISA's vector sum (|sum| <= 128 * kMaxDepth)
      else
        for (int32_t t = 0; t < depth; ++t) sum_w += w[t];
    }
    const int64_t bias = j.bias != nullptr ? j.bias[c0 + i] : 0;
    // |bias| + |factor * sum_w| <= the validated accumulator bound < 2^31.
    blk.bias_corr[i] = static_cast<int32_t>(bias - factor * sum_w);
    const int32_t shift = j.requant[2 * (c0 + i) + 1];
    blk.multiplier[i] = j.requant[2 * (c0 + i)];
    blk.left_shift[i] = shift > 0 ? shift : 0;
    blk.right_shift[i] = shift > 0 ? 0 : -shift;
  }
}

// n elements of src encoded into dst: the ISA's own copy where its encoding
// is the identity (Isa::CopyRaw, e.g. Helium's vector copy), else Encode.
template <class Isa, typename TSrc>
void EncodeRun(const TSrc* src, typename Isa::Elem* __restrict dst, int32_t n, int32_t zp) {
  if constexpr (requires { Isa::CopyRaw(dst, src, n); })
    Isa::CopyRaw(dst, src, n);
  else
    for (int32_t i = 0; i < n; ++i) dst[i] = Isa::Encode(src[i], zp);
}

// The pad pixel (already encoded) into dst.
template <class Isa>
void CopyPad(const typename Isa::Elem* pad_pixel, typename Isa::Elem* __restrict dst, int32_t c) {
  if constexpr (requires { Isa::CopyRaw(dst, pad_pixel, c); })
    Isa::CopyRaw(dst, pad_pixel, c);
  else
    std::memcpy(dst, pad_pixel, sizeof(*dst) * c);
}

// Writes pixel p's encoded window (K elements) of `input` to dst.
template <class Isa, typename TSrc>
void GatherWindow(const ConvJob& j, const TSrc* input, int64_t p, const typename Isa::Elem* pad_pixel,
                  typename Isa::Elem* __restrict dst) {  // a scratch row: never the input or the pad pixel
  int32_t ox, oy;
  int64_t b;
  if (p <= INT32_MAX) {  // 32-bit divisions (a 64-bit one is a library call on 32-bit cores)
    const uint32_t p32 = static_cast<uint32_t>(p), w = static_cast<uint32_t>(j.out_w);
    const uint32_t h = static_cast<uint32_t>(j.out_h), t = p32 / w;
    ox = static_cast<int32_t>(p32 - t * w), oy = static_cast<int32_t>(t % h), b = t / h;
  } else {
    const int64_t t = p / j.out_w;
    ox = static_cast<int32_t>(p % j.out_w), oy = static_cast<int32_t>(t % j.out_h), b = t / j.out_h;
  }
  const int32_t iy0 = oy * j.stride_h - j.pad_top, ix0 = ox * j.stride_w - j.pad_left;
  const int32_t c = j.in_c, row = j.k_w * c, zp = j.input_zero_point;
  for (int32_t ky = 0; ky < j.k_h; ++ky) {
    typename Isa::Elem* d = dst + int64_t{ky} * row;
    const int32_t iy = iy0 + ky;
    if (iy < 0 || iy >= j.in_h) {
      for (int32_t kx = 0; kx < j.k_w; ++kx) CopyPad<Isa>(pad_pixel, d + int64_t{kx} * c, c);
      continue;
    }
    const TSrc* src = input + ((b * j.in_h + iy) * j.in_w) * c;
    if (ix0 >= 0 && ix0 + j.k_w <= j.in_w) {  // whole window row inside: one run
      EncodeRun<Isa>(src + int64_t{ix0} * c, d, row, zp);
      continue;
    }
    for (int32_t kx = 0; kx < j.k_w; ++kx) {
      const int32_t ix = ix0 + kx;
      typename Isa::Elem* dk = d + int64_t{kx} * c;
      if (ix < 0 || ix >= j.in_w)
        CopyPad<Isa>(pad_pixel, dk, c);
      else
        EncodeRun<Isa>(src + int64_t{ix} * c, dk, c, zp);
    }
  }
}

template <class Isa, typename TSrc = int8_t>
void RunConv(const ConvJob& j, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch) {
  using Elem = typename Isa::Elem;
  static_assert(sizeof(Elem) == Isa::kRows.elem_bytes, "the scratch layout's row format is the ISA's");
  const TSrc* input;
  if constexpr (sizeof(TSrc) == 1)
    input = j.input;
  else
    input = j.input16;
  const int32_t depth = j.k_h * j.k_w * j.in_c;
  const ConvScratchLayout layout = ConvScratch(Isa::kRows, depth, j.in_c, j.out_c);
  const int32_t stride = static_cast<int32_t>(layout.row_stride);
  const int32_t lanes = static_cast<int32_t>(layout.block_channels);
  Elem* rows = reinterpret_cast<Elem*>(scratch + layout.rows);
  Elem* pad_pixel = reinterpret_cast<Elem*>(scratch + layout.pad_pixel);
  int32_t* acc = reinterpret_cast<int32_t*>(scratch + layout.acc);  // [4][lanes]
  int32_t* constants = reinterpret_cast<int32_t*>(scratch + layout.block);
  const ChannelBlock blk{constants, constants + lanes, constants + 2 * lanes, constants + 3 * lanes};
  std::memset(acc, 0, sizeof(int32_t) * 4 * lanes);  // lanes past the block are computed on, then dropped
  for (int32_t i = 0; i < j.in_c; ++i) {
    if constexpr (sizeof(TSrc) == 1)
      pad_pixel[i] = Isa::Encode(j.pad_values != nullptr ? j.pad_values[i] : static_cast<int8_t>(j.input_zero_point),
                                 j.input_zero_point);
    else
      pad_pixel[i] = Isa::Encode(int16_t{0}, 0);  // int16 inputs: zero point 0, no pad values
  }
  for (int r = 0; r < 4; ++r)  // depth padding: multiplied by zero weights, but defined
    for (int32_t t = depth; t < stride; ++t) rows[r * stride + t] = 0;

  for (int32_t c0 = 0; c0 < j.out_c; c0 += kChannelBlock) {
    const int32_t cb = j.out_c - c0 < kChannelBlock ? j.out_c - c0 : kChannelBlock;
    PrepareBlock<Isa>(j, depth, c0, cb, lanes, blk);
    for (int64_t p0 = pixel_begin; p0 < pixel_end; p0 += 4) {
      const int nr = pixel_end - p0 < 4 ? static_cast<int>(pixel_end - p0) : 4;
      const Elem* a[4];
      for (int r = 0; r < 4; ++r) {
        if (r < nr) GatherWindow<Isa>(j, input, p0 + r, pad_pixel, rows + r * stride);
        a[r] = rows + (r < nr ? r : 0) * stride;  // missing pixels repeat row 0, results dropped
      }
      for (int32_t cq = 0; cq < cb; cq += 4) {
        const int8_t* w[4];
        for (int i = 0; i < 4; ++i) {
          const int32_t ci = cq + i < cb ? cq + i : cb - 1;
          w[i] = j.filter + int64_t{c0 + ci} * depth;
        }
        if constexpr (requires { Isa::TileAcc(a, w, depth, acc, lanes); }) {
          Isa::TileAcc(a, w, depth, acc + cq, lanes);  // straight into the rows (cq + 4 <= lanes: lanes is 16k >= cb)
        } else {
          int32_t tile[4][4];
          Isa::Tile4x4(a, w, depth, tile);
          for (int r = 0; r < 4; ++r)
            for (int i = 0; i < 4 && cq + i < lanes; ++i) acc[r * lanes + cq + i] = tile[r][i];
        }
      }
      for (int r = 0; r < nr; ++r) {
        const int64_t offset = (p0 + r) * j.out_c + c0;
        Isa::Epilogue(j, blk, acc + r * lanes, cb, j.residual.input != nullptr ? j.residual.input + offset : nullptr,
                      j.residual.input16 != nullptr ? j.residual.input16 + offset : nullptr,
                      j.output != nullptr ? j.output + offset : nullptr,
                      j.output16 != nullptr ? j.output16 + offset : nullptr);
      }
    }
  }
}

}  // namespace
}  // namespace sqhoi::simd
