// libFuzzer: the safetensors reader (header length, JSON header, dtypes,
// shapes, data offsets) on arbitrary bytes. A thrown error is a rejection.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <vector>

#include "codegen/io/safetensors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const std::vector<uint8_t> file(data, data + size);
    (void)sqhoi::codegen::ParseSafetensors(file, "fuzz");
  } catch (const std::exception&) {
  }
  return 0;
}
