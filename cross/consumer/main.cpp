// cross/consumer: a firmware project that uses only an installed sqhoi
// (find_package(sqhoi); docs/cross.md). It streams the committed test clip
// (clip/, 16 RGB frames of a sqhoi-synth scene, in read-only memory) through
// the trained edge_trained_16x8 package that sqhoi_add_trained_model generated
// for this target, prints the predicted action by name, theta, the stack
// high-water mark and a checksum of the exact outputs, and exits 0 only if the
// checksum equals the committed golden (golden.txt): the same number on x86,
// aarch64 (qemu-user) and the Cortex-M55 (qemu-system-arm, MPS3 AN547).
// No heap, no exceptions, no printf (newlib's stdio would bring malloc).
#include <bit>
#include <cstdint>

#include "board.h"
#include "clip_info.hpp"
#include "edge_trained_16x8_model.hpp"
#include "runtime/result_text.hpp"
#include "runtime/runtime.hpp"

extern "C" const uint8_t sqhoi_consumer_clip[];  // clip.S: [frames][height][width][3] RGB

namespace {

namespace model = sqhoi_models::edge_trained_16x8;
static_assert(model::kImageHeight == consumer::kClipHeight && model::kImageWidth == consumer::kClipWidth,
              "the committed clip's frame size must be the model's");

// The one arena (the linker script places .bss.sqhoi_arena; on the M55: DTCM).
alignas(64) __attribute__((section(".bss.sqhoi_arena"))) uint8_t g_arena[model::kArenaBytes];
float g_hand_params[model::kFrames * 2 * 61];
sqhoi::Runtime g_runtime;
sqhoi::Result g_result;
char g_text[768];

// FNV-1a 32 over the bytes of each float: outputs that are exact functions of
// the int8/int16 results (dequantized logits, theta_raw, hand parameters), not
// the libm-dependent decoded geometry.
uint32_t HashFloats(const float* v, int64_t n, uint32_t hash) {
  for (int64_t i = 0; i < n; ++i) {
    const uint32_t bits = std::bit_cast<uint32_t>(v[i]);
    for (int b = 0; b < 4; ++b) {
      hash ^= (bits >> (8 * b)) & 0xFFu;
      hash *= 16777619u;
    }
  }
  return hash;
}

void Write(const char* text) { sqhoi_board_write(text); }

int Fail(const sqhoi::Status& s, const char* what) {
  sqhoi::TextBuffer t(g_text, sizeof g_text);
  t.Append("sqhoi consumer: ").Append(what).Append(" failed: ").Append(s.message).Append("\n");
  Write(t.text());
  return 2;
}

}  // namespace

int main() {
  {
    sqhoi::TextBuffer t(g_text, sizeof g_text);
    t.Append("sqhoi consumer: package ").Append(model::kInfo.package).Append(" (").Append(model::kTargetName)
        .Append(", sqhoi-codegen ").Append(model::kCodegenVersion).Append("), checkpoint ")
        .AppendHex(model::kCheckpointHash, 16).Append("\n  arena ").Append(int64_t{model::kArenaBytes})
        .Append(" bytes, weights ").Append(int64_t{model::kWeightsBytes}).Append(" bytes, clip ")
        .Append(int64_t{consumer::kClipFrames}).Append(" frames, true action ")
        .Append(int64_t{consumer::kClipTrueAction}).Append(" '")
        .Append(sqhoi::ActionName(model::kInfo, consumer::kClipTrueAction)).Append("'\n");
    Write(t.text());
  }
  sqhoi::Status s = g_runtime.Init(model::plan(), g_arena, sizeof g_arena);
  if (!s.ok()) return Fail(s, "Runtime::Init");

  constexpr int64_t kFrameBytes = int64_t{consumer::kClipHeight} * consumer::kClipWidth * 3;
  uint32_t hash = 2166136261u;
  for (int f = 0; f < consumer::kClipFrames; ++f) {
    sqhoi::ImageView image;
    image.data = sqhoi_consumer_clip + f * kFrameBytes;
    image.width = consumer::kClipWidth;
    image.height = consumer::kClipHeight;
    image.stride_bytes = int64_t{consumer::kClipWidth} * 3;
    s = g_runtime.push_frame(image);
    if (!s.ok()) return Fail(s, "push_frame");
    // Infer at half the clip (a partly filled ring) and at its end.
    if (f + 1 != consumer::kClipFrames / 2 && f + 1 != consumer::kClipFrames) continue;
    g_result = sqhoi::Result{};
    g_result.hand_params = g_hand_params;
    g_result.hand_params_capacity = sizeof g_hand_params / sizeof g_hand_params[0];
    s = g_runtime.infer(&g_result);
    if (!s.ok()) return Fail(s, "infer");
    hash = HashFloats(g_result.action_logits, g_result.actions, hash);
    hash = HashFloats(g_result.verb_logits, g_result.verbs, hash);
    hash = HashFloats(g_result.noun_logits, g_result.nouns, hash);
    hash = HashFloats(g_result.theta_raw, sqhoi::kThetaSize, hash);
    hash = HashFloats(g_hand_params, int64_t{g_result.frames} * 2 * 61, hash);
    sqhoi::TextBuffer t(g_text, sizeof g_text);
    t.Append("  after ").Append(int64_t{f + 1}).Append(" frames: ");
    sqhoi::FormatPrediction(g_result, model::kInfo, t);
    t.Append("\n");
    Write(t.text());
  }
  sqhoi::TextBuffer t(g_text, sizeof g_text);
  t.Append("  ");
  sqhoi::FormatTheta(g_result, t);
  t.Append("\n  predicted '").Append(sqhoi::ActionName(model::kInfo, g_result.action)).Append("', true '")
      .Append(sqhoi::ActionName(model::kInfo, consumer::kClipTrueAction)).Append("'");
  if (sqhoi_board_stack_size() != 0)
    t.Append("\n  stack high-water ").Append(int64_t{sqhoi_board_stack_high_water()}).Append(" of ")
        .Append(int64_t{sqhoi_board_stack_size()}).Append(" bytes");
  t.Append("\n  checksum ").AppendHex(hash, 8).Append(", expected ").AppendHex(SQHOI_CONSUMER_GOLDEN, 8);
  const bool ok = hash == SQHOI_CONSUMER_GOLDEN;
  t.Append(ok ? "\n  checksum ok\n" : "\n  checksum MISMATCH\n");
  Write(t.text());
  return ok ? 0 : 1;
}
