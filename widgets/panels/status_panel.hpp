#pragma once
// What the operator must see at a glance: engine and safety state with the last trip's reason, the
// loop's rate, latency p99 and overruns, samples dropped, and the real-time setup warning.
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

 private:
  Engine& engine_;
  QLabel* state_;
  QLabel* trip_;
  QLabel* loop_;
  QLabel* drops_;
  QLabel* rt_;
  QLabel* overrun_warning_;
  // (time ms, overrun count) once a second, for the last ten seconds.
  std::deque<std::pair<qint64, std::uint64_t>> overrun_history_;
  QElapsedTimer clock_;
  std::uint64_t recent_overruns_ = 0;
};

// Human text for a trip: what, where, when and the values, in display units.
QString describeTrip(const TripRecord& t);

}  // namespace rrf::gui
