// A reference sqhoi::kernels::ParallelFor on std::thread, for desktop tools
// and tests (outside runtime/). The worker threads start in the constructor;
// run() allocates nothing: it publishes the task under a mutex, works on it
// too, and returns once every worker has finished that run. Tasks are taken
// from a shared counter, so their order and thread differ from run to run.
#pragma once

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "kernels/parallel.hpp"

namespace sqhoi::tools {

class StdThreadParallelFor {
 public:
  explicit StdThreadParallelFor(int32_t threads) : threads_(std::max<int32_t>(threads, 1)) {
    for (int32_t t = 1; t < threads_; ++t) workers_.emplace_back([this] { WorkerLoop(); });
  }
  ~StdThreadParallelFor() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& w : workers_) w.join();
  }
  StdThreadParallelFor(const StdThreadParallelFor&) = delete;
  StdThreadParallelFor& operator=(const StdThreadParallelFor&) = delete;

  kernels::ParallelFor get() { return {&Run, this, threads_}; }

 private:
  static void Run(void* ctx, int32_t tasks, void (*task)(void* arg, int32_t index), void* arg) {
    static_cast<StdThreadParallelFor*>(ctx)->RunAll(tasks, task, arg);
  }

  void RunAll(int32_t tasks, void (*task)(void*, int32_t), void* arg) {
    const std::lock_guard<std::mutex> one_run_at_a_time(run_mutex_);
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      tasks_ = tasks, task_ = task, arg_ = arg;
      next_.store(0);
      pending_ = static_cast<int32_t>(workers_.size());
      ++generation_;
    }
    wake_.notify_all();
    Work();
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
  }

  // Every worker takes part in every run (so none can mix two runs up).
  void WorkerLoop() {
    uint64_t seen = 0;
    for (;;) {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      lock.unlock();
      Work();
      lock.lock();
      if (--pending_ == 0) done_.notify_one();
    }
  }

  void Work() {
    for (int32_t i = next_.fetch_add(1); i < tasks_; i = next_.fetch_add(1)) task_(arg_, i);
  }

  const int32_t threads_;
  std::vector<std::thread> workers_;
  std::mutex run_mutex_, mutex_;
  std::condition_variable wake_, done_;
  bool stop_ = false;
  uint64_t generation_ = 0;
  int32_t pending_ = 0, tasks_ = 0;
  void (*task_)(void*, int32_t) = nullptr;
  void* arg_ = nullptr;
  std::atomic<int32_t> next_{0};
};

}  // namespace sqhoi::tools
