// sqhoi-demo: the main job. Streams a clip through the int8 runtime frame by
// frame — by default a sqhoi-synth clip rendered frame by frame straight into
// the runtime, or a clip file, or any video (--video) — infers after every
// frame and prints the prediction and the per-frame latency. With --overlay
// it writes each frame as a PNG with the predicted superquadric wireframe,
// both hand skeletons (contact keypoints red) and predicted vs true action,
// a strip of every (T/8)-th overlay, and a latency plot.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <vector>

#include "codegen/io/config.hpp"
#include "runtime/runtime.hpp"
#include "tools/common/clips.hpp"
#include "tools/common/model_registry.hpp"
#include "tools/common/status_text.hpp"
#include "tools/overlay/geometry_overlay.hpp"
#include "tools/synth/synth.hpp"

namespace {

double Ms(std::chrono::steady_clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

std::string Name(const std::vector<std::string>& names, int32_t i) {
  return i >= 0 && i < static_cast<int32_t>(names.size()) ? names[static_cast<size_t>(i)] : std::to_string(i);
}

// Frames one at a time from a sqhoi-synth stream, a loaded clip or a video.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual const char* describe() const = 0;
  // Next RGB frame (size x size x 3); false at the end.
  virtual bool next(std::vector<uint8_t>* rgb) = 0;
  virtual int32_t frames() const = 0;  // -1: unknown (video)
  std::optional<sqhoi::tools::ClipLabels> labels;  // ground truth when known (joints may be empty)
};

class SynthSource : public FrameSource {
 public:
  SynthSource(const std::string& config, uint64_t seed, int action)
      : config_(sqhoi::synth::LoadSynthConfig(config)), stream_(config_, seed, action) {
    labels = sqhoi::tools::LabelsOf(stream_.info());
    name_ = "sqhoi-synth seed " + std::to_string(seed) + " action " + std::to_string(action);
  }
  const char* describe() const override { return name_.c_str(); }
  bool next(std::vector<uint8_t>* rgb) override {
    sqhoi::synth::Frame frame;
    if (!stream_.next(&frame)) return false;
    *rgb = std::move(frame.rgb);
    labels->joints.insert(labels->joints.end(), &frame.labels.joints[0][0][0], &frame.labels.joints[0][0][0] + 2 * 21 * 3);
    return true;
  }
  int32_t frames() const override { return stream_.frames(); }

 private:
  sqhoi::synth::SynthConfig config_;
  sqhoi::synth::ClipStream stream_;
  std::string name_;
};

class ClipSource : public FrameSource {
 public:
  explicit ClipSource(sqhoi::tools::Clip clip) : clip_(std::move(clip)) {
    labels = clip_.labels;
    name_ = clip_.name;
  }
  const char* describe() const override { return name_.c_str(); }
  bool next(std::vector<uint8_t>* rgb) override {
    if (next_ >= clip_.valid) return false;
    const size_t bytes = static_cast<size_t>(clip_.height) * clip_.width * 3;
    rgb->assign(clip_.frame(next_), clip_.frame(next_) + bytes);
    ++next_;
    return true;
  }
  int32_t frames() const override { return clip_.valid; }

 private:
  sqhoi::tools::Clip clip_;
  std::string name_;
  int32_t next_ = 0;
};

// Any video OpenCV reads: centre square crop, resized to the model's input.
class VideoSource : public FrameSource {
 public:
  VideoSource(const std::string& path, int size) : path_(path), size_(size) {
    // FFmpeg only, its log quiet: a corrupt file gets sqhoi's one error, not
    // GStreamer's and libavformat's warnings first.
    setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    if (!cap_.open(path, cv::CAP_FFMPEG)) throw std::runtime_error("--video: OpenCV cannot open '" + path + "'");
  }
  const char* describe() const override { return path_.c_str(); }
  bool next(std::vector<uint8_t>* rgb) override {
    cv::Mat bgr;
    if (!cap_.read(bgr) || bgr.empty()) return false;
    const int side = std::min(bgr.cols, bgr.rows);
    cv::Mat square = bgr(cv::Rect((bgr.cols - side) / 2, (bgr.rows - side) / 2, side, side)), small, out;
    cv::resize(square, small, cv::Size(size_, size_), 0, 0, cv::INTER_AREA);
    cv::cvtColor(small, out, cv::COLOR_BGR2RGB);
    rgb->assign(out.data, out.data + static_cast<size_t>(size_) * size_ * 3);
    return true;
  }
  int32_t frames() const override { return -1; }

