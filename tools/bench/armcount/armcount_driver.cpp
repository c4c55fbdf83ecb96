// sqhoi-armcount-driver: the guest program of the ARM instruction counter
// (tools/bench/armcount). Streams frames through a linked model package
// (push_frame + infer, caller arena, as on the device) and calls the marker
// sqhoi_armcount_mark() around every op (OpObserver before_op / after_op)
// and around each push_frame and infer. The qemu plugin snapshots its
// counters at every mark; this program writes what its k-th mark was (one
// label line each, in order) so armcount.py can join the two by index.
// Labels are kept in memory and written at exit: no I/O between marks.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "kernels/kernels.hpp"
#include "runtime/runtime.hpp"
#include "runtime/target.hpp"
#include "tools/bench/sqhoi_bench/bench_models.hpp"
#include "tools/bench/sqhoi_bench/profile.hpp"
#include "tools/common/status_text.hpp"

// The plugin recognises this function's entry by symbol. noipa: the calls
// must stay, even though the function does nothing.
extern "C" __attribute__((noinline, noipa)) void sqhoi_armcount_mark() { __asm__ volatile("" ::: "memory"); }

namespace {

struct Label {
  const char* what;  // push, op, gap, infer, end
  int frame;
  const sqhoi::Op* op;  // for "op"
  bool clip_plan;
  int64_t macs;
};

struct Marks {
  const sqhoi::Runtime* rt = nullptr;
  int frame = 0;
  std::vector<Label> labels;  // reserved up front: no allocation between marks

  // The label is stored before the mark (in the previous segment) except after an op, where it is
  // stored after it (in the glue segment that follows): an op's segment holds no driver bookkeeping.
  void Mark(const char* what, const sqhoi::Op* op = nullptr, bool clip = false, int64_t macs = 0) {
    const bool after_op = std::strcmp(what, "gap") == 0;
    if (!after_op) labels.push_back({what, frame, op, clip, macs});
    sqhoi_armcount_mark();
    if (after_op) labels.push_back({what, frame, op, clip, macs});
  }
};

void BeforeOp(void* context, const sqhoi::Plan& plan, const sqhoi::Op& op, bool clip_plan, const uint8_t*) {
  Marks* m = static_cast<Marks*>(context);
  m->Mark("op", &op, clip_plan, sqhoi::bench::OpMacs(plan, op, clip_plan ? m->rt->valid_frames() : 0));
}

void AfterOp(void* context, const sqhoi::Plan&, const sqhoi::Op&, bool, const uint8_t*) {
  static_cast<Marks*>(context)->Mark("gap");
}

[[noreturn]] void Fail(const std::string& message) {
  std::fprintf(stderr, "sqhoi-armcount-driver: %s\n", message.c_str());
  std::exit(2);
}

void Check(const sqhoi::Status& s, const char* what) {
  if (!s.ok()) Fail(std::string(what) + ": " + sqhoi::tools::StatusText(s));
}

int ParseInt(const char* flag, const char* text, int lo, int hi) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || v < lo || v > hi)
    Fail(std::string(flag) + " must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
  return static_cast<int>(v);
}

// The element type of an op's first input ("s8", "s16", ...): 16x8 ops run other kernels than int8 ones.
const char* InputType(const sqhoi::Plan& plan, const sqhoi::Op& op) {
  return sqhoi::VisitOp(plan, op, "-", [&](const auto& params) -> const char* {
    if constexpr (requires { params.input; }) {
      switch (plan.tensors[params.input].dtype) {
        case sqhoi::DType::kInt8: return "s8";
        case sqhoi::DType::kUInt8: return "u8";
        case sqhoi::DType::kInt16: return "s16";
        case sqhoi::DType::kInt32: return "s32";
        case sqhoi::DType::kFloat32: return "f32";
      }
    }
    return "-";
  });
}

