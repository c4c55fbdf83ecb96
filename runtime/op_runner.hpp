// Maps each plan op to its kernel. Compute kernels go through their entry
// points (kernels/kernels.hpp), which pick the SIMD variant (same bits as ref).
#pragma once

#include "kernels/kernels.hpp"
#include "kernels/status.hpp"
#include "runtime/plan.hpp"

namespace sqhoi {

// Byte address of tensor `index` (arena or blob). The plan must be valid.
inline const uint8_t* TensorBytes(const Plan& plan, const uint8_t* arena, int16_t index) {
  const TensorDesc& t = plan.tensors[index];
  return (t.region == Region::kArena ? arena : plan.blob) + t.offset;
}
inline uint8_t* ArenaBytes(const Plan& plan, uint8_t* arena, int16_t index) {
  return arena + plan.tensors[index].offset;
}

// The tensor an op writes (its main output), for observers and parity.
int16_t OpOutput(const Plan& plan, const Op& op);

// Optional kernel resources of RunOp: a parallel-for (may be null) that
// splits conv output pixels into tasks. Same bits either way.
struct OpResources {
  const kernels::ParallelFor* parallel = nullptr;
};

// Runs one op of a validated plan; `valid` is the clip's present frame count
// (used by attention masks only). The kernels get op.scratch (in the arena)
// as their KernelContext scratch. A conv / linear whose weights are in a
// packed layout (TensorDesc::layout) reads them in place with that layout's
// microkernel; every other op runs on the active kernel variant.
Status RunOp(const Plan& plan, const Op& op, uint8_t* arena, int32_t valid, const OpResources& resources = {});

// Bytes of scratch the kernels of `op` need on `variant` (0: none): the
// kernels' *ScratchBytes twins for the op's shapes and types, covering the
// packed and unpacked paths. Pure arithmetic on any host; codegen plans
// op.scratch as a uint8 arena tensor of at least this many bytes. A conv
// splits its output pixels over the caller's ParallelFor into as many tasks
// as scratch slices fit: `tasks` sizes its scratch for that many (one slice
// each), every other op for one.
int64_t OpScratchBytes(const Plan& plan, const Op& op, kernels::KernelVariant variant, int32_t tasks = 1);

// A conv's own result, NHWC [1, H, W, C_out]: its output's shape, or with a
// fused max pool the shape before pooling (which never exists whole). For a
// plan ValidatePlan accepted.
Shape ConvResultShape(const Plan& plan, const ConvOp& conv);

// The number of leading keys visible under `mask` with `valid` frames (every
// mask kind is "keys < VisibleKeys", plus the window rule for kBlock).
constexpr int32_t VisibleKeys(const MaskSpec& mask, int32_t valid, int32_t keys) {
  int64_t n = keys;
  switch (mask.kind) {
    case MaskKind::kNone: break;
    case MaskKind::kKeyPadding: n = int64_t{mask.offset} + valid; break;
    case MaskKind::kBlock: n = valid; break;
    case MaskKind::kSegmentPadding: n = int64_t{mask.offset} + (int64_t{valid} + mask.window - 1) / mask.window; break;
  }
  return static_cast<int32_t>(n < keys ? n : keys);
}

// Whether key j is visible to query i (the rule of docs/plan.md; tests use it).
constexpr bool KeyVisible(const MaskSpec& mask, int32_t valid, int32_t keys, int32_t query, int32_t key) {
  if (key >= VisibleKeys(mask, valid, keys)) return false;
  return mask.kind != MaskKind::kBlock || key / mask.window == query;
}

}  // namespace sqhoi
