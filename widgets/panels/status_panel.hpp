#pragma once
// What the operator must see at a glance: engine and safety state with the last trip's reason, the
// loop's rate, latency p99 and overruns, samples dropped, the real-time setup warning, and per joint how
// often the drive's speed limiter cut the torque lately (it should not while a feasible reference is
// tracked: speed_limit_law.hpp).
#include <QElapsedTimer>
#include <QWidget>
#include <deque>
#include <utility>

#include "engine/engine.hpp"

class QLabel;

namespace rrf::gui {

class StatusPanel : public QWidget {
  Q_OBJECT
 public:
  explicit StatusPanel(Engine& engine, QWidget* parent = nullptr);
  void refresh();  // from the window's timer
  QString stateText() const;
  QString tripText() const;
  // Missed deadlines in the last ten seconds, and the warning shown about them (empty when none).
  std::uint64_t recentOverruns() const noexcept { return recent_overruns_; }
  QString overrunWarning() const;
  // "ankle: speed limiter active 0.0 % of the last 10 s" per enabled joint, one line each.
  QString speedLimiterText() const;

 private:
  Engine& engine_;
  QLabel* state_;
  QLabel* trip_;
  QLabel* loop_;
  QLabel* drops_;
  QLabel* rt_;
  QLabel* overrun_warning_;
  QLabel* limiter_;
  // (time ms, overrun count) once a second, for the last ten seconds.
  std::deque<std::pair<qint64, std::uint64_t>> overrun_history_;
  QElapsedTimer clock_;
  std::uint64_t recent_overruns_ = 0;
  // (time ms, counts) once a second, for the last ten seconds.
  std::deque<std::pair<qint64, SpeedLimiterCounts>> limiter_history_;
};

// Human text for a trip: what, where, when and the values, in display units.
QString describeTrip(const TripRecord& t);

}  // namespace rrf::gui
