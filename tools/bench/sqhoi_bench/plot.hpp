// sqhoi-bench --plot: latency histogram and per-layer bars as a PNG (OpenCV
// drawing). Compiled only into desktop builds (plot.cpp); elsewhere
// plot_stub.cpp reports that the option is missing.
#pragma once

#include <string>

#include "tools/bench/sqhoi_bench/report.hpp"

namespace sqhoi::bench {

extern const bool kPlotAvailable;
// "" on success, else what went wrong.
std::string WritePlot(const std::string& path, const Report& report);

}  // namespace sqhoi::bench
