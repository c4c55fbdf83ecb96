// sqhoi-parity: float reference vs int8 runtime on clips, per tensor and end
// to end, with thresholds that set the exit code (docs/parity.md).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "codegen/io/config.hpp"
#include "codegen/float_reference/graph_builder.hpp"
#include "codegen/io/safetensors.hpp"
#include "tools/common/model_registry.hpp"
#include "tools/parity/parity.hpp"

namespace {

using sqhoi::tools::TensorStats;
constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

struct Thresholds {
  double min_tensor_sqnr_db = kNone, min_tensor_cosine = kNone, min_logit_cosine = kNone;
  double min_top1_agreement = kNone, max_theta_error = kNone, max_joint_error_mm = kNone;
  double max_action_top1_drop = kNone, max_mepe_increase_mm = kNone;
};

nlohmann::ordered_json TensorJson(const std::string& name, const char* plan, const TensorStats& s) {
  return {{"name", name},           {"op", s.op_kind},      {"plan", plan},         {"calls", s.calls},
          {"values", s.values},     {"sqnr_db", s.sqnr_db()}, {"cosine", s.cosine()},
          {"max_abs_error", s.max_abs_error}, {"clipped_fraction", s.clipped_fraction()}};
}

// Appends a failure message when `value` is on the wrong side of `bound` (NaN bound: no check).
void CheckMin(const char* what, double value, double bound, std::vector<std::string>* failures) {
  if (!std::isnan(bound) && !(value >= bound))
    failures->push_back(std::string(what) + " " + std::to_string(value) + " < " + std::to_string(bound));
}
void CheckMax(const char* what, double value, double bound, std::vector<std::string>* failures) {
  if (!std::isnan(bound) && !(value <= bound))
    failures->push_back(std::string(what) + " " + std::to_string(value) + " > " + std::to_string(bound));
}

// A threshold must be a finite number: "nan" would silently disable its check.
const CLI::Validator kFinite(
    [](std::string& text) {
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      return end != text.c_str() && *end == '\0' && std::isfinite(v) ? std::string() : "not a finite number: " + text;
    },
    "FINITE");

// The config's name of noun n (the package and the config list the same nouns).
std::string NounName(const sqhoi::codegen::Config& cfg, size_t n) {
  return n < cfg.nouns.size() ? cfg.nouns[n] : "noun " + std::to_string(n);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sqhoi-parity: float reference vs int8 runtime, per tensor and end to end"};
  std::string model = "edge", checkpoint, config, json_path;
  std::vector<std::string> clip_files;
  std::string dataset, split = "S0", subset = "test";
  int dataset_limit = 0, synth_test = 0;
  sqhoi::tools::SynthDatasetSpec synth_spec;
  int synthetic = 0, synthetic_valid = 0;
  uint32_t seed = 1;
  int show = 12;
  Thresholds t;
  app.add_option("--model", model, "linked model package (" + sqhoi::tools::LinkedModelNames() + ")");
  app.add_option("--checkpoint", checkpoint, "float checkpoint (default: the package's)");
  app.add_option("--config", config, "config.json (default: the package's)");
  app.add_option("--clips", clip_files,
                 "clip files: golden fixtures (case{k}.input.clip) or sqhoi-synth clips (input.clip + label.*)");
  app.add_option("--dataset", dataset, "sqhoi-synth dataset directory: compare on a split's clips, with task metrics");
  app.add_option("--split", split, "split of --dataset (S0, S1, S2)");
  app.add_option("--subset", subset, "train or test clips of the split")->check(CLI::IsMember({"train", "test"}));
  app.add_option("--limit", dataset_limit, "first N clips of the split (0: all)")->check(CLI::Range(0, 1000000));
  app.add_option("--synth-test", synth_test,
                 "render the first N test clips of the training dataset in memory (the files of "
                 "models/train_edge.sh, without writing them)")->check(CLI::Range(0, 1000000));
  app.add_option("--synth-seed", synth_spec.seed, "dataset seed of --synth-test");
  app.add_option("--synth-train-per-action", synth_spec.train_per_action, "dataset layout of --synth-test");
  app.add_option("--synth-test-per-action", synth_spec.test_per_action, "dataset layout of --synth-test");
  app.add_option("--synthetic", synthetic, "number of seeded synthetic clips (valid = T, T/3, 1, ...)")
      ->check(CLI::Range(0, 100000));
  app.add_option("--seed", seed, "first synthetic seed");
  app.add_option("--synthetic-valid", synthetic_valid, "present frames of every synthetic clip (default: cycle T, T/3, 1)")
      ->check(CLI::Range(0, 100000));
  app.add_option("--json", json_path, "write the report as JSON (fields: docs/parity.md)");
  app.add_option("--show", show, "tensors printed, worst SQNR first");
  bool float_features = false;
  app.add_flag("--float-features", float_features,
               "feed the clip plan the float backbone features quantized to its input instead of the int8 frame "
               "plan's: isolates the temporal plan's error");
  app.add_option("--min-tensor-sqnr-db", t.min_tensor_sqnr_db, "every compared tensor's SQNR (dB) at least this")->check(kFinite);
  app.add_option("--min-tensor-cosine", t.min_tensor_cosine, "every compared tensor's cosine at least this")->check(kFinite);
  app.add_option("--min-logit-cosine", t.min_logit_cosine, "action/verb/noun logit cosine, min over clips")->check(kFinite);
  app.add_option("--min-top1-agreement", t.min_top1_agreement, "fraction of clips whose argmax agrees, each head")->check(kFinite);
  app.add_option("--max-theta-error", t.max_theta_error, "max |theta_float - theta_int8| over parameters and clips")->check(kFinite);
  app.add_option("--max-joint-error-mm", t.max_joint_error_mm, "mean keypoint distance (mm) over present frames")->check(kFinite);
  app.add_option("--max-action-top1-drop", t.max_action_top1_drop,
                 "labelled clips: float action top-1 minus int8 action top-1, in points (%)")->check(kFinite);
  app.add_option("--max-mepe-increase-mm", t.max_mepe_increase_mm,
                 "labelled clips: int8 MEPE minus float MEPE against the labels (mm)")->check(kFinite);
  CLI11_PARSE(app, argc, argv);

  try {
    const sqhoi::tools::ModelEntry* entry = sqhoi::tools::FindModel(model);
    if (entry == nullptr) {
      std::cerr << "sqhoi-parity: no linked model package '" << model << "' (linked: "
                << sqhoi::tools::LinkedModelNames() << ")\n";
      return 2;
    }
    const sqhoi::Plan& plan = entry->plan();
    if (checkpoint.empty()) checkpoint = entry->checkpoint;
    if (config.empty()) config = entry->config;
    const sqhoi::codegen::Config cfg = sqhoi::codegen::LoadConfig(config);
    std::vector<std::string> plan_names;  // the package's graph options follow from its tensor names
    for (int32_t i = 0; i < plan.tensors.size; ++i) plan_names.push_back(sqhoi::PlanName(plan, plan.tensors[i].name));
    const sqhoi::codegen::Graph graph = sqhoi::codegen::BuildGraph(cfg, sqhoi::codegen::LoadSafetensors(checkpoint),
                                                                   sqhoi::codegen::GraphOptionsOfTensors(plan_names));

    const sqhoi::ModelConfig& mc = plan.config;
    std::vector<sqhoi::tools::Clip> clips;
    for (const std::string& f : clip_files) {
      auto loaded = sqhoi::tools::LoadClipFile(f, mc.frames, mc.image_height, mc.image_width);
      clips.insert(clips.end(), loaded.begin(), loaded.end());
    }
    if (!dataset.empty()) {
      std::fprintf(stderr, "sqhoi-parity: loading %s %s/%s\n", dataset.c_str(), split.c_str(), subset.c_str());
      auto loaded = sqhoi::tools::LoadDatasetSplit(dataset, split, subset, dataset_limit, mc.frames, mc.image_height,
                                                   mc.image_width);
      clips.insert(clips.end(), loaded.begin(), loaded.end());
    }
    if (synth_test > 0) {
      synth_spec.config = config;
      std::fprintf(stderr, "sqhoi-parity: rendering %d test clips (dataset seed %llu)\n", synth_test,
                   static_cast<unsigned long long>(synth_spec.seed));
      auto rendered = sqhoi::tools::RenderSynthTestClips(synth_spec, synth_test);
      clips.insert(clips.end(), rendered.begin(), rendered.end());
    }
    if (clips.empty() && synthetic == 0) synthetic = 2;
    const int32_t valid_cycle[3] = {mc.frames, std::max(1, mc.frames / 3), 1};
    for (int i = 0; i < synthetic; ++i)
      clips.push_back(sqhoi::tools::SyntheticClip(seed + static_cast<uint32_t>(i), mc.frames, mc.image_height,
                                                  mc.image_width,
                                                  synthetic_valid > 0 ? std::min(synthetic_valid, mc.frames) : valid_cycle[i % 3]));

    if (clips.empty()) throw std::runtime_error("no clips to compare (check --clips, --dataset, --limit, --synthetic)");
    std::fprintf(stderr, "sqhoi-parity: %s, %zu clips\n", model.c_str(), clips.size());
    const sqhoi::tools::ParityReport r = sqhoi::tools::RunParity(model, graph, plan, clips, float_features);
    const auto& e = r.e2e;

    // Per-tensor table, worst SQNR first.
    std::vector<std::tuple<double, std::string, const char*, const TensorStats*>> rows;
    for (const auto& [n, s] : r.frame_tensors) rows.emplace_back(s.sqnr_db(), n, "frame", &s);
    for (const auto& [n, s] : r.clip_tensors) rows.emplace_back(s.sqnr_db(), n, "clip", &s);
    std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return std::get<0>(a) < std::get<0>(b); });
    std::printf("%-44s %-10s %-5s %9s %9s %12s %10s\n", "tensor", "op", "plan", "SQNR dB", "cosine", "max |err|",
                "clipped %");
    for (size_t i = 0; i < rows.size() && static_cast<int>(i) < show; ++i) {
      const TensorStats& s = *std::get<3>(rows[i]);
      std::printf("%-44s %-10s %-5s %9.2f %9.5f %12.5g %10.4f\n", std::get<1>(rows[i]).c_str(), s.op_kind,
                  std::get<2>(rows[i]), s.sqnr_db(), s.cosine(), s.max_abs_error, 100.0 * s.clipped_fraction());
    }
    std::printf("(%zu tensors compared, %zu int8 outputs without a float tap)\n", rows.size(), r.unmatched.size());
    // Saturation: float values beyond what the calibrated int8/int16 range can hold.
    const auto most_clipped = std::max_element(rows.begin(), rows.end(), [](const auto& a, const auto& b) {
      return std::get<3>(a)->clipped_fraction() < std::get<3>(b)->clipped_fraction();
    });
    const int clipping = static_cast<int>(std::count_if(rows.begin(), rows.end(), [](const auto& row) {
      return std::get<3>(row)->clipped > 0;
    }));
    if (clipping > 0)
      std::printf("saturation: %d tensors clip some float values; most: %s %.4f%%\n", clipping,
                  std::get<1>(*most_clipped).c_str(), 100.0 * std::get<3>(*most_clipped)->clipped_fraction());
    else
      std::printf("saturation: no float value beyond any tensor's range\n");
    const char* heads[3] = {"action", "verb", "noun"};
    for (int h = 0; h < 3; ++h)
      std::printf("%-6s logits: cosine min %.5f mean %.5f, top-1 agreement %d/%d\n", heads[h], e.logit_cosine_min[h],
                  e.logit_cosine_mean[h], e.top1_agree[h], e.clips);
    // Each disagreement with the float decision's margin: a flip on a near tie is rounding, a
    // flip with a wide margin is a quantization defect.
    for (int h = 0; h < 3; ++h)
      for (const sqhoi::tools::Disagreement& d : e.disagreements[static_cast<size_t>(h)])
        std::printf("  %-6s disagrees on %s: float %d, int8 %d, float margin %.4f, logit |error| max %.4f\n", heads[h],
                    d.clip.c_str(), d.float_top1, d.int8_top1, d.float_margin, d.logit_error_max);
    double theta_max = 0;
    std::printf("theta |error| max:");
    for (int i = 0; i < 11; ++i) {
      std::printf(" %s %.4g", sqhoi::tools::kThetaNames[static_cast<size_t>(i)], e.theta_abs_error_max[static_cast<size_t>(i)]);
      theta_max = std::max(theta_max, e.theta_abs_error_max[static_cast<size_t>(i)]);
    }
    std::printf("\njoints: mean %.3f mm, max %.3f mm over %lld keypoints\n", e.joint_error_mm_mean,
                e.joint_error_mm_max, static_cast<long long>(e.joints_compared));
    const sqhoi::tools::TaskMetrics& task = r.task;
    const auto pct = [&](int32_t n) { return task.clips ? 100.0 * n / task.clips : 0.0; };
    if (task.clips > 0) {
      std::printf("\ntask metrics on %d labelled clips       float      int8     int8-float\n", task.clips);
      for (int h = 0; h < 3; ++h)
        std::printf("  %-6s top-1 (%%)                  %8.2f  %8.2f  %+9.2f\n", heads[h],
                    pct(task.float_ref.top1_correct[h]), pct(task.int8.top1_correct[h]),
                    pct(task.int8.top1_correct[h]) - pct(task.float_ref.top1_correct[h]));
      std::printf("  MEPE (mm)                        %8.2f  %8.2f  %+9.2f\n", task.float_ref.mepe_mm,
                  task.int8.mepe_mm, task.int8.mepe_mm - task.float_ref.mepe_mm);
      std::printf("  theta L1                         %8.4f  %8.4f  %+9.4f\n", task.float_ref.theta_l1,
                  task.int8.theta_l1, task.int8.theta_l1 - task.float_ref.theta_l1);
      std::printf("  object Chamfer to label (mm)     %8.2f  %8.2f  %+9.2f\n", task.float_ref.chamfer_mm,
                  task.int8.chamfer_mm, task.int8.chamfer_mm - task.float_ref.chamfer_mm);
      std::printf("  Chamfer float vs int8 (mm) %.3f; all three heads agree on %d/%d clips (%.2f%%)\n",
                  task.chamfer_float_int8_mm, task.all_heads_agree, task.clips, pct(task.all_heads_agree));
      std::printf("\nper noun (label)            clips   action float/int8   verb float/int8   noun float/int8 (%%)\n");
      for (size_t n = 0; n < task.by_noun.size(); ++n) {
        const sqhoi::tools::NounTask& g = task.by_noun[n];
        if (g.clips == 0) continue;
        const auto share = [&](int32_t k) { return 100.0 * k / g.clips; };
        std::printf("  %-24s %6d   %7.2f %7.2f   %7.2f %7.2f   %7.2f %7.2f\n", NounName(cfg, n).c_str(), g.clips,
                    share(g.float_correct[0]), share(g.int8_correct[0]), share(g.float_correct[1]),
                    share(g.int8_correct[1]), share(g.float_correct[2]), share(g.int8_correct[2]));
      }
    }

