// Lowering: the float IR (codegen/graph.hpp) plus calibration observations
// -> a quantized Package (plan tables, weights blob, memory plan).
//
// - The frame input is int8 q = pixel - 128 (scale 1/255, zero point -128);
//   the Normalize node is folded into the first conv: w' = w / std_c,
//   b' = b - sum w mean_c / std_c, and padded pixels take the per-input-channel
//   value round(255 mean_c) - 128 (normalized zero).
// - Weights int8 symmetric per output channel, biases int32 at s_in * s_w[c],
//   activations int8 per tensor asymmetric from the chosen observer.
// - 1/sqrt(d_head) is folded into the Q x K scale of each attention.
// - Slices and reshapes are views (no op); MaxPool keeps its input's params.
// - theta_raw -> theta is an 11-channel table (the decode as int8 LUT).
// - A residual block's conv + Add is one ConvOp with `residual` (fuse_residuals).
// - A conv + MaxPool (the stem) is one ConvOp with the pool (fuse_pools).
// - int16_streams: the residual streams of the named temporal modules are
//   int16 (symmetric, zero point 0): every Add or Concat there whose readers
//   are only LayerNorms and Adds (the pre-LN residual stream: the module's
//   input concat and each sublayer's residual add). Their LayerNorms read
//   int16; everything else stays int8.
// - int16_linears: those Linear outputs are int16 (symmetric).
// - target: conv / linear weights in the target's layout (plain, or packed
//   at codegen time with kernels::PackConv2dFilter).
#pragma once

#include <map>
#include <set>
#include <string>

#include "codegen/float_reference/graph.hpp"
#include "codegen/quantize/observers.hpp"
#include "codegen/plan/package.hpp"

namespace sqhoi::codegen {

struct LowerOptions {
  std::string name = "model";
  ObserverKind observer = ObserverKind::kMinMax;
  ModelConfig config;        // frames, window, image size, heads' sizes
  HandModelTable hand_model;
  // conv (no activation) -> Add(+ReLU) as one ConvOp with the residual, when
  // the Add is the conv output's only reader; same bits either way.
  bool fuse_residuals = true;
  // conv -> MaxPool as one ConvOp streaming the conv result through the
  // pool in row stripes, when the pool is its only reader (the stem: the
  // conv's whole output is never in the arena); same bits either way.
  bool fuse_pools = true;
  // A stripe's conv rows take at most this many bytes (at least one pool
  // row's worth): small stripes keep the stem's arena peak small; each is one
  // conv call of a few hundred pixels. A conv result that fits is not streamed.
  int64_t pool_stripe_bytes = 8 * 1024;
  // Temporal modules (first name component: app_encoder, geo_decoder,
  // hand_encoder, inter_decoder) whose residual stream is int16.
  std::set<std::string> int16_streams;
  // Linear nodes (by output tensor) whose output is int16, e.g. hand_mlp.fc3:
  // the hand head mixes radians and metres, and int8 steps of its one scale
  // are centimetres of wrist translation. Only int16-capable readers allowed.
  std::set<std::string> int16_linears;
  // 16x8 backbone: every backbone activation after the int8 frame (conv
  // outputs, residual sums, max pool, the mean = the frame features) is int16
  // (symmetric, its calibrated range widened by int16_backbone_headroom); the
  // weights stay int8. The ring and the clip input hold int16 features; the
  // temporal Linears that read them take int16 inputs, and an Add or Concat
  // that reads them writes int16. Needs fuse_residuals (the backbone's Adds
  // carry a ReLU, which an int16 Add does not fuse).
  bool int16_backbone = false;
  // Calibration clips are few; test frames exceed their ranges, and at 1.0x
  // int16 saturation costs more than the finer step gains (fake_quant_sim.py:
  // 31 dB features at 1.0x, 42 dB at 1.5x).
  float int16_backbone_headroom = 1.5f;
  // Conv scratch is planned for this many parallel tasks (a ParallelFor of
  // more threads runs as many tasks as fit); 1 keeps the arena smallest.
  int32_t threads = 1;
  // The kernels the package is built for (runtime/target.hpp): every conv /
  // linear with an int8 input gets the target's weight layout (packed weights
  // replace the plain ones in the blob); portable keeps every weight plain.
  sqhoi::Target target = sqhoi::Target::kPortable;
};

// The temporal modules int16_streams may name, in graph order.
const std::vector<std::string>& TemporalModules();

// Throws std::runtime_error naming the node or tensor that cannot be lowered.
Package Lower(const Graph& graph, const Observations& observations, const LowerOptions& options);

}  // namespace sqhoi::codegen
