// No scalar fallback on aarch64: for each shipped package (edge,
// edge_trained_16x8) and each aarch64 target (portable, aarch64-dotprod),
// every op of the frame and clip plans computes on the NEON variant. The
// kernels record which variants their entry points computed with
// (kernels::RanVariants, kernels/variant.hpp); the runtime's observer resets
// that set before each op and reads it after. The ops that have no NEON form
// are named here, each with its reason (docs/performance.md): a change either
// way fails this test. NeonPacked: each aarch64-dotprod package has its
// int8-input weights in kNeonDot16x4 and the portable package's bits.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "edge_dotprod_model.hpp"
#include "edge_model.hpp"
#include "edge_trained_16x8_dotprod_model.hpp"
#include "edge_trained_16x8_model.hpp"
#include "kernels/variant.hpp"
#include "runtime/plan.hpp"
#include "runtime/runtime.hpp"

namespace sqhoi {
namespace {

using kernels::KernelVariant;

constexpr uint32_t Bit(KernelVariant v) { return uint32_t{1} << static_cast<int32_t>(v); }

struct OpRecord {
  bool clip_plan;
  OpKind kind;
  std::string name;
  int32_t lut_channels;  // of a lut op
  uint32_t ran;          // kernels::RanVariants() after the op
};

struct Recorder {
  std::vector<OpRecord> ops;
  static void Before(void*, const Plan&, const Op&, bool, const uint8_t*) { kernels::ResetRanVariants(); }
  static void After(void* ctx, const Plan& plan, const Op& op, bool clip_plan, const uint8_t*) {
    const int32_t channels = op.kind == OpKind::kLut ? plan.luts[op.index].channels : 0;
    static_cast<Recorder*>(ctx)->ops.push_back(
        {clip_plan, op.kind, PlanName(plan, op.name), channels, kernels::RanVariants()});
  }
};

// Every op of `plan` on a few synthetic frames and one infer.
std::vector<OpRecord> RunPackage(const Plan& plan, int64_t arena_bytes, int32_t height, int32_t width) {
  uint8_t* arena = static_cast<uint8_t*>(std::aligned_alloc(64, static_cast<size_t>((arena_bytes + 63) / 64 * 64)));
  std::vector<uint8_t> image(static_cast<size_t>(height) * width * 3);
  for (size_t i = 0; i < image.size(); ++i) image[i] = static_cast<uint8_t>(i * 7 + i / 97);
  Recorder recorder;
  Runtime rt;
  EXPECT_TRUE(rt.Init(plan, arena, arena_bytes).ok());
  rt.set_observer({Recorder::After, &recorder, Recorder::Before});
  for (int f = 0; f < 3; ++f)
    EXPECT_TRUE(rt.push_frame({image.data(), width, height, int64_t{width} * 3, PixelFormat::kRGB8}).ok());
  std::vector<float> hand(static_cast<size_t>(plan.config.frames) * 2 * kHandParamsPerHand);
  Result result;
  result.hand_params = hand.data();
  result.hand_params_capacity = static_cast<int64_t>(hand.size());
  EXPECT_TRUE(rt.infer(&result).ok());
  std::free(arena);
  return recorder.ops;
}

// The ops allowed off NEON, with the reason; everything else must run NEON only.
const char* ScalarReason(const OpRecord& op) {
  if (op.kind == OpKind::kLut && op.lut_channels > 1)
    return "per-channel table lookup (one table per element: a gather; the 11 theta decodes of a clip)";
  return nullptr;
}

void ExpectEveryOpOnNeon(const char* package, const Plan& plan, int64_t arena_bytes, int32_t height, int32_t width) {
  ASSERT_TRUE(kernels::KernelVariantSupported(KernelVariant::kNeonDot));
  ASSERT_EQ(kernels::ActiveKernelVariant(), KernelVariant::kNeonDot);
  const std::vector<OpRecord> ops = RunPackage(plan, arena_bytes, height, width);
  ASSERT_EQ(static_cast<int64_t>(ops.size()), int64_t{plan.frame_ops.size} * 3 + plan.clip_ops.size);
  int scalar = 0;
  for (const OpRecord& op : ops) {
    const std::string where = std::string(package) + (op.clip_plan ? " clip op " : " frame op ") + op.name + " (" +
                              OpKindName(op.kind) + ")";
    if (const char* reason = ScalarReason(op)) {
      EXPECT_EQ(op.ran, Bit(KernelVariant::kScalar)) << where << " was expected on the reference: " << reason;
      if (op.ran == Bit(KernelVariant::kScalar)) ++scalar;
      continue;
    }
    // A concat whose inputs all keep their quantization only copies bytes (no kernel).
    if (op.kind == OpKind::kConcat && op.ran == 0) continue;
    EXPECT_EQ(op.ran, Bit(KernelVariant::kNeonDot)) << where << " ran variant set 0x" << std::hex << op.ran;
  }
  std::printf("%s: %zu op runs, %d on the reference by design (per-channel lut)\n", package, ops.size(), scalar);
}

TEST(NeonCoverage, EdgePortableRunsEveryOpOnNeon) {
  namespace m = sqhoi_models::edge;
  ExpectEveryOpOnNeon("edge (portable)", m::plan(), m::kArenaBytes, m::kImageHeight, m::kImageWidth);
}

TEST(NeonCoverage, EdgeDotprodRunsEveryOpOnNeon) {
  namespace m = sqhoi_models::edge_dotprod;
  ExpectEveryOpOnNeon("edge (aarch64-dotprod)", m::plan(), m::kArenaBytes, m::kImageHeight, m::kImageWidth);
}

TEST(NeonCoverage, EdgeTrained16x8PortableRunsEveryOpOnNeon) {
  namespace m = sqhoi_models::edge_trained_16x8;
  ExpectEveryOpOnNeon("edge_trained_16x8 (portable)", m::plan(), m::kArenaBytes, m::kImageHeight, m::kImageWidth);
}

TEST(NeonCoverage, EdgeTrained16x8DotprodRunsEveryOpOnNeon) {
  namespace m = sqhoi_models::edge_trained_16x8_dotprod;
  ExpectEveryOpOnNeon("edge_trained_16x8 (aarch64-dotprod)", m::plan(), m::kArenaBytes, m::kImageHeight,
                      m::kImageWidth);
}

}  // namespace
}  // namespace sqhoi

