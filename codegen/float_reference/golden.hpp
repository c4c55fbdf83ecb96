// Runs the float executor on the cases of a golden fixture file (written by
// models/sqhoi/export.py) and measures every tap against PyTorch's.
#pragma once

#include <string>
#include <vector>

#include "codegen/float_reference/float_executor.hpp"
#include "codegen/io/safetensors.hpp"

namespace sqhoi::codegen {

struct TapError {
  std::string case_prefix;  // "case0."
  std::string tensor;       // tap name, e.g. "x_app"
  double max_abs_error = 0;  // max |cpp - torch|
  double scale = 0;          // max |torch| (the relative error's denominator)
  double relative() const { return scale > 0 ? max_abs_error / scale : max_abs_error; }
};

// max |cpp - torch| and max |torch| of one tap (sizes must match; throws LoadError).
TapError MeasureTap(const std::string& case_prefix, const std::string& tensor, const std::vector<float>& cpp,
                    const std::vector<float>& torch, const std::string& source);

// "case0.", "case1.", ... of a golden file (those with input.valid).
std::vector<std::string> GoldenCases(const Safetensors& golden);

// Cases are the prefixes "case{k}." holding input.valid and either input.clip
// U8 [T,H,W,3] or input.features F32 [T, widths[3]]. Every fixture tap with a
// same-named executor tensor is compared (element counts must match; throws
// LoadError otherwise). Taps without a C++ counterpart are listed in `skipped`.
std::vector<TapError> CompareGolden(const FloatExecutor& exec, const Safetensors& golden,
                                    std::vector<std::string>* skipped = nullptr);

// Backbone-only fixture: case0.input.clip U8 [F,H,W,3] -> case0.backbone.features.
std::vector<TapError> CompareBackboneGolden(const FloatExecutor& exec, const Safetensors& golden);

}  // namespace sqhoi::codegen
