// sqhoi-synth: writes synthetic hand-object clips and dataset splits (docs/synthetic.md).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "tools/synth/synth.hpp"

namespace fs = std::filesystem;
using namespace sqhoi::synth;

namespace {

void WriteJson(const nlohmann::json& j, const fs::path& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("sqhoi-synth: cannot write '" + path.string() + "'");
  out << j.dump(1) << "\n";
}

int RunClip(const std::string& config_path, uint64_t seed, int action, const std::string& out, const std::string& png,
            const std::string& rgb) {
  const SynthConfig config = LoadSynthConfig(config_path);
  const Clip clip = GenerateClip(config, seed, action);
  if (!out.empty()) WriteClip(clip, seed, out);
  if (!rgb.empty()) {
    std::ofstream f(rgb, std::ios::binary);
    f.write(reinterpret_cast<const char*>(clip.rgb.data()), static_cast<std::streamsize>(clip.rgb.size()));
    if (!f) throw std::runtime_error("sqhoi-synth: cannot write '" + rgb + "'");
  }
  if (!png.empty()) WriteStripPng(clip, png, std::max(1, clip.frames / 8));
  std::printf("clip seed %llu: action %d (%s %s), %d frames %dx%d%s%s\n", static_cast<unsigned long long>(seed), action,
              config.verbs[clip.info.verb].c_str(), config.nouns[clip.info.noun].c_str(), clip.frames, clip.size, clip.size,
              out.empty() ? "" : (" -> " + out).c_str(), png.empty() ? "" : (", strip " + png).c_str());
  return 0;
}

int RunDataset(const std::string& config_path, const std::string& out, uint64_t seed, uint64_t split_seed,
               int train_per_action, int test_per_action, bool pngs) {
  const SynthConfig config = LoadSynthConfig(config_path);
  const std::vector<DatasetEntry> plan = PlanDataset(config, seed, train_per_action, test_per_action);
  const fs::path root(out);
  fs::create_directories(root / "clips");
  fs::create_directories(root / "splits");
  if (pngs) fs::create_directories(root / "png");
  // Resume only clips of this generator version: an older version's clips of the same seed differ.
  const fs::path stamp = root / "generator";
  std::string found;
  if (std::ifstream in(stamp); in) std::getline(in, found);
  const bool resume = found == kGeneratorVersion;
  if (!resume && !fs::is_empty(root / "clips"))
    std::fprintf(stderr, "sqhoi-synth: %s holds clips of '%s', not '%s': rendering them again\n", out.c_str(),
                 found.empty() ? "an unknown version" : found.c_str(), kGeneratorVersion);
  {
    std::ofstream s(stamp);
    if (!(s << kGeneratorVersion << "\n")) throw std::runtime_error("sqhoi-synth: cannot write '" + stamp.string() + "'");
  }
  nlohmann::json index = nlohmann::json::array();
  const auto start = std::chrono::steady_clock::now();
  for (size_t i = 0; i < plan.size(); ++i) {
    const DatasetEntry& e = plan[i];
    const fs::path file = root / e.file;
    if (!resume || !fs::exists(file)) {  // resumable: existing clips are kept (same seed -> same bytes)
      const Clip clip = GenerateClip(config, e.seed, e.action);
      WriteClip(clip, e.seed, file.string());
      if (pngs && i < 72) WriteStripPng(clip, (root / "png" / (file.stem().string() + ".png")).string(), 2);
    }
    index.push_back({{"file", e.file}, {"seed", std::to_string(e.seed)}, {"index", e.index}, {"action", e.action},
                     {"verb", e.verb}, {"noun", e.noun}, {"test", e.test}});
    if ((i + 1) % 50 == 0 || i + 1 == plan.size()) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const double eta = s / static_cast<double>(i + 1) * static_cast<double>(plan.size() - i - 1);
      std::fprintf(stderr, "sqhoi-synth: %zu/%zu clips (%.1f s, ETA %.0f s)\n", i + 1, plan.size(), s, eta);
    }
  }
  const nlohmann::json source = {{"config", config.name}, {"seed", std::to_string(seed)},
                                 {"train_per_action", train_per_action}, {"test_per_action", test_per_action}};
  WriteJson({{"source", source}, {"clips", index}}, root / "index.json");
  for (const SplitManifest& m : MakeSplits(config, plan, split_seed)) {
    nlohmann::json names = nlohmann::json::array();
    for (int n : m.held_out_nouns) names.push_back(config.nouns[n]);
    WriteJson({{"name", m.name}, {"source", source}, {"split_seed", std::to_string(split_seed)},
               {"held_out_nouns", m.held_out_nouns}, {"held_out_noun_names", names}, {"train", m.train}, {"test", m.test}},
              root / "splits" / (m.name + ".json"));
  }
  std::printf("dataset: %zu clips in %s, splits S0 S1 S2 in %s\n", plan.size(), out.c_str(), (root / "splits").c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sqhoi-synth: synthetic egocentric hand-object clips with labels (docs/synthetic.md)"};
  app.require_subcommand(1);
  std::string config = "models/configs/edge.json";

  auto* clip = app.add_subcommand("clip", "render one clip to a safetensors file and/or a PNG strip");
  uint64_t seed = 1;
  int action = 0;
  std::string out, png, rgb;
  clip->add_option("--config", config, "config.json (frames, image_size, verbs, nouns, actions)")->check(CLI::ExistingFile);
  clip->add_option("--seed", seed, "clip seed");
  clip->add_option("--action", action, "action index into the config's actions");
  clip->add_option("--out", out, "write the clip (safetensors)");
  clip->add_option("--png", png, "write every (T/8)-th frame side by side as a PNG");
  clip->add_option("--rgb", rgb, "write the frames as raw RGB8 bytes [T][H][W][3] (firmware test data, cross/consumer)");

  auto* ds = app.add_subcommand("dataset", "render a dataset (clips/, index.json) and the S0/S1/S2 split manifests");
  uint64_t ds_seed = 1, split_seed = 1;
  int train_per_action = 24, test_per_action = 6;
  bool pngs = false;
  std::string ds_out;
  ds->add_option("--config", config, "config.json")->check(CLI::ExistingFile);
  ds->add_option("--out", ds_out, "dataset directory")->required();
  ds->add_option("--seed", ds_seed, "dataset seed (clip i gets ClipSeed(seed, i))");
  ds->add_option("--split-seed", split_seed, "seed of the held-out nouns of S1/S2");
  ds->add_option("--train-per-action", train_per_action, "training clips per action")->check(CLI::Range(0, 100000));
  ds->add_option("--test-per-action", test_per_action, "test clips per action")->check(CLI::Range(0, 100000));
  ds->add_flag("--png", pngs, "also write PNG strips of the first 72 clips to png/");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*clip) {
      if (out.empty() && png.empty() && rgb.empty())
        throw std::runtime_error("sqhoi-synth clip: nothing to do, give --out, --png and/or --rgb");
      return RunClip(config, seed, action, out, png, rgb);
    }
    return RunDataset(config, ds_out, ds_seed, split_seed, train_per_action, test_per_action, pngs);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sqhoi-synth: error: %s\n", e.what());
    return 1;
  }
}