// A conv's geometry "in_h,in_w,cin,cout,kh,kw,stride_h,stride_w,pad_top,pad_left" (tools/bench/arm_peers.sh
// runs the same convs through XNNPACK); "-" for other kinds.
std::string ConvGeometry(const sqhoi::Plan& plan, const sqhoi::Op& op) {
  if (op.kind != sqhoi::OpKind::kConv) return "-";
  const sqhoi::ConvOp& c = plan.convs[op.index];
  const sqhoi::Shape& in = plan.tensors[c.input].shape;
  const sqhoi::Shape& w = plan.tensors[c.weights].shape;
  char text[160];
  std::snprintf(text, sizeof text, "%d,%d,%d,%d,%d,%d,%d,%d,%d,%d", in[0], in[1], in[2], w[0], w[1], w[2], c.stride_h,
                c.stride_w, c.pad_top, c.pad_left);
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  std::string model = "edge", labels_path;
  int frames = 1, warmup = -1;  // -1: T - 1, so the counted infers see a full ring
  bool portable = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help") {
      std::printf(
          "usage: sqhoi-armcount-driver --labels FILE [--model NAME] [--frames N] [--warmup N] [--portable]\n"
          "  runs N counted frames (push_frame + infer) of a linked package (%s) after N warm-up\n"
          "  frames (default T-1) and writes one label per marker call to FILE; run it under qemu with\n"
          "  the armcount plugin (tools/bench/armcount/armcount.py does both).\n",
          sqhoi::bench::BenchModelNames().c_str());
      return 0;
    }
    if (a == "--portable") {
      portable = true;
      continue;
    }
    if (i + 1 >= argc) Fail(a + " needs a value (see --help)");
    const char* v = argv[++i];
    if (a == "--model") model = v;
    else if (a == "--labels") labels_path = v;
    else if (a == "--frames") frames = ParseInt("--frames", v, 1, 1000);
    else if (a == "--warmup") warmup = ParseInt("--warmup", v, 0, 100000);
    else Fail("unknown option '" + a + "' (see --help)");
  }
  if (labels_path.empty()) Fail("--labels FILE is required (see --help)");
  const sqhoi::bench::BenchPackage* package = sqhoi::bench::FindBenchPackage(model, portable);
  if (package == nullptr) Fail("no linked package for model '" + model + "' (linked: " + sqhoi::bench::BenchModelNames() + ")");
  const sqhoi::Plan& plan = package->plan();
  if (warmup < 0) warmup = plan.config.frames - 1;

  const size_t arena_bytes = static_cast<size_t>((plan.arena_bytes + 63) / 64 * 64);
  std::unique_ptr<uint8_t, decltype(&std::free)> arena(static_cast<uint8_t*>(std::aligned_alloc(64, arena_bytes)),
                                                        &std::free);
  if (!arena) Fail("cannot allocate the arena");
  sqhoi::Runtime rt;
  Check(rt.Init(plan, arena.get(), static_cast<int64_t>(arena_bytes)), "Init");

  // Deterministic noise frames, cycled, as sqhoi-bench (content does not change the work).
  const int w = plan.config.image_width, h = plan.config.image_height;
  std::vector<std::vector<uint8_t>> images(4, std::vector<uint8_t>(static_cast<size_t>(w) * h * 3));
  uint32_t state = 12345;
  for (auto& img : images)
    for (auto& b : img) state = state * 1664525u + 1013904223u, b = static_cast<uint8_t>(state >> 24);
  const auto image = [&](int k) {
    return sqhoi::ImageView{images[static_cast<size_t>(k) % images.size()].data(), w, h, int64_t{w} * 3,
                            sqhoi::PixelFormat::kRGB8};
  };
  sqhoi::Result result;
  for (int k = 0; k < warmup; ++k) Check(rt.push_frame(image(k)), "push_frame (warm-up)");

  Marks marks;
  marks.rt = &rt;
  marks.labels.reserve(static_cast<size_t>(frames) * (2 * (plan.frame_ops.size + plan.clip_ops.size) + 4));
  sqhoi::OpObserver observer;
  observer.before_op = BeforeOp;
  observer.after_op = AfterOp;
  observer.context = &marks;
  rt.set_observer(observer);
  for (int k = 0; k < frames; ++k) {
    marks.frame = k;
    marks.Mark("push");
    Check(rt.push_frame(image(warmup + k)), "push_frame");
    marks.Mark("infer");
    Check(rt.infer(&result), "infer");
    marks.Mark("end");
  }
  rt.set_observer({});

  FILE* f = std::fopen(labels_path.c_str(), "w");
  if (f == nullptr) Fail("cannot write " + labels_path);
  std::fprintf(f, "package\t%s\nmodel\t%s\ntarget\t%s\nvariant\t%s\nframes\t%d\nwarmup\t%d\nclip_frames\t%d\nvalid\t%d\n",
               package->package, package->model, sqhoi::FindTarget(plan.target)->name,
               sqhoi::kernels::KernelVariantName(sqhoi::kernels::ActiveKernelVariant()), frames, warmup,
               plan.config.frames, rt.valid_frames());
  for (const Label& l : marks.labels) {
    if (l.op == nullptr) {
      std::fprintf(f, "mark\t%s\t%d\n", l.what, l.frame);
      continue;
    }
    const sqhoi::Table<sqhoi::Op>& ops = l.clip_plan ? plan.clip_ops : plan.frame_ops;
    std::fprintf(f, "mark\top\t%d\t%s\t%d\t%s\t%s\t%lld\t%s\t%s\n", l.frame, l.clip_plan ? "clip" : "frame",
                 static_cast<int>(l.op - &ops[0]), sqhoi::PlanName(plan, l.op->name), sqhoi::OpKindName(l.op->kind),
                 static_cast<long long>(l.macs), InputType(plan, *l.op), ConvGeometry(plan, *l.op).c_str());
  }
  const bool ok = std::fclose(f) == 0;
  if (!ok) Fail("cannot write " + labels_path);
  std::printf("sqhoi-armcount-driver: %s, %d frame(s) after %d warm-up, %zu marks\n", package->package, frames, warmup,
              marks.labels.size());
  return 0;
}
