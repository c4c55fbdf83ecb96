// ValidatePlan: the one gate Runtime::Init puts a plan through. Every offset
// and size is checked without overflow (no op can read or write out of
// bounds), and every op's parameters are checked against the domain its
// kernel takes: requantizers (multiplier 0 or >= 2^30, shift in [-31, 30],
// also each entry of the per-channel tables in the blob), zero points and
// activation ranges inside their dtype, LayerNorm, softmax and mask
// parameters. An error about an op names it: Status::op (its position, frame
// ops then clip ops) and Status::op_name; the message starts with its kind.
#pragma once

#include "kernels/status.hpp"
#include "runtime/plan.hpp"

namespace sqhoi {

// Largest class count a Result can hold (paper: 36 actions).
inline constexpr int32_t kMaxClasses = 256;

Status ValidatePlan(const Plan& plan);

}  // namespace sqhoi
