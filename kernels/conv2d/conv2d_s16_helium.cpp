// Cortex-M55 Helium (MVE) int16-input (16x8) convolution, bit-exact with
// ref::Conv2d, on the loop of conv2d_helium_loop.hpp: VLDRB.S16 widens 8
// int8 weights as it loads, VMLADAVA.S16 sums 8 int16 products into a scalar
// int32 (exact: the validated per-channel bound keeps every partial sum in
// int32). int16 inputs have zero point 0 and no pad values: no correction.
#include <arm_mve.h>

#include "kernels/conv2d/conv2d_helium_loop.hpp"

namespace sqhoi::simd {
namespace {

struct HeliumS16 {
  using Elem = int16_t;
  static constexpr int32_t kStep = 8;
  static constexpr ConvRowFormat kRows = kHeliumS16Rows;
  static constexpr bool kZeroPointCorrection = false;
  static const int16_t* Input(const ConvJob& j) { return j.input16; }
  static int16_t PadValue(const ConvJob& /*j*/, int32_t /*i*/) { return 0; }
  static mve_pred16_t Tail(int32_t n) { return vctp16q(static_cast<uint32_t>(n)); }
  static int16x8_t LoadA(const int16_t* a) { return vldrhq_s16(a); }
  static int16x8_t LoadA(const int16_t* a, mve_pred16_t p) { return vldrhq_z_s16(a, p); }
  static int16x8_t LoadW(const int8_t* w) { return vldrbq_s16(w); }
  static int16x8_t LoadW(const int8_t* w, mve_pred16_t p) { return vldrbq_z_s16(w, p); }
  static int32_t Dot(int32_t acc, int16x8_t a, int16x8_t w) { return vmladavaq_s16(acc, a, w); }
};

}  // namespace

void Conv2dS16Helium(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch) {
  RunHeliumConv<HeliumS16>(job, pixel_begin, pixel_end, scratch);
}

}  // namespace sqhoi::simd
