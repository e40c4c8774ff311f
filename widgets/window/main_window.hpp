#pragma once
// rrf-workbench's main window: live plots in the centre, panels in docks (operate, gains, profile,
// status, events), an E-stop that is always visible and bound to Esc. One timer at 30 frames per
// second moves the engine's samples into the plot data and replots; nothing is done per sample.
#include <QMainWindow>
#include <QTimer>
#include <array>
#include <memory>

#include "window/workbench_session.hpp"

class QAction;
class QDoubleSpinBox;
class QListWidget;

namespace rrf::gui {

class ControlPanel;
class GainsPanel;
class LivePlot;
class ProfilePanel;
class StatusPanel;

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  // resources_dir: the shipped profiles and presets.
  MainWindow(WorkbenchSession& session, const QString& resources_dir, QWidget* parent = nullptr);
  ~MainWindow() override;

  // One frame: pump samples, replot, refresh panels, log events. Called by the 30 Hz timer (and tests).
  void frame();
  void eStop();
  std::uint64_t framesDrawn() const noexcept { return frames_; }
  bool saveScreenshot(const QString& png_path);

  ControlPanel* controlPanel() const { return control_; }
  GainsPanel* gainsPanel() const { return gains_; }
  ProfilePanel* profilePanel() const { return profile_; }
  StatusPanel* statusPanel() const { return status_; }
  const std::array<LivePlot*, 5>& plots() const { return plots_; }
  QListWidget* eventLog() const { return events_; }
  QAction* eStopAction() const { return estop_; }

 protected:
  void closeEvent(QCloseEvent* e) override;

 private:
  void buildPlots();
  void buildDocks(const QString& resources_dir);
  void buildToolBar();
  void logEvents();
  void restoreSettings();
  void saveSettings();

  WorkbenchSession& session_;
  QTimer timer_;
  std::array<LivePlot*, 5> plots_{};
  ControlPanel* control_ = nullptr;
  GainsPanel* gains_ = nullptr;
  ProfilePanel* profile_ = nullptr;
  StatusPanel* status_ = nullptr;
  QListWidget* events_ = nullptr;
  QAction* estop_ = nullptr;
  QAction* pause_ = nullptr;
  QDoubleSpinBox* window_s_ = nullptr;
  std::uint64_t frames_ = 0;
};

}  // namespace rrf::gui
