// What a package carries besides the graph: the runtime's ModelConfig (from
// config.json) and the hand model table (models/hand/hand_model.json).
#pragma once

#include <string>

#include "codegen/io/config.hpp"
#include "runtime/plan.hpp"

namespace sqhoi::codegen {

sqhoi::ModelConfig ToModelConfig(const Config& config);

// Parses models/hand/hand_model.json (docs/formats.md); throws LoadError
// naming the file and field on a missing field or a wrong size.
sqhoi::HandModelTable LoadHandModel(const std::string& path);
sqhoi::HandModelTable ParseHandModel(const std::string& json_text, const std::string& source);

}  // namespace sqhoi::codegen
