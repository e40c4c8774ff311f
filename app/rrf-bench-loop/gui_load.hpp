#pragma once
// rrf-bench-loop --gui-load: what the workbench's live plots cost the engine. One process runs the
// workbench's session (WorkbenchSession: the engine on its real-time thread over the chosen rig, the
// hub, the plot data) and a QApplication on the offscreen platform; first the engine alone for N
// seconds (the GUI thread only pumps the hub every 30 ms, so the sample queue is drained as in the
// workbench), then with the five live plots of the Live tab refreshed and painted every 30 ms, the
// workbench's frame rate. Prints, for each half: missed deadlines per minute, wake-up latency
// p50/p99/p99.9/max, cycle compute p99, and their ratios (with load / alone).
#include <string>

#include "thread_knobs.hpp"

namespace rrf::bench {

struct GuiLoadOptions {
  double rate_hz = 1000.0;
  double seconds = 10.0;        // per half
  std::string rig = "virtual";  // as rrf-workbench --rig: virtual (its default), twin
  bool trial = false;           // arm and start a trial (the paper's sine) instead of idling
  bool json = false;
  bool show_plots = true;  // the plots are on the (offscreen) screen, as in the workbench
  bool grab = false;       // also grab() the Live tab into a pixmap every frame (a second full paint)
  ThreadKnobs knobs;       // scheduling changes applied before the first half, for both halves
};

// Runs both halves and prints the figures; returns the process exit code (2: bad options or no rig).
int runGuiLoad(const GuiLoadOptions& options, int argc, char** argv);

}  // namespace rrf::bench
