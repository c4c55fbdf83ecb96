// What a checkpoint must hold for a config: every state_dict name
// (docs/formats.md) and its shape, and the validator that compares a loaded
// safetensors file against it.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "codegen/io/config.hpp"
#include "codegen/io/safetensors.hpp"

namespace sqhoi::codegen {

// ResNet-18 stage layout shared by the checkpoint spec and the graph builder.
struct BasicBlockSpec {
  std::string prefix;  // backbone.layer{s}.{b}
  int32_t in_c, out_c, stride;
  bool downsample;
};
std::vector<BasicBlockSpec> BackboneBlocks(const Config& c);

// name -> shape of every tensor the config implies (all F32).
std::map<std::string, std::vector<int64_t>> ExpectedCheckpoint(const Config& c);

// Throws LoadError listing missing tensors, unexpected tensors, wrong dtypes
// and wrong shapes (each with its name; expected vs found).
void ValidateCheckpoint(const Safetensors& st, const Config& c);

}  // namespace sqhoi::codegen
