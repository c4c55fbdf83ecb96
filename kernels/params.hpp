// Shared parameter types and validation helpers of the scalar reference
// kernels (namespace sqhoi::ref). Integer only: every real-valued scale has
// already been turned into a Requantizer by codegen.
#pragma once

#include <cstdint>
#include <limits>

#include "kernels/quant.hpp"
#include "kernels/status.hpp"

namespace sqhoi::ref {

// Output clamp in the quantized domain; a fused ReLU is {output_zero_point, max}.
struct ActivationRange {
  int32_t min = std::numeric_limits<int8_t>::min();
  int32_t max = std::numeric_limits<int8_t>::max();
};

template <typename T>
constexpr ActivationRange FullRange() {
  return {std::numeric_limits<T>::min(), std::numeric_limits<T>::max()};
}

// Explicit padding in input pixels on each border.
struct Padding {
  int32_t top = 0;
  int32_t left = 0;
  int32_t bottom = 0;
  int32_t right = 0;
};

// The largest |q - zero_point| a value of type T can have: the factor that
// enters every accumulator bound (255 for int8 with any int8 zero point).
template <typename T>
constexpr int64_t MaxAbsOffset(int32_t zero_point) {
  const int64_t hi = int64_t{std::numeric_limits<T>::max()} - zero_point;
  const int64_t lo = int64_t{zero_point} - std::numeric_limits<T>::min();
  return hi > lo ? hi : lo;
}

inline constexpr int64_t kAccumulatorMax = std::numeric_limits<int32_t>::max();

// The 16x8 accumulator bound of one output channel (Conv2d and
// FullyConnected with an int16 input, zero point 0):
// 32768 * sum_k |w[k]| + |bias|, to be <= kAccumulatorMax. The depth-wide
// bound K * 32768 * 128 would stop at K = 511; the actual weights allow
// every layer of the model (largest sum |w| about 57,000 of 65,535).
inline constexpr int64_t kInt16InputMaxAbs = 32768;
constexpr int64_t Int16InputAccumulatorBound(const int8_t* weights, int64_t depth, int32_t bias) {
  // Runs on every 16x8 call: int32 partial sums (<= 128 * 2^20 per chunk) keep it vectorizable.
  int64_t sum = 0;
  for (int64_t k0 = 0; k0 < depth; k0 += int64_t{1} << 20) {
    const int64_t k1 = depth - k0 < (int64_t{1} << 20) ? depth : k0 + (int64_t{1} << 20);
    int32_t part = 0;
    for (int64_t k = k0; k < k1; ++k) {
      const int32_t w = weights[k];
      part += w < 0 ? -w : w;
    }
    sum += part;
  }
  return sum * kInt16InputMaxAbs + (bias < 0 ? -int64_t{bias} : int64_t{bias});
}

// kUnsupported naming the first channel whose bound exceeds int32 (found =
// the channel, expected = kAccumulatorMax); weights [channels][depth].
inline Status CheckInt16InputBound(const int8_t* weights, int32_t channels, int64_t depth, const int32_t* bias,
                                   const char* message) {
  for (int32_t c = 0; c < channels; ++c)
    if (Int16InputAccumulatorBound(weights + int64_t{c} * depth, depth, bias != nullptr ? bias[c] : 0) >
        std::numeric_limits<int32_t>::max())
      return Status::Error(StatusCode::kUnsupported, message, std::numeric_limits<int32_t>::max(), c);
  return Status::Ok();
}

// Shift range MultiplyByQuantizedMultiplier accepts; multiplier must be >= 0.
constexpr Status CheckRequantizer(const Requantizer& r, const char* message) {
  if (r.multiplier < 0) return Status::Error(StatusCode::kInvalidArgument, message, 0, r.multiplier);
  if (r.shift < -31 || r.shift > 30)
    return Status::Error(StatusCode::kInvalidArgument, message, 30, r.shift);
  return Status::Ok();
}

template <typename T>
constexpr Status CheckZeroPoint(int32_t zero_point, const char* message) {
  if (zero_point < std::numeric_limits<T>::min() || zero_point > std::numeric_limits<T>::max())
    return Status::Error(StatusCode::kInvalidArgument, message, std::numeric_limits<T>::max(),
                         zero_point);
  return Status::Ok();
}

template <typename T>
constexpr Status CheckActivation(const ActivationRange& a, const char* message) {
  if (a.min < std::numeric_limits<T>::min() || a.max > std::numeric_limits<T>::max() ||
      a.min > a.max)
    return Status::Error(StatusCode::kInvalidArgument, message, a.min, a.max);
  return Status::Ok();
}

// Codegen's weight contract: symmetric int8 in [-127, 127] (never -128), so
// SIMD variants may rely on it; `found` is the index of the first offender.
inline Status CheckSymmetricInt8Weights(const int8_t* weights, int64_t count, const char* message) {
  if (weights == nullptr && count > 0) return Status::Error(StatusCode::kInvalidArgument, message, 0, -1);
  for (int64_t i = 0; i < count; ++i)
    if (weights[i] == std::numeric_limits<int8_t>::min())
      return Status::Error(StatusCode::kInvalidArgument, message, -127, i);
  return Status::Ok();
}

}  // namespace sqhoi::ref
