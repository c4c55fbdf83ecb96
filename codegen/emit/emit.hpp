// Emission of a model package (docs/codegen.md): <name>_model.hpp (constexpr
// sizes, IO quantization, plan()), <name>_model.cpp (the plan as constexpr
// tables per runtime/plan.hpp), <name>_weights.bin + <name>_weights.S (the one
// 64-byte-aligned read-only blob via .incbin) and <name>_report.{json,md}.
// Output is a pure function of the Package: byte-identical on every run.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "codegen/plan/package.hpp"

namespace sqhoi::codegen {

// Per-tensor error of the quantized simulation against the float reference.
struct TensorError {
  double sqnr_db = 0.0;
  double cosine = 0.0;
  double max_abs = 0.0;
};

// What the package was made from, emitted as constexpr data in <name>_model.hpp
// (class names, the action -> (verb, noun) table, content hashes; no paths, so
// the same inputs give the same header on every machine).
struct PackageMetadata {
  std::vector<std::string> verbs, nouns;              // class names (config.json)
  std::vector<std::pair<int32_t, int32_t>> actions;   // action -> (verb, noun)
  std::string config_name;
  uint64_t config_hash = 0;       // FNV-1a 64 of config.json's bytes
  uint64_t checkpoint_hash = 0;   // FNV-1a 64 of model.safetensors' bytes
  std::string calibration;        // path-free description of the calibration source
  uint64_t calibration_hash = 0;  // FNV-1a 64 over its files' bytes in name order (0: synthetic)
  std::string codegen_version;    // sqhoi-codegen's version (sqhoi's project version)
};

struct ReportExtras {
  std::string observer;
  std::string int16_streams;  // comma list of modules with an int16 residual stream, or "none"
  std::string int16_linears;  // comma list of linear outputs that are int16, or "none"
  bool split_token_rows = false;
  bool int16_backbone = false;
  int32_t threads = 1;  // parallel conv tasks the scratch is planned for
  std::string calibration;  // description of the calibration source
  int64_t calibration_frames = 0;
  std::map<std::string, TensorError> errors;  // by tensor name (may be empty)
  PackageMetadata metadata;  // class names empty: the header names classes "action 3", ...
};

// The generated files' text, by file name.
std::map<std::string, std::string> RenderPackage(const Package& package, const ReportExtras& extras);

// Renders and writes every file atomically into `out_dir` (created if missing).
void WritePackage(const Package& package, const ReportExtras& extras, const std::filesystem::path& out_dir);

// C++ identifier check for --name (letters, digits, underscore; not leading digit).
bool IsValidPackageName(const std::string& name);

}  // namespace sqhoi::codegen
