// Config loading, RNG, whole clips and their on-disk form (docs/synthetic.md).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "codegen/io/input_file.hpp"
#include "codegen/io/safetensors.hpp"
#include "tools/synth/synth.hpp"

namespace sqhoi::synth {

namespace {

// An integer field in [lo, hi]: 16.9 or 1e30 is an error, never truncated.
int ConfigInt(const nlohmann::json& v, const std::string& where, int lo, int hi) {
  if (!v.is_number_integer() || v.get<int64_t>() < lo || v.get<int64_t>() > hi)
    throw std::runtime_error(where + ": expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) +
                             ", found " + codegen::JsonPreview(v));
  return static_cast<int>(v.get<int64_t>());
}

}  // namespace

SynthConfig LoadSynthConfig(const std::string& path) {
  return ParseSynthConfig(codegen::ReadInputFile(path, codegen::kMaxJsonBytes), path);
}

SynthConfig ParseSynthConfig(const std::string& text, const std::string& source) {
  const nlohmann::json j = codegen::ParseJson(text, source);
  const std::string where = "synth: config '" + source + "'";
  SynthConfig c;
  try {
    c.name = j.at("name").get<std::string>();
    c.frames = ConfigInt(j.at("frames"), where + ": frames", 1, 4096);
    c.image_size = ConfigInt(j.at("image_size"), where + ": image_size", 16, 4096);
    c.verbs = j.at("verbs").get<std::vector<std::string>>();
    c.nouns = j.at("nouns").get<std::vector<std::string>>();
    const auto& actions = j.at("actions");
    if (!actions.is_array() || actions.empty()) throw std::runtime_error(where + ": actions must be a non-empty array");
    for (size_t i = 0; i < actions.size(); ++i) {
      const auto& a = actions[i];
      const std::string at = where + ": actions[" + std::to_string(i) + "]";
      if (!a.is_array() || a.size() != 2) throw std::runtime_error(at + ": expected [verb, noun], found " + codegen::JsonPreview(a));
      c.actions.push_back({ConfigInt(a[0], at + " verb", 0, static_cast<int>(c.verbs.size()) - 1),
                           ConfigInt(a[1], at + " noun", 0, static_cast<int>(c.nouns.size()) - 1)});
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(where + ": " + e.what());
  }
  return c;
}

uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
uint64_t ClipSeed(uint64_t seed, uint64_t index) { return SplitMix64(SplitMix64(seed) ^ (index * 0x9e3779b97f4a7c15ull)); }

uint64_t Rng::next() {
  state_ += 0x9e3779b97f4a7c15ull;
  uint64_t z = state_;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
double Rng::uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53; }
int Rng::below(int n) { return n <= 1 ? 0 : static_cast<int>(next() % static_cast<uint64_t>(n)); }
double Rng::normal() {
  const double u1 = 1.0 - uniform(), u2 = uniform();  // u1 in (0, 1]
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

Clip GenerateClip(const SynthConfig& config, uint64_t seed, int action) {
  ClipStream stream(config, seed, action);
  Clip clip;
  clip.info = stream.info();
  clip.frames = config.frames;
  clip.size = config.image_size;
  const size_t frame_bytes = static_cast<size_t>(clip.size) * clip.size * 3;
  clip.rgb.resize(frame_bytes * clip.frames);
  Frame frame;
  for (int k = 0; stream.next(&frame); ++k) {
    std::memcpy(clip.rgb.data() + frame_bytes * k, frame.rgb.data(), frame_bytes);
    clip.labels.push_back(frame.labels);
  }
  return clip;
}

namespace {
codegen::StTensor I32(std::vector<int32_t> v) {
  codegen::StTensor t;
  t.dtype = codegen::StDType::kI32;
  t.shape = {static_cast<int64_t>(v.size())};
  t.i32 = std::move(v);
  return t;
}
}  // namespace

std::vector<uint8_t> SerializeClip(const Clip& clip, uint64_t seed) {
  codegen::Safetensors st;
  const int T = clip.frames;
  codegen::StTensor rgb;
  rgb.dtype = codegen::StDType::kU8;
  rgb.shape = {T, clip.size, clip.size, 3};
  rgb.u8 = clip.rgb;
  st.tensors["input.clip"] = std::move(rgb);
  st.tensors["input.valid"] = I32({T});
  st.tensors["label.verb"] = I32({clip.info.verb});
  st.tensors["label.noun"] = I32({clip.info.noun});
  st.tensors["label.action"] = I32({clip.info.action});
  st.tensors["label.theta"] = codegen::MakeF32({11}, std::vector<float>(clip.info.theta, clip.info.theta + 11));
  st.tensors["label.camera"] = codegen::MakeF32({4}, std::vector<float>(clip.info.camera, clip.info.camera + 4));
  std::vector<float> params, joints;
  codegen::StTensor visible;
  visible.dtype = codegen::StDType::kU8;
  visible.shape = {T, 2};
  for (const FrameLabels& l : clip.labels) {
    params.insert(params.end(), &l.hand_params[0][0], &l.hand_params[0][0] + 2 * kHandParams);
    joints.insert(joints.end(), &l.joints[0][0][0], &l.joints[0][0][0] + 2 * kKeypoints * 3);
    visible.u8.push_back(l.hand_visible[0]);
    visible.u8.push_back(l.hand_visible[1]);
  }
  st.tensors["label.hand_params"] = codegen::MakeF32({T, 2, kHandParams}, params);
  st.tensors["label.joints"] = codegen::MakeF32({T, 2, kKeypoints, 3}, joints);
  st.tensors["label.hand_visible"] = std::move(visible);
  st.metadata["generator"] = kGeneratorVersion;
  st.metadata["seed"] = std::to_string(seed);
  return codegen::SerializeSafetensors(st);
}

void WriteClip(const Clip& clip, uint64_t seed, const std::string& path) {
  const std::vector<uint8_t> bytes = SerializeClip(clip, seed);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error("synth: cannot write '" + tmp + "'");
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw std::runtime_error("synth: write failed for '" + tmp + "'");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error("synth: cannot rename to '" + path + "'");
}

void WriteStripPng(const Clip& clip, const std::string& path, int stride) {
  stride = std::max(1, stride);
  const int n = (clip.frames + stride - 1) / stride;
  cv::Mat strip(clip.size, clip.size * n, CV_8UC3);
  const size_t frame_bytes = static_cast<size_t>(clip.size) * clip.size * 3;
  for (int i = 0; i < n; ++i) {
    cv::Mat rgb(clip.size, clip.size, CV_8UC3, const_cast<uint8_t*>(clip.rgb.data() + frame_bytes * i * stride));
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    bgr.copyTo(strip(cv::Rect(clip.size * i, 0, clip.size, clip.size)));
  }
  if (!cv::imwrite(path, strip)) throw std::runtime_error("synth: cannot write PNG '" + path + "'");
}

}  // namespace sqhoi::synth
