#pragma once
// One segment of a durability run in the workbench: the TrialRecording filter that puts a
// DurabilityRecorder (footwear/durability_recorder.hpp) between the hub and the trial recorder once the
// segment's trial is begun, as rrf-trial's RecordingFilter does. The segment is registered in the run's
// DurabilityLog when the trial begins (its trial id is known then). A failed log write is kept (the
// view stops the engine and fails the run) instead of leaving the hub's pump.
//
// GUI thread (the thread that pumps the hub).
#include <functional>
#include <memory>
#include <string>

#include "footwear/durability_recorder.hpp"
#include "trials/trial_recording.hpp"

namespace rrf::gui {

class DurabilitySegmentFilter final : public TrialRecording::Filter {
 public:
  // plan.segment is filled when the trial begins. notes: what the trial's record says about the run.
  DurabilitySegmentFilter(const DurabilityProtocol& protocol, const DurabilitySegmentPlan& plan, DurabilityLog& log,
                          std::string notes, std::function<void(const StoredCycle&)> on_cycle);
  ~DurabilitySegmentFilter() override;

  void amendContext(TrialContext& c) override;
  SampleSink& attach(TrialRecorder& recorder, TrialId trial) override;
  void finish() override;

  // Null until the trial is begun.
  DurabilityRecorder* recorder() const noexcept { return rec_.get(); }
  bool attached() const noexcept { return static_cast<bool>(rec_); }
  bool finished() const noexcept { return finished_; }
  const DurabilitySegmentPlan& plan() const noexcept { return plan_; }
  std::optional<TrialId> trial() const noexcept { return trial_; }
  // Why the segment's figures could not be stored (empty when they could).
  std::string error() const;

 private:
  class Guard;
  DurabilityProtocol protocol_;
  DurabilitySegmentPlan plan_;
  DurabilityLog& log_;
  std::string notes_;
  std::function<void(const StoredCycle&)> on_cycle_;
  std::unique_ptr<DurabilityRecorder> rec_;
  std::unique_ptr<Guard> guard_;
  std::optional<TrialId> trial_;
  std::string error_;
  bool finished_ = false;
};

}  // namespace rrf::gui
