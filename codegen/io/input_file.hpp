// Bounded input: every file a desktop tool reads goes through these, so a
// directory, a device, an oversized file or a deeply nested JSON value gets
// a LoadError naming the file, never a crash (std::bad_alloc, stack overflow).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace sqhoi::codegen {

// The deepest nesting any sqhoi JSON file needs is 3 ({"actions": [[v, n]]},
// safetensors {name: {"shape": [..]}}); deeper input is rejected.
inline constexpr int kMaxJsonDepth = 8;
inline constexpr int64_t kMaxJsonBytes = int64_t{64} << 20;

// The size of `path` if it is a regular file of at most max_bytes; LoadError
// otherwise ("no such file", "is a directory, not a file", "is N bytes, above
// the limit of M").
uint64_t CheckInputFile(const std::string& path, int64_t max_bytes);
// CheckInputFile, then the file's bytes.
std::string ReadInputFile(const std::string& path, int64_t max_bytes);

// Parses JSON text from `source`, rejecting nesting deeper than max_depth.
nlohmann::json ParseJson(const std::string& text, const std::string& source, int max_depth = kMaxJsonDepth);

// A value for an error message: its compact text, cut to max_chars with "...".
std::string JsonPreview(const nlohmann::json& value, size_t max_chars = 80);

}  // namespace sqhoi::codegen
