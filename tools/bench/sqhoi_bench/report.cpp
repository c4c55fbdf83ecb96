#include "tools/bench/sqhoi_bench/report.hpp"

#include <cstdio>
#include <map>

namespace sqhoi::bench {
namespace {

std::string Format(const char* fmt, auto... args) {
  char buf[512];
  std::snprintf(buf, sizeof(buf), fmt, args...);
  return buf;
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      out += Format("\\u%04x", c);
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string Num(double v) { return Format("%.6g", v); }

std::string StatsJson(const Stats& s) {
  return "{\"p50\": " + Num(s.p50) + ", \"p90\": " + Num(s.p90) + ", \"p99\": " + Num(s.p99) + ", \"max\": " +
         Num(s.max) + ", \"mean\": " + Num(s.mean) + "}";
}

const char* PlanName(bool clip_plan) { return clip_plan ? "clip" : "frame"; }

}  // namespace

void FillLayers(const Plan& plan, const OpProfiler& profiler, int32_t valid, Report* report) {
  for (bool clip : {false, true}) {
    const Table<Op>& ops = clip ? plan.clip_ops : plan.frame_ops;
    std::map<std::string, KindRow> kinds;
    std::vector<std::string> order;
    for (int32_t i = 0; i < ops.size; ++i) {
      LayerRow row;
      row.clip_plan = clip;
      row.index = i;
      row.name = PlanName(plan, ops[i].name);
      row.kind = OpKindName(ops[i].kind);
      row.macs = OpMacs(plan, ops[i], clip ? valid : 0);
      row.ms_p50 = Summarize(profiler.wall(clip)[static_cast<size_t>(i)]).p50;
      row.cpu_ms_p50 = Summarize(profiler.cpu(clip)[static_cast<size_t>(i)]).p50;
      KindRow& k = kinds[row.kind];
      if (k.ops == 0) order.push_back(row.kind);
      k.clip_plan = clip, k.kind = row.kind, ++k.ops, k.macs += row.macs;
      k.ms_p50 += row.ms_p50, k.cpu_ms_p50 += row.cpu_ms_p50;
      report->layers.push_back(row);
    }
    for (const std::string& kind : order) report->kinds.push_back(kinds[kind]);
  }
}

std::string ToJson(const Report& r) {
  std::string j = "{\n";
  j += "  \"tool\": \"sqhoi-bench\",\n  \"schema\": 1,\n";
  j += "  \"model\": " + Quote(r.model) + ",\n  \"variant\": " + Quote(r.variant) + ",\n";
  j += Format("  \"threads\": %d,\n  \"frames\": %d,\n  \"warmup\": %d,\n", r.threads, r.frames, r.warmup);
  j += "  \"package\": " + Quote(r.package) + ",\n  \"target\": " + Quote(r.target) + ",\n";
  j += Format("  \"packed_weights_bytes\": %lld,\n", static_cast<long long>(r.packed_weights_bytes));
  j += Format("  \"image\": {\"width\": %d, \"height\": %d},\n", r.image_width, r.image_height);
  j += Format("  \"clip_frames\": %d,\n  \"valid_frames\": %d,\n", r.clip_frames, r.valid_frames);
  j += Format("  \"arena_bytes\": %lld,\n  \"weights_bytes\": %lld,\n", static_cast<long long>(r.arena_bytes),
              static_cast<long long>(r.weights_bytes));
  j += "  \"push_frame_ms\": " + StatsJson(r.push_frame_ms) + ",\n";
  j += "  \"infer_ms\": " + StatsJson(r.infer_ms) + ",\n";
  j += "  \"push_frame_cpu_ms\": " + StatsJson(r.push_frame_cpu_ms) + ",\n";
  j += "  \"infer_cpu_ms\": " + StatsJson(r.infer_cpu_ms) + ",\n";
  j += Format("  \"frame_macs\": %lld,\n  \"clip_macs\": %lld,\n", static_cast<long long>(r.frame_macs),
              static_cast<long long>(r.clip_macs));
  j += "  \"push_frame_gmacs_per_s\": " + Num(r.Gmacs(r.frame_macs, r.push_frame_ms.p50)) + ",\n";
  j += "  \"infer_gmacs_per_s\": " + Num(r.Gmacs(r.clip_macs, r.infer_ms.p50)) + ",\n";
  j += "  \"push_frame_fraction_of_peak\": " + Num(r.FractionOfPeak(r.frame_macs, r.push_frame_cpu_ms.p50)) + ",\n";
  j += "  \"infer_fraction_of_peak\": " + Num(r.FractionOfPeak(r.clip_macs, r.infer_cpu_ms.p50)) + ",\n";
  j += "  \"peak\": {\"kernel\": " + Quote(r.peak.kernel) + ", \"gmacs_per_s\": " + Num(r.peak.gmacs_per_s) + "},\n";
  j += "  \"layers\": [\n";
  for (size_t i = 0; i < r.layers.size(); ++i) {
    const LayerRow& l = r.layers[i];
    j += Format("    {\"plan\": \"%s\", \"index\": %d, \"name\": ", PlanName(l.clip_plan), l.index) + Quote(l.name) +
         ", \"kind\": " + Quote(l.kind) + Format(", \"macs\": %lld", static_cast<long long>(l.macs)) +
         ", \"ms_p50\": " + Num(l.ms_p50) + ", \"cpu_ms_p50\": " + Num(l.cpu_ms_p50) +
         ", \"gmacs_per_s\": " + Num(r.Gmacs(l.macs, l.ms_p50)) +
         ", \"fraction_of_peak\": " + Num(r.FractionOfPeak(l.macs, l.cpu_ms_p50)) + "}" +
         (i + 1 < r.layers.size() ? ",\n" : "\n");
  }
  j += "  ],\n  \"kinds\": [\n";
  for (size_t i = 0; i < r.kinds.size(); ++i) {
    const KindRow& k = r.kinds[i];
    j += Format("    {\"plan\": \"%s\", \"kind\": ", PlanName(k.clip_plan)) + Quote(k.kind) +
         Format(", \"ops\": %d, \"macs\": %lld", k.ops, static_cast<long long>(k.macs)) + ", \"ms_p50\": " +
         Num(k.ms_p50) + ", \"cpu_ms_p50\": " + Num(k.cpu_ms_p50) + ", \"gmacs_per_s\": " +
         Num(r.Gmacs(k.macs, k.ms_p50)) + ", \"fraction_of_peak\": " + Num(r.FractionOfPeak(k.macs, k.cpu_ms_p50)) +
         "}" + (i + 1 < r.kinds.size() ? ",\n" : "\n");
  }
  j += "  ]\n}\n";
  return j;
}

std::string ToText(const Report& r) {
  std::string t;
  t += Format("sqhoi-bench: model %s, variant %s, %d thread(s), %d frames (+%d warm-up), %dx%d, T %d, valid %d\n",
              r.model.c_str(), r.variant.c_str(), r.threads, r.frames, r.warmup, r.image_width, r.image_height,
              r.clip_frames, r.valid_frames);
  t += Format("package %s (target %s): arena %lld bytes, weights %lld bytes (%lld of them packed), no other buffer\n",
              r.package.c_str(), r.target.c_str(), static_cast<long long>(r.arena_bytes),
              static_cast<long long>(r.weights_bytes), static_cast<long long>(r.packed_weights_bytes));
  t += Format("peak (%s): %.1f GMAC/s per core\n", r.peak.kernel, r.peak.gmacs_per_s);
  t += "              p50 ms    p90 ms    p99 ms    max ms  cpu p50 ms    GMAC  GMAC/s  of peak\n";
  const auto line = [&](const char* what, const Stats& s, const Stats& cpu, int64_t macs) {
    t += Format("%-11s %8.3f  %8.3f  %8.3f  %8.3f  %10.3f  %6.3f  %6.1f  %6.1f%%\n", what, s.p50, s.p90, s.p99, s.max,
                cpu.p50, static_cast<double>(macs) * 1e-9, r.Gmacs(macs, s.p50),
                100 * r.FractionOfPeak(macs, cpu.p50));
  };
  line("push_frame", r.push_frame_ms, r.push_frame_cpu_ms, r.frame_macs);
  line("infer", r.infer_ms, r.infer_cpu_ms, r.clip_macs);
  t += "\nper op kind (sum of per-layer medians)\nplan   kind         ops     MMAC    p50 ms  cpu p50 ms  GMAC/s  of peak\n";
  for (const KindRow& k : r.kinds)
    t += Format("%-6s %-11s %4d %8.1f  %8.3f  %10.3f  %6.1f  %6.1f%%\n", PlanName(k.clip_plan), k.kind.c_str(), k.ops,
                static_cast<double>(k.macs) * 1e-6, k.ms_p50, k.cpu_ms_p50, r.Gmacs(k.macs, k.ms_p50),
                100 * r.FractionOfPeak(k.macs, k.cpu_ms_p50));
  t += "\nper layer (median over frames)\nplan   #    kind        name                                        MMAC    p50 ms  "
       "GMAC/s  of peak\n";
  for (const LayerRow& l : r.layers)
    t += Format("%-6s %-4d %-11s %-40.40s %8.2f  %8.4f  %6.1f  %6.1f%%\n", PlanName(l.clip_plan), l.index,
                l.kind.c_str(), l.name.c_str(), static_cast<double>(l.macs) * 1e-6, l.ms_p50, r.Gmacs(l.macs, l.ms_p50),
                100 * r.FractionOfPeak(l.macs, l.cpu_ms_p50));
  return t;
}

}  // namespace sqhoi::bench
