// Cortex-M55 Helium (MVE) int8 convolution (VMLADAVA.S8: 16 int8 products
// summed into a scalar int32), bit-exact with ref::Conv2d. Like NEON sdot it
// multiplies signed by signed bytes, so windows keep the raw int8 x and the
// constant zp_in * sum(w) is taken out per channel. MVE has 8 q registers and
// the sums live in general registers, so the 4x4 tile runs as four 2x2
// blocks (4 loads per 4 VMLADAVA, no spills). Built where __ARM_FEATURE_MVE is.
#include <arm_mve.h>

#include "kernels/conv2d/conv2d_driver.hpp"
#include "kernels/conv2d/conv2d_helium.hpp"

namespace sqhoi::simd {
namespace {

struct HeliumS8 : HeliumEpilogue {
  using Elem = int8_t;
  static constexpr ConvRowFormat kRows = kHeliumS8Rows;
  static int8_t Encode(int8_t x, int32_t /*zp*/) { return x; }
  static int32_t CorrectionFactor(int32_t zp) { return zp; }

  // The per-channel sum of weights of the zp correction, 16 at a time
  // (VADDVA.S8; the tail predicated): scalar, it cost as much as a small
  // layer's dot products.
  static int32_t SumWeights(const int8_t* w, int32_t depth) {
    int32_t sum = 0;
    for (int32_t k = 0; k < depth; k += 16)
      sum = vaddvaq_s8(sum, vldrbq_z_s8(w + k, vctp8q(static_cast<uint32_t>(depth - k))));
    return sum;
  }

  // Out of line: its own registers (4 sums, 4 pointers, no spills). Whole
  // vectors first, then one predicated tail (weights past the depth read as
  // zero; the rows are zero-padded to the vector by the driver).
  __attribute__((noinline)) static void Tile2x2(const int8_t* a0, const int8_t* a1, const int8_t* w0, const int8_t* w1,
                                                int32_t depth, int32_t out[2][2]) {
    int32_t s00 = 0, s01 = 0, s10 = 0, s11 = 0;
    int32_t k = 0;
    for (; k + 16 <= depth; k += 16, a0 += 16, a1 += 16, w0 += 16, w1 += 16) {  // post-increment loads
      const int8x16_t x0 = vld1q_s8(a0), x1 = vld1q_s8(a1);
      const int8x16_t v0 = vld1q_s8(w0), v1 = vld1q_s8(w1);
      s00 = vmladavaq_s8(s00, x0, v0);
      s01 = vmladavaq_s8(s01, x0, v1);
      s10 = vmladavaq_s8(s10, x1, v0);
      s11 = vmladavaq_s8(s11, x1, v1);
    }
    if (k < depth) {
      const mve_pred16_t p = vctp8q(static_cast<uint32_t>(depth - k));
      const int8x16_t x0 = vld1q_s8(a0), x1 = vld1q_s8(a1);
      const int8x16_t v0 = vldrbq_z_s8(w0, p), v1 = vldrbq_z_s8(w1, p);
      s00 = vmladavaq_s8(s00, x0, v0);
      s01 = vmladavaq_s8(s01, x0, v1);
      s10 = vmladavaq_s8(s10, x1, v0);
      s11 = vmladavaq_s8(s11, x1, v1);
    }
    out[0][0] = s00, out[0][1] = s01, out[1][0] = s10, out[1][1] = s11;
  }

  static void Tile4x4(const int8_t* const a[4], const int8_t* const w[4], int32_t depth, int32_t out[4][4]) {
    for (int r = 0; r < 4; r += 2)
      for (int c = 0; c < 4; c += 2) {
        int32_t t[2][2];
        Tile2x2(a[r], a[r + 1], w[c], w[c + 1], depth, t);
        out[r][c] = t[0][0], out[r][c + 1] = t[0][1], out[r + 1][c] = t[1][0], out[r + 1][c + 1] = t[1][1];
      }
  }
};

}  // namespace

void Conv2dS8Helium(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch) {
  RunConv<HeliumS8>(job, pixel_begin, pixel_end, scratch);
}

}  // namespace sqhoi::simd
