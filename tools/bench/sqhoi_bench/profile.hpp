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

// Nearest-rank percentiles of a sample (ms).
struct Stats {
  double p50 = 0, p90 = 0, p99 = 0, max = 0, mean = 0;
};
Stats Summarize(std::vector<double> samples);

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
  // Wall and CPU ms per op of the frame (clip_plan false) or clip plan, one entry per run.
  const std::vector<std::vector<double>>& wall(bool clip_plan) const { return clip_plan ? clip_wall_ : frame_wall_; }
  const std::vector<std::vector<double>>& cpu(bool clip_plan) const { return clip_plan ? clip_cpu_ : frame_cpu_; }
  void Clear();

 private:
  double start_wall_ = 0, start_cpu_ = 0;
  std::vector<std::vector<double>> frame_wall_, frame_cpu_, clip_wall_, clip_cpu_;
};

void BeforeOpHook(void* context, const Plan& plan, const Op& op, bool clip_plan, const uint8_t* arena);
void AfterOpHook(void* context, const Plan& plan, const Op& op, bool clip_plan, const uint8_t* arena);

}  // namespace sqhoi::bench
