#pragma once
// One stored trial loaded for viewing: hrec's rrf::LoadedTrial (summary, metadata, every committed
// sample, bit for bit as stored) plus what the views make from it on first use and then keep: one
// complete signal per (joint, channel) over the trial time t_s for the plots (which decimate it when they
// paint; nothing is thinned), and its gait cycles (trial/trial_comparison.hpp trialGaitCycles).
//
// TrialCache keeps the last few loaded trials, so changing the selection does not reload them.
// GUI thread only.
#include <QString>
#include <array>
#include <cstddef>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "common/joint.hpp"
#include "plot/plot_data_model.hpp"
#include "plot/signal_buffer.hpp"
#include "trial/gait_cycles.hpp"
#include "trial/store/trial_store.hpp"
#include "trial/trial_comparison.hpp"

namespace rrf::gui {

class CachedTrial {
 public:
  // Throws TrialStoreError (as the store does).
  CachedTrial(const TrialStore& store, TrialId id);

  TrialId id() const noexcept { return data_.summary.id; }
  const rrf::LoadedTrial& data() const noexcept { return data_; }
  const TrialSummary& summary() const noexcept { return data_.summary; }
  const TrialMeta& meta() const noexcept { return data_.meta; }
  const std::vector<EngineSample>& samples() const noexcept { return data_.samples; }
  // "#3 pid" - how plots and tables name the trial.
  QString label() const;
  // The channel's SI values over t_s, one point per sample.
  std::shared_ptr<const SignalBuffer> signal(Joint joint, PlotChannel channel) const;
  // Whether the joint was enabled in any sample.
  bool jointEnabled(Joint joint) const noexcept { return enabled_[jointIndex(joint)]; }
  // The gait cycles on a grid of grid_points (computed once per grid size).
  const GaitCycleSet& gaitCycles(std::size_t grid_points = 201) const;

  // Lends the loaded trial out (moved, not copied: a 60 s trial is 20 MB) for an API that takes trials
  // by value in a vector (compareLoadedTrials), and takes it back. Between the two nothing else may
  // read this trial. Makes the signals first, so the plots never need the samples while they are out.
  rrf::LoadedTrial lend();
  void giveBack(rrf::LoadedTrial&& data);

 private:
  rrf::LoadedTrial data_;
  std::array<bool, kJointCount> enabled_{};
  mutable std::array<std::shared_ptr<const SignalBuffer>, kJointCount * kPlotChannelCount> signals_{};
  mutable std::optional<GaitCycleSet> cycles_;
  mutable std::size_t cycles_grid_ = 0;
};

class TrialCache {
 public:
  explicit TrialCache(std::size_t capacity = 8) : capacity_(capacity == 0 ? 1 : capacity) {}
  // The loaded trial (from the cache, or loaded now). Throws TrialStoreError.
  std::shared_ptr<CachedTrial> get(const TrialStore& store, TrialId id);
  // Drops a trial (its samples or tags changed).
  void forget(TrialId id);
  void clear() { entries_.clear(); }
  std::size_t size() const noexcept { return entries_.size(); }

 private:
  std::size_t capacity_;
  std::deque<std::shared_ptr<CachedTrial>> entries_;  // most recently used first
};

}  // namespace rrf::gui
