// An optional caller-provided parallel-for. The kernels split work into
// independent tasks (ranges of output pixels) whose results do not depend on
// which thread runs them or in what order, so any ParallelFor gives output
// bit-identical to one thread. The kernels never create threads themselves.
//
// Contract for `run`: call task(arg, i) exactly once for every i in
// [0, tasks), on any threads, and return only when all calls have returned.
// It must not allocate inside the kernels' no-heap guarantee if the caller
// wants that guarantee to hold (a pool created ahead of time can do this).
#pragma once

#include <cstdint>

namespace sqhoi::kernels {

struct ParallelFor {
  void (*run)(void* ctx, int32_t tasks, void (*task)(void* arg, int32_t index), void* arg) = nullptr;
  void* ctx = nullptr;
  int32_t threads = 1;  // how many tasks may run at once (work is split into >= threads tasks)
};

// Runs task(arg, 0..tasks-1): through `parallel` when it has a run function
// and more than one thread, else in order on the calling thread.
inline void RunTasks(const ParallelFor* parallel, int32_t tasks, void (*task)(void* arg, int32_t index), void* arg) {
  if (parallel != nullptr && parallel->run != nullptr && parallel->threads > 1 && tasks > 1) {
    parallel->run(parallel->ctx, tasks, task, arg);
    return;
  }
  for (int32_t i = 0; i < tasks; ++i) task(arg, i);
}

}  // namespace sqhoi::kernels
