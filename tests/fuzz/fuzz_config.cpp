// libFuzzer: config.json parsing and its bounds (frames, image size, widths,
// blocks, heads, layers, classes) on arbitrary text. A thrown error is a rejection.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "codegen/io/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)sqhoi::codegen::ParseConfig(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
  } catch (const std::exception&) {
  }
  return 0;
}