 private:
  std::string path_;
  int size_;
  cv::VideoCapture cap_;
};

std::string ActionName(const sqhoi::codegen::Config& cfg, int32_t action) {
  if (action < 0 || action >= static_cast<int32_t>(cfg.actions.size())) return std::to_string(action);
  const auto [verb, noun] = cfg.actions[static_cast<size_t>(action)];
  return Name(cfg.verbs, verb) + " " + Name(cfg.nouns, noun);
}

// The frame upscaled, with the predicted object (theta) and the newest frame's
// hands (joints, mm) drawn through the clip's camera, or a pinhole of focal
// length = width when it is unknown.
cv::Mat DrawOverlay(const uint8_t* rgb, int w, int h, int scale, const sqhoi::Result& r, const float* newest_joints,
                    const sqhoi::geometry::HandObjectGeometry* contacts, const std::array<float, 4>* intrinsics,
                    const std::string& predicted, const std::string& truth) {
  cv::Mat frame(h, w, CV_8UC3, const_cast<uint8_t*>(rgb));
  cv::Mat bgr;
  cv::cvtColor(frame, bgr, cv::COLOR_RGB2BGR);
  cv::resize(bgr, bgr, cv::Size(w * scale, h * scale), 0, 0, cv::INTER_NEAREST);
  sqhoi::overlay::PinholeCamera camera;
  const float s = static_cast<float>(scale);
  if (intrinsics != nullptr) {
    camera.fx = (*intrinsics)[0] * s, camera.fy = (*intrinsics)[1] * s;
    camera.cx = (*intrinsics)[2] * s, camera.cy = (*intrinsics)[3] * s;
  } else {
    camera.fx = camera.fy = static_cast<float>(w) * s;
    camera.cx = static_cast<float>(w) * s / 2, camera.cy = static_cast<float>(h) * s / 2;
  }
  sqhoi::geometry::Superquadric object;
  if (sqhoi::geometry::superquadric_from_theta(r.theta, &object).ok())
    sqhoi::overlay::draw_superquadric_wireframe(bgr, object, camera, cv::Scalar(255, 200, 0));
  float hand[sqhoi::geometry::kHandKeypoints][3];
  for (int side = 0; side < 2; ++side) {
    std::copy_n(newest_joints + side * 21 * 3, 21 * 3, &hand[0][0]);
    sqhoi::overlay::draw_hand_skeleton(bgr, hand, camera, side ? cv::Scalar(0, 200, 255) : cv::Scalar(0, 255, 0),
                                       contacts ? contacts->contact[side] : nullptr);
  }
  const auto text = [&](const std::string& t, int row, const cv::Scalar& color) {
    cv::putText(bgr, t, cv::Point(6, 16 + 18 * row), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(bgr, t, cv::Point(6, 16 + 18 * row), cv::FONT_HERSHEY_SIMPLEX, 0.45, color, 1, cv::LINE_AA);
  };
  const bool right = !truth.empty() && predicted == truth;
  text("pred: " + predicted, 0, truth.empty() ? cv::Scalar(255, 255, 255) : right ? cv::Scalar(80, 255, 80) : cv::Scalar(80, 80, 255));
  if (!truth.empty()) text("true: " + truth, 1, cv::Scalar(255, 255, 255));
  return bgr;
}

// Per-frame push_frame and infer latency as a line plot (PNG).
void WriteLatencyPlot(const std::string& path, const std::vector<double>& push_ms, const std::vector<double>& infer_ms) {
  const int w = 720, h = 360, left = 60, right = 20, top = 30, bottom = 40;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  double y_max = 0;
  for (size_t i = 0; i < push_ms.size(); ++i) y_max = std::max(y_max, push_ms[i] + infer_ms[i]);
  y_max = y_max > 0 ? y_max * 1.1 : 1.0;
  const size_t n = push_ms.size();
  const auto px = [&](size_t i) { return left + static_cast<int>((w - left - right) * (n > 1 ? double(i) / double(n - 1) : 0.5)); };
  const auto py = [&](double ms) { return top + static_cast<int>((h - top - bottom) * (1.0 - ms / y_max)); };
  cv::line(img, {left, top}, {left, h - bottom}, cv::Scalar(0, 0, 0));
  cv::line(img, {left, h - bottom}, {w - right, h - bottom}, cv::Scalar(0, 0, 0));
  for (int k = 0; k <= 4; ++k) {
    const double ms = y_max * k / 4;
    char label[32];
    std::snprintf(label, sizeof label, "%.2f", ms);
    cv::putText(img, label, {4, py(ms) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::line(img, {left, py(ms)}, {w - right, py(ms)}, cv::Scalar(225, 225, 225));
  }
  const struct {
    const char* name;
    cv::Scalar color;
    bool total;
  } series[] = {{"push_frame", cv::Scalar(200, 120, 0), false}, {"infer", cv::Scalar(0, 140, 255), false},
                {"push_frame + infer", cv::Scalar(60, 60, 60), true}};
  for (int si = 0; si < 3; ++si) {
    const auto value = [&](size_t i) {
      return series[si].total ? push_ms[i] + infer_ms[i] : si == 0 ? push_ms[i] : infer_ms[i];
    };
    for (size_t i = 1; i < n; ++i)
      cv::line(img, {px(i - 1), py(value(i - 1))}, {px(i), py(value(i))}, series[si].color, 2, cv::LINE_AA);
    cv::putText(img, series[si].name, {left + 10 + 190 * si, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, series[si].color, 1,
                cv::LINE_AA);
  }
  cv::putText(img, "frame", {w / 2 - 20, h - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, "ms", {8, top - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write " + path);
}

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sqhoi-demo: stream a clip through the int8 runtime, printing per-frame predictions and latency"};
  // The trained checkpoint's 16x8 package (the one that meets the parity targets,
  // docs/parity.md), else its all-int8 package, else the random-weight edge package.
  std::string model = "edge", clip_file, video;
  for (const char* preferred : {"edge_trained", "edge_trained_16x8"})
    if (sqhoi::tools::FindModel(preferred) != nullptr) model = preferred;
  int clip_case = 0, frames = 0, action = -1;
  uint64_t seed = 0;
  std::string overlay_dir;
  int overlay_scale = 4;
  app.add_option("--model", model, "linked model package (" + sqhoi::tools::LinkedModelNames() + ")");
  app.add_option("--seed", seed, "sqhoi-synth clip seed (default: test clip 0 of the training dataset)");
  app.add_option("--action", action, "sqhoi-synth clip action index (default: that test clip's)");
  app.add_option("--clip", clip_file, "clip file instead: a golden fixture (with --case) or a sqhoi-synth clip");
  app.add_option("--case", clip_case, "which case{k} of a fixture --clip");
  app.add_option("--video", video, "any video file OpenCV reads instead (centre square, resized)");
  app.add_option("--frames", frames, "frames to stream (default: the whole clip; video: T)")->check(CLI::Range(0, 1000000));
  app.add_option("--overlay", overlay_dir,
                 "write frame_NNN.png overlays, strip.png and latency.png (predicted superquadric and hands) into DIR");
  app.add_option("--overlay-scale", overlay_scale, "overlay upscaling factor")->check(CLI::Range(1, 16));
  CLI11_PARSE(app, argc, argv);

  try {
    const sqhoi::tools::ModelEntry* entry = sqhoi::tools::FindModel(model);
    if (entry == nullptr) {
      std::cerr << "sqhoi-demo: no linked model package '" << model << "' (linked: " << sqhoi::tools::LinkedModelNames()
                << ")\n";
      return 2;
    }
    if (!clip_file.empty() + !video.empty() > 1) throw std::runtime_error("give at most one of --clip and --video");
    const sqhoi::Plan& plan = entry->plan();
    const sqhoi::ModelConfig& c = plan.config;
    const sqhoi::codegen::Config cfg = sqhoi::codegen::LoadConfig(entry->config);

    std::unique_ptr<FrameSource> source;
    if (!video.empty()) {
      if (c.image_width != c.image_height) throw std::runtime_error("--video needs a square model input");
      source = std::make_unique<VideoSource>(video, c.image_width);
      if (frames <= 0) frames = c.frames;
    } else if (!clip_file.empty()) {
      auto clips = sqhoi::tools::LoadClipFile(clip_file, c.frames, c.image_height, c.image_width);
      if (clip_case < 0 || clip_case >= static_cast<int>(clips.size()))
        throw std::runtime_error("--case " + std::to_string(clip_case) + " outside 0.." + std::to_string(clips.size() - 1));
      source = std::make_unique<ClipSource>(std::move(clips[static_cast<size_t>(clip_case)]));
    } else {
      // A test clip of models/train_edge.sh's dataset (the first of its action): never trained on.
      const sqhoi::synth::SynthConfig sc = sqhoi::synth::LoadSynthConfig(entry->config);
      const int actions = static_cast<int>(sc.actions.size());
      const sqhoi::tools::SynthDatasetSpec dataset;
      if (seed == 0) {
        const int index = dataset.train_per_action * actions + (action >= 0 ? action % actions : 0);
        seed = sqhoi::synth::ClipSeed(dataset.seed, static_cast<uint64_t>(index));
        if (action < 0) action = index % actions;
      }
      if (action < 0) action = 0;
      if (action >= actions) throw std::runtime_error("--action " + std::to_string(action) + " outside 0.." + std::to_string(actions - 1));
      source = std::make_unique<SynthSource>(entry->config, seed, action);
    }
    if (frames <= 0) frames = source->frames();
    const std::string truth = source->labels ? ActionName(cfg, source->labels->action) : "";

    uint8_t* arena = static_cast<uint8_t*>(std::aligned_alloc(64, static_cast<size_t>((plan.arena_bytes + 63) / 64 * 64)));
    if (arena == nullptr) throw std::runtime_error("cannot allocate the arena");
    std::unique_ptr<uint8_t, decltype(&std::free)> arena_owner(arena, &std::free);
    sqhoi::Runtime rt;
    const sqhoi::Status init = rt.Init(plan, arena, plan.arena_bytes);
    if (!init.ok()) throw std::runtime_error("runtime init: " + sqhoi::tools::StatusText(init));
    std::vector<float> joints(static_cast<size_t>(c.frames) * 2 * 21 * 3);
    sqhoi::Result r;
    r.joints = joints.data();
    r.joints_capacity = static_cast<int64_t>(joints.size());

    std::printf("sqhoi-demo: model %s (T %d, %dx%d, arena %lld bytes), clip %s, %d frames%s%s\n", model.c_str(),
                c.frames, c.image_width, c.image_height, static_cast<long long>(plan.arena_bytes), source->describe(),
                frames, truth.empty() ? "" : ", true action: ", truth.c_str());
    std::printf("%5s %5s  %-24s %-9s %-11s %8s %8s %7s %8s %6s\n", "frame", "valid", "action", "verb", "noun",
                "push ms", "infer ms", "geo ms", "wrist mm", "pen mm");
    if (!overlay_dir.empty()) std::filesystem::create_directories(overlay_dir);
    std::vector<double> push_ms, infer_ms, geo_ms;
    std::vector<cv::Mat> strip;
    const int stride = std::max(1, frames / 8);
    std::vector<uint8_t> rgb;
    for (int f = 0; f < frames; ++f) {
      if (!source->next(&rgb)) {
        if (f == 0) throw std::runtime_error(std::string("no frames in ") + source->describe());
        std::printf("(the clip ends after %d frames)\n", f);
        frames = f;
        break;
      }
      const auto t0 = std::chrono::steady_clock::now();
      const sqhoi::Status sp = rt.push_frame({rgb.data(), c.image_width, c.image_height, int64_t{c.image_width} * 3,
                                              sqhoi::PixelFormat::kRGB8});
      const auto t1 = std::chrono::steady_clock::now();
      const sqhoi::Status si = sp.ok() ? rt.infer(&r) : sp;
      const auto t2 = std::chrono::steady_clock::now();
      if (!si.ok()) throw std::runtime_error("frame " + std::to_string(f) + ": " + sqhoi::tools::StatusText(si));
      push_ms.push_back(Ms(t1 - t0));
      infer_ms.push_back(Ms(t2 - t1));
      const std::string predicted = ActionName(cfg, r.action);
      const float* newest = joints.data() + static_cast<size_t>(r.frames - 1) * 2 * 21 * 3;
      const float* wrist = newest + 21 * 3;  // right hand
      // Hand-object geometry of the newest frame only (contacts, penetration, 5 mm voxel
      // intersection volume), timed on its own: Result::hand_object would do every present frame.
      sqhoi::geometry::HandObjectGeometry newest_geometry;
      const sqhoi::geometry::HandObjectGeometry* geo = nullptr;
      const auto g0 = std::chrono::steady_clock::now();
      sqhoi::geometry::Superquadric object;
      if (sqhoi::geometry::superquadric_from_theta(r.theta, &object).ok()) {
        float hands[2][sqhoi::geometry::kHandKeypoints][3];
        std::copy_n(newest, 2 * 21 * 3, &hands[0][0][0]);
        if (sqhoi::geometry::measure_hand_object(object, hands, {}, &newest_geometry).ok()) geo = &newest_geometry;
      }
      geo_ms.push_back(Ms(std::chrono::steady_clock::now() - g0));
      std::printf("%5d %5d  %-24s %-9s %-11s %8.2f %8.2f %7.2f %8.1f %6.1f\n", f, r.frames, predicted.c_str(),
                  Name(cfg.verbs, r.verb).c_str(), Name(cfg.nouns, r.noun).c_str(), push_ms.back(), infer_ms.back(),
                  geo_ms.back(), std::sqrt(wrist[0] * wrist[0] + wrist[1] * wrist[1] + wrist[2] * wrist[2]),
                  geo ? geo->max_penetration_mm : 0.0f);
      if (!overlay_dir.empty()) {
        const cv::Mat img = DrawOverlay(rgb.data(), c.image_width, c.image_height, overlay_scale, r, newest, geo,
                                        source->labels ? &source->labels->camera : nullptr, predicted, truth);
        char name[32];
        std::snprintf(name, sizeof name, "frame_%03d.png", f);
        const std::string path = (std::filesystem::path(overlay_dir) / name).string();
        if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write overlay " + path);
        if (f % stride == stride - 1) strip.push_back(img);
      }
    }
    std::printf("latency over %d frames: push_frame p50 %.3f p90 %.3f max %.3f ms; infer p50 %.3f p90 %.3f max %.3f ms; "
                "newest-frame geometry p50 %.3f ms\n",
                frames, Percentile(push_ms, 0.5), Percentile(push_ms, 0.9), Percentile(push_ms, 1.0),
                Percentile(infer_ms, 0.5), Percentile(infer_ms, 0.9), Percentile(infer_ms, 1.0), Percentile(geo_ms, 0.5));
    std::printf("final: %s%s%s; theta e1 %.3f e2 %.3f a (%.4f %.4f %.4f) m, t (%.3f %.3f %.3f) m\n",
                ActionName(cfg, r.action).c_str(), truth.empty() ? "" : ", true ", truth.c_str(), r.theta[0],
                r.theta[1], r.theta[2], r.theta[3], r.theta[4], r.theta[8], r.theta[9], r.theta[10]);
    if (source->labels) {
      const auto& t = source->labels->theta;
      std::printf("true theta: e1 %.3f e2 %.3f a (%.4f %.4f %.4f) m, t (%.3f %.3f %.3f) m\n", t[0], t[1], t[2], t[3],
                  t[4], t[8], t[9], t[10]);
    }
    if (!overlay_dir.empty()) {
      cv::Mat row;
      cv::hconcat(strip, row);
      const std::string strip_path = (std::filesystem::path(overlay_dir) / "strip.png").string();
      const std::string plot_path = (std::filesystem::path(overlay_dir) / "latency.png").string();
      if (!cv::imwrite(strip_path, row)) throw std::runtime_error("cannot write " + strip_path);
      WriteLatencyPlot(plot_path, push_ms, infer_ms);
      std::printf("overlays: %s/frame_000.png .. frame_%03d.png, %s, %s\n", overlay_dir.c_str(), frames - 1,
                  strip_path.c_str(), plot_path.c_str());
    }
    return 0;
  } catch (const std::exception& ex) {
    std::cerr << "sqhoi-demo: " << ex.what() << "\n";
    return 2;
  }
}
