// libFuzzer: sqhoi-synth's config.json reader (name, frames, image_size, verbs,
// nouns, actions and their index bounds) on arbitrary text. A thrown error is a rejection.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "tools/synth/synth.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)sqhoi::synth::ParseSynthConfig(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
  } catch (const std::exception&) {
  }
  return 0;
}
