#pragma once
// What the operator must see at a glance: engine and safety state with the last trip's reason, the
// loop's rate, latency p99 and overruns, samples dropped, and the real-time setup warning.
#include <QWidget>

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

 private:
  Engine& engine_;
  QLabel* state_;
  QLabel* trip_;
  QLabel* loop_;
  QLabel* drops_;
  QLabel* rt_;
};

// Human text for a trip: what, where, when and the values, in display units.
QString describeTrip(const TripRecord& t);

}  // namespace rrf::gui
