// AArch64 NEON dot-product convolution (sdot), bit-exact with ref::Conv2d.
// sdot multiplies signed by signed bytes, so windows keep the raw int8 x and
// the constant zp_in * sum(w) is taken out per channel. Requantization uses
// the instructions whose rounding is the contract: SQRDMULH is
// SaturatingRoundingDoublingHighMul, SQSHL the saturating left shift, and
// SRSHL after gemmlowp's negative-value fixup is RoundingDivideByPOT.
// int16 inputs (16x8) take SMLAL on widened weights instead (NeonInt16).
// Built with -march=armv8.2-a+dotprod; dispatch.cpp checks HWCAP_ASIMDDP.
#include <arm_neon.h>

#include "kernels/simd/conv_driver.hpp"

namespace sqhoi::simd {
namespace {

// right_neg = -right shift (<= 0) per lane.
inline int32x4_t MultiplyByQuantizedMultiplier4(int32x4_t x, int32x4_t multiplier, int32x4_t left, int32x4_t right_neg) {
  const int32x4_t high = vqrdmulhq_s32(vqshlq_s32(x, left), multiplier);
  const int32x4_t fixup = vshrq_n_s32(vandq_s32(high, right_neg), 31);  // -1 iff high < 0 and a shift happens
  return vrshlq_s32(vqaddq_s32(high, fixup), right_neg);
}

inline int32x4_t ClampAddZeroPoint4(int32x4_t x, int32_t zp, int32_t lo, int32_t hi) {
  x = vmaxq_s32(x, vdupq_n_s32(lo - zp));
  x = vminq_s32(x, vdupq_n_s32(hi - zp));
  return vaddq_s32(x, vdupq_n_s32(zp));
}

inline int32x4_t ApplyScalarRequant(int32x4_t v, int32_t mult, int32_t shift) {
  return MultiplyByQuantizedMultiplier4(v, vdupq_n_s32(mult), vdupq_n_s32(shift > 0 ? shift : 0),
                                        vdupq_n_s32(shift > 0 ? 0 : shift));
}

// 8 weights widened to int16, zero beyond the depth.
inline int16x8_t LoadWeights8Wide(const int8_t* w, int32_t left) {
  if (left >= 8) return vmovl_s8(vld1_s8(w));
  int8_t tail[8] = {};
  for (int32_t i = 0; i < left; ++i) tail[i] = w[i];
  return vmovl_s8(vld1_s8(tail));
}

inline int8x16_t LoadWeights16(const int8_t* w, int32_t left) {
  if (left >= 16) return vld1q_s8(w);
  int8_t tail[16] = {};  // zero weights beyond the depth
  for (int32_t i = 0; i < left; ++i) tail[i] = w[i];
  return vld1q_s8(tail);
}

// Both variants' epilogue: requantize, clamp, add the residual (int8 or
// int16), store int8 or int16.
struct NeonEpilogue {
  static void Epilogue(const ConvJob& j, const ChannelBlock& blk, const int32_t* acc, int32_t cb,
                       const int8_t* residual, const int16_t* residual16, int8_t* out, int16_t* out16) {
    const ResidualAdd& ra = j.residual;
    for (int32_t c = 0; c < cb; c += 4) {
      const int32_t n = cb - c < 4 ? cb - c : 4;
      int32x4_t x = vaddq_s32(vld1q_s32(acc + c), vld1q_s32(blk.bias_corr + c));
      x = MultiplyByQuantizedMultiplier4(x, vld1q_s32(blk.multiplier + c), vld1q_s32(blk.left_shift + c),
                                         vnegq_s32(vld1q_s32(blk.right_shift + c)));
      x = ClampAddZeroPoint4(x, j.output_zero_point, j.min, j.max);
      if (residual != nullptr || residual16 != nullptr) {
        int32_t res[4] = {};
        for (int32_t i = 0; i < n; ++i) res[i] = residual != nullptr ? residual[c + i] : residual16[c + i];
        const int32x4_t ls = vdupq_n_s32(ra.left_shift);
        const int32x4_t a = vshlq_s32(vsubq_s32(x, vdupq_n_s32(ra.input1_zero_point)), ls);
        const int32x4_t b = vshlq_s32(vsubq_s32(vld1q_s32(res), vdupq_n_s32(ra.input2_zero_point)), ls);
        const int32x4_t sum = vaddq_s32(ApplyScalarRequant(a, ra.input1_multiplier, ra.input1_shift),
                                        ApplyScalarRequant(b, ra.input2_multiplier, ra.input2_shift));
        x = ClampAddZeroPoint4(ApplyScalarRequant(sum, ra.output_multiplier, ra.output_shift), ra.output_zero_point,
                               ra.min, ra.max);
      }
      int32_t lanes[4];
      vst1q_s32(lanes, x);
      if (out16 != nullptr)
        for (int32_t i = 0; i < n; ++i) out16[c + i] = static_cast<int16_t>(lanes[i]);
      else
        for (int32_t i = 0; i < n; ++i) out[c + i] = static_cast<int8_t>(lanes[i]);
    }
  }
};

struct NeonDot : NeonEpilogue {
  using Elem = int8_t;
  static constexpr int32_t kDepthAlign = 16;
  static int8_t Encode(int8_t x, int32_t /*zp*/) { return x; }
  static int32_t CorrectionFactor(int32_t zp) { return zp; }

