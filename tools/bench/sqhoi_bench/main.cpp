// sqhoi-bench: streams N frames through a linked model package, timing every
// push_frame and infer and every op (OpObserver before_op/after_op), and
// reports latency percentiles, a per-layer and per-kind table, achieved
// GMAC/s and the fraction of the variant's measured ISA peak. No OpenCV in
// the core: it cross-builds for aarch64; --plot exists in desktop builds.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "kernels/kernels.hpp"
#include "runtime/runtime.hpp"
#include "runtime/target.hpp"
#include "tools/common/status_text.hpp"
#include "tools/common/std_thread_parallel_for.hpp"
#include "tools/bench/sqhoi_bench/bench_models.hpp"
#include "tools/bench/sqhoi_bench/peak.hpp"
#include "tools/bench/sqhoi_bench/plot.hpp"
#include "tools/bench/sqhoi_bench/profile.hpp"
#include "tools/bench/sqhoi_bench/report.hpp"

namespace {

using sqhoi::kernels::KernelVariant;

struct Options {
  std::string model = "edge", variant, json, plot;
  int frames = 20, warmup = 1, threads = 1;
  bool packed = true;  // false: the model's portable package
  double peak_seconds = 0.5;
  bool quiet = false;
};

// The command-line names of the variants (--variant, JSON "variant").
struct VariantName {
  const char* name;
  KernelVariant variant;
};
constexpr VariantName kVariants[] = {{"scalar", KernelVariant::kScalar},
                                     {"avx2", KernelVariant::kAvx2},
                                     {"avx512vnni", KernelVariant::kAvx512Vnni},
                                     {"neondot", KernelVariant::kNeonDot}};

const char* CliName(KernelVariant v) {
  for (const VariantName& n : kVariants)
    if (n.variant == v) return n.name;
  return "unknown";
}

std::string SupportedVariants() {
  std::string s;
  for (const VariantName& n : kVariants)
    if (sqhoi::kernels::KernelVariantSupported(n.variant)) s += (s.empty() ? "" : ", ") + std::string(n.name);
  return s;
}

void PrintHelp() {
  std::printf(
      "sqhoi-bench: stream N frames through a linked model package and report per-frame push_frame and infer\n"
      "latency (p50/p90/p99/max), a per-layer and per-op-kind time table, achieved GMAC/s and the fraction of the\n"
      "kernel variant's ISA peak (measured by a register-resident MAC loop), arena and weights bytes.\n\n"
      "usage: sqhoi-bench [options]\n"
      "  --model NAME        linked model (%s); default edge. Its packed package (e.g. paper_vnni, built\n"
      "                      for x86-avx512vnni) runs where the CPU has the target's ISA, else the portable one\n"
      "  --frames N          timed frames, push_frame + infer each (default 20)\n"
      "  --warmup N          untimed frames pushed first (default 1; T fills the ring so every infer sees T frames)\n"
      "  --variant NAME      kernel variant: scalar|avx2|avx512vnni|neondot (default: the best this CPU runs; here: %s);\n"
      "                      a packed package runs its layout's microkernel, so another variant picks the portable one\n"
      "  --threads N         worker threads for the conv kernels (caller-provided ParallelFor; default 1)\n"
      "  --no-packed         run the model's portable package (plain weights) even where a packed one runs\n"
      "  --peak-seconds S    time spent measuring the ISA peak (default 0.5)\n"
      "  --json FILE         write the report as JSON (fields: docs/bench.md)\n"
      "  --plot FILE.png     latency histogram and per-layer bars (desktop builds with OpenCV)%s\n"
      "  --quiet             no per-layer table on stdout\n"
      "  --help              this text\n",
      sqhoi::bench::BenchModelNames().c_str(), SupportedVariants().c_str(),
      sqhoi::bench::kPlotAvailable ? "" : " [not in this build]");
}

[[noreturn]] void Fail(const std::string& message) {
  std::fprintf(stderr, "sqhoi-bench: %s (see --help)\n", message.c_str());
  std::exit(2);
}

int ParseInt(const std::string& flag, const char* text, int lo, int hi) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0') Fail(flag + " needs an integer, got '" + text + "'");
  if (v < lo || v > hi) Fail(flag + " must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + text);
  return static_cast<int>(v);
}

Options Parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      PrintHelp();
      std::exit(0);
    }
    if (a == "--quiet") {
      o.quiet = true;
      continue;
    }
    if (a == "--no-packed") {
      o.packed = false;
      continue;
    }
    if (a.rfind("--", 0) != 0) Fail("unexpected argument '" + a + "'");
    if (i + 1 >= argc) Fail(a + " needs a value");
    const char* v = argv[++i];
    if (a == "--model") o.model = v;
    else if (a == "--frames") o.frames = ParseInt(a, v, 1, 1000000);
    else if (a == "--warmup") o.warmup = ParseInt(a, v, 0, 1000000);
    else if (a == "--threads") o.threads = ParseInt(a, v, 1, 64);
    else if (a == "--variant") o.variant = v;
    else if (a == "--json") o.json = v;
    else if (a == "--plot") o.plot = v;
    else if (a == "--peak-seconds") {
      char* end = nullptr;
      o.peak_seconds = std::strtod(v, &end);
      if (end == v || *end != '\0' || !(o.peak_seconds >= 0.01 && o.peak_seconds <= 60))
        Fail("--peak-seconds must be a number in 0.01..60, got '" + std::string(v) + "'");
    } else {
      Fail("unknown option '" + a + "'");
    }
  }
  return o;
}

void Check(const sqhoi::Status& s, const char* what) {
  if (!s.ok()) {
    std::fprintf(stderr, "sqhoi-bench: %s: %s\n", what, sqhoi::tools::StatusText(s).c_str());
    std::exit(1);
  }
}

