#include "tools/bench/sqhoi_bench/profile.hpp"

#include <algorithm>
#include <chrono>
#include <concepts>
#include <ctime>

#include "runtime/op_runner.hpp"

namespace sqhoi::bench {

namespace {

struct MacArgs {
  const Plan& plan;
  int32_t valid;  // present frames (attention masks)
  const Shape& shape(int16_t t) const { return plan.tensors[t].shape; }
};

int64_t Macs(const ConvOp& c, const MacArgs& a) {
  const Shape& w = a.shape(c.weights);  // [C_out, K_h, K_w, C_in]
  return ConvResultShape(a.plan, c).elements() * w[1] * w[2] * w[3];  // a fused pool adds none
}
int64_t Macs(const LinearOp& l, const MacArgs& a) {
  return a.shape(l.output).elements() * a.shape(l.weights)[1];  // rows*out * in
}
int64_t Macs(const AttentionOp& at, const MacArgs& a) {
  const Shape &q = a.shape(at.q), &k = a.shape(at.k);
  return 2 * int64_t{q[0]} * VisibleKeys(at.mask, a.valid, k[0]) * q[1];
}
// No multiply-accumulate work (elementwise, pooling, data movement).
int64_t Macs(const MaxPoolOp&, const MacArgs&) { return 0; }
int64_t Macs(const AddOp&, const MacArgs&) { return 0; }
int64_t Macs(const MeanRowsOp&, const MacArgs&) { return 0; }
int64_t Macs(const LayerNormOp&, const MacArgs&) { return 0; }
int64_t Macs(const ConcatOp&, const MacArgs&) { return 0; }
int64_t Macs(const LutOp&, const MacArgs&) { return 0; }

}  // namespace

int64_t OpMacs(const Plan& plan, const Op& op, int32_t valid) {
  const MacArgs args{plan, valid};
  return VisitOp(plan, op, int64_t{0}, [&](const auto& params) -> int64_t {
    static_assert(requires { { Macs(params, args) } -> std::same_as<int64_t>; },
                  "every op kind of runtime/op_schema.hpp needs int64_t Macs(const Params&, const MacArgs&)");
    return Macs(params, args);
  });
}

void Samples::Add(double v) {
  ++count_;
  sum_ += v;
  max_ = count_ == 1 || v > max_ ? v : max_;
  if (kept_.size() < capacity_) {
    kept_.push_back(v);
    return;
  }
  state_ = state_ * 6364136223846793005ull + 1442695040888963407ull;  // 64-bit LCG
  const uint64_t slot = (state_ >> 11) % static_cast<uint64_t>(count_);  // keep v with probability capacity / count
  if (slot < capacity_) kept_[static_cast<size_t>(slot)] = v;
}

Stats Summarize(const Samples& samples) {
  Stats s;
  if (samples.count() == 0) return s;
  std::vector<double> sorted = samples.kept();
  std::sort(sorted.begin(), sorted.end());
  const auto rank = [&](double p) {
    const size_t n = sorted.size();
    size_t i = static_cast<size_t>(p * static_cast<double>(n) + 0.999999);  // nearest rank, 1-based
    i = std::clamp<size_t>(i, 1, n);
    return sorted[i - 1];
  };
  s.p50 = rank(0.50), s.p90 = rank(0.90), s.p99 = rank(0.99), s.max = samples.max();
  s.mean = samples.sum() / static_cast<double>(samples.count());
  return s;
}

double WallMs() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double CpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

// Per-op reservoirs of 1024: the per-layer table quotes p50s.
OpProfiler::OpProfiler(const Plan& plan)
    : frame_wall_(static_cast<size_t>(plan.frame_ops.size), Samples(1024)),
      frame_cpu_(static_cast<size_t>(plan.frame_ops.size), Samples(1024)),
      clip_wall_(static_cast<size_t>(plan.clip_ops.size), Samples(1024)),
      clip_cpu_(static_cast<size_t>(plan.clip_ops.size), Samples(1024)) {}

void OpProfiler::Before(const Op&) {
  start_cpu_ = CpuMs();
  start_wall_ = WallMs();
}

void OpProfiler::After(const Plan& plan, const Op& op, bool clip_plan) {
  const double wall = WallMs(), cpu = CpuMs();
  const Table<Op>& ops = clip_plan ? plan.clip_ops : plan.frame_ops;
  const size_t i = static_cast<size_t>(&op - ops.data);
  (clip_plan ? clip_wall_ : frame_wall_)[i].Add(wall - start_wall_);
  (clip_plan ? clip_cpu_ : frame_cpu_)[i].Add(cpu - start_cpu_);
}

void OpProfiler::Clear() {
  for (auto* table : {&frame_wall_, &frame_cpu_, &clip_wall_, &clip_cpu_})
    for (auto& v : *table) v = Samples(1024);
}

void BeforeOpHook(void* context, const Plan&, const Op& op, bool, const uint8_t*) {
  static_cast<OpProfiler*>(context)->Before(op);
}
void AfterOpHook(void* context, const Plan& plan, const Op& op, bool clip_plan, const uint8_t*) {
  static_cast<OpProfiler*>(context)->After(plan, op, clip_plan);
}

}  // namespace sqhoi::bench
