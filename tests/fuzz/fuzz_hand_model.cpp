// libFuzzer: hand_model.json parsing (joint tree, rest pose, mesh, blend
// weights) on arbitrary text. A thrown error is a rejection.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "codegen/io/model_info.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)sqhoi::codegen::ParseHandModel(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
  } catch (const std::exception&) {
  }
  return 0;
}