    std::vector<std::string> failures;
    for (const auto& row : rows) {
      const std::string what = "tensor " + std::get<1>(row);
      CheckMin((what + " sqnr_db").c_str(), std::get<3>(row)->sqnr_db(), t.min_tensor_sqnr_db, &failures);
      CheckMin((what + " cosine").c_str(), std::get<3>(row)->cosine(), t.min_tensor_cosine, &failures);
    }
    double cos_min = 1, top1_min = 1;
    for (int h = 0; h < 3; ++h) {
      cos_min = std::min(cos_min, e.logit_cosine_min[h]);
      top1_min = std::min(top1_min, e.clips ? static_cast<double>(e.top1_agree[h]) / e.clips : 1.0);
    }
    CheckMin("logit cosine", cos_min, t.min_logit_cosine, &failures);
    CheckMin("top-1 agreement", top1_min, t.min_top1_agreement, &failures);
    CheckMax("theta error", theta_max, t.max_theta_error, &failures);
    CheckMax("joint error mm", e.joint_error_mm_mean, t.max_joint_error_mm, &failures);
    if (task.clips == 0 && (!std::isnan(t.max_action_top1_drop) || !std::isnan(t.max_mepe_increase_mm)))
      failures.push_back("task thresholds given but no labelled clips (--dataset, --synth-test or synth clip files)");
    if (task.clips > 0) {
      CheckMax("action top-1 drop (points)", pct(task.float_ref.top1_correct[0]) - pct(task.int8.top1_correct[0]),
               t.max_action_top1_drop, &failures);
      CheckMax("MEPE increase mm", task.int8.mepe_mm - task.float_ref.mepe_mm, t.max_mepe_increase_mm, &failures);
    }

