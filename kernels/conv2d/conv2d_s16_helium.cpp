// Cortex-M55 Helium (MVE) int16-input (16x8) convolution: VLDRB.S16 widens 8
// int8 weights as it loads, VMLADAVA.S16 sums 8 int16 products into a scalar
// int32 (exact: the validated per-channel bound keeps every partial sum in
// int32). Bit-exact with ref::Conv2d; 2x2 blocks as in conv2d_s8_helium.cpp.
#include <arm_mve.h>

#include "kernels/conv2d/conv2d_driver.hpp"
#include "kernels/conv2d/conv2d_helium.hpp"

namespace sqhoi::simd {
namespace {

struct HeliumS16 : HeliumEpilogue {
  using Elem = int16_t;
  static constexpr ConvRowFormat kRows = kHeliumS16Rows;
  static int16_t Encode(int16_t x, int32_t /*zp*/) { return x; }
  static int32_t CorrectionFactor(int32_t /*zp*/) { return 0; }

  // Out of line: its own registers (4 sums, 4 pointers, no spills). Whole
  // vectors first, then one predicated tail (weights past the depth read as
  // zero; the rows are zero-padded to the vector by the driver).
  __attribute__((noinline)) static void Tile2x2(const int16_t* a0, const int16_t* a1, const int8_t* w0,
                                                const int8_t* w1, int32_t depth, int32_t out[2][2]) {
    int32_t s00 = 0, s01 = 0, s10 = 0, s11 = 0;
    int32_t k = 0;
    for (; k + 8 <= depth; k += 8, a0 += 8, a1 += 8, w0 += 8, w1 += 8) {  // post-increment loads
      const int16x8_t x0 = vld1q_s16(a0), x1 = vld1q_s16(a1);
      const int16x8_t v0 = vldrbq_s16(w0), v1 = vldrbq_s16(w1);
      s00 = vmladavaq_s16(s00, x0, v0);
      s01 = vmladavaq_s16(s01, x0, v1);
      s10 = vmladavaq_s16(s10, x1, v0);
      s11 = vmladavaq_s16(s11, x1, v1);
    }
    if (k < depth) {
      const mve_pred16_t p = vctp16q(static_cast<uint32_t>(depth - k));
      const int16x8_t x0 = vld1q_s16(a0), x1 = vld1q_s16(a1);
      const int16x8_t v0 = vldrbq_z_s16(w0, p), v1 = vldrbq_z_s16(w1, p);
      s00 = vmladavaq_s16(s00, x0, v0);
      s01 = vmladavaq_s16(s01, x0, v1);
      s10 = vmladavaq_s16(s10, x1, v0);
      s11 = vmladavaq_s16(s11, x1, v1);
    }
    out[0][0] = s00, out[0][1] = s01, out[1][0] = s10, out[1][1] = s11;
  }

  static void Tile4x4(const int16_t* const a[4], const int8_t* const w[4], int32_t depth, int32_t out[4][4]) {
    for (int r = 0; r < 4; r += 2)
      for (int c = 0; c < 4; c += 2) {
        int32_t t[2][2];
        Tile2x2(a[r], a[r + 1], w[c], w[c + 1], depth, t);
        out[r][c] = t[0][0], out[r][c + 1] = t[0][1], out[r + 1][c] = t[1][0], out[r + 1][c + 1] = t[1][1];
      }
  }
};

}  // namespace

void Conv2dS16Helium(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch) {
  RunConv<HeliumS16, int16_t>(job, pixel_begin, pixel_end, scratch);
}

}  // namespace sqhoi::simd