bool WriteFile(const std::string& path, const std::string& text) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  return std::fclose(f) == 0 && ok;
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = Parse(argc, argv);
  if (!opt.plot.empty() && !sqhoi::bench::kPlotAvailable) Fail("--plot needs a desktop build with OpenCV");
  if (!opt.variant.empty()) {
    const VariantName* chosen = nullptr;
    for (const VariantName& n : kVariants)
      if (opt.variant == n.name) chosen = &n;
    if (chosen == nullptr) Fail("--variant must be scalar, avx2, avx512vnni or neondot, got '" + opt.variant + "'");
    if (!sqhoi::kernels::SetKernelVariant(chosen->variant).ok())
      Fail("--variant " + opt.variant + " is not supported here (supported: " + SupportedVariants() + ")");
  }
  const KernelVariant variant = sqhoi::kernels::ActiveKernelVariant();
  // A packed package's layout fixes its convs' variant: --variant another one measures the portable package.
  const sqhoi::bench::BenchPackage* package = sqhoi::bench::FindBenchPackage(opt.model, !opt.packed);
  if (package != nullptr && !opt.variant.empty() && package->plan().target != sqhoi::Target::kPortable &&
      sqhoi::FindTarget(package->plan().target)->isa != variant)
    package = sqhoi::bench::FindBenchPackage(opt.model, true);
  if (package == nullptr)
    Fail("no linked model package '" + opt.model + "' (linked: " + sqhoi::bench::BenchModelNames() + ")");
  const sqhoi::Plan& plan = package->plan();

  // The arena the caller provides (64-byte aligned), as on the device: the only memory besides the package.
  const size_t arena_bytes = static_cast<size_t>((plan.arena_bytes + 63) / 64 * 64);
  std::unique_ptr<uint8_t, decltype(&std::free)> arena(static_cast<uint8_t*>(std::aligned_alloc(64, arena_bytes)),
                                                        &std::free);
  if (!arena) Fail("cannot allocate the arena");
  sqhoi::Runtime rt;
  Check(rt.Init(plan, arena.get(), static_cast<int64_t>(arena_bytes)), "Init");
  sqhoi::tools::StdThreadParallelFor pool(opt.threads);
  rt.set_parallel_for(pool.get());

  // A few deterministic noise frames, cycled (content does not change the work).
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

  for (int k = 0; k < opt.warmup; ++k) Check(rt.push_frame(image(k)), "push_frame (warm-up)");
  if (opt.warmup > 0) Check(rt.infer(&result), "infer (warm-up)");

  sqhoi::bench::OpProfiler profiler(plan);
  sqhoi::OpObserver observer;
  observer.before_op = sqhoi::bench::BeforeOpHook;
  observer.after_op = sqhoi::bench::AfterOpHook;
  observer.context = &profiler;
  rt.set_observer(observer);

  sqhoi::bench::Report r;
  sqhoi::bench::Samples push_cpu, infer_cpu;
  for (int k = 0; k < opt.frames; ++k) {
    double c0 = sqhoi::bench::CpuMs(), t0 = sqhoi::bench::WallMs();
    Check(rt.push_frame(image(opt.warmup + k)), "push_frame");
    double t1 = sqhoi::bench::WallMs(), c1 = sqhoi::bench::CpuMs();
    r.push_frame_samples.Add(t1 - t0), push_cpu.Add(c1 - c0);
    c0 = sqhoi::bench::CpuMs(), t0 = sqhoi::bench::WallMs();
    Check(rt.infer(&result), "infer");
    t1 = sqhoi::bench::WallMs(), c1 = sqhoi::bench::CpuMs();
    r.infer_samples.Add(t1 - t0), infer_cpu.Add(c1 - c0);
  }
  rt.set_observer({});

  r.model = opt.model;
  r.package = package->package;
  r.target = sqhoi::FindTarget(plan.target)->name;
  r.variant = CliName(variant);
  r.frames = opt.frames, r.warmup = opt.warmup;
  r.threads = opt.threads;  // conv kernels split over this many; other ops run on the calling thread
  for (int32_t i = 0; i < plan.tensors.size; ++i)
    if (plan.tensors[i].layout != sqhoi::WeightLayout::kPlain) r.packed_weights_bytes += plan.tensors[i].bytes;
  r.image_width = w, r.image_height = h;
  r.clip_frames = plan.config.frames;
  r.valid_frames = rt.valid_frames();  // after the last frame; earlier infers may have seen fewer
  r.arena_bytes = plan.arena_bytes, r.weights_bytes = plan.blob_bytes;
  r.push_frame_ms = sqhoi::bench::Summarize(r.push_frame_samples);
  r.infer_ms = sqhoi::bench::Summarize(r.infer_samples);
  r.push_frame_cpu_ms = sqhoi::bench::Summarize(push_cpu);
  r.infer_cpu_ms = sqhoi::bench::Summarize(infer_cpu);
  sqhoi::bench::FillLayers(plan, profiler, r.valid_frames, &r);
  for (const auto& l : r.layers) (l.clip_plan ? r.clip_macs : r.frame_macs) += l.macs;
  r.peak = sqhoi::bench::MeasurePeak(variant, opt.peak_seconds);

  std::string text = sqhoi::bench::ToText(r);
  if (opt.quiet) text = text.substr(0, text.find("\nper op kind"));
  std::fputs(text.c_str(), stdout);
  if (!opt.json.empty() && !WriteFile(opt.json, sqhoi::bench::ToJson(r))) Fail("cannot write --json " + opt.json);
  if (!opt.plot.empty()) {
    const std::string error = sqhoi::bench::WritePlot(opt.plot, r);
    if (!error.empty()) Fail("--plot: " + error);
  }
  return 0;
}
