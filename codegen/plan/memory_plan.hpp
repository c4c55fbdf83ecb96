// Static memory planning: tensors with byte sizes and [first, last] use steps
// get offsets in one arena so that no two simultaneously-live tensors overlap.
// The plan is data (offsets + lifetimes): it is printed, verified and emitted.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sqhoi::codegen {

inline constexpr int64_t kArenaAlignment = 64;

constexpr int64_t AlignUp(int64_t x, int64_t a) { return (x + a - 1) / a * a; }

// One arena tensor. It is live on steps first..last inclusive (first = the
// step that writes it, last = the last step that reads it).
struct PlanTensor {
  std::string name;
  int64_t bytes = 0;
  int32_t first = 0;
  int32_t last = 0;
  // In-place: index of an input tensor whose buffer this tensor may reuse
  // (e.g. a residual sum written over its input). Legal only when that input
  // dies at the step that writes this one; -1 for none.
  int32_t reuse_of = -1;
};

struct MemoryPlan {
  std::vector<int64_t> offsets;  // one per tensor, multiple of kArenaAlignment
  int64_t arena_bytes = 0;       // end of the highest tensor, aligned
  int64_t lower_bound = 0;       // peak of live (aligned) bytes, in-place groups counted once
  std::string strategy;          // which ordering won
};

// Checks the request: sizes >= 0, first <= last, reuse_of legal. Returns an
// error message naming the tensor, or nullopt.
std::optional<std::string> ValidateTensors(const std::vector<PlanTensor>& tensors);

// Peak over steps of the sum of aligned live bytes (in-place groups once).
int64_t PeakLiveBytes(const std::vector<PlanTensor>& tensors);

// Plans offsets: in-place groups become one buffer, then greedy best-fit
// placement under several orderings (size, lifetime length, size*length,
// first use); the smallest arena wins. Deterministic. Requires a valid request.
MemoryPlan PlanMemory(const std::vector<PlanTensor>& tensors);

// Independent check of a plan: alignment, bounds, and no address overlap
// between tensors whose lifetimes intersect, except an in-place pair
// (transitively) whose lifetimes touch in one step. Error names both tensors.
std::optional<std::string> VerifyPlan(const std::vector<PlanTensor>& tensors,
                                      const MemoryPlan& plan);

}  // namespace sqhoi::codegen