    if (!json_path.empty()) {
      nlohmann::ordered_json j;
      j["tool"] = "sqhoi-parity";
      j["schema"] = 1;  // bump when a field changes meaning or goes (docs/parity.md)
      j["model"] = model;
      j["checkpoint"] = checkpoint;
      j["clips"] = r.clip_names;
      auto& tensors = j["tensors"] = nlohmann::ordered_json::array();
      for (const auto& [n, s] : r.frame_tensors) tensors.push_back(TensorJson(n, "frame", s));
      for (const auto& [n, s] : r.clip_tensors) tensors.push_back(TensorJson(n, "clip", s));
      j["unmatched"] = r.unmatched;
      auto& ee = j["end_to_end"];
      for (int h = 0; h < 3; ++h) {
        ee[std::string(heads[h]) + "_logit_cosine_min"] = e.logit_cosine_min[h];
        ee[std::string(heads[h]) + "_logit_cosine_mean"] = e.logit_cosine_mean[h];
        ee[std::string(heads[h]) + "_top1_agreement"] = e.clips ? static_cast<double>(e.top1_agree[h]) / e.clips : 1.0;
      }
      for (int i = 0; i < 11; ++i) {
        ee["theta_abs_error_max"][sqhoi::tools::kThetaNames[static_cast<size_t>(i)]] = e.theta_abs_error_max[static_cast<size_t>(i)];
        ee["theta_abs_error_mean"][sqhoi::tools::kThetaNames[static_cast<size_t>(i)]] = e.theta_abs_error_mean[static_cast<size_t>(i)];
      }
      auto& dj = ee["disagreements"] = nlohmann::ordered_json::array();
      for (int h = 0; h < 3; ++h)
        for (const sqhoi::tools::Disagreement& d : e.disagreements[static_cast<size_t>(h)])
          dj.push_back({{"head", heads[h]}, {"clip", d.clip}, {"float_top1", d.float_top1}, {"int8_top1", d.int8_top1},
                        {"float_margin", d.float_margin}, {"logit_error_max", d.logit_error_max}});
      ee["joint_error_mm_mean"] = e.joint_error_mm_mean;
      ee["joint_error_mm_max"] = e.joint_error_mm_max;
      ee["joints_compared"] = e.joints_compared;
      if (task.clips > 0) {
        auto& tj = j["task"];
        tj["clips"] = task.clips;
        for (const auto& [side_name, side] : {std::pair<const char*, const sqhoi::tools::TaskSide*>{"float", &task.float_ref},
                                              {"int8", &task.int8}}) {
          auto& sj = tj[side_name];
          for (int h = 0; h < 3; ++h) sj[std::string(heads[h]) + "_top1"] = pct(side->top1_correct[h]) / 100.0;
          sj["mepe_mm"] = side->mepe_mm;
          sj["theta_l1"] = side->theta_l1;
          sj["chamfer_mm"] = side->chamfer_mm;
        }
        tj["chamfer_float_int8_mm"] = task.chamfer_float_int8_mm;
        tj["all_heads_agreement"] = pct(task.all_heads_agree) / 100.0;
        auto& nj = tj["by_noun"] = nlohmann::ordered_json::array();
        for (size_t n = 0; n < task.by_noun.size(); ++n) {
          const sqhoi::tools::NounTask& g = task.by_noun[n];
          if (g.clips == 0) continue;
          nlohmann::ordered_json row = {{"noun", NounName(cfg, n)}, {"clips", g.clips}};
          for (const auto& [side_name, correct] :
               {std::pair<const char*, const std::array<int32_t, 3>*>{"float", &g.float_correct}, {"int8", &g.int8_correct}})
            for (int h = 0; h < 3; ++h)
              row[side_name][std::string(heads[h]) + "_top1"] = static_cast<double>((*correct)[static_cast<size_t>(h)]) / g.clips;
          nj.push_back(row);
        }
      }
      j["failures"] = failures;
      j["pass"] = failures.empty();
      // Written whole or not at all: a temporary file renamed into place.
      const std::string tmp = json_path + ".tmp";
      {
        std::ofstream out(tmp);
        out << j.dump(2) << "\n";
        if (!out.flush()) throw std::runtime_error("cannot write " + tmp);
      }
      if (std::rename(tmp.c_str(), json_path.c_str()) != 0) throw std::runtime_error("cannot rename " + tmp + " to " + json_path);
    }
    for (const std::string& f : failures) std::printf("FAIL %s\n", f.c_str());
    // Say what was checked: a PASS with no threshold given would claim nothing.
    std::string checked;
    for (const auto& [flag, bound] : std::initializer_list<std::pair<const char*, double>>{
             {"min-tensor-sqnr-db", t.min_tensor_sqnr_db}, {"min-tensor-cosine", t.min_tensor_cosine},
             {"min-logit-cosine", t.min_logit_cosine}, {"min-top1-agreement", t.min_top1_agreement},
             {"max-theta-error", t.max_theta_error}, {"max-joint-error-mm", t.max_joint_error_mm},
             {"max-action-top1-drop", t.max_action_top1_drop}, {"max-mepe-increase-mm", t.max_mepe_increase_mm}})
      if (!std::isnan(bound)) checked += (checked.empty() ? "" : ", ") + std::string(flag);
    if (checked.empty())
      std::printf("parity: no thresholds given, nothing checked (report only)\n");
    else
      std::printf("parity: %s (checked: %s)\n", failures.empty() ? "PASS" : "FAIL", checked.c_str());
    return failures.empty() ? 0 : 1;
  } catch (const std::exception& ex) {
    std::cerr << "sqhoi-parity: " << ex.what() << "\n";
    return 2;
  }
}
