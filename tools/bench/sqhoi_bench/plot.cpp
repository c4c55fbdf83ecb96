#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <map>

#include "tools/bench/sqhoi_bench/plot.hpp"

namespace sqhoi::bench {
namespace {

const cv::Scalar kText(30, 30, 30), kAxis(120, 120, 120);

void Label(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, kText, 1, cv::LINE_AA);
}

std::string Ms(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), v < 10 ? "%.2f ms" : "%.1f ms", v);
  return buf;
}

// Histogram of `samples` (ms) in the rectangle `box`.
void Histogram(cv::Mat& img, cv::Rect box, const std::vector<double>& samples, const std::string& title,
               cv::Scalar color) {
  Label(img, title, {box.x, box.y - 8}, 0.5);
  cv::rectangle(img, box, kAxis);
  if (samples.empty()) return;
  const double lo = *std::min_element(samples.begin(), samples.end());
  const double hi = std::max(*std::max_element(samples.begin(), samples.end()), lo * 1.001 + 1e-6);
  const int bins = 30;
  std::vector<int> count(bins, 0);
  for (double v : samples) ++count[static_cast<size_t>(std::min(bins - 1, static_cast<int>((v - lo) / (hi - lo) * bins)))];
  const int top = *std::max_element(count.begin(), count.end());
  for (int b = 0; b < bins; ++b) {
    const int x0 = box.x + box.width * b / bins, x1 = box.x + box.width * (b + 1) / bins - 1;
    const int bar = box.height * count[static_cast<size_t>(b)] / std::max(top, 1);
    cv::rectangle(img, cv::Point(x0, box.y + box.height - bar), cv::Point(x1, box.y + box.height), color, cv::FILLED);
  }
  Label(img, Ms(lo), {box.x, box.y + box.height + 16});
  Label(img, Ms(hi), {box.x + box.width - 60, box.y + box.height + 16});
  Label(img, "max count " + std::to_string(top), {box.x + 4, box.y + 16});
}

}  // namespace

const bool kPlotAvailable = true;

std::string WritePlot(const std::string& path, const Report& r) {
  const int width = 1200, height = 760;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  Label(img, "sqhoi-bench " + r.model + " / " + r.variant + ": " + std::to_string(r.frames) + " frames", {20, 24}, 0.6);
  Histogram(img, {40, 60, 520, 200}, r.push_frame_samples.kept(), "push_frame latency (p50 " + Ms(r.push_frame_ms.p50) + ")",
            cv::Scalar(200, 120, 40));
  Histogram(img, {640, 60, 520, 200}, r.infer_samples.kept(), "infer latency (p50 " + Ms(r.infer_ms.p50) + ")",
            cv::Scalar(40, 140, 220));

  // Per-layer p50 bars in plan order (frame plan, then clip plan), coloured by op kind.
  const cv::Scalar palette[] = {{200, 120, 40}, {40, 140, 220}, {60, 170, 60}, {160, 60, 160}, {40, 40, 200},
                                {150, 150, 30}, {120, 80, 40},  {90, 90, 90},  {30, 200, 200}};
  std::map<std::string, cv::Scalar> colors;
  for (const LayerRow& l : r.layers)
    if (!colors.count(l.kind)) colors[l.kind] = palette[colors.size() % 9];
  const cv::Rect box(40, 330, 1120, 330);
  Label(img, "per-layer p50 (frame plan | clip plan)", {box.x, box.y - 8}, 0.5);
  cv::rectangle(img, box, kAxis);
  double top = 0;
  for (const LayerRow& l : r.layers) top = std::max(top, l.ms_p50);
  const int n = static_cast<int>(r.layers.size());
  for (int i = 0; i < n; ++i) {
    const LayerRow& l = r.layers[static_cast<size_t>(i)];
    const int x0 = box.x + box.width * i / n, x1 = std::max(x0, box.x + box.width * (i + 1) / n - 1);
    const int bar = top > 0 ? static_cast<int>(box.height * l.ms_p50 / top) : 0;
    cv::rectangle(img, cv::Point(x0, box.y + box.height - bar), cv::Point(x1, box.y + box.height), colors[l.kind],
                  cv::FILLED);
    if (i > 0 && l.clip_plan && !r.layers[static_cast<size_t>(i - 1)].clip_plan)
      cv::line(img, cv::Point(x0, box.y), cv::Point(x0, box.y + box.height), kText, 2);
  }
  Label(img, "tallest " + Ms(top), {box.x + 4, box.y + 16});
  int x = box.x;
  for (const auto& [kind, color] : colors) {
    cv::rectangle(img, cv::Rect(x, box.y + box.height + 20, 14, 14), color, cv::FILLED);
    Label(img, kind, {x + 18, box.y + box.height + 32});
    x += 130;
  }
  try {
    if (!cv::imwrite(path, img)) return "cannot write " + path;
  } catch (const cv::Exception& e) {
    return "cannot write " + path + ": " + e.what();
  }
  return "";
}

}  // namespace sqhoi::bench
