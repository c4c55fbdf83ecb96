#include "codegen/quantize/observers.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "codegen/quantize/quantize.hpp"

namespace sqhoi::codegen {

ObserverKind ParseObserver(const std::string& name) {
  if (name == "minmax") return ObserverKind::kMinMax;
  if (name == "percentile") return ObserverKind::kPercentile;
  if (name == "mse") return ObserverKind::kMse;
  throw std::invalid_argument("unknown observer '" + name + "'; expected minmax, percentile or mse");
}

const char* ObserverName(ObserverKind kind) {
  switch (kind) {
    case ObserverKind::kMinMax: return "minmax";
    case ObserverKind::kPercentile: return "percentile";
    case ObserverKind::kMse: return "mse";
  }
  return "?";
}

void RangeObserver::Observe(const float* x, int64_t n) {
  for (int64_t i = 0; i < n; ++i) {
    const float v = x[i];
    if (!std::isfinite(v)) throw std::invalid_argument("calibration value is not finite");
    if (count_ == 0) min_ = max_ = v;
    min_ = std::min(min_, v);
    max_ = std::max(max_, v);
    ++count_;
    if (++phase_ >= stride_) {
      phase_ = 0;
      samples_.push_back(v);
      if (samples_.size() >= 2 * kMaxSamples) {  // decimate: keep every other sample
        size_t k = 0;
        for (size_t j = 0; j < samples_.size(); j += 2) samples_[k++] = samples_[j];
        samples_.resize(k);
        stride_ *= 2;
      }
    }
  }
}

double QuantizationMse(const std::vector<float>& samples, float lo, float hi) {
  const QuantParams q = ChooseInt8Params(lo, hi);
  double err = 0.0;
  for (float v : samples) {
    const double r = static_cast<double>(q.scale) * (QuantizeValue(v, q) - q.zero_point);
    err += (r - v) * (r - v);
  }
  return samples.empty() ? 0.0 : err / static_cast<double>(samples.size());
}

std::pair<float, float> RangeObserver::Range(ObserverKind kind) const {
  if (count_ == 0) throw std::logic_error("observer saw no values");
  if (kind == ObserverKind::kMinMax || samples_.size() < 16) return {min_, max_};
  if (kind == ObserverKind::kPercentile) {
    std::vector<float> s = samples_;
    std::sort(s.begin(), s.end());
    const auto at = [&](double p) {
      return s[static_cast<size_t>(std::llround(p * static_cast<double>(s.size() - 1)))];
    };
    return {at(1e-4), at(1.0 - 1e-4)};
  }
  std::pair<float, float> best{min_, max_};
  double best_err = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 20; ++k) {  // shrink factors 1.0 .. 0.3
    const float f = 1.0f - 0.035f * static_cast<float>(k);
    const double err = QuantizationMse(samples_, f * min_, f * max_);
    if (err < best_err) {
      best_err = err;
      best = {f * min_, f * max_};
    }
  }
  return best;
}

}  // namespace sqhoi::codegen