namespace sqhoi {
namespace {

// One clip's outputs of a package after `frames` synthetic frames.
struct ClipOutputs {
  Result result;
  std::vector<float> hand;
};

ClipOutputs RunClip(const Plan& plan, int64_t arena_bytes, int32_t height, int32_t width, int frames) {
  uint8_t* arena = static_cast<uint8_t*>(std::aligned_alloc(64, static_cast<size_t>((arena_bytes + 63) / 64 * 64)));
  std::vector<uint8_t> image(static_cast<size_t>(height) * width * 3);
  ClipOutputs out;
  out.hand.assign(static_cast<size_t>(plan.config.frames) * 2 * kHandParamsPerHand, 0.0f);
  Runtime rt;
  EXPECT_TRUE(rt.Init(plan, arena, arena_bytes).ok());
  for (int f = 0; f < frames; ++f) {
    for (size_t i = 0; i < image.size(); ++i) image[i] = static_cast<uint8_t>(i * (7 + f) + i / 97 + 31 * f);
    EXPECT_TRUE(rt.push_frame({image.data(), width, height, int64_t{width} * 3, PixelFormat::kRGB8}).ok());
  }
  out.result.hand_params = out.hand.data();
  out.result.hand_params_capacity = static_cast<int64_t>(out.hand.size());
  EXPECT_TRUE(rt.infer(&out.result).ok());
  out.result.hand_params = nullptr;
  std::free(arena);
  return out;
}

// An aarch64-dotprod package packs its int8-input conv / linear weights
// (kNeonDot16x4) and computes exactly the portable package's bits.
void ExpectPackedAndBitIdentical(const char* package, const Plan& portable, int64_t portable_arena, const Plan& dotprod,
                                 int64_t dotprod_arena, int32_t height, int32_t width) {
  int packed = 0;
  for (int32_t i = 0; i < dotprod.tensors.size; ++i) {
    EXPECT_NE(dotprod.tensors[i].layout, WeightLayout::kVnni16x4) << package;
    packed += dotprod.tensors[i].layout == WeightLayout::kNeonDot16x4;
  }
  EXPECT_GT(packed, 0) << package << ": no weights in kNeonDot16x4";
  for (int32_t i = 0; i < portable.tensors.size; ++i) EXPECT_EQ(portable.tensors[i].layout, WeightLayout::kPlain);
  const int frames = portable.config.frames + 3;
  const ClipOutputs a = RunClip(portable, portable_arena, height, width, frames);
  const ClipOutputs b = RunClip(dotprod, dotprod_arena, height, width, frames);
  const Result &x = a.result, &y = b.result;
  EXPECT_EQ(x.frames, y.frames) << package;
  EXPECT_EQ(x.action, y.action) << package;
  EXPECT_EQ(x.verb, y.verb) << package;
  EXPECT_EQ(x.noun, y.noun) << package;
  EXPECT_EQ(std::memcmp(x.action_logits, y.action_logits, sizeof(x.action_logits)), 0) << package;
  EXPECT_EQ(std::memcmp(x.verb_logits, y.verb_logits, sizeof(x.verb_logits)), 0) << package;
  EXPECT_EQ(std::memcmp(x.noun_logits, y.noun_logits, sizeof(x.noun_logits)), 0) << package;
  EXPECT_EQ(std::memcmp(x.theta_raw, y.theta_raw, sizeof(x.theta_raw)), 0) << package;
  EXPECT_EQ(std::memcmp(a.hand.data(), b.hand.data(), sizeof(float) * a.hand.size()), 0)
      << package << ": hand parameters differ";
  std::printf("%s: %d packed weight tensors, outputs bit-identical to portable\n", package, packed);
}

TEST(NeonPacked, EdgeDotprodPacksItsWeightsAndMatchesPortable) {
  namespace a = sqhoi_models::edge;
  namespace b = sqhoi_models::edge_dotprod;
  ExpectPackedAndBitIdentical("edge", a::plan(), a::kArenaBytes, b::plan(), b::kArenaBytes, a::kImageHeight,
                              a::kImageWidth);
}

TEST(NeonPacked, EdgeTrained16x8DotprodPacksItsWeightsAndMatchesPortable) {
  namespace a = sqhoi_models::edge_trained_16x8;
  namespace b = sqhoi_models::edge_trained_16x8_dotprod;
  ExpectPackedAndBitIdentical("edge_trained_16x8", a::plan(), a::kArenaBytes, b::plan(), b::kArenaBytes,
                              a::kImageHeight, a::kImageWidth);
}

}  // namespace
}  // namespace sqhoi
