// What one sqhoi-bench run measured, and its JSON form (fields: docs/bench.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tools/bench/sqhoi_bench/peak.hpp"
#include "tools/bench/sqhoi_bench/profile.hpp"

namespace sqhoi::bench {

struct LayerRow {
  bool clip_plan = false;
  int32_t index = 0;  // position in its plan
  std::string name, kind;
  int64_t macs = 0;
  double ms_p50 = 0, cpu_ms_p50 = 0;  // median over runs
};

struct KindRow {
  bool clip_plan = false;
  std::string kind;
  int32_t ops = 0;
  int64_t macs = 0;
  double ms_p50 = 0, cpu_ms_p50 = 0;  // sums of the layers' medians
};

struct Report {
  std::string model, variant;
  std::string package, target;  // the linked package that ran and its codegen target
  int32_t frames = 0, warmup = 0, threads = 1;
  int64_t packed_weights_bytes = 0;  // weights in a packed layout, part of weights_bytes (the blob)
  int32_t image_width = 0, image_height = 0, clip_frames = 0, valid_frames = 0;
  int64_t arena_bytes = 0, weights_bytes = 0;
  Stats push_frame_ms, infer_ms, push_frame_cpu_ms, infer_cpu_ms;
  int64_t frame_macs = 0, clip_macs = 0;
  Peak peak;
  std::vector<LayerRow> layers;
  std::vector<KindRow> kinds;
  Samples push_frame_samples, infer_samples;  // wall ms per frame (the plot's histograms)

  double Gmacs(int64_t macs, double ms) const { return ms > 0 ? static_cast<double>(macs) / ms * 1e-6 : 0; }
  // Achieved rate per CPU-second over the single-core peak.
  double FractionOfPeak(int64_t macs, double cpu_ms) const {
    return peak.gmacs_per_s > 0 ? Gmacs(macs, cpu_ms) / peak.gmacs_per_s : 0;
  }
};

// Fills layers and kinds from the profiler's samples.
void FillLayers(const Plan& plan, const OpProfiler& profiler, int32_t valid, Report* report);
std::string ToJson(const Report& report);
// The human-readable summary and tables.
std::string ToText(const Report& report);

}  // namespace sqhoi::bench
