// Calibration observers: per-tensor range estimates from float activations.
// min/max (exact), percentile (clip 0.01% tails) and MSE-optimal (the clip
// range among shrunk min/max ranges that minimizes int8 round-trip error).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace sqhoi::codegen {

enum class ObserverKind : uint8_t { kMinMax, kPercentile, kMse };

// "minmax" | "percentile" | "mse"; throws std::invalid_argument otherwise.
ObserverKind ParseObserver(const std::string& name);
const char* ObserverName(ObserverKind kind);

class RangeObserver {
 public:
  static constexpr size_t kMaxSamples = size_t{1} << 15;

  void Observe(const float* x, int64_t n);
  int64_t count() const { return count_; }
  float min() const { return min_; }
  float max() const { return max_; }
  // The range to quantize to; requires count() > 0.
  std::pair<float, float> Range(ObserverKind kind) const;

 private:
  float min_ = 0.0f, max_ = 0.0f;
  int64_t count_ = 0;
  int64_t stride_ = 1;  // keeps every stride-th value; doubles when samples fill up
  int64_t phase_ = 0;
  std::vector<float> samples_;
};

// Mean squared error of quantizing `samples` to int8 over [lo, hi].
double QuantizationMse(const std::vector<float>& samples, float lo, float hi);

// Observations by tensor name: every activation of both subgraphs, plus
// "<attention output>.scores" (Q K^T / sqrt(d_head) over visible pairs).
using Observations = std::map<std::string, RangeObserver>;

inline std::string ScoresTapName(const std::string& attention_output) { return attention_output + ".scores"; }

}  // namespace sqhoi::codegen
