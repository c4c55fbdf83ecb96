// Builds without OpenCV (cross): no --plot.
#include "tools/bench/sqhoi_bench/plot.hpp"

namespace sqhoi::bench {

const bool kPlotAvailable = false;
std::string WritePlot(const std::string&, const Report&) { return "this build has no OpenCV"; }

}  // namespace sqhoi::bench
