// AArch64 NEON dot-product int8 convolution (sdot), bit-exact with
// ref::Conv2d. sdot multiplies signed by signed bytes, so windows keep the raw
// int8 x and the constant zp_in * sum(w) is taken out per channel.
// Built with -march=armv8.2-a+dotprod; kernels/variant.cpp checks HWCAP_ASIMDDP.
#include <arm_neon.h>

#include "kernels/conv2d/conv2d_driver.hpp"
#include "kernels/conv2d/conv2d_neon.hpp"

namespace sqhoi::simd {
namespace {

struct NeonDot : NeonEpilogue {
  using Elem = int8_t;
  static constexpr ConvRowFormat kRows = kNeonDotS8Rows;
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

}  // namespace

void Conv2dS8NeonDot(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch) {
  RunConv<NeonDot>(job, pixel_begin, pixel_end, scratch);
}

}  // namespace sqhoi::simd
