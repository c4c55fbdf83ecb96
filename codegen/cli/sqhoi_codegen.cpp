// sqhoi-codegen: checkpoint + config + calibration clips -> one model package
// (<name>_model.{hpp,cpp}, <name>_weights.{bin,S}, <name>_report.{json,md}).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "codegen/quantize/calibration.hpp"
#include "codegen/io/config.hpp"
#include "codegen/emit/emit.hpp"
#include "codegen/float_reference/graph_builder.hpp"
#include "codegen/lower/lower.hpp"
#include "codegen/io/model_info.hpp"
#include "codegen/plan/plan_dataflow.hpp"
#include "codegen/sim/quant_sim.hpp"
#include "runtime/plan_check.hpp"
#include "runtime/target.hpp"
#include "codegen/io/safetensors.hpp"

namespace {

// "none" or a comma list; Lower rejects unknown names.
std::set<std::string> CommaList(const std::string& list) {
  if (list == "none" || list.empty()) return {};
  std::set<std::string> items;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    items.insert(list.substr(start, comma - start));
    start = comma + 1;
  }
  return items;
}

// "all" or CommaList of TemporalModules().
std::set<std::string> ParseInt16Streams(const std::string& list) {
  if (list == "all") return {sqhoi::codegen::TemporalModules().begin(), sqhoi::codegen::TemporalModules().end()};
  return CommaList(list);
}

// --target names, in runtime/target.hpp's order.
std::vector<std::string> TargetNames() {
  std::vector<std::string> names;
  for (const sqhoi::TargetInfo& t : sqhoi::kTargets) names.emplace_back(t.name);
  return names;
}

sqhoi::Target ParseTarget(const std::string& name) {
  for (const sqhoi::TargetInfo& t : sqhoi::kTargets)
    if (name == t.name) return t.target;
  throw std::runtime_error("unknown --target '" + name + "'");
}

// The default --hand-model: beside an installed sqhoi-codegen (<prefix>/bin ->
// <prefix>/share/sqhoi/hand/hand_model.json), else the source tree it was built from.
std::string DefaultHandModel() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed = exe.parent_path().parent_path() / "share/sqhoi/hand/hand_model.json";
    if (std::filesystem::is_regular_file(installed, ec)) return installed.string();
  }
  return std::string(SQHOI_SOURCE_DIR) + "/models/hand/hand_model.json";
}

// FNV-1a 64 of a file's bytes, continuing from `hash`.
uint64_t HashFile(const std::string& path, uint64_t hash = 0xcbf29ce484222325ull) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "' to hash it");
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      hash ^= static_cast<uint8_t>(buf[i]);
      hash *= 0x100000001b3ull;
    }
  }
  if (in.bad()) throw std::runtime_error("read error hashing '" + path + "'");
  return hash;
}

// The calibration source without paths (the header must not depend on where
// the build tree is) and the hash of its files: a directory's regular files in
// name order, or the one video; synthetic:N sources have no files (hash 0).
void DescribeCalibration(const std::string& spec, int64_t clips, int64_t frames, std::string* text, uint64_t* hash) {
  namespace fs = std::filesystem;
  const std::string counts = " (" + std::to_string(clips) + " clips, " + std::to_string(frames) + " frames)";
  std::error_code ec;
  *hash = 0;
  if (fs::is_directory(spec, ec)) {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(spec, ec))
      if (e.is_regular_file()) files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    uint64_t h = 0xcbf29ce484222325ull;
    for (const std::string& f : files) h = HashFile(f, h);
    *hash = h;
    *text = std::to_string(files.size()) + " files of directory '" + fs::path(spec).filename().string() + "'" + counts;
  } else if (fs::is_regular_file(spec, ec)) {
    *hash = HashFile(spec);
    *text = "file '" + fs::path(spec).filename().string() + "'" + counts;
  } else {
    *text = spec + counts;
  }
}

void CheckPlan(const sqhoi::codegen::Package& package) {
  const sqhoi::Status valid = sqhoi::ValidatePlan(package.View());
  if (!valid.ok())
    throw std::runtime_error(std::string("emitted plan rejected by ValidatePlan: ") + valid.message + " (expected " +
                             std::to_string(valid.expected) + ", found " + std::to_string(valid.found) + ")");
  if (const auto err = sqhoi::codegen::CheckPlanDataflow(package.View()))
    throw std::runtime_error("memory plan unsound: " + *err);
}

