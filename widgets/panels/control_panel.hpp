#pragma once
// Operating the rig: which rig, arm / start / stop / reset, the position law and the control mode.
// Every action goes through the engine's validated calls; a refusal is shown with its reason.
#include <QWidget>
#include <functional>
#include <optional>

#include "engine/engine.hpp"

class QComboBox;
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

  // Follows the engine's state (enables what makes sense); called by the window's timer.
  void refresh();
  QString lastError() const;

  QPushButton* armButton() const { return arm_; }
  QPushButton* startButton() const { return start_; }
  QPushButton* stopButton() const { return stop_; }
  QPushButton* resetButton() const { return reset_; }
  QComboBox* lawBox() const { return law_; }
  QComboBox* modeBox() const { return mode_; }

 Q_SIGNALS:
  void errorShown(const QString& message);
  void rigRequested(int index);

 private:
  void show(const std::optional<std::string>& refusal);

  Engine& engine_;
  QComboBox* rig_;
  QPushButton* arm_;
  QPushButton* start_;
  QPushButton* stop_;
  QPushButton* reset_;
  QComboBox* law_;
  QComboBox* mode_;
  QLabel* error_;
  std::function<std::optional<QString>()> arm_guard_;
};

}  // namespace rrf::gui
