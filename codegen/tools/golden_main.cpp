// sqhoi-golden: runs the C++ float reference on a golden fixture and prints
// every tap's error against PyTorch; exit 1 above the tolerance, 2 on bad input.
//   sqhoi-golden --config C.json --checkpoint M.safetensors --golden G.safetensors
//                [--backbone B.safetensors] [--tolerance 1e-4] [--stream-frames N] [--print-graph]
// --stream-frames N also streams N seeded frames through FloatStream, infers
// once and prints the time per frame (a measurement, not a check).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <exception>
#include <random>

#include "codegen/float_reference/golden.hpp"
#include "codegen/float_reference/graph_builder.hpp"
#include "sqhoi_generated/hand_model_data.hpp"

int main(int argc, char** argv) {
  using namespace sqhoi::codegen;
  CLI::App app("sqhoi-golden: C++ float reference vs PyTorch golden fixtures");
  std::string config_path, checkpoint_path, golden_path, backbone_path;
  double tolerance = 1e-4;
  int stream_frames = 0;
  bool print_graph = false;
  app.add_option("--config", config_path, "config.json")->required();
  app.add_option("--checkpoint", checkpoint_path, "model.safetensors")->required();
  app.add_option("--golden", golden_path, "golden.safetensors (case{k}. taps)");
  app.add_option("--backbone", backbone_path, "backbone.safetensors (frames -> backbone.features)");
  app.add_option("--tolerance", tolerance, "max relative error per tap (max|err| / max|torch|), 0..1");
  app.add_option("--stream-frames", stream_frames, "stream N seeded frames and infer (timing)")
      ->check(CLI::Range(0, 1000000));
  app.add_flag("--print-graph", print_graph, "print the float graph (one line per node)");
  CLI11_PARSE(app, argc, argv);
  if (!(tolerance >= 0 && tolerance <= 1)) {  // NaN too: it would pass every tap
    std::fprintf(stderr, "sqhoi-golden: --tolerance %g: expected a number in 0..1\n", tolerance);
    return 2;
  }
  if (golden_path.empty() && backbone_path.empty() && stream_frames == 0 && !print_graph) {
    std::fprintf(stderr, "sqhoi-golden: nothing to do: give --golden, --backbone, --stream-frames or --print-graph\n");
    return 2;
  }
  try {
    const auto start = std::chrono::steady_clock::now();
    const Graph graph = BuildGraph(LoadConfig(config_path), LoadSafetensors(checkpoint_path));
    const FloatExecutor exec(graph, &sqhoi::geometry::kHandModel);
    if (print_graph) std::fputs(DescribeGraph(graph).c_str(), stdout);
    std::vector<TapError> errors;
    std::vector<std::string> skipped;
    if (!golden_path.empty()) errors = CompareGolden(exec, LoadSafetensors(golden_path), &skipped);
    if (!backbone_path.empty())
      for (const TapError& e : CompareBackboneGolden(exec, LoadSafetensors(backbone_path))) errors.push_back(e);
    double worst = 0;
    int failed = 0;
    for (const TapError& e : errors) {
      const bool ok = e.relative() <= tolerance;
      failed += ok ? 0 : 1;
      worst = std::max(worst, e.relative());
      std::printf("%-4s %-8s%-28s rel %.3g  (max abs %.3g, scale %.3g)\n", ok ? "ok" : "FAIL", e.case_prefix.c_str(),
                  e.tensor.c_str(), e.relative(), e.max_abs_error, e.scale);
    }
    if (stream_frames > 0) {
      std::mt19937 rng(1);
      std::vector<uint8_t> frame(static_cast<size_t>(graph.tensor("frame").elements()));
      FloatStream stream(exec);
      const auto t0 = std::chrono::steady_clock::now();
      for (int f = 0; f < stream_frames; ++f) {
        for (auto& b : frame) b = static_cast<uint8_t>(rng());
        stream.PushFrame(frame.data(), frame.size());
      }
      const auto t1 = std::chrono::steady_clock::now();
      const TensorMap out = stream.Infer();
      const auto t2 = std::chrono::steady_clock::now();
      std::printf("stream: %d frames, %.1f ms per frame (backbone), infer %.1f ms, action_logits[0] %.6g\n",
                  stream_frames, std::chrono::duration<double, std::milli>(t1 - t0).count() / stream_frames,
                  std::chrono::duration<double, std::milli>(t2 - t1).count(), out.at("action_logits")[0]);
    }
    for (const std::string& s : skipped) std::printf("skip %s (no C++ tap)\n", s.c_str());
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%zu taps, %d above %.3g, worst %.3g, %.1f s\n", errors.size(), failed, tolerance, worst, seconds);
    return failed == 0 && (!errors.empty() || stream_frames > 0 || print_graph) ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sqhoi-golden: %s\n", e.what());
    return 2;
  }
}
