// A reference sqhoi::kernels::ParallelFor on std::thread, for desktop tools
// and tests (not for runtime/: it starts threads and allocates per call).
// Each run() starts min(threads, tasks) - 1 threads, the calling thread
// works too, and tasks are taken from a shared counter.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "kernels/parallel.hpp"

namespace sqhoi::tools {

class StdThreadParallelFor {
 public:
  explicit StdThreadParallelFor(int32_t threads) : threads_(std::max<int32_t>(threads, 1)) {}

  kernels::ParallelFor get() { return {&Run, this, threads_}; }

 private:
  static void Run(void* ctx, int32_t tasks, void (*task)(void* arg, int32_t index), void* arg) {
    const auto* self = static_cast<const StdThreadParallelFor*>(ctx);
    std::atomic<int32_t> next{0};
    const auto work = [&] {
      for (int32_t i = next.fetch_add(1); i < tasks; i = next.fetch_add(1)) task(arg, i);
    };
    std::vector<std::thread> helpers;
    for (int32_t t = 1; t < std::min(self->threads_, tasks); ++t) helpers.emplace_back(work);
    work();
    for (std::thread& h : helpers) h.join();
  }

  int32_t threads_;
};

}  // namespace sqhoi::tools
