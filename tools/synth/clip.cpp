// Config loading, RNG, whole clips and their on-disk form (docs/synthetic.md).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "codegen/io/safetensors.hpp"
#include "tools/synth/synth.hpp"

namespace sqhoi::synth {

SynthConfig LoadSynthConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("synth: cannot open config '" + path + "'");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw std::runtime_error("synth: config '" + path + "' is not valid JSON: " + e.what());
  }
  SynthConfig c;
  try {
    c.name = j.at("name").get<std::string>();
    c.frames = j.at("frames").get<int>();
    c.image_size = j.at("image_size").get<int>();
    c.verbs = j.at("verbs").get<std::vector<std::string>>();
    c.nouns = j.at("nouns").get<std::vector<std::string>>();
    for (const auto& a : j.at("actions")) c.actions.push_back({a.at(0).get<int>(), a.at(1).get<int>()});
  } catch (const std::exception& e) {
    throw std::runtime_error("synth: config '" + path + "': " + e.what());
  }
  for (size_t i = 0; i < c.actions.size(); ++i)
    if (c.actions[i][0] < 0 || c.actions[i][0] >= static_cast<int>(c.verbs.size()) || c.actions[i][1] < 0 ||
        c.actions[i][1] >= static_cast<int>(c.nouns.size()))
      throw std::runtime_error("synth: config '" + path + "': action " + std::to_string(i) + " out of range");
  if (c.frames < 1 || c.image_size < 16 || c.actions.empty())
    throw std::runtime_error("synth: config '" + path + "': needs frames >= 1, image_size >= 16 and actions");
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
