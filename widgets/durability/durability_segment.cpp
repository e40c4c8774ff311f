#include "durability/durability_segment.hpp"

#include <utility>

namespace rrf::gui {

// Forwards to the durability recorder; a log write that fails is kept, not thrown into the hub's pump.
class DurabilitySegmentFilter::Guard final : public SampleSink {
 public:
  explicit Guard(DurabilitySegmentFilter& owner) : owner_(owner) {}
  void onSamples(const EngineSample* s, std::size_t n) override {
    if (!owner_.error_.empty()) return;
    try {
      owner_.rec_->onSamples(s, n);
    } catch (const std::exception& e) {
      owner_.error_ = e.what();
    }
  }
  void onEvents(const EngineEvent* e, std::size_t n) override { owner_.rec_->onEvents(e, n); }

 private:
  DurabilitySegmentFilter& owner_;
};

DurabilitySegmentFilter::DurabilitySegmentFilter(const DurabilityProtocol& protocol, const DurabilitySegmentPlan& plan,
                                                 DurabilityLog& log, std::string notes,
                                                 std::function<void(const StoredCycle&)> on_cycle)
    : protocol_(protocol), plan_(plan), log_(log), notes_(std::move(notes)), on_cycle_(std::move(on_cycle)) {}

DurabilitySegmentFilter::~DurabilitySegmentFilter() = default;

void DurabilitySegmentFilter::amendContext(TrialContext& c) {
  c.tags.push_back("durability");
  c.notes = (c.notes.empty() ? "" : c.notes + "; ") + notes_;
}

SampleSink& DurabilitySegmentFilter::attach(TrialRecorder& recorder, TrialId trial) {
  trial_ = trial;
  guard_ = std::make_unique<Guard>(*this);
  try {
    plan_.segment = log_.beginSegment(plan_.run, trial, plan_.first_cycle);
    rec_ = std::make_unique<DurabilityRecorder>(protocol_, plan_, log_, &recorder);
    if (on_cycle_) rec_->setCycleObserver(on_cycle_);
  } catch (const std::exception& e) {
    error_ = e.what();
    rec_.reset();
    return recorder;  // the trial is recorded whole; the view stops it and fails the run
  }
  return *guard_;
}

void DurabilitySegmentFilter::finish() {
  finished_ = true;
  if (!rec_) return;
  try {
    rec_->finish();
  } catch (const std::exception& e) {
    if (error_.empty()) error_ = e.what();
  }
}

std::string DurabilitySegmentFilter::error() const {
  if (!error_.empty()) return error_;
  return rec_ ? rec_->logError() : std::string();
}

}  // namespace rrf::gui
