// AVX-512 VNNI convolution over a packed filter (PackedConvJob), bit-exact
// with ref::Conv2d. Microkernel: 6 output pixels x 64 output channels = 24
// zmm accumulators; per 4 depth bytes it loads 4 weight vectors (16 channels
// x 4 bytes each), broadcasts 4 activation bytes per pixel and issues 24
// vpdpbusd, with no horizontal sums. Activations are x ^ 0x80 = x + 128 (u8);
// the packed bias_corr already holds bias - (128 + zp_in) * sum w.
//
// Loop: per super-tile of pixels (windows gathered once into `rows`), per
// group of 64 channels (weights stream from cache), per 6-pixel tile.
// Scratch (PackedConvScratch in conv2d_job.hpp): up to kPackRowsBytes of
// windows, one encoded pad pixel and the 64-channel constants; no stack buffer.
#include <immintrin.h>

#include <cstring>

#include "kernels/conv2d/conv2d_avx512.hpp"
#include "kernels/conv2d/conv2d_job.hpp"

namespace sqhoi::simd {
namespace {

constexpr int kTilePixels = kPackTilePixels;
constexpr int kTileBlocks = kPackTileBlocks;

constexpr int32_t RoundUpTo(int32_t x, int32_t a) { return (x + a - 1) / a * a; }

// n bytes of src, encoded x ^ 0x80, to dst.
inline void EncodeRun(uint8_t* dst, const int8_t* src, int32_t n) {
  const __m512i flip = _mm512_set1_epi8(static_cast<char>(0x80));
  int32_t i = 0;
  for (; i + 64 <= n; i += 64)
    _mm512_storeu_si512(dst + i, _mm512_xor_si512(_mm512_loadu_si512(src + i), flip));
  if (i < n) {
    const __mmask64 m = (~__mmask64{0}) >> (64 - (n - i));
    _mm512_mask_storeu_epi8(dst + i, m, _mm512_xor_si512(_mm512_maskz_loadu_epi8(m, src + i), flip));
  }
}

// Pixel p's encoded window (K bytes, then zeros up to a multiple of 4).
void GatherWindow(const ConvJob& j, int64_t p, const uint8_t* pad_pixel, int32_t depth, uint8_t* dst) {
  const int32_t ox = static_cast<int32_t>(p % j.out_w);
  const int64_t t = p / j.out_w;
  const int32_t oy = static_cast<int32_t>(t % j.out_h);
  const int64_t b = t / j.out_h;
  const int32_t iy0 = oy * j.stride_h - j.pad_top, ix0 = ox * j.stride_w - j.pad_left;
  const int32_t c = j.in_c, row = j.k_w * c;
  for (int32_t ky = 0; ky < j.k_h; ++ky) {
    uint8_t* d = dst + int64_t{ky} * row;
    const int32_t iy = iy0 + ky;
    if (iy < 0 || iy >= j.in_h) {
      for (int32_t kx = 0; kx < j.k_w; ++kx) std::memcpy(d + int64_t{kx} * c, pad_pixel, static_cast<size_t>(c));
      continue;
    }
    const int8_t* src = j.input + ((b * j.in_h + iy) * j.in_w) * c;
    if (ix0 >= 0 && ix0 + j.k_w <= j.in_w) {  // whole window row inside: one run
      EncodeRun(d, src + int64_t{ix0} * c, row);
      continue;
    }
    for (int32_t kx = 0; kx < j.k_w; ++kx) {
      const int32_t ix = ix0 + kx;
      if (ix < 0 || ix >= j.in_w)
        std::memcpy(d + int64_t{kx} * c, pad_pixel, static_cast<size_t>(c));
      else
        EncodeRun(d + int64_t{kx} * c, src + int64_t{ix} * c, c);
    }
  }
  for (int32_t k = depth; k < RoundUpTo(depth, kPackDepthStep); ++k) dst[k] = 0;  // meets zero weights
}

// Per-channel constants of one 64-channel group (lanes past out_c are zero).
struct GroupConstants {
  alignas(64) int32_t bias_corr[kTileBlocks * kPackLanes];
  alignas(64) int32_t multiplier[kTileBlocks * kPackLanes];
  alignas(64) int32_t left_shift[kTileBlocks * kPackLanes];
  alignas(64) int32_t right_shift[kTileBlocks * kPackLanes];
  alignas(64) int32_t right_mask[kTileBlocks * kPackLanes];
  bool any_left_shift = false;
};
static_assert(sizeof(GroupConstants) <= kPackGroupBytes, "PackedConvScratch sizes the group constants");

// 16 lanes at a time: the {multiplier, shift} pairs deinterleaved, lanes past
// out_c zero. Once per super-tile and group, so cheap next to a tile even
// when small weights make the super-tiles short (PackedConvScratch).
void PrepareGroup(const PackedConvJob& pj, int32_t c0, GroupConstants& g) {
  const ConvJob& j = pj.conv;
  const auto lanes = [](int32_t k) {  // the first k of 16 lanes
    return k >= 16 ? __mmask16{0xFFFF} : k <= 0 ? __mmask16{0} : static_cast<__mmask16>((1u << k) - 1u);
  };
  const __m512i even = _mm512_set_epi32(30, 28, 26, 24, 22, 20, 18, 16, 14, 12, 10, 8, 6, 4, 2, 0);
  const __m512i odd = _mm512_set_epi32(31, 29, 27, 25, 23, 21, 19, 17, 15, 13, 11, 9, 7, 5, 3, 1);
  const __m512i zero = _mm512_setzero_si512(), one = Broadcast(1);
  __mmask16 any_left = 0;
  for (int b = 0; b < kTileBlocks; ++b) {
    const int32_t c = c0 + b * kPackLanes, n = j.out_c - c;  // real lanes of this block
    const __mmask16 m = lanes(n);
    const __m512i lo = _mm512_maskz_loadu_epi32(lanes(2 * n), m != 0 ? j.requant + 2 * int64_t{c} : j.requant);
    const __m512i hi = _mm512_maskz_loadu_epi32(lanes(2 * n - 16), n > 8 ? j.requant + 2 * int64_t{c} + 16 : j.requant);
    const __m512i multiplier = _mm512_permutex2var_epi32(lo, even, hi);
    const __m512i shift = _mm512_permutex2var_epi32(lo, odd, hi);
    const __m512i left = _mm512_max_epi32(shift, zero);
    const __m512i right = _mm512_max_epi32(_mm512_sub_epi32(zero, shift), zero);
    const int lane = b * kPackLanes;
    _mm512_store_si512(g.bias_corr + lane, _mm512_maskz_loadu_epi32(m, m != 0 ? pj.bias_corr + c : pj.bias_corr));
    _mm512_store_si512(g.multiplier + lane, multiplier);
    _mm512_store_si512(g.left_shift + lane, left);
    _mm512_store_si512(g.right_shift + lane, right);
    _mm512_store_si512(g.right_mask + lane, _mm512_sub_epi32(_mm512_sllv_epi32(one, right), one));  // 2^right - 1
    any_left = any_left | _mm512_cmpgt_epi32_mask(shift, zero);
  }
  g.any_left_shift = any_left != 0;
}

// Forced inline into Tile (Microkernel, Store16): GCC's size heuristics
// otherwise may keep them out of line, passing the 24 accumulators through
// memory (measured: every conv 2-3x slower).
#define SQHOI_PACKED_INLINE inline __attribute__((always_inline))

// acc[p][b] = sum over depth of rows[p] x weights of block b (16 channels).
template <int kBlocks>
SQHOI_PACKED_INLINE void Microkernel(const uint8_t* const a[kTilePixels], const int8_t* w, int64_t block_bytes,
                                     int32_t steps, __m512i acc[kTilePixels][kBlocks]) {
#pragma GCC unroll 8
  for (int p = 0; p < kTilePixels; ++p)
#pragma GCC unroll 4
    for (int b = 0; b < kBlocks; ++b) acc[p][b] = _mm512_setzero_si512();
  for (int32_t s = 0; s < steps; ++s) {
    __m512i wv[kBlocks];
#pragma GCC unroll 4
    for (int b = 0; b < kBlocks; ++b) wv[b] = _mm512_load_si512(w + b * block_bytes + int64_t{s} * 64);
#pragma GCC unroll 8
    for (int p = 0; p < kTilePixels; ++p) {
      int32_t four;
      std::memcpy(&four, a[p] + 4 * s, sizeof(four));
      const __m512i av = _mm512_set1_epi32(four);
#pragma GCC unroll 4
      for (int b = 0; b < kBlocks; ++b) acc[p][b] = Dpbusd(acc[p][b], av, wv[b]);
    }
  }
}

// The job's epilogue scalars, read once per call into a local copy per tile:
// the output stores (int8 through any pointer) could alias the job, so
// reading them from it would reload them after every store.
struct Epilogue {
  int32_t zp, lo, hi;  // output zero point, the conv clamp less zp
  const int8_t* residual;
  const int16_t* residual16;
  int8_t* output;
  int16_t* output16;
  int32_t out_c;
  AddConstants add;
};

Epilogue MakeEpilogue(const ConvJob& j) {
  Epilogue e;
  e.zp = j.output_zero_point, e.lo = j.min - j.output_zero_point, e.hi = j.max - j.output_zero_point;
  e.residual = j.residual.input, e.residual16 = j.residual.input16;
  e.output = j.output, e.output16 = j.output16;
  e.out_c = j.out_c;
  e.add = MakeAddConstants(j.residual);
  return e;
}

// Requantize (the group's per-channel constants of block b), clamp, add the
// residual, store 16 channels at `offset`.
template <bool kLeftShift>
SQHOI_PACKED_INLINE void Store16(const Epilogue& e, const __m512i k[5], __m512i acc, int64_t offset, __mmask16 m) {
  __m512i x = _mm512_add_epi32(acc, k[0]);
  x = MultiplyByQuantizedMultiplierNonNegative<kLeftShift>(x, k[1], k[2], k[3], k[4]);  // CheckRequantizer: >= 0
  x = _mm512_add_epi32(_mm512_min_epi32(_mm512_max_epi32(x, Broadcast(e.lo)), Broadcast(e.hi)), Broadcast(e.zp));
  if (e.residual != nullptr)
    x = AddElement(x, _mm512_cvtepi8_epi32(_mm_maskz_loadu_epi8(m, e.residual + offset)), e.add);
  else if (e.residual16 != nullptr)
    x = AddElement(x, _mm512_cvtepi16_epi32(_mm256_maskz_loadu_epi16(m, e.residual16 + offset)), e.add);
  if (e.output16 != nullptr)  // int16 output (16x8 stem); min/max are within int16
    _mm256_mask_storeu_epi16(e.output16 + offset, m, _mm512_cvtepi32_epi16(x));
  else
    _mm_mask_storeu_epi8(e.output + offset, m, _mm512_cvtepi32_epi8(x));
}

// One tile: `pixels` (<= 6) real pixels from p0, channels c0.. (kBlocks x 16).
// The accumulators leave the registers once, into `spill` (scratch), for the
// epilogue: 24 live vectors plus its temporaries exceed the 32 zmm registers.
// Never inlined: one function per tile shape whatever GCC does with the
// caller (inlined into it, conv1 measured 3-5% slower).
template <int kBlocks, bool kLeftShift>
__attribute__((noinline)) void Tile(const PackedConvJob& pj, const Epilogue& epilogue, const GroupConstants& g,
                                    const uint8_t* const a[kTilePixels], int64_t p0, int pixels, int32_t c0,
                                    __m512i* spill) {
  const ConvJob& j = pj.conv;
  const int32_t steps = RoundUpTo(j.k_h * j.k_w * j.in_c, kPackDepthStep) / kPackDepthStep;
  const int64_t block_bytes = int64_t{steps} * 64;
  const int8_t* w = pj.weights + int64_t{c0 / kPackLanes} * block_bytes;
  __m512i acc[kTilePixels][kBlocks];
  Microkernel<kBlocks>(a, w, block_bytes, steps, acc);
#pragma GCC unroll 8
  for (int p = 0; p < kTilePixels; ++p)
#pragma GCC unroll 4
    for (int b = 0; b < kBlocks; ++b) _mm512_store_si512(spill + p * kBlocks + b, acc[p][b]);
  const Epilogue e = epilogue;  // local: not reloaded after each store
  for (int b = 0; b < kBlocks; ++b) {
    const int32_t left = e.out_c - (c0 + b * kPackLanes);
    const __mmask16 m = left >= 16 ? __mmask16{0xFFFF} : static_cast<__mmask16>((1u << left) - 1);
    const int lane = b * kPackLanes;
    const __m512i k[5] = {_mm512_load_si512(g.bias_corr + lane), _mm512_load_si512(g.multiplier + lane),
                          _mm512_load_si512(g.left_shift + lane), _mm512_load_si512(g.right_shift + lane),
                          _mm512_load_si512(g.right_mask + lane)};
    for (int p = 0; p < pixels; ++p)
      Store16<kLeftShift>(e, k, _mm512_load_si512(spill + p * kBlocks + b), (p0 + p) * e.out_c + c0 + lane, m);
  }
}

template <bool kLeftShift>
void TileFor(int blocks, const PackedConvJob& pj, const Epilogue& e, const GroupConstants& g,
             const uint8_t* const a[kTilePixels], int64_t p0, int pixels, int32_t c0, __m512i* spill) {
  switch (blocks) {
    case 1: return Tile<1, kLeftShift>(pj, e, g, a, p0, pixels, c0, spill);
    case 2: return Tile<2, kLeftShift>(pj, e, g, a, p0, pixels, c0, spill);
    case 3: return Tile<3, kLeftShift>(pj, e, g, a, p0, pixels, c0, spill);
    default: return Tile<4, kLeftShift>(pj, e, g, a, p0, pixels, c0, spill);
  }
}

}  // namespace

void Conv2dAvx512VnniPacked(const PackedConvJob& pj, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch) {
  const ConvJob& j = pj.conv;
  const int32_t depth = j.k_h * j.k_w * j.in_c;
  // Whole 6-pixel tiles per super-tile; kPackRowsBytes >= 6 rows at kMaxDepth.
  const PackedConvScratchLayout layout = PackedConvScratch(depth, j.in_c, j.out_c, pixel_end - pixel_begin);
  const int32_t row_stride = static_cast<int32_t>(layout.row_stride);
  const int32_t super_pixels = static_cast<int32_t>(layout.super_pixels);
  uint8_t* rows = scratch + layout.rows;
  uint8_t* pad_pixel = scratch + layout.pad_pixel;
  GroupConstants& g = *reinterpret_cast<GroupConstants*>(scratch + layout.group);
  __m512i* spill = reinterpret_cast<__m512i*>(scratch + layout.tile);
  for (int32_t i = 0; i < j.in_c; ++i)
    pad_pixel[i] = static_cast<uint8_t>(
        (j.pad_values != nullptr ? j.pad_values[i] : static_cast<int8_t>(j.input_zero_point)) ^ 0x80);
  const int32_t blocks = RoundUpTo(j.out_c, kPackLanes) / kPackLanes;
  const Epilogue e = MakeEpilogue(j);

  for (int64_t s0 = pixel_begin; s0 < pixel_end; s0 += super_pixels) {
    const int32_t n = static_cast<int32_t>(pixel_end - s0 < super_pixels ? pixel_end - s0 : super_pixels);
    for (int32_t r = 0; r < n; ++r) GatherWindow(j, s0 + r, pad_pixel, depth, rows + int64_t{r} * row_stride);
    for (int32_t b0 = 0; b0 < blocks; b0 += kTileBlocks) {
      const int32_t c0 = b0 * kPackLanes;
      PrepareGroup(pj, c0, g);
      const int nb = blocks - b0 < kTileBlocks ? blocks - b0 : kTileBlocks;
      for (int32_t t0 = 0; t0 < n; t0 += kTilePixels) {
        const int pixels = n - t0 < kTilePixels ? n - t0 : kTilePixels;
        const uint8_t* a[kTilePixels];
        for (int p = 0; p < kTilePixels; ++p)  // missing pixels repeat the last row, results dropped
          a[p] = rows + int64_t{t0 + (p < pixels ? p : pixels - 1)} * row_stride;
        if (g.any_left_shift)
          TileFor<true>(nb, pj, e, g, a, s0 + t0, pixels, c0, spill);
        else
          TileFor<false>(nb, pj, e, g, a, s0 + t0, pixels, c0, spill);
      }
    }
  }
}

}  // namespace sqhoi::simd
