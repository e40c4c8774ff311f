#pragma once
// The Live tab's five plots and their curves, in one place: the workbench's window and the benchmark
// that reproduces its GUI load (rrf-bench-loop --gui-load) draw the same plots.
#include <array>

#include "plot/live_plot.hpp"

namespace rrf::gui {

// Titles, axis titles and curves of: angles vs references, tracking error, torque command, speed limit,
// adaptive estimates.
void addLiveCurves(const std::array<LivePlot*, 5>& plots);

}  // namespace rrf::gui
