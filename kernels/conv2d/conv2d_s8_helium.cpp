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

  // The window gather's copy (raw int8 elements are their own encoding), 16 at a time.
  static void CopyRaw(int8_t* __restrict dst, const int8_t* src, int32_t n) {
    for (int32_t k = 0; k < n; k += 16) {
      const mve_pred16_t p = vctp8q(static_cast<uint32_t>(n - k));
      vstrbq_p_s8(dst + k, vldrbq_z_s8(src + k, p), p);
    }
  }

  // The per-channel sum of weights of the zp correction, 16 at a time
  // (VADDVA.S8; the tail predicated): scalar, it cost as much as a small
  // layer's dot products.
  static int32_t SumWeights(const int8_t* w, int32_t depth) {
    int32_t sum = 0;
    for (int32_t k = 0; k < depth; k += 16)
      sum = vaddvaq_s8(sum, vldrbq_z_s8(w + k, vctp8q(static_cast<uint32_t>(depth - k))));
    return sum;
  }

  // 4 sums and 4 pointers (no spills). Whole vectors first, then one
  // predicated tail (weights past the depth read as zero; the rows are
  // zero-padded to the vector by the driver). o0 / o1: rows of the sums.
  __attribute__((always_inline)) static void Tile2x2(const int8_t* a0, const int8_t* a1, const int8_t* w0, const int8_t* w1,
                                                int32_t depth, int32_t* o0, int32_t* o1) {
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
    o0[0] = s00, o0[1] = s01, o1[0] = s10, o1[1] = s11;
  }

  // The driver's 4x4 tile (RunConv: Isa::TileAcc) as four 2x2 blocks in one
  // out-of-line call, the sums stored straight into its accumulator rows.
  __attribute__((noinline)) static void TileAcc(const int8_t* const a[4], const int8_t* const w[4], int32_t depth,
                                                int32_t* acc, int32_t lanes) {
    for (int r = 0; r < 4; r += 2)
      for (int c = 0; c < 4; c += 2)
        Tile2x2(a[r], a[r + 1], w[c], w[c + 1], depth, acc + r * lanes + c, acc + (r + 1) * lanes + c);
  }
};

}  // namespace

void Conv2dS8Helium(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch) {
  RunConv<HeliumS8>(job, pixel_begin, pixel_end, scratch);
}

}  // namespace sqhoi::simd
