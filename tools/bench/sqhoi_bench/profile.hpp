// sqhoi-bench core: per-op MAC counts from a plan's shapes, per-op timing
// through the runtime's OpObserver hooks, and latency statistics. No OpenCV
// (the core cross-builds for the device).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "runtime/plan.hpp"

namespace sqhoi::bench {

// Multiply-accumulates of one op: conv out_h*out_w*C_out*K_h*K_w*C_in, linear
// rows*out*in, attention 2*L_q*visible_keys*d (QK^T and PV, `valid` present
// frames); every other kind 0. (Op kind names: sqhoi::OpKindName.)
int64_t OpMacs(const Plan& plan, const Op& op, int32_t valid);

// A bounded sample of timings (ms): the count, mean and max of everything
// added are exact; percentiles come from a uniform reservoir of at most
// `capacity` values (Vitter's algorithm R, fixed seed: runs repeat), so they
// are exact up to `capacity` samples and memory does not grow with --frames.
class Samples {
 public:
  explicit Samples(size_t capacity = 4096) : capacity_(capacity) {}
  void Add(double v);
  int64_t count() const { return count_; }
  double sum() const { return sum_; }
  double max() const { return max_; }
  const std::vector<double>& kept() const { return kept_; }  // the reservoir, in arrival order until it is full

 private:
  size_t capacity_;
  std::vector<double> kept_;
  int64_t count_ = 0;
  double sum_ = 0, max_ = 0;
  uint64_t state_ = 0x9E3779B97F4A7C15ull;
};

// Nearest-rank percentiles (of the reservoir), exact mean and max (ms).
struct Stats {
  double p50 = 0, p90 = 0, p99 = 0, max = 0, mean = 0;
};
Stats Summarize(const Samples& samples);

// Monotonic wall clock and this process's CPU time, in ms.
double WallMs();
double CpuMs();

// Times every op of both plans: install Hooks() with this as context.
class OpProfiler {
 public:
  explicit OpProfiler(const Plan& plan);
  // Called by the hooks; public for the C function pointers.
  void Before(const Op& op);
  void After(const Plan& plan, const Op& op, bool clip_plan);
  // Wall and CPU ms per op of the frame (clip_plan false) or clip plan, one sample per run.
  const std::vector<Samples>& wall(bool clip_plan) const { return clip_plan ? clip_wall_ : frame_wall_; }
  const std::vector<Samples>& cpu(bool clip_plan) const { return clip_plan ? clip_cpu_ : frame_cpu_; }
  void Clear();

 private:
  double start_wall_ = 0, start_cpu_ = 0;
  std::vector<Samples> frame_wall_, frame_cpu_, clip_wall_, clip_cpu_;
};

void BeforeOpHook(void* context, const Plan& plan, const Op& op, bool clip_plan, const uint8_t* arena);
void AfterOpHook(void* context, const Plan& plan, const Op& op, bool clip_plan, const uint8_t* arena);

}  // namespace sqhoi::bench
