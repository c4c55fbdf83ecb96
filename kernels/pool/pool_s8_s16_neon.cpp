// AArch64 NEON pooling, bit-exact with ref::MaxPool2d and ref::GlobalAveragePool.
//   Max pool: per output pixel the window clipped to the input (padding never
//     wins, as in the reference), the lane-wise max over it of 16 int8 or 8
//     int16 channels at a time, then the activation clamp; channels past the
//     last whole vector go through a zero-filled copy.
//   Mean: per 8 channels the sum of (x - zp) over the H*W pixels in int32
//     lanes (exact: the validated bound H*W*max|x - zp| <= INT32_MAX), the
//     requantization on 4 lanes, then per channel TFLite's rounding division
//     by H*W (ties away from zero, int64; NEON has no integer divide) and
//     the output clamp.
#include <arm_neon.h>

#include <cstddef>
#include <cstdint>

#include "kernels/fixedpoint/fixedpoint_neon.hpp"
#include "kernels/pool/pool_job.hpp"

namespace sqhoi::simd {
namespace {

template <typename T>
struct Lanes;  // one vector of T and its operations
template <>
struct Lanes<int8_t> {
  using V = int8x16_t;
  static constexpr int32_t kN = 16;
  static V Load(const int8_t* p) { return vld1q_s8(p); }
  static void Store(int8_t* p, V v) { vst1q_s8(p, v); }
  static V Dup(int32_t x) { return vdupq_n_s8(static_cast<int8_t>(x)); }
  static V Max(V a, V b) { return vmaxq_s8(a, b); }
  static V Min(V a, V b) { return vminq_s8(a, b); }
};
template <>
struct Lanes<int16_t> {
  using V = int16x8_t;
  static constexpr int32_t kN = 8;
  static V Load(const int16_t* p) { return vld1q_s16(p); }
  static void Store(int16_t* p, V v) { vst1q_s16(p, v); }
  static V Dup(int32_t x) { return vdupq_n_s16(static_cast<int16_t>(x)); }
  static V Max(V a, V b) { return vmaxq_s16(a, b); }
  static V Min(V a, V b) { return vminq_s16(a, b); }
};

template <typename T>
void MaxPool(const MaxPoolJob& j) {
  using L = Lanes<T>;
  const T* in = static_cast<const T*>(j.input);
  T* out = static_cast<T*>(j.output);
  const int32_t ch = j.channels, whole = ch / L::kN * L::kN;
  const typename L::V lowest = L::Dup(sizeof(T) == 1 ? INT8_MIN : INT16_MIN), lo = L::Dup(j.min), hi = L::Dup(j.max);
  for (int32_t b = 0; b < j.batches; ++b)
    for (int32_t oy = 0; oy < j.out_h; ++oy)
      for (int32_t ox = 0; ox < j.out_w; ++ox) {
        const int32_t iy0 = oy * j.stride_h - j.pad_top, ix0 = ox * j.stride_w - j.pad_left;
        const int32_t y_lo = iy0 < 0 ? 0 : iy0, y_hi = iy0 + j.filter_h < j.in_h ? iy0 + j.filter_h : j.in_h;
        const int32_t x_lo = ix0 < 0 ? 0 : ix0, x_hi = ix0 + j.filter_w < j.in_w ? ix0 + j.filter_w : j.in_w;
        T* o = out + ((int64_t{b} * j.out_h + oy) * j.out_w + ox) * ch;
        const auto pixel = [&](int32_t iy, int32_t ix) { return in + ((int64_t{b} * j.in_h + iy) * j.in_w + ix) * ch; };
        for (int32_t c = 0; c < whole; c += L::kN) {
          typename L::V m = lowest;
          for (int32_t iy = y_lo; iy < y_hi; ++iy)
            for (int32_t ix = x_lo; ix < x_hi; ++ix) m = L::Max(m, L::Load(pixel(iy, ix) + c));
          L::Store(o + c, L::Min(L::Max(m, lo), hi));
        }
        if (whole == ch) continue;
        const int32_t n = ch - whole;  // the last channels through a copy
        typename L::V m = lowest;
        T lanes[L::kN] = {};
        for (int32_t iy = y_lo; iy < y_hi; ++iy)
          for (int32_t ix = x_lo; ix < x_hi; ++ix) {
            __builtin_memcpy(lanes, pixel(iy, ix) + whole, sizeof(T) * static_cast<size_t>(n));
            m = L::Max(m, L::Load(lanes));
          }
        L::Store(lanes, L::Min(L::Max(m, lo), hi));
        __builtin_memcpy(o + whole, lanes, sizeof(T) * static_cast<size_t>(n));
      }
}

// 8 channels of one pixel as int16 lanes (n < 8: zero-filled copy).
inline int16x8_t Load8(const MeanJob& j, int64_t index, int32_t n) {
  if (j.input_int16) {
    const int16_t* p = static_cast<const int16_t*>(j.input) + index;
    if (n == 8) return vld1q_s16(p);
    int16_t lanes[8] = {};
    for (int32_t i = 0; i < n; ++i) lanes[i] = p[i];
    return vld1q_s16(lanes);
  }
  const int8_t* p = static_cast<const int8_t*>(j.input) + index;
  if (n == 8) return vmovl_s8(vld1_s8(p));
  int8_t lanes[8] = {};
  for (int32_t i = 0; i < n; ++i) lanes[i] = p[i];
  return vmovl_s8(vld1_s8(lanes));
}

}  // namespace

void MaxPoolNeon(const MaxPoolJob& j) {
  if (j.int16)
    MaxPool<int16_t>(j);
  else
    MaxPool<int8_t>(j);
}

void MeanNeon(const MeanJob& j) {
  const int16x4_t zp = vdup_n_s16(static_cast<int16_t>(j.input_zero_point));  // in the input type
  const int32x4_t mult = vdupq_n_s32(j.multiplier);
  const int32x4_t left = vdupq_n_s32(j.shift > 0 ? j.shift : 0), right_neg = vdupq_n_s32(j.shift > 0 ? 0 : j.shift);
  const int64_t n = j.count;
  const int64_t lo = j.output_int16 ? INT16_MIN : INT8_MIN, hi = j.output_int16 ? INT16_MAX : INT8_MAX;
  for (int32_t b = 0; b < j.batches; ++b)
    for (int32_t c = 0; c < j.channels; c += 8) {
      const int32_t w = j.channels - c < 8 ? j.channels - c : 8;
      int32x4_t s0 = vdupq_n_s32(0), s1 = vdupq_n_s32(0);
      for (int32_t i = 0; i < j.count; ++i) {
        const int16x8_t x = Load8(j, (int64_t{b} * j.count + i) * j.channels + c, w);
        s0 = vaddq_s32(s0, vsubl_s16(vget_low_s16(x), zp));
        s1 = vaddq_s32(s1, vsubl_s16(vget_high_s16(x), zp));
      }
      int32_t acc[8];
      vst1q_s32(acc, MultiplyByQuantizedMultiplier(s0, mult, left, right_neg));
      vst1q_s32(acc + 4, MultiplyByQuantizedMultiplier(s1, mult, left, right_neg));
      for (int32_t i = 0; i < w; ++i) {
        const int64_t a = acc[i];
        const int64_t q = a > 0 ? (a + n / 2) / n : (a - n / 2) / n;  // ref: ties away from zero
        int64_t y = q + j.output_zero_point;
        y = y < lo ? lo : (y > hi ? hi : y);
        const int64_t index = int64_t{b} * j.channels + c + i;
        if (j.output_int16)
          static_cast<int16_t*>(j.output)[index] = static_cast<int16_t>(y);
        else
          static_cast<int8_t*>(j.output)[index] = static_cast<int8_t>(y);
      }
    }
}

}  // namespace sqhoi::simd
