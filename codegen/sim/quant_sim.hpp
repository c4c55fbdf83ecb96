// Quantized simulation: runs a package's plan with sqhoi::Runtime (the very
// dispatch and kernels the device runs) beside the float reference on the
// same clips, and measures every op output against the float tap of the same
// name: SQNR (dB), cosine, max abs error. One int8 truth.
#pragma once

#include <map>
#include <string>

#include "codegen/quantize/calibration.hpp"
#include "codegen/emit/emit.hpp"
#include "codegen/plan/package.hpp"

namespace sqhoi::codegen {

// Up to max_clips clips from `source`; throws std::runtime_error when the
// runtime rejects the plan or an op fails (message from its Status).
std::map<std::string, TensorError> SimulateQuantized(const Package& package, const FloatExecutor& executor,
                                                     ClipSource& source, int32_t max_clips);

}  // namespace sqhoi::codegen
