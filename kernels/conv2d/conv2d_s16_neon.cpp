// AArch64 NEON int16-input (16x8) convolution (SMLAL on widened weights),
// bit-exact with ref::Conv2d. No dot-product instruction needed; built in the
// same -march=armv8.2-a+dotprod library and picked with kNeonDot.
#include <arm_neon.h>

#include "kernels/conv2d/conv2d_driver.hpp"
#include "kernels/conv2d/conv2d_neon.hpp"

namespace sqhoi::simd {
namespace {

// 16x8: int16 activations times int8 weights widened to int16, SMLAL /
// SMLAL2 into int32 (exact: the validated per-channel bound keeps every
// partial sum in int32). No dot-product instruction needed.
struct NeonInt16 : NeonEpilogue {
  using Elem = int16_t;
  static constexpr ConvRowFormat kRows = kNeonS16Rows;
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

void Conv2dS16Neon(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch) {
  RunConv<NeonInt16, int16_t>(job, pixel_begin, pixel_end, scratch);
}

}  // namespace sqhoi::simd
