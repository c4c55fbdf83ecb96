#include "tools/common/clips.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>

#include "codegen/io/input_file.hpp"
#include "codegen/io/safetensors.hpp"
#include "tools/synth/synth.hpp"

namespace sqhoi::tools {

namespace {

// Every case{k}. of a golden fixture (docs/formats.md).
std::vector<Clip> FixtureClips(const codegen::Safetensors& st, const std::string& path, int32_t frames,
                               int32_t height, int32_t width) {
  std::vector<Clip> clips;
  for (int k = 0;; ++k) {
    const std::string prefix = "case" + std::to_string(k) + ".";
    if (!st.has(prefix + "input.clip")) break;
    const codegen::StTensor& pixels = st.at(prefix + "input.clip");
    const std::vector<int64_t> want = {frames, height, width, 3};
    if (pixels.dtype != codegen::StDType::kU8 || pixels.shape != want)
      throw std::runtime_error(path + ": " + prefix + "input.clip must be U8 [" + std::to_string(frames) + "," +
                               std::to_string(height) + "," + std::to_string(width) + ",3] for this model");
    const codegen::StTensor& valid = st.at(prefix + "input.valid");
    if (valid.dtype != codegen::StDType::kI32 || valid.i32.size() != 1 || valid.i32[0] < 1 || valid.i32[0] > frames)
      throw std::runtime_error(path + ": " + prefix + "input.valid must be I32 [1] in 1.." + std::to_string(frames));
    Clip c;
    c.name = "case" + std::to_string(k);
    c.frames = frames, c.height = height, c.width = width, c.valid = valid.i32[0];
    c.pixels = pixels.u8;
    clips.push_back(std::move(c));
  }
  if (clips.empty()) throw std::runtime_error(path + ": no case0.input.clip in the fixture");
  return clips;
}

std::string FileStem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

const codegen::StTensor& NeedTensor(const codegen::Safetensors& st, const std::string& path, const std::string& name,
                                    codegen::StDType dtype, const std::vector<int64_t>& shape) {
  if (!st.has(name)) throw std::runtime_error(path + ": no tensor '" + name + "'");
  const codegen::StTensor& t = st.at(name);
  if (t.dtype != dtype || t.shape != shape) {
    std::string message = path + ": '" + name + "' must have shape [";
    for (size_t i = 0; i < shape.size(); ++i) {
      if (i > 0) message += ',';
      message += std::to_string(shape[i]);
    }
    message += "] and its documented dtype";
    throw std::runtime_error(message);
  }
  return t;
}

// A sqhoi-synth clip file: unprefixed input.* and label.* (docs/synthetic.md).
Clip ClipFromSynthFile(const codegen::Safetensors& st, const std::string& path, int32_t frames, int32_t height,
                       int32_t width) {
  using codegen::StDType;
  Clip c;
  c.name = FileStem(path);
  c.frames = frames, c.height = height, c.width = width;
  c.pixels = NeedTensor(st, path, "input.clip", StDType::kU8, {frames, height, width, 3}).u8;
  const int32_t valid = NeedTensor(st, path, "input.valid", StDType::kI32, {1}).i32[0];
  if (valid < 1 || valid > frames) throw std::runtime_error(path + ": input.valid outside 1.." + std::to_string(frames));
  c.valid = valid;
  if (!st.has("label.action")) return c;
  ClipLabels l;
  l.verb = NeedTensor(st, path, "label.verb", StDType::kI32, {1}).i32[0];
  l.noun = NeedTensor(st, path, "label.noun", StDType::kI32, {1}).i32[0];
  l.action = NeedTensor(st, path, "label.action", StDType::kI32, {1}).i32[0];
  const auto& theta = NeedTensor(st, path, "label.theta", StDType::kF32, {11}).f32;
  std::copy(theta.begin(), theta.end(), l.theta.begin());
  const auto& camera = NeedTensor(st, path, "label.camera", StDType::kF32, {4}).f32;
  std::copy(camera.begin(), camera.end(), l.camera.begin());
  l.joints = NeedTensor(st, path, "label.joints", StDType::kF32, {frames, 2, 21, 3}).f32;
  c.labels = std::move(l);
  return c;
}

}  // namespace

ClipLabels LabelsOf(const synth::ClipInfo& info) {
  ClipLabels l;
  l.verb = info.verb, l.noun = info.noun, l.action = info.action;
  std::copy_n(info.theta, 11, l.theta.begin());
  std::copy_n(info.camera, 4, l.camera.begin());
  return l;
}

std::vector<Clip> LoadFixtureClips(const std::string& path, int32_t frames, int32_t height, int32_t width) {
  return FixtureClips(codegen::LoadSafetensors(path), path, frames, height, width);
}

std::vector<Clip> ClipsFromFile(const codegen::Safetensors& st, const std::string& path, int32_t frames,
                                int32_t height, int32_t width) {
  if (st.has("input.clip")) return {ClipFromSynthFile(st, path, frames, height, width)};
  return FixtureClips(st, path, frames, height, width);
}

std::vector<Clip> LoadClipFile(const std::string& path, int32_t frames, int32_t height, int32_t width) {
  return ClipsFromFile(codegen::LoadSafetensors(path), path, frames, height, width);
}

std::vector<Clip> LoadDatasetSplit(const std::string& dir, const std::string& split, const std::string& subset,
                                   int32_t limit, int32_t frames, int32_t height, int32_t width) {
  if (subset != "train" && subset != "test")
    throw std::runtime_error("dataset subset '" + subset + "' must be train or test");
  const std::string manifest = (std::filesystem::path(dir) / "splits" / (split + ".json")).string();
  const nlohmann::json j = codegen::ParseJson(codegen::ReadInputFile(manifest, codegen::kMaxJsonBytes), manifest);
  if (!j.contains(subset) || !j[subset].is_array()) throw std::runtime_error(manifest + ": no '" + subset + "' list");
  std::vector<Clip> clips;
  for (const auto& f : j[subset]) {
    if (limit > 0 && static_cast<int32_t>(clips.size()) >= limit) break;
    const std::string path = (std::filesystem::path(dir) / f.get<std::string>()).string();
    const codegen::Safetensors st = codegen::LoadSafetensors(path);
    clips.push_back(ClipFromSynthFile(st, path, frames, height, width));
    if (!clips.back().labels) throw std::runtime_error(path + ": a dataset clip without label.* tensors");
  }
  if (clips.empty()) throw std::runtime_error(manifest + ": the '" + subset + "' list is empty");
  return clips;
}

std::vector<Clip> RenderSynthTestClips(const SynthDatasetSpec& spec, int32_t count) {
  const synth::SynthConfig config = synth::LoadSynthConfig(spec.config);
  const std::vector<synth::DatasetEntry> plan =
      synth::PlanDataset(config, spec.seed, spec.train_per_action, spec.test_per_action);
  std::vector<Clip> clips;
  for (const synth::DatasetEntry& e : plan) {
    if (static_cast<int32_t>(clips.size()) >= count) break;
    if (!e.test) continue;
    const synth::Clip s = synth::GenerateClip(config, e.seed, e.action);
    Clip c;
    c.name = FileStem(e.file);
    c.frames = c.valid = s.frames;
    c.height = c.width = s.size;
    c.pixels = s.rgb;
    ClipLabels l = LabelsOf(s.info);
    for (const synth::FrameLabels& f : s.labels) l.joints.insert(l.joints.end(), &f.joints[0][0][0], &f.joints[0][0][0] + 2 * 21 * 3);
    c.labels = std::move(l);
    clips.push_back(std::move(c));
  }
  if (static_cast<int32_t>(clips.size()) < count)
    throw std::runtime_error("synth dataset has " + std::to_string(clips.size()) + " test clips, " +
                             std::to_string(count) + " asked for");
  return clips;
}

Clip SyntheticClip(uint32_t seed, int32_t frames, int32_t height, int32_t width, int32_t valid) {
  Clip c;
  c.name = "synthetic" + std::to_string(seed);
  c.frames = frames, c.height = height, c.width = width, c.valid = valid;
  c.pixels.resize(static_cast<size_t>(frames) * height * width * 3);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const float cx0 = u(rng) * width, cy0 = u(rng) * height, vx = (u(rng) - 0.5f) * 4, vy = (u(rng) - 0.5f) * 4;
  const float radius = (0.15f + 0.2f * u(rng)) * static_cast<float>(std::min(width, height));
  const float blob[3] = {255 * u(rng), 255 * u(rng), 255 * u(rng)};
  for (int32_t f = 0; f < frames; ++f) {
    const float cx = cx0 + vx * f, cy = cy0 + vy * f;
    uint8_t* px = c.pixels.data() + static_cast<size_t>(f) * height * width * 3;
    for (int32_t y = 0; y < height; ++y)
      for (int32_t x = 0; x < width; ++x, px += 3) {
        const float dx = x - cx, dy = y - cy;
        const bool in_blob = dx * dx + dy * dy < radius * radius;
        for (int ch = 0; ch < 3; ++ch) {
          const float base = 128 + 90 * std::sin(0.05f * (x + 2 * f) + 0.07f * y * (ch + 1) + ch);
          const float v = (in_blob ? blob[ch] : base) + 12 * (u(rng) - 0.5f);
          px[ch] = static_cast<uint8_t>(std::lround(std::fmin(255.0f, std::fmax(0.0f, v))));
        }
      }
  }
  return c;
}

}  // namespace sqhoi::tools