int Run(int argc, char** argv) {
  CLI::App app{"sqhoi-codegen: turn a checkpoint into a static int8 model package"};
  std::string checkpoint, config_path, calibration = "synthetic:8", name, out, observer = "minmax";
  std::string int16_streams = "none", int16_linears = "none", target = "portable";
  std::string hand_model = DefaultHandModel();
  bool quiet = false, split_token_rows = false, int16_backbone = false;
  int32_t sim_clips = 2, threads = 1;
  app.add_option("--checkpoint", checkpoint, "model.safetensors (F32, PyTorch state_dict names)")->required();
  app.add_option("--config", config_path, "config.json of the model")->required();
  app.add_option("--calibration", calibration,
                 "calibration clips: a directory (videos, *.safetensors with input.clip), a video file, "
                 "or synthetic:N[:SEED]")
      ->capture_default_str();
  app.add_option("--name", name, "package name (C++ identifier); default: the config's name");
  app.add_option("--out", out, "output directory")->required();
  app.add_option("--observer", observer, "activation range observer: minmax, percentile or mse")
      ->capture_default_str()
      ->check(CLI::IsMember({"minmax", "percentile", "mse"}));
  app.add_option("--int16-streams", int16_streams,
                 "temporal modules whose residual stream is int16: comma list of app_encoder, geo_decoder, "
                 "hand_encoder, inter_decoder, or all, or none")
      ->capture_default_str();
  app.add_option("--int16-linears", int16_linears,
                 "linear nodes (output tensor names, comma list, e.g. hand_mlp.fc3) with an int16 output, or none")
      ->capture_default_str();
  app.add_flag("--int16-backbone", int16_backbone,
               "16x8 backbone: int16 activations (int8 weights) from the first conv's output to the mean, so "
               "the frame features, the ring and the clip input are int16 too; the input frame stays int8 "
               "(docs/codegen.md)");
  app.add_flag("--split-token-rows", split_token_rows,
               "each encoder's learned token row is its own residual stream with its own quantization");
  app.add_option("--target", target,
                 "kernels the package is built for: portable (plain OHWI weights, every CPU), x86-avx512vnni "
                 "(int8-input conv/linear weights in the VNNI packed layout), x86-avx2, aarch64-dotprod (plain "
                 "weights, the ISA required), cortex-m55 (plain weights, Helium/MVE kernels: scratch for Helium "
                 "and the scalar reference only); Runtime::Init refuses a CPU without the target's ISA")
      ->capture_default_str()
      ->check(CLI::IsMember(TargetNames()));
  app.add_option("--hand-model", hand_model, "hand_model.json")->capture_default_str();
  app.add_option("--threads", threads,
                 "conv scratch planned for this many parallel tasks (Runtime::set_parallel_for); more threads "
                 "than this run as this many tasks; each extra task adds one conv scratch slice to the arena")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--sim-clips", sim_clips,
                 "calibration clips replayed through the int8 runtime for the per-tensor error report (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app.add_flag("--quiet", quiet, "no progress output");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  using namespace sqhoi::codegen;
  const Config config = LoadConfig(config_path);
  if (name.empty()) name = config.name;
  if (!IsValidPackageName(name)) {
    std::fprintf(stderr, "sqhoi-codegen: --name '%s' is not a C++ identifier\n", name.c_str());
    return 2;
  }
  const Safetensors weights = LoadSafetensors(checkpoint);
  GraphOptions graph_options;
  graph_options.split_token_rows = split_token_rows;
  const Graph graph = BuildGraph(config, weights, graph_options);
  const FloatExecutor executor(graph);
  auto source = OpenClipSource(calibration, config.frames, config.image_size);
  if (!quiet) std::fprintf(stderr, "sqhoi-codegen: calibrating '%s' on %s\n", name.c_str(), source->Describe().c_str());
  // Progress: clips done, elapsed, and an ETA where the clip count is known up
  // front (synthetic:N; a directory of one clip per file, as sqhoi-synth writes).
  int64_t expected_clips = 0;
  if (calibration.rfind("synthetic:", 0) == 0) {
    expected_clips = std::atoll(calibration.c_str() + 10);
  } else if (std::error_code ec; std::filesystem::is_directory(calibration, ec)) {
    for (const auto& e : std::filesystem::directory_iterator(calibration, ec))
      if (e.is_regular_file() && e.path().extension() == ".safetensors") ++expected_clips;
  }
  const auto calibration_start = std::chrono::steady_clock::now();
  CalibrationStats stats;
  const Observations obs = Calibrate(executor, *source, &stats, [&](int64_t clips) {
    if (quiet) return;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - calibration_start).count();
    if (expected_clips >= clips)
      std::fprintf(stderr, "  calibration clip %lld/%lld done, %.1f s, ETA %.0f s\n", static_cast<long long>(clips),
                   static_cast<long long>(expected_clips), s,
                   s / static_cast<double>(clips) * static_cast<double>(expected_clips - clips));
    else
      std::fprintf(stderr, "  calibration clip %lld done, %.1f s\n", static_cast<long long>(clips), s);
  });

  LowerOptions options;
  options.name = name;
  options.observer = ParseObserver(observer);
  options.config = ToModelConfig(config);
  options.hand_model = LoadHandModel(hand_model);
  options.int16_streams = ParseInt16Streams(int16_streams);
  options.int16_linears = CommaList(int16_linears);
  options.int16_backbone = int16_backbone;
  options.target = ParseTarget(target);
  options.threads = threads;
  const Package package = Lower(graph, obs, options);
  CheckPlan(package);

  ReportExtras extras;
  if (sim_clips > 0) {
    // The portable lowering (same bits as every target's) runs on any host CPU.
    if (!quiet) std::fprintf(stderr, "sqhoi-codegen: int8 simulation on %d clip(s)\n", sim_clips);
    LowerOptions portable_options = options;
    portable_options.target = sqhoi::Target::kPortable;
    const Package portable =
        options.target == sqhoi::Target::kPortable ? Package{} : Lower(graph, obs, portable_options);
    auto replay = OpenClipSource(calibration, config.frames, config.image_size);
    extras.errors = SimulateQuantized(options.target == sqhoi::Target::kPortable ? package : portable, executor,
                                      *replay, sim_clips);
    if (!quiet)
      for (const char* out : {"action_logits", "verb_logits", "noun_logits", "theta", "hand_params"}) {
        const auto it = extras.errors.find(out);
        if (it != extras.errors.end())
          std::fprintf(stderr, "  %-14s SQNR %6.2f dB  cosine %.4f\n", out, it->second.sqnr_db, it->second.cosine);
      }
  }
  extras.observer = observer;
  extras.int16_streams = int16_streams;
  extras.int16_linears = int16_linears;
  extras.split_token_rows = split_token_rows;
  extras.int16_backbone = int16_backbone;
  extras.threads = threads;
  extras.calibration = source->Describe();
  extras.calibration_frames = stats.frames;
  PackageMetadata& meta = extras.metadata;
  meta.verbs = config.verbs;
  meta.nouns = config.nouns;
  meta.actions = config.actions;
  meta.config_name = config.name;
  meta.config_hash = HashFile(config_path);
  meta.checkpoint_hash = HashFile(checkpoint);
  meta.codegen_version = SQHOI_VERSION;
  DescribeCalibration(calibration, stats.clips, stats.frames, &meta.calibration, &meta.calibration_hash);
  WritePackage(package, extras, out);
  if (!quiet)
    std::fprintf(stderr, "sqhoi-codegen: wrote %s/%s_model.{hpp,cpp}: arena %lld bytes (lower bound %lld, x%.4f), "
                 "weights %lld bytes, %zu frame ops, %zu clip ops\n",
                 out.c_str(), name.c_str(), static_cast<long long>(package.arena_bytes),
                 static_cast<long long>(package.memory.lower_bound),
                 static_cast<double>(package.arena_bytes) / static_cast<double>(package.memory.lower_bound),
                 static_cast<long long>(package.blob.size()), package.frame_ops.size(), package.clip_ops.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sqhoi-codegen: error: %s\n", e.what());
    return 1;
  }
}
