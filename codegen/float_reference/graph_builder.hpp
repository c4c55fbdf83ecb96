// Builds the float graph (graph.hpp) of the network from a config and a
// checkpoint: BatchNorm folded into the convs (weights OHWI), sine PE tables
// as constants, input normalization kept as its own node. Tensor names:
// docs/formats.md "Graph tensor names".
#pragma once

#include "codegen/io/config.hpp"
#include "codegen/float_reference/graph.hpp"
#include "codegen/io/safetensors.hpp"

namespace sqhoi::codegen {

struct GraphOptions {
  // Each encoder's learned token row is its own residual stream: LayerNorms and
  // residual adds run on the token row and on the other rows separately (the
  // same float math), so the two get separate quantization. The appearance
  // encoder's token (|x| <= 1) shares its stream with backbone features up to
  // 1e4; in one tensor no scale serves both. Extra tensors per layer:
  // <p>.normK.token / .rows (concatenated back into <p>.normK), the sublayer
  // output's .token / .rows views, <p>.residual1.token / .rows, <p>.out.token /
  // .rows; the final norm writes <module>.out.token and x_app / x_geo.
  bool split_token_rows = false;
};

// Validates the checkpoint against the config first (throws LoadError).
Graph BuildGraph(const Config& config, const Safetensors& checkpoint, const GraphOptions& options = {});

// The options a package's graph was built with, from its tensor names
// (split token rows: "app_encoder.out.token" exists).
GraphOptions GraphOptionsOfTensors(const std::vector<std::string>& tensor_names);

}  // namespace sqhoi::codegen
