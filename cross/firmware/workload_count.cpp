// Workload: the generated edge package's steady-state frame (T - 1 warm-up
// frames, then one push_frame + infer) on the scalar reference and then on
// the best variant (Helium), in one run. The package's target plans scratch
// for both, so one image compares them exactly: the checksum is the best
// variant's outputs, the expected value the scalar ones'. Around every op
// and phase it calls sqhoi_armcount_mark(), the marker of the armcount TCG
// plugin (tools/bench/armcount), and at the end prints one label per mark
// (tools/bench/armcount/m55_count.py joins them with the plugin's counters).
// Without the plugin the marks cost a call each and nothing else.
#include <bit>
#include <cstdint>

#include "cross/board/board.h"
#include "cross/firmware/model_workload.hpp"
#include "cross/firmware/pipeline.hpp"
#include "cross/firmware/workload.hpp"
#include "kernels/variant.hpp"
#include "runtime/runtime.hpp"
#include SQHOI_FIRMWARE_MODEL_HEADER

extern "C" __attribute__((noinline, noipa)) void sqhoi_armcount_mark() { __asm__ volatile("" ::: "memory"); }

namespace sqhoi::firmware {
namespace {

namespace model = SQHOI_FIRMWARE_MODEL_NS;
using kernels::KernelVariant;

alignas(64) __attribute__((section(".bss.sqhoi_arena"))) uint8_t g_arena[model::kArenaBytes];
float g_hand_params[model::kFrames * 2 * 61];
alignas(64) __attribute__((section(".rodata.sqhoi_frames"))) constexpr auto kPanorama =
    MakePanorama<model::kImageHeight, model::kImageWidth>();

struct Label {
  const char* what;         // push, op, gap, infer, end
  KernelVariant variant;
  const Op* op;             // for "op"
  bool clip_plan;
};
constexpr int kMaxLabels = 1024;
Label g_labels[kMaxLabels];
int g_count = 0;
Runtime g_runtime;
Result g_result;

struct Marks {
  KernelVariant variant = KernelVariant::kScalar;
  // A label is stored before its mark, except after an op ("gap"), where it
  // is stored after it: an op's segment holds no bookkeeping.
  void Mark(const char* what, const Op* op = nullptr, bool clip = false) {
    const bool after_op = what[0] == 'g';
    if (!after_op && g_count < kMaxLabels) g_labels[g_count++] = {what, variant, op, clip};
    sqhoi_armcount_mark();
    if (after_op && g_count < kMaxLabels) g_labels[g_count++] = {what, variant, op, clip};
  }
};
Marks g_marks;

void BeforeOp(void* context, const Plan&, const Op& op, bool clip_plan, const uint8_t*) {
  static_cast<Marks*>(context)->Mark("op", &op, clip_plan);
}
void AfterOp(void* context, const Plan&, const Op&, bool, const uint8_t*) { static_cast<Marks*>(context)->Mark("gap"); }

ImageView Frame(int k) {
  const int32_t width = model::kImageWidth;
  return {kPanorama.data() + static_cast<int64_t>(k % kModelFrames) * kModelFrameShift * 3, width, model::kImageHeight,
          int64_t{PanoramaWidth(width)} * 3, PixelFormat::kRGB8};
}

uint32_t HashResult(const Result& r, uint32_t hash) {
  const auto bytes = [&hash](const float* v, int64_t n) {
    hash = Fnv1a(reinterpret_cast<const int8_t*>(v), static_cast<size_t>(n) * sizeof(float), hash);
  };
  bytes(r.action_logits, r.actions);
  bytes(r.verb_logits, r.verbs);
  bytes(r.noun_logits, r.nouns);
  bytes(r.theta_raw, kThetaSize);
  bytes(r.hand_params, int64_t{r.frames} * 2 * 61);
  return hash;
}

// T - 1 unmarked warm-up frames, then one marked push_frame + infer.
Status CountFrame(KernelVariant variant, uint32_t* hash) {
  SQHOI_RETURN_IF_ERROR(kernels::SetKernelVariant(variant));
  SQHOI_RETURN_IF_ERROR(g_runtime.reset());
  const Plan& plan = model::plan();
  for (int k = 0; k + 1 < plan.config.frames; ++k) SQHOI_RETURN_IF_ERROR(g_runtime.push_frame(Frame(k)));
  g_marks.variant = variant;
  g_runtime.set_observer({AfterOp, &g_marks, BeforeOp});
  g_result = Result{};
  g_result.hand_params = g_hand_params;
  g_result.hand_params_capacity = model::kFrames * 2 * 61;
  g_marks.Mark("push");
  SQHOI_RETURN_IF_ERROR(g_runtime.push_frame(Frame(plan.config.frames - 1)));
  g_marks.Mark("infer");
  SQHOI_RETURN_IF_ERROR(g_runtime.infer(&g_result));
  g_marks.Mark("end");
  g_runtime.set_observer({});
  *hash = HashResult(g_result, kFnvOffsetBasis);
  return Status::Ok();
}

void WriteInt(int64_t v) {
  char text[24];
  int n = 23;
  text[n] = '\0';
  uint64_t u = v < 0 ? 0u - static_cast<uint64_t>(v) : static_cast<uint64_t>(v);
  do {
    text[--n] = static_cast<char>('0' + u % 10);
    u /= 10;
  } while (u != 0);
  if (v < 0) text[--n] = '-';
  sqhoi_board_write(text + n);
}

// One line per mark: "label <variant> <what>" and, for an op, "<plan> <index> <name> <kind>".
void WriteLabels() {
  const Plan& plan = model::plan();
  sqhoi_board_write("armcount labels ");
  WriteInt(g_count);
  sqhoi_board_write("\n");
  for (int i = 0; i < g_count; ++i) {
    const Label& l = g_labels[i];
    sqhoi_board_write("label\t");
    sqhoi_board_write(kernels::KernelVariantName(l.variant));
    sqhoi_board_write("\t");
    sqhoi_board_write(l.what);
    if (l.op != nullptr) {
      const Table<Op>& ops = l.clip_plan ? plan.clip_ops : plan.frame_ops;
      sqhoi_board_write(l.clip_plan ? "\tclip\t" : "\tframe\t");
      WriteInt(l.op - &ops[0]);
      sqhoi_board_write("\t");
      sqhoi_board_write(PlanName(plan, l.op->name));
      sqhoi_board_write("\t");
      sqhoi_board_write(OpKindName(l.op->kind));
    }
    sqhoi_board_write("\n");
  }
}

#ifdef SQHOI_FIRMWARE_WRONG_GOLDEN
constexpr uint32_t kFlip = 1u;
#else
constexpr uint32_t kFlip = 0u;
#endif

}  // namespace

WorkloadResult RunWorkload() {
  WorkloadResult out;
  out.name = "generated model package " SQHOI_FIRMWARE_MODEL_HEADER ": one frame, scalar then the best variant";
  out.arena_bytes = sizeof g_arena;
  out.status = g_runtime.Init(model::plan(), g_arena, sizeof g_arena);
  const KernelVariant best = kernels::BestKernelVariant();
  uint32_t scalar = 0, simd = 0;
  if (out.status.ok()) out.status = CountFrame(KernelVariant::kScalar, &scalar);
  if (out.status.ok()) out.status = CountFrame(best, &simd);
  kernels::ResetKernelVariant();
  if (out.status.ok() && best == KernelVariant::kScalar)
    out.status = Status::Error(StatusCode::kUnsupported, "no SIMD variant is built into this image");
  if (out.status.ok() && g_count >= kMaxLabels)
    out.status = Status::Error(StatusCode::kBufferTooSmall, "count workload: more marks than labels", kMaxLabels, g_count);
  if (out.status.ok()) WriteLabels();
  out.checksum = simd;
  out.expected = scalar ^ kFlip;
  out.frames = 2;
  return out;
}

}  // namespace sqhoi::firmware
