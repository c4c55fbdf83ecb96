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
#define SQHOI_PACKAGE_TABLE(Kind, Struct, table, name) std::vector<sqhoi::Struct> table;
  SQHOI_OP_KINDS(SQHOI_PACKAGE_TABLE)  // one vector per op kind, named as the Plan table
#undef SQHOI_PACKAGE_TABLE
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

  // The vector of op kind T (rows<sqhoi::ConvOp>() is convs).
#define SQHOI_PACKAGE_ROWS(Kind, Struct, table, name)                                          \
  std::vector<sqhoi::Struct>& rows(sqhoi::KindTag<sqhoi::Struct>) { return table; }             \
  const std::vector<sqhoi::Struct>& rows(sqhoi::KindTag<sqhoi::Struct>) const { return table; }
  SQHOI_OP_KINDS(SQHOI_PACKAGE_ROWS)
#undef SQHOI_PACKAGE_ROWS
  template <typename T>
  std::vector<T>& rows() {
    return rows(sqhoi::KindTag<T>{});
  }
  template <typename T>
  const std::vector<T>& rows() const {
    return rows(sqhoi::KindTag<T>{});
  }
  // Appends one op of kind T to the frame or clip plan: its params to T's
  // table, then Op{kind, index, name}.
  template <typename T>
  void AppendOp(const T& params, int32_t name, bool frame_plan) {
    rows<T>().push_back(params);
    sqhoi::Op op;
    op.kind = sqhoi::OpTraits<T>::kind;
    op.index = static_cast<int32_t>(rows<T>().size() - 1);
    op.name = name;
    (frame_plan ? frame_ops : clip_ops).push_back(op);
  }

  // A sqhoi::Plan pointing into this package's vectors (valid while it lives and is
  // not modified).
  sqhoi::Plan View() const;

};

}  // namespace sqhoi::codegen
