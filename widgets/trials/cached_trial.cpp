#include "trials/cached_trial.hpp"

#include <QString>
#include <algorithm>
#include <limits>

namespace rrf::gui {

CachedTrial::CachedTrial(const TrialStore& store, TrialId id) : data_(loadTrial(store, id)) {
  for (const EngineSample& s : data_.samples)
    for (std::size_t j = 0; j < kJointCount; ++j) enabled_[j] = enabled_[j] || s.axes[j].enabled != 0;
}

QString CachedTrial::label() const {
  return QStringLiteral("#%1 %2").arg(id().value).arg(QString::fromStdString(data_.meta.controller));
}

std::shared_ptr<const SignalBuffer> CachedTrial::signal(Joint joint, PlotChannel channel) const {
  auto& slot = signals_[jointIndex(joint) * kPlotChannelCount + static_cast<std::size_t>(channel)];
  if (!slot) {
    auto buffer = std::make_shared<SignalBuffer>(std::max<std::size_t>(1, data_.samples.size()));
    const std::size_t j = jointIndex(joint);
    double last_t = -std::numeric_limits<double>::infinity();
    for (const EngineSample& s : data_.samples) {
      // Only the trial's running part has a trial time (t_s is 0 before the start); the buffer needs
      // non-decreasing times, which the running part has (t_s = cycles since the start x period).
      if (s.t_s < last_t) continue;
      buffer->append(s.t_s, PlotDataModel::valueOf(s.axes[j], channel));
      last_t = s.t_s;
    }
    slot = std::move(buffer);
  }
  return slot;
}

const GaitCycleSet& CachedTrial::gaitCycles(std::size_t grid_points) const {
  if (!cycles_ || cycles_grid_ != grid_points) {
    cycles_ = trialGaitCycles(data_, grid_points);
    cycles_grid_ = grid_points;
  }
  return *cycles_;
}

rrf::LoadedTrial CachedTrial::lend() {
  for (Joint j : kAllJoints)
    for (PlotChannel c : {PlotChannel::Angle, PlotChannel::RefAngle, PlotChannel::Error}) (void)signal(j, c);
  (void)gaitCycles();
  return std::move(data_);
}

void CachedTrial::giveBack(rrf::LoadedTrial&& data) { data_ = std::move(data); }

std::shared_ptr<CachedTrial> TrialCache::get(const TrialStore& store, TrialId id) {
  const auto it = std::find_if(entries_.begin(), entries_.end(), [id](const auto& e) { return e->id() == id; });
  if (it != entries_.end()) {
    auto hit = *it;
    entries_.erase(it);
    entries_.push_front(hit);
    return hit;
  }
  auto loaded = std::make_shared<CachedTrial>(store, id);
  entries_.push_front(loaded);
  while (entries_.size() > capacity_) entries_.pop_back();
  return loaded;
}

void TrialCache::forget(TrialId id) {
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(), [id](const auto& e) { return e->id() == id; }),
                 entries_.end());
}

}  // namespace rrf::gui
