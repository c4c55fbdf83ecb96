// libFuzzer: the clip readers of the desktop tools (a sqhoi-synth clip file
// with its labels, or a golden fixture's case{k}. tensors) on arbitrary bytes,
// for a model of 2 frames at 16x16 (the seed corpus's shapes). A thrown error
// is a rejection.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <vector>

#include "codegen/io/safetensors.hpp"
#include "tools/common/clips.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const std::vector<uint8_t> file(data, data + size);
    const sqhoi::codegen::Safetensors st = sqhoi::codegen::ParseSafetensors(file, "fuzz");
    (void)sqhoi::tools::ClipsFromFile(st, "fuzz", /*frames=*/2, /*height=*/16, /*width=*/16);
  } catch (const std::exception&) {
  }
  return 0;
}
