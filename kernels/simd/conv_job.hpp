// The plain-data description of one validated int8 convolution (a fully
// connected layer is the 1x1 case over a [1][1][M][K] input) that dispatch.cpp
// hands to a SIMD variant. Only <cstdint>: a SIMD translation unit compiled
// with -mavx512* must not instantiate inline functions that generic code could
// link to (that copy would fault on a CPU without the extension).
#pragma once

#include <cstdint>

namespace sqhoi::simd {

// Depth (K = K_h * K_w * C_in) and channel limits of the SIMD variants; they
// keep every working buffer on the stack (about 40 KiB at most). Larger
// layers run the scalar reference.
inline constexpr int32_t kMaxDepth = 4608;  // 3x3x512, the largest model conv
inline constexpr int32_t kChannelBlock = 256;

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

struct ConvJob {
  const int8_t* input = nullptr;  // NHWC
  // Instead of input: int16 activations (16x8, zero point 0, no pad_values);
  // only the Conv2dInt16* variants below read it.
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

// A convolution whose filter PackConv2dFilter (kernels/dispatch.hpp) laid out
// for the AVX-512 VNNI microkernel: 16 output channels x 4 depth bytes per
// 64-byte vector, so one weight vector meets a broadcast of 4 activation
// bytes (no horizontal sums). Depth and channels are zero-padded.
inline constexpr int32_t kPackLanes = 16;     // output channels per vector
inline constexpr int32_t kPackDepthStep = 4;  // depth bytes per lane
struct PackedConvJob {
  ConvJob conv;                        // conv.filter and conv.bias are not read
  const int8_t* weights = nullptr;     // [ceil(out_c/16)][ceil(K/4)][16][4]
  const int32_t* bias_corr = nullptr;  // [ceil(out_c/16)*16]: bias - (128 + zp_in) * sum w
};

// Output pixels (flat index over batch, row, column) [pixel_begin, pixel_end)
// of a packed job; disjoint ranges may run on different threads.
void Conv2dAvx512VnniPacked(const PackedConvJob& job, int64_t pixel_begin, int64_t pixel_end);

// Each variant computes exactly sqhoi::ref::Conv2d on a job that passed
// ref::ValidateConv2d and has K <= kMaxDepth, for the output pixels (flat
// index over batch, row, column) [pixel_begin, pixel_end); disjoint ranges
// may run on different threads.
void Conv2dAvx512Vnni(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end);
void Conv2dAvx2(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end);
void Conv2dNeonDot(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end);

// The same contract for a job with an int16 input (input16): AVX-512 VNNI
// multiplies int16 pairs with vpdpwssd, AVX2 with vpmaddwd, NEON with SMLAL.
void Conv2dInt16Avx512Vnni(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end);
void Conv2dInt16Avx2(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end);
void Conv2dInt16NeonDot(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end);

}  // namespace sqhoi::simd
