#pragma once
// Operating the rig: which rig, arm / start / stop / reset, the position law, the CCM friction
// compensation and the control mode. Every action goes through the engine's validated calls; a refusal
// is shown with its reason. The friction compensation (control/ccm_friction_observer.hpp) is switched
// and its gain set for both joints at once, through the parameter mailbox, during a trial too (the
// engine ramps it in and out over its blend time); its model stays the engine's (the session sets it).
#include <QWidget>
#include <functional>
#include <optional>

#include "engine/engine.hpp"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;

namespace rrf::gui {

class ControlPanel : public QWidget {
  Q_OBJECT
 public:
  explicit ControlPanel(Engine& engine, QWidget* parent = nullptr);

  // The rig this session runs on (index: 0 in-process twin, 1 twin over virtual CAN, 2 SocketCAN), shown
  // in the rig selector; choosing another emits rigRequested (the window restarts on it).
  void setRigChoice(int index, const QString& description);
  // Asked before Arm: a reason not to arm (e.g. the CAN drives are not up yet), or nothing.
  void setArmGuard(std::function<std::optional<QString>()> guard) { arm_guard_ = std::move(guard); }
  void setLengthStop(std::function<std::optional<std::string>()> stop) { length_stop_ = std::move(stop); }

  // Follows the engine's state (enables what makes sense); called by the window's timer.
  void refresh();
  QString lastError() const;

  QPushButton* armButton() const { return arm_; }
  QPushButton* startButton() const { return start_; }
  QPushButton* stopButton() const { return stop_; }
  QPushButton* resetButton() const { return reset_; }
  QComboBox* lawBox() const { return law_; }
  QComboBox* modeBox() const { return mode_; }
  QCheckBox* frictionBox() const { return friction_; }
  QDoubleSpinBox* frictionGainBox() const { return friction_gain_; }
  // The trial's planned length in seconds (0: until stopped). When a running trial reaches it, the
  // panel emits lengthReached and stops it with the length stop (by default Engine::stop; the window's
  // records the trial as completed).
  QDoubleSpinBox* lengthBox() const { return length_; }
  void setLengthS(double s);
  // Seconds since the running trial started (0 when none runs).
  double trialTimeS() const;

 Q_SIGNALS:
  void errorShown(const QString& message);
  void rigRequested(int index);
  // The running trial reached its planned length; the stop follows at once.
  void lengthReached();

 private:
  void show(const std::optional<std::string>& refusal);
  // Sends the friction compensation as the two controls stand; on a refusal they go back to what the
  // engine has.
  void applyFriction();
  void showFrictionFromEngine();

  Engine& engine_;
  QComboBox* rig_;
  QPushButton* arm_;
  QPushButton* start_;
  QPushButton* stop_;
  QPushButton* reset_;
  QComboBox* law_;
  QComboBox* mode_;
  QCheckBox* friction_;
  QDoubleSpinBox* friction_gain_;
  QDoubleSpinBox* length_;
  QLabel* progress_;
  QLabel* error_;
  std::optional<std::uint64_t> running_since_cycle_;
  std::uint64_t last_cycle_ = 0;
  bool length_stop_sent_ = false;
  std::uint64_t shown_trip_cycle_ = ~std::uint64_t{0};  // the trip whose reason the panel shows
  std::function<std::optional<QString>()> arm_guard_;
  std::function<std::optional<std::string>()> length_stop_;
};

}  // namespace rrf::gui
