// The plain-data description of one validated int8 convolution (a fully
// connected layer is the 1x1 case over a [1][1][M][K] input) that conv2d.cpp
// hands to a SIMD variant, and each variant's scratch layout (pure arithmetic,
// so codegen on any host sizes the scratch of any variant). Only <cstdint>,
// and the layout functions in an anonymous namespace: a SIMD translation unit
// compiled with -mavx512* must not emit inline functions that generic code
// could link to (that copy would fault on a CPU without the extension).
#pragma once

#include <cstdint>

namespace sqhoi::simd {

// Depth (K = K_h * K_w * C_in) limit of the SIMD variants (larger layers run
// the scalar reference) and the output channels one pass computes.
inline constexpr int32_t kMaxDepth = 4608;  // 3x3x512, the largest model conv
inline constexpr int32_t kChannelBlock = 256;

// How one unpacked variant stores a gathered window: element bytes and the
// multiple of elements each row is padded to (its vector width).
struct ConvRowFormat {
  int32_t elem_bytes = 1;
  int32_t depth_align = 1;
};
inline constexpr ConvRowFormat kAvx512VnniS8Rows{1, 64};   // x ^ 0x80 (u8), vpdpbusd
inline constexpr ConvRowFormat kAvx512VnniS16Rows{2, 32};  // int16, vpdpwssd
inline constexpr ConvRowFormat kAvx2Rows{2, 16};           // x - zp (int16), vpmaddwd
inline constexpr ConvRowFormat kNeonDotS8Rows{1, 16};      // int8, sdot
inline constexpr ConvRowFormat kNeonS16Rows{2, 8};         // int16, smlal
inline constexpr ConvRowFormat kHeliumS8Rows{1, 16};       // int8, vmladava.s8
inline constexpr ConvRowFormat kHeliumS16Rows{2, 8};       // int16, vmladava.s16

namespace {

constexpr int64_t RoundUpTo64(int64_t x) { return (x + 63) / 64 * 64; }

// One task's scratch of RunConv (conv2d_driver.hpp), byte offsets from a
// 64-byte aligned base: 4 gathered windows, the encoded pad pixel, the
// accumulators [4][block_channels] and the 4 per-channel constant arrays of
// one channel block (block_channels = min(C_out, kChannelBlock) rounded to 16
// lanes, the widest vector).
struct ConvScratchLayout {
  int64_t row_stride = 0;      // elements
  int64_t block_channels = 0;  // int32 lanes per accumulator row and constant array
  int64_t rows = 0, pad_pixel = 0, acc = 0, block = 0, bytes = 0;
};

constexpr ConvScratchLayout ConvScratch(ConvRowFormat f, int32_t depth, int32_t in_c, int32_t out_c) {
  ConvScratchLayout l;
  l.row_stride = (int64_t{depth} + f.depth_align - 1) / f.depth_align * f.depth_align;
  l.block_channels = ((out_c < kChannelBlock ? int64_t{out_c} : kChannelBlock) + 15) / 16 * 16;
  l.rows = 0;
  l.pad_pixel = RoundUpTo64(4 * l.row_stride * f.elem_bytes);
  l.acc = l.pad_pixel + RoundUpTo64(int64_t{in_c} * f.elem_bytes);
  l.block = l.acc + 4 * l.block_channels * 4;
  l.bytes = l.block + 4 * l.block_channels * 4;
  return l;
}

}  // namespace

struct ResidualAdd {  // TFLite ADD of the conv result (input1) and `input` (input2)
  const int8_t* input = nullptr;  // same layout as the output; nullptr = none
  int32_t input1_zero_point = 0, input2_zero_point = 0, output_zero_point = 0;
  int32_t left_shift = 20;
  int32_t input1_multiplier = 0, input1_shift = 0;
  int32_t input2_multiplier = 0, input2_shift = 0;
  int32_t output_multiplier = 0, output_shift = 0;
  int32_t min = -128, max = 127;  // final activation clamp
  const int16_t* input16 = nullptr;  // instead of input: an int16 residual (int16 output, left_shift 15)
};

// Stores n int32 lanes (already clamped to the output type's range) at
// column c of the output row: int16 where out16 is set, else int8. The
// tail store of the 128-bit-lane epilogues (AVX2, NEON).
inline void StoreClampedLanes(const int32_t* lanes, int32_t n, int32_t c, int8_t* out, int16_t* out16) {
  if (out16 != nullptr)
    for (int32_t i = 0; i < n; ++i) out16[c + i] = static_cast<int16_t>(lanes[i]);
  else
    for (int32_t i = 0; i < n; ++i) out[c + i] = static_cast<int8_t>(lanes[i]);
}

struct ConvJob {
  const int8_t* input = nullptr;  // NHWC
  // Instead of input: int16 activations (16x8, zero point 0, no pad_values);
  // only the Conv2dS16* variants below read it.
  const int16_t* input16 = nullptr;
  int32_t batches = 1, in_h = 1, in_w = 1, in_c = 1;
  const int8_t* filter = nullptr;  // OHWI, K contiguous per output channel
  int32_t k_h = 1, k_w = 1, out_c = 1;
  const int32_t* bias = nullptr;  // [out_c] or nullptr
  int32_t stride_h = 1, stride_w = 1, pad_top = 0, pad_left = 0;
  int32_t out_h = 1, out_w = 1;
  int32_t input_zero_point = 0, output_zero_point = 0;
  const int32_t* requant = nullptr;  // [out_c] pairs {multiplier, shift} (Requantizer layout)
  const int8_t* pad_values = nullptr;  // [in_c] or nullptr (= input zero point)
  int32_t min = -128, max = 127;       // clamp of the conv result
  ResidualAdd residual;
  int8_t* output = nullptr;  // NHWC [batches][out_h][out_w][out_c]
  // Instead of output: int16 results (a FullyConnected head with an int16
  // output, no residual), the same arithmetic with the int16 clamp in min/max.
  int16_t* output16 = nullptr;
};

// A convolution whose filter PackConv2dFilter (kernels/conv2d/conv2d.hpp) laid out
// for the AVX-512 VNNI microkernel: 16 output channels x 4 depth bytes per
// 64-byte vector, so one weight vector meets a broadcast of 4 activation
// bytes (no horizontal sums). Depth and channels are zero-padded.
inline constexpr int32_t kPackLanes = 16;     // output channels per vector
inline constexpr int32_t kPackDepthStep = 4;  // depth bytes per lane
inline constexpr int32_t kPackTilePixels = 6;  // the microkernel's pixel tile
inline constexpr int32_t kPackTileBlocks = 4;  // 16-channel blocks per tile: 64 channels
// Gathered windows of one super-tile are at most this many bytes (whole tiles).
inline constexpr int64_t kPackRowsBytes = 96 * 1024;
// Per-channel constants of one 64-channel group: 5 int32 arrays and a flag.
inline constexpr int64_t kPackGroupBytes = 5 * int64_t{kPackTileBlocks} * kPackLanes * 4 + 64;

namespace {

// One task's scratch of Conv2dAvx512VnniPacked over `pixels` output pixels:
// the super-tile's windows (K padded to 64 bytes each; at most
// kPackRowsBytes, and no more than twice the packed weights: a super-tile
// only exists so weights larger than the cache stream once per tile group,
// small weights stay cached anyway), the encoded pad pixel,
// the group constants and one tile's 6 x 4 accumulator vectors (stored there
// for the epilogue instead of spilled to the stack), each 64-byte aligned.
struct PackedConvScratchLayout {
  int64_t row_stride = 0, super_pixels = 0;
  int64_t rows = 0, pad_pixel = 0, group = 0, tile = 0, bytes = 0;
};

constexpr PackedConvScratchLayout PackedConvScratch(int32_t depth, int32_t in_c, int32_t out_c, int64_t pixels) {
  PackedConvScratchLayout l;
  l.row_stride = RoundUpTo64(depth);
  const int64_t weight_bytes = (int64_t{out_c} + kPackLanes - 1) / kPackLanes * kPackLanes *
                               ((int64_t{depth} + kPackDepthStep - 1) / kPackDepthStep * kPackDepthStep);
  const int64_t rows_bytes = 2 * weight_bytes < kPackRowsBytes ? 2 * weight_bytes : kPackRowsBytes;
  l.super_pixels = rows_bytes / l.row_stride / kPackTilePixels * kPackTilePixels;
  if (l.super_pixels < kPackTilePixels) l.super_pixels = kPackTilePixels;  // K <= kMaxDepth: 6 rows fit kPackRowsBytes
  const int64_t whole = (pixels + kPackTilePixels - 1) / kPackTilePixels * kPackTilePixels;
  if (whole < l.super_pixels) l.super_pixels = whole;
  l.rows = 0;
  l.pad_pixel = l.super_pixels * l.row_stride;
  l.group = l.pad_pixel + RoundUpTo64(in_c);
  l.tile = l.group + RoundUpTo64(kPackGroupBytes);
  l.bytes = l.tile + int64_t{kPackTilePixels} * kPackTileBlocks * 64;
  return l;
}

}  // namespace
struct PackedConvJob {
  ConvJob conv;                        // conv.filter and conv.bias are not read
  const int8_t* weights = nullptr;     // [ceil(out_c/16)][ceil(K/4)][16][4]
  const int32_t* bias_corr = nullptr;  // [ceil(out_c/16)*16]: bias - (128 + zp_in) * sum w (NEON: zp_in * sum w)
};

// The NEON dot-product packed layout (PackConv2dFilter for kNeonDot) is the
// same [ceil(out_c/16)][ceil(K/4)][16][4] bytes (one 16-byte vector = 4
// channels x 4 depth bytes, the operand of a lane-indexed sdot) followed by
// bias_corr = bias - zp_in * sum w (sdot takes the raw int8 x).
inline constexpr int32_t kNeonPackTilePixels = 4;  // 4 pixels x 16 channels = 16 accumulators

namespace {

// One task's scratch of Conv2dNeonDotPacked, whatever its pixel count: the
// pad pixel (gathered: a window row of them), the per-tap input offsets and one tile's window pointers
// (C_in % 4 == 0: windows are read in place), else 4 gathered windows (K
// zero-padded to 16); then the per-channel requantization constants
// (multiplier, left shift, -right shift; C_out rounded to 16), one tile's
// accumulators, the fused add's constants as vectors and output staging for
// a channel tail (kept off the stack: kernel functions stay under 1 KiB).
struct NeonPackedConvScratchLayout {
  int64_t row_stride = 0, channels = 0;
  int64_t pad_pixel = 0, offsets = 0, pointers = 0, rows = 0, constants = 0, sums = 0, add = 0, staging = 0, bytes = 0;
};
inline constexpr int64_t kNeonPackAddBytes = 512;  // >= sizeof the kernel's AddVectors (static_assert there)

constexpr NeonPackedConvScratchLayout NeonPackedConvScratch(int32_t k_h, int32_t k_w, int32_t in_c, int32_t out_c) {
  NeonPackedConvScratchLayout l;
  const int64_t taps = int64_t{k_h} * k_w, depth = taps * in_c;
  const bool in_place = in_c % 4 == 0;
  l.row_stride = in_place ? 0 : (depth + 15) / 16 * 16;
  l.channels = (int64_t{out_c} + 15) / 16 * 16;
  l.pad_pixel = 0;
  l.offsets = RoundUpTo64(in_place ? in_c : int64_t{k_w} * in_c);  // gathered: a window row of pad pixels
  l.pointers = l.offsets + RoundUpTo64(in_place ? 8 * taps : 0);
  l.rows = l.pointers + RoundUpTo64(in_place ? 8 * taps * kNeonPackTilePixels : 8 * kNeonPackTilePixels);
  l.constants = l.rows + RoundUpTo64(kNeonPackTilePixels * l.row_stride);
  l.sums = l.constants + RoundUpTo64(3 * 4 * l.channels);
  l.add = l.sums + 4 * kNeonPackTilePixels * 16;
  l.staging = l.add + kNeonPackAddBytes;
  l.bytes = l.staging + 64;
  return l;
}

}  // namespace

// Output pixels (flat index over batch, row, column) [pixel_begin, pixel_end)
// of a packed job; disjoint ranges may run on different threads, each with
// its own `scratch` of PackedConvScratch(K, C_in, C_out, its pixel count).bytes.
void Conv2dAvx512VnniPacked(const PackedConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch);
// The same contract for the kNeonDot layout (bias_corr = bias - zp_in * sum w),
// any range of pixels, scratch of NeonPackedConvScratch(...).bytes.
void Conv2dNeonDotPacked(const PackedConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch);

// Each variant computes exactly sqhoi::ref::Conv2d on a job that passed
// ref::ValidateConv2d and has K <= kMaxDepth, for the output pixels (flat
// index over batch, row, column) [pixel_begin, pixel_end); disjoint ranges
// may run on different threads, each with its own 64-byte aligned `scratch`
// of ConvScratch(the variant's row format, K, C_in, C_out).bytes.
// conv2d_s8_<isa>.cpp: int8 input. AVX-512 VNNI vpdpbusd, AVX2 vpmaddwd, NEON sdot,
// Helium vmladava.
void Conv2dS8Avx512Vnni(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch);
void Conv2dS8Avx2(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch);
void Conv2dS8NeonDot(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch);
void Conv2dS8Helium(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch);

// conv2d_s16_<isa>.cpp: the same contract for a job with an int16 input
// (input16, 16x8): AVX-512 VNNI vpdpwssd, AVX2 vpmaddwd, NEON SMLAL, Helium vmladava.s16.
void Conv2dS16Avx512Vnni(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch);
void Conv2dS16Avx2(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch);
void Conv2dS16Neon(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch);
void Conv2dS16Helium(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch);

}  // namespace sqhoi::simd
