// A model package in memory: the plan tables of runtime/plan.hpp as vectors,
// the weights blob, the names and what the report needs. Lowering fills it,
// emission prints it, the quantized simulation runs View().
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "codegen/plan/memory_plan.hpp"
#include "codegen/io/output_files.hpp"
#include "runtime/plan.hpp"

namespace sqhoi::codegen {

// Per-tensor facts for the report (index-aligned with Package::tensors).
struct TensorFacts {
  std::string name;
  float observed_min = 0.0f, observed_max = 0.0f;  // float reference over calibration
  float range_lo = 0.0f, range_hi = 0.0f;          // what the observer chose
  bool calibrated = false;                          // false: weights, constants, fixed params
  int64_t macs = 0;                                 // of the op writing it (per call)
  int32_t view_of = -1;                             // arena view: parent tensor index
  float channel_scale_min = 0.0f, channel_scale_max = 0.0f;  // per-channel weights: their scales
};

struct Package {
  std::string name;
  sqhoi::Target target = sqhoi::Target::kPortable;
  sqhoi::ModelConfig config;
  sqhoi::HandModelTable hand_model;

  std::vector<sqhoi::TensorDesc> tensors;
  std::vector<TensorFacts> facts;
  std::vector<sqhoi::ConvOp> convs;
  std::vector<sqhoi::MaxPoolOp> max_pools;
  std::vector<sqhoi::AddOp> adds;
  std::vector<sqhoi::MeanRowsOp> means;
  std::vector<sqhoi::LinearOp> linears;
  std::vector<sqhoi::LayerNormOp> layer_norms;
  std::vector<sqhoi::AttentionOp> attentions;
  std::vector<sqhoi::ConcatOp> concats;
  std::vector<sqhoi::LutOp> luts;
  std::vector<sqhoi::Op> frame_ops, clip_ops;

  int16_t frame_input = sqhoi::kNoTensor, frame_output = kNoTensor, clip_input = kNoTensor;
  int16_t action_logits = kNoTensor, verb_logits = kNoTensor, noun_logits = kNoTensor;
  int16_t theta_raw = kNoTensor, hand_params = kNoTensor;

  BlobBuilder blob;
  NameTable names;

  // Memory plan over the arena tensors that own storage (views excluded).
  std::vector<PlanTensor> lifetimes;
  std::vector<int16_t> lifetime_tensor;  // lifetimes[i] is tensors[lifetime_tensor[i]]
  MemoryPlan memory;
  int64_t arena_bytes = 0, ring_offset = 0, ring_slot_bytes = 0;

  // A sqhoi::Plan pointing into this package's vectors (valid while it lives and is
  // not modified).
  sqhoi::Plan View() const;
};

}  // namespace sqhoi::codegen