  static void Tile4x4(const int8_t* const a[4], const int8_t* const w[4], int32_t depth, int32_t out[4][4]) {
    int32x4_t acc[4][4];
    for (auto& row : acc)
      for (auto& v : row) v = vdupq_n_s32(0);
    for (int32_t k = 0; k < depth; k += 16) {
      int8x16_t wv[4], av[4];
      for (int c = 0; c < 4; ++c) wv[c] = LoadWeights16(w[c] + k, depth - k);
      for (int r = 0; r < 4; ++r) av[r] = vld1q_s8(a[r] + k);
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) acc[r][c] = vdotq_s32(acc[r][c], av[r], wv[c]);
    }
    for (int r = 0; r < 4; ++r)
      vst1q_s32(out[r], vpaddq_s32(vpaddq_s32(acc[r][0], acc[r][1]), vpaddq_s32(acc[r][2], acc[r][3])));
  }
};

// 16x8: int16 activations times int8 weights widened to int16, SMLAL /
// SMLAL2 into int32 (exact: the validated per-channel bound keeps every
// partial sum in int32). No dot-product instruction needed.
struct NeonInt16 : NeonEpilogue {
  using Elem = int16_t;
  static constexpr int32_t kDepthAlign = 8;
  static int16_t Encode(int16_t x, int32_t /*zp*/) { return x; }
  static int32_t CorrectionFactor(int32_t /*zp*/) { return 0; }

  static void Tile4x4(const int16_t* const a[4], const int8_t* const w[4], int32_t depth, int32_t out[4][4]) {
    int32x4_t acc[4][4];
    for (auto& row : acc)
      for (auto& v : row) v = vdupq_n_s32(0);
    for (int32_t k = 0; k < depth; k += 8) {
      int16x8_t wv[4], av[4];
      for (int c = 0; c < 4; ++c) wv[c] = LoadWeights8Wide(w[c] + k, depth - k);
      for (int r = 0; r < 4; ++r) av[r] = vld1q_s16(a[r] + k);
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
          acc[r][c] = vmlal_high_s16(vmlal_s16(acc[r][c], vget_low_s16(av[r]), vget_low_s16(wv[c])), av[r], wv[c]);
    }
    for (int r = 0; r < 4; ++r)
      vst1q_s32(out[r], vpaddq_s32(vpaddq_s32(acc[r][0], acc[r][1]), vpaddq_s32(acc[r][2], acc[r][3])));
  }
};

}  // namespace

void Conv2dNeonDot(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end) {
  RunConv<NeonDot>(job, pixel_begin, pixel_end);
}

void Conv2dInt16NeonDot(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end) {
  RunConv<NeonInt16, int16_t>(job, pixel_begin, pixel_end);
}

}  // namespace sqhoi::simd
