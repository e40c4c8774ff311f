#pragma once
// What one workbench window runs: the engine on its real-time thread over a rig (the digital twin by
// default), the hub that serves its samples, and the plot data model all plots read.
#include <QString>
#include <memory>

#include "engine/engine.hpp"
#include "engine/sample_hub.hpp"
#include "plot/plot_data_model.hpp"
#include "twin/twin_params.hpp"

namespace rrf::gui {

struct SessionOptions {
  double rate_hz = 1000.0;
  std::uint64_t seed = 1;
  RigTwinParams twin;
  bool realtime_thread = true;  // false: simulated clock, stepped by the caller (tests)
};

class WorkbenchSession {
 public:
  explicit WorkbenchSession(const SessionOptions& o = {});
  ~WorkbenchSession();

  Engine& engine() { return *engine_; }
  SampleHub& hub() { return *hub_; }
  PlotDataModel& data() { return *data_; }
  // Moves what the engine published into the plots (GUI thread, from the window's timer).
  std::size_t pump() { return hub_->pump(); }

 private:
  std::unique_ptr<Engine> engine_;
  std::unique_ptr<SampleHub> hub_;
  std::unique_ptr<PlotDataModel> data_;
};

}  // namespace rrf::gui
