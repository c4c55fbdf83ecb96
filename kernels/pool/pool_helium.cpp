// Cortex-M55 Helium (MVE) max pool, bit-exact with ref::MaxPool2d: per output
// pixel, the window (clipped to the input: padding never wins) is reduced 16
// int8 or 8 int16 channels at a time with VMAX, then clamped to the
// activation range; the channel tail is predicated (loads and stores).
#include <arm_mve.h>

#include <cstdint>

#include "kernels/pool/pool_job.hpp"

namespace sqhoi::simd {
namespace {

template <typename T>
void Run(const MaxPoolJob& j) {
  const T* in = static_cast<const T*>(j.input);
  T* out = static_cast<T*>(j.output);
  constexpr int32_t kLanes = 16 / sizeof(T);
  for (int32_t b = 0; b < j.batches; ++b)
    for (int32_t oy = 0; oy < j.out_h; ++oy)
      for (int32_t ox = 0; ox < j.out_w; ++ox) {
        const int32_t iy0 = oy * j.stride_h - j.pad_top, ix0 = ox * j.stride_w - j.pad_left;
        const int32_t y_lo = iy0 < 0 ? 0 : iy0, y_hi = iy0 + j.filter_h < j.in_h ? iy0 + j.filter_h : j.in_h;
        const int32_t x_lo = ix0 < 0 ? 0 : ix0, x_hi = ix0 + j.filter_w < j.in_w ? ix0 + j.filter_w : j.in_w;
        T* o = out + ((int64_t{b} * j.out_h + oy) * j.out_w + ox) * j.channels;
        for (int32_t c = 0; c < j.channels; c += kLanes) {
          const uint32_t left = static_cast<uint32_t>(j.channels - c);
          if constexpr (sizeof(T) == 1) {
            const mve_pred16_t p = vctp8q(left);
            int8x16_t m = vdupq_n_s8(INT8_MIN);
            for (int32_t iy = y_lo; iy < y_hi; ++iy)
              for (int32_t ix = x_lo; ix < x_hi; ++ix)
                m = vmaxq_s8(m, vldrbq_z_s8(in + ((int64_t{b} * j.in_h + iy) * j.in_w + ix) * j.channels + c, p));
            m = vminq_s8(vmaxq_s8(m, vdupq_n_s8(static_cast<int8_t>(j.min))), vdupq_n_s8(static_cast<int8_t>(j.max)));
            vstrbq_p_s8(o + c, m, p);
          } else {
            const mve_pred16_t p = vctp16q(left);
            int16x8_t m = vdupq_n_s16(INT16_MIN);
            for (int32_t iy = y_lo; iy < y_hi; ++iy)
              for (int32_t ix = x_lo; ix < x_hi; ++ix)
                m = vmaxq_s16(m, vldrhq_z_s16(in + ((int64_t{b} * j.in_h + iy) * j.in_w + ix) * j.channels + c, p));
            m = vminq_s16(vmaxq_s16(m, vdupq_n_s16(static_cast<int16_t>(j.min))),
                          vdupq_n_s16(static_cast<int16_t>(j.max)));
            vstrhq_p_s16(o + c, m, p);
          }
        }
      }
}

}  // namespace

void MaxPool2dHelium(const MaxPoolJob& job) {
  if (job.int16)
    Run<int16_t>(job);
  else
    Run<int8_t>(job);
}

}  // namespace sqhoi::simd
