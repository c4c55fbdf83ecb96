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

  // The window gather's copy (int16 elements are their own encoding), 8 at a time.
  static void CopyRaw(int16_t* __restrict dst, const int16_t* src, int32_t n) {
    for (int32_t k = 0; k < n; k += 8) {
      const mve_pred16_t p = vctp16q(static_cast<uint32_t>(n - k));
      vstrhq_p_s16(dst + k, vldrhq_z_s16(src + k, p), p);
    }
  }

  // 4 sums and 4 pointers (no spills). Whole vectors first, then one
  // predicated tail (weights past the depth read as zero; the rows are
  // zero-padded to the vector by the driver). o0 / o1: rows of the sums.
  __attribute__((always_inline)) static void Tile2x2(const int16_t* a0, const int16_t* a1, const int8_t* w0,
                                                const int8_t* w1, int32_t depth, int32_t* o0, int32_t* o1) {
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
    o0[0] = s00, o0[1] = s01, o1[0] = s10, o1[1] = s11;
  }

  // The driver's 4x4 tile (RunConv: Isa::TileAcc) as four 2x2 blocks in one
  // out-of-line call, the sums stored straight into its accumulator rows.
  __attribute__((noinline)) static void TileAcc(const int16_t* const a[4], const int8_t* const w[4], int32_t depth,
                                                int32_t* acc, int32_t lanes) {
    for (int r = 0; r < 4; r += 2)
      for (int c = 0; c < 4; c += 2)
        Tile2x2(a[r], a[r + 1], w[c], w[c + 1], depth, acc + r * lanes + c, acc + (r + 1) * lanes + c);
  }
};

}  // namespace

void Conv2dS16Helium(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch) {
  RunConv<HeliumS16, int16_t>(job, pixel_begin, pixel_end, scratch);
}

}  // namespace sqhoi::simd
