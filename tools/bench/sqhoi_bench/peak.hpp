// The single-core int8 MAC peak of a kernel variant's ISA, measured by a
// register-resident loop of independent accumulators (no loads, so it is the
// issue-rate bound the variant's kernels are compared with).
#pragma once

#include <cstdint>

#include "kernels/kernels.hpp"

namespace sqhoi::bench {

struct Peak {
  const char* kernel = "";  // what the loop runs, e.g. "24 independent vpdpbusd zmm"
  double gmacs_per_s = 0;   // per CPU-second of this thread (best of several runs)
};

// `seconds` of measurement in total. Peak.gmacs_per_s is 0 if the variant's
// loop is not compiled into this build.
Peak MeasurePeak(kernels::KernelVariant variant, double seconds);

// One run of the variant's loop for `iterations` steps (for Google Benchmark
// callers); returns the MACs done, 0 if the loop is not in this build.
int64_t RunPeakLoop(kernels::KernelVariant variant, int64_t iterations);

}  // namespace sqhoi::bench
