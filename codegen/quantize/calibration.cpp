#include "codegen/quantize/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <random>

#include "codegen/io/load_error.hpp"
#include "codegen/io/safetensors.hpp"

namespace sqhoi::codegen {
namespace {

uint8_t ToByte(double v) { return static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

class SyntheticSource final : public ClipSource {
 public:
  SyntheticSource(int32_t count, uint32_t seed, int32_t frames, int32_t size)
      : count_(count), seed_(seed), frames_(frames), size_(size) {}
  bool Next(CalibrationClip* clip) override {
    if (index_ >= count_) return false;
    *clip = SyntheticClip(seed_, index_++, frames_, size_);
    return true;
  }
  std::string Describe() const override {
    return "synthetic:" + std::to_string(count_) + ":" + std::to_string(seed_);
  }

 private:
  int32_t count_;
  uint32_t seed_;
  int32_t frames_, size_, index_ = 0;
};

// Center-crops to a square and resizes to size x size RGB.
void AppendFrame(const cv::Mat& bgr, int32_t size, std::vector<uint8_t>* out) {
  const int side = std::min(bgr.cols, bgr.rows);
  const cv::Mat crop = bgr(cv::Rect((bgr.cols - side) / 2, (bgr.rows - side) / 2, side, side));
  cv::Mat resized, rgb;
  cv::resize(crop, resized, cv::Size(size, size), 0, 0, cv::INTER_AREA);
  cv::cvtColor(resized, rgb, cv::COLOR_BGR2RGB);
  if (!rgb.isContinuous()) rgb = rgb.clone();
  out->insert(out->end(), rgb.data, rgb.data + static_cast<size_t>(size) * size * 3);
}

// Clips of T consecutive frames from one video; the last partial clip is a
// warm-up clip (valid < T, padding frames zero).
std::vector<CalibrationClip> VideoClips(const std::string& path, int32_t frames, int32_t size) {
  // FFmpeg only, its log quiet: a corrupt file gets this one error, not
  // GStreamer's and libavformat's warnings first.
  setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  if (!cap.isOpened()) throw LoadError("calibration: cannot open video '" + path + "'");
  std::vector<CalibrationClip> clips;
  CalibrationClip cur;
  cv::Mat frame;
  while (cap.read(frame)) {
    if (frame.empty() || frame.channels() != 3) throw LoadError("calibration: video '" + path + "' has a non-BGR frame");
    AppendFrame(frame, size, &cur.frames);
    if (++cur.valid == frames) {
      clips.push_back(std::move(cur));
      cur = {};
    }
  }
  if (cur.valid > 0) {
    cur.frames.resize(static_cast<size_t>(frames) * size * size * 3, 0);
    clips.push_back(std::move(cur));
  }
  if (clips.empty()) throw LoadError("calibration: video '" + path + "' has no frames");
  return clips;
}

// Every "[prefix]input.clip" of a fixture-style safetensors file.
std::vector<CalibrationClip> SafetensorsClips(const std::string& path, int32_t frames, int32_t size) {
  const Safetensors st = LoadSafetensors(path);
  std::vector<CalibrationClip> clips;
  const std::vector<int64_t> want = {frames, size, size, 3};
  for (const auto& [name, t] : st.tensors) {
    if (name.size() < 10 || name.compare(name.size() - 10, 10, "input.clip") != 0) continue;
    if (t.dtype != StDType::kU8 || t.shape != want)
      throw LoadError("calibration: '" + path + "' tensor '" + name + "' must be U8 [" + std::to_string(frames) +
                      ", " + std::to_string(size) + ", " + std::to_string(size) + ", 3]");
    CalibrationClip c;
    c.frames = t.u8;
    c.valid = frames;
    const std::string valid_name = name.substr(0, name.size() - 10) + "input.valid";
    if (st.has(valid_name)) {
      const StTensor& v = st.at(valid_name);
      if (v.dtype != StDType::kI32 || v.i32.size() != 1 || v.i32[0] < 1 || v.i32[0] > frames)
        throw LoadError("calibration: '" + path + "' tensor '" + valid_name + "' must be I32 [1] in 1.." +
                        std::to_string(frames));
      c.valid = v.i32[0];
    }
    clips.push_back(std::move(c));
  }
  if (clips.empty()) throw LoadError("calibration: '" + path + "' has no tensor named *input.clip");
  return clips;
}

// Clips of a list of files, loaded one file at a time.
class FileSource final : public ClipSource {
 public:
  FileSource(std::vector<std::string> files, std::string description, int32_t frames, int32_t size)
      : files_(std::move(files)), description_(std::move(description)), frames_(frames), size_(size) {}
  bool Next(CalibrationClip* clip) override {
    while (pending_index_ >= pending_.size()) {
      if (file_index_ >= files_.size()) return false;
      const std::string& f = files_[file_index_++];
      pending_ = std::filesystem::path(f).extension() == ".safetensors" ? SafetensorsClips(f, frames_, size_)
                                                                         : VideoClips(f, frames_, size_);
      pending_index_ = 0;
    }
    *clip = std::move(pending_[pending_index_++]);
    return true;
  }
  std::string Describe() const override { return description_; }

 private:
  std::vector<std::string> files_;
  std::string description_;
  int32_t frames_, size_;
  size_t file_index_ = 0, pending_index_ = 0;
  std::vector<CalibrationClip> pending_;
};

int32_t ParseCount(const std::string& text, const std::string& spec) {
  try {
    size_t used = 0;
    const long v = std::stol(text, &used);
    if (used == text.size() && v >= 1 && v <= 1000000) return static_cast<int32_t>(v);
  } catch (const std::exception&) {
  }
  throw LoadError("calibration: '" + spec + "': expected synthetic:N[:SEED] with N, SEED positive integers");
}

void ObserveScores(const Graph& g, const TensorMap& values, int32_t valid, Observations& obs) {
  for (const Node& n : g.temporal.nodes) {
    const auto* op = std::get_if<graph::Attention>(&n.op);
    if (!op) continue;
    const std::vector<float>& q = values.at(n.inputs.at(0));
    const std::vector<float>& k = values.at(n.inputs.at(1));
    const TensorInfo& qi = g.tensor(n.inputs[0]);
    const int32_t d = qi.shape.back();
    const auto lq = static_cast<int32_t>(q.size() / d), lk = static_cast<int32_t>(k.size() / d);
    const int32_t dh = d / op->heads;
    const float inv = 1.0f / std::sqrt(static_cast<float>(dh));
    const std::vector<uint8_t> mask = AttentionMask(*op, lq, lk, valid);
    std::vector<float> scores;
    for (int32_t h = 0; h < op->heads; ++h)
      for (int32_t i = 0; i < lq; ++i)
        for (int32_t j = 0; j < lk; ++j) {
          if (!mask[static_cast<size_t>(i) * lk + j]) continue;
          float s = 0.0f;
          for (int32_t c = 0; c < dh; ++c)
            s += q[static_cast<size_t>(i) * d + h * dh + c] * k[static_cast<size_t>(j) * d + h * dh + c];
          scores.push_back(s * inv);
        }
    if (!scores.empty()) obs[ScoresTapName(n.output)].Observe(scores.data(), static_cast<int64_t>(scores.size()));
  }
}

}  // namespace

CalibrationClip SyntheticClip(uint32_t seed, int32_t index, int32_t frames, int32_t size) {
  std::mt19937 rng(seed * 1000003u + static_cast<uint32_t>(index));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  constexpr int kGrid = 5;
  double g0[kGrid][kGrid][3], g1[kGrid][kGrid][3];
  for (auto* g : {&g0, &g1})
    for (auto& row : *g)
      for (auto& cell : row)
        for (double& c : cell) c = 255.0 * u(rng);
  double disc[7];
  for (double& v : disc) v = u(rng);
  CalibrationClip clip;
  clip.valid = index % 4 == 3 ? frames / 2 + 1 : frames;
  clip.frames.resize(static_cast<size_t>(frames) * size * size * 3, 0);
  for (int32_t f = 0; f < clip.valid; ++f) {
    const double a = frames > 1 ? static_cast<double>(f) / (frames - 1) : 0.0;
    const double cx = (1 - a) * disc[0] + a * disc[2], cy = (1 - a) * disc[1] + a * disc[3];
    for (int32_t y = 0; y < size; ++y)
      for (int32_t x = 0; x < size; ++x) {
        // bilinear colour field between two grids, drifting over time
        const double gy = static_cast<double>(y) * (kGrid - 1) / std::max(size - 1, 1);
        const double gx = static_cast<double>(x) * (kGrid - 1) / std::max(size - 1, 1);
        const int y0 = std::min(static_cast<int>(gy), kGrid - 2), x0 = std::min(static_cast<int>(gx), kGrid - 2);
        const double fy = gy - y0, fx = gx - x0;
        const double ny = static_cast<double>(y) / std::max(size - 1, 1), nx = static_cast<double>(x) / std::max(size - 1, 1);
        const bool inside = (nx - cx) * (nx - cx) + (ny - cy) * (ny - cy) < 0.04;
        for (int c = 0; c < 3; ++c) {
          const auto field = [&](const double (&g)[kGrid][kGrid][3]) {
            return (1 - fy) * ((1 - fx) * g[y0][x0][c] + fx * g[y0][x0 + 1][c]) +
                   fy * ((1 - fx) * g[y0 + 1][x0][c] + fx * g[y0 + 1][x0 + 1][c]);
          };
          double v = (1 - a) * field(g0) + a * field(g1);
          if (inside) v = 255.0 * disc[4 + c];
          v += 24.0 * u(rng) - 12.0;
          clip.frames[((static_cast<size_t>(f) * size + y) * size + x) * 3 + c] = ToByte(v);
        }
      }
  }
  return clip;
}

std::unique_ptr<ClipSource> OpenClipSource(const std::string& spec, int32_t frames, int32_t image_size) {
  if (spec.rfind("synthetic:", 0) == 0) {
    const std::string rest = spec.substr(10);
    const auto colon = rest.find(':');
    const int32_t count = ParseCount(rest.substr(0, colon), spec);
    const uint32_t seed = colon == std::string::npos ? 1u : static_cast<uint32_t>(ParseCount(rest.substr(colon + 1), spec));
    return std::make_unique<SyntheticSource>(count, seed, frames, image_size);
  }
  std::error_code ec;
  if (std::filesystem::is_directory(spec, ec)) {
    std::vector<std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(spec, ec))
      if (e.is_regular_file()) files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw LoadError("calibration: directory '" + spec + "' has no files");
    return std::make_unique<FileSource>(files, spec, frames, image_size);
  }
  if (!std::filesystem::is_regular_file(spec, ec))
    throw LoadError("calibration: '" + spec + "' is neither synthetic:N, a directory nor a file");
  return std::make_unique<FileSource>(std::vector<std::string>{spec}, spec, frames, image_size);
}

Observations Calibrate(const FloatExecutor& executor, ClipSource& source, CalibrationStats* stats,
                       const ProgressFn& progress) {
  const Graph& g = executor.graph();
  const size_t frame_bytes = static_cast<size_t>(g.tensor("frame").elements());
  const size_t d = static_cast<size_t>(g.d_model);
  Observations obs;
  CalibrationStats s;
  CalibrationClip clip;
  const TapFn observe = [&](const TensorInfo& info, const float* data) {
    obs[info.name].Observe(data, info.elements());
  };
  while (source.Next(&clip)) {
    if (clip.frames.size() != frame_bytes * static_cast<size_t>(g.frames) || clip.valid < 1 || clip.valid > g.frames)
      throw LoadError("calibration: clip " + std::to_string(s.clips) + " of " + source.Describe() +
                      " has the wrong size or valid count");
    std::vector<float> features(d * static_cast<size_t>(g.frames), 0.0f);
    for (int32_t f = 0; f < clip.valid; ++f) {
      const std::vector<float> feat = executor.RunFrame(clip.frames.data() + f * frame_bytes, frame_bytes, observe);
      std::copy(feat.begin(), feat.end(), features.begin() + static_cast<std::ptrdiff_t>(f * d));
    }
    obs["clip.features"].Observe(features.data(), static_cast<int64_t>(features.size()));
    const TensorMap values = executor.RunTemporal(features, clip.valid, observe);
    ObserveScores(g, values, clip.valid, obs);
    ++s.clips;
    s.frames += clip.valid;
    if (progress) progress(s.clips);
  }
  if (s.clips == 0) throw LoadError("calibration: " + source.Describe() + " gave no clips");
  if (stats) *stats = s;
  return obs;
}

}  // namespace sqhoi::codegen
