// Random tensors and quantization parameters for the kernel tests, biased
// toward the edges (zero points -128 / 127, weights +-127, saturation).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "kernels/quant.hpp"
#include "tests/kernels/tflite_oracle.hpp"

namespace testing_util {

inline int32_t Uniform(std::mt19937_64& rng, int32_t lo, int32_t hi) {
  return std::uniform_int_distribution<int32_t>(lo, hi)(rng);
}

// A zero point: one time in three an extreme of the type's range.
inline int32_t RandomZeroPoint(std::mt19937_64& rng, int32_t lo = -128, int32_t hi = 127) {
  switch (Uniform(rng, 0, 5)) {
    case 0: return lo;
    case 1: return hi;
    default: return Uniform(rng, lo, hi);
  }
}

// int8 data; with probability 1/4 an element is at an extreme.
inline std::vector<int8_t> RandomInt8(std::mt19937_64& rng, size_t n, int32_t lo = -128, int32_t hi = 127) {
  std::vector<int8_t> v(n);
  for (auto& x : v) {
    const int32_t r = Uniform(rng, 0, 7);
    x = static_cast<int8_t>(r == 0 ? lo : r == 1 ? hi : Uniform(rng, lo, hi));
  }
  return v;
}

// int16 data; one element in four at -32768, 32767 or 0.
inline std::vector<int16_t> RandomInt16(std::mt19937_64& rng, size_t n) {
  std::vector<int16_t> v(n);
  for (auto& x : v) {
    const int32_t r = Uniform(rng, 0, 11);
    x = static_cast<int16_t>(r == 0 ? -32768 : r == 1 ? 32767 : r == 2 ? 0 : Uniform(rng, -32768, 32767));
  }
  return v;
}

// One element of T (int8, uint8, int16): one time in four an extreme of the type.
template <typename T>
T RandomElem(std::mt19937_64& rng) {
  const int32_t lo = std::numeric_limits<T>::min(), hi = std::numeric_limits<T>::max();
  const int32_t r = Uniform(rng, 0, 7);  // extremes one time in four
  return static_cast<T>(r == 0 ? lo : r == 1 ? hi : Uniform(rng, lo, hi));
}

// int8 data uniform over [lo, hi], no bias toward the extremes.
inline std::vector<int8_t> UniformInt8(std::mt19937_64& rng, size_t n, int lo, int hi) {
  std::uniform_int_distribution<int> d(lo, hi);
  std::vector<int8_t> v(n);
  for (int8_t& x : v) x = static_cast<int8_t>(d(rng));
  return v;
}

// A requantizer whose real multiplier maps a typical |acc| ~ typical onto
// ~50 output steps, times a random factor in [1/8, 8] so some outputs saturate.
inline sqhoi::Requantizer RandomRequantizer(std::mt19937_64& rng, double typical) {
  const double factor = std::exp2(std::uniform_real_distribution<double>(-3.0, 3.0)(rng));
  const float real = static_cast<float>(50.0 / typical * factor);
  return sqhoi::QuantizeMultiplier(real);
}

inline oracle::Multiplier ToOracle(const sqhoi::Requantizer& r) { return {r.multiplier, r.shift}; }

}  // namespace testing_util
