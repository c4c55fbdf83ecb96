// Cortex-M55 Helium (MVE) int8 convolution (VMLADAVA.S8: 16 int8 products
// summed into a scalar int32), bit-exact with ref::Conv2d, on the loop of
// conv2d_helium_loop.hpp. Like NEON sdot it multiplies signed by signed
// bytes, so windows keep the raw int8 x and the constant zp_in * sum(w) is
// taken out per channel. Built where __ARM_FEATURE_MVE is.
#include <arm_mve.h>

#include "kernels/conv2d/conv2d_helium_loop.hpp"

namespace sqhoi::simd {
namespace {

struct HeliumS8 {
  using Elem = int8_t;
  static constexpr int32_t kStep = 16;
  static constexpr ConvRowFormat kRows = kHeliumS8Rows;
  static constexpr bool kZeroPointCorrection = true;
  static const int8_t* Input(const ConvJob& j) { return j.input; }
  static int8_t PadValue(const ConvJob& j, int32_t i) {
    return j.pad_values != nullptr ? j.pad_values[i] : static_cast<int8_t>(j.input_zero_point);
  }
  static mve_pred16_t Tail(int32_t n) { return vctp8q(static_cast<uint32_t>(n)); }
  static int8x16_t LoadA(const int8_t* a) { return vld1q_s8(a); }
  static int8x16_t LoadA(const int8_t* a, mve_pred16_t p) { return vldrbq_z_s8(a, p); }
  static int8x16_t LoadW(const int8_t* w) { return vld1q_s8(w); }
  static int8x16_t LoadW(const int8_t* w, mve_pred16_t p) { return vldrbq_z_s8(w, p); }
  static int32_t Dot(int32_t acc, int8x16_t a, int8x16_t w) { return vmladavaq_s8(acc, a, w); }
};

}  // namespace

void Conv2dS8Helium(const ConvJob& job, int64_t pixel_begin, int64_t pixel_end, uint8_t* scratch) {
  RunHeliumConv<HeliumS8>(job, pixel_begin, pixel_end, scratch);
}

}  // namespace sqhoi::simd
