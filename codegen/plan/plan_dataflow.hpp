// An independent check of an emitted plan's memory: replays the op sequence
// (frame plan, then clip plan) on a shadow arena that records which write
// produced each byte, and proves that every tensor an op reads still holds
// exactly the bytes its producer wrote (no live tensor was overwritten), that
// the ring is never written by an op, and that the outputs survive to the end.
// This is the "no two simultaneously-live tensors overlap" test on the plan
// itself, views and in-place ops included.
#pragma once

#include <optional>
#include <string>

#include "runtime/plan.hpp"

namespace sqhoi::codegen {

std::optional<std::string> CheckPlanDataflow(const sqhoi::Plan& plan);

}  // namespace sqhoi::codegen
