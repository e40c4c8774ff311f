#pragma once
// rrf-workbench's main window: live plots in the centre ("Live" tab) beside the Trials view ("Trials"
// tab), panels in docks (operate, trial info, gains, profile, status, events), an E-stop that is always
// visible and bound to Esc. One timer at 30 frames per second moves the engine's samples and events
// into the plot data, the event log and the trial recorder, and replots; nothing is done per sample.
//
// Every trial started from Operate is recorded into the workspace (File > Open workspace...; by
// default <AppDataLocation>/workspace.rrfw) with the Trial info panel's operator, footwear, tags and
// notes; a recording failure stops the trial and is shown (event log, status bar, a message box).
//
// The lab store: File > Sync to lab store... (and Sync... in the Trials view) pushes the workspace's
// finished trials (lab_sync_dialog.hpp); File > Connect to lab store... opens a separate window that
// browses it (lab_store_dialog.hpp, lab_store_window.hpp). Recording stays in the local workspace.
#include <QByteArray>
#include <QMainWindow>
#include <QPointer>
#include <QTimer>
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "trial/trial_metadata.hpp"
#include "trials/trial_recording.hpp"
#include "trials/workspace.hpp"
#include "window/workbench_session.hpp"

class QAction;
class QDockWidget;
class QDoubleSpinBox;
class QGridLayout;
class QListWidget;
class QMessageBox;
class QPushButton;
class QTabWidget;

namespace rrf::gui {

class ControlPanel;
class DurabilityView;
class EStopGuard;
class GainsPanel;
class LabStoreDialog;
class LabSyncDialog;
class LivePlot;
class ProfilePanel;
class RigStatusPanel;
class StatusPanel;
class TrialInfoPanel;
class TrialsView;

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  // resources_dir: the shipped profiles and presets.
  // The workspace opened is workspace_path, or the default one when it is empty; one that cannot be
  // opened leaves the window without a workspace (trials run unrecorded) and says why.
  MainWindow(WorkbenchSession& session, const QString& resources_dir, QWidget* parent = nullptr);
  MainWindow(WorkbenchSession& session, const QString& resources_dir, const QString& workspace_path,
             const TrialStoreOptions& store_options = {}, QWidget* parent = nullptr);
  ~MainWindow() override;

  // One frame: pump samples, replot, refresh panels, log events. Called by the 30 Hz timer (and tests).
  void frame();
  void eStop();
  std::uint64_t framesDrawn() const noexcept { return frames_; }
  bool saveScreenshot(const QString& png_path);
  // Opens another workspace (refused while a trial records). Returns the error (also shown).
  std::optional<QString> openWorkspace(const QString& path);
  // Creates a workspace at a path where no file is yet and opens it (File > New workspace...).
  std::optional<QString> newWorkspace(const QString& path);
  // File > Sync to lab store...: shows the sync dialog (not modal; made on first use) and returns it.
  LabSyncDialog* openSyncDialog();
  // File > Connect to lab store...: shows the connect dialog (not modal) and returns it.
  LabStoreDialog* openLabStoreDialog();
  LabSyncDialog* syncDialog() const { return sync_dialog_; }
  LabStoreDialog* labStoreDialog() const { return lab_dialog_; }
  // View > Reset layout: the docks, toolbar and plots as on the first start.
  void resetLayout();
  // Shows the Live or the Trials tab.
  void showTrialsView(bool trials);
  // What the record of the next trial says beyond the engine configuration.
  TrialContext trialContext() const;

  ControlPanel* controlPanel() const { return control_; }
  GainsPanel* gainsPanel() const { return gains_; }
  ProfilePanel* profilePanel() const { return profile_; }
  StatusPanel* statusPanel() const { return status_; }
  RigStatusPanel* rigStatusPanel() const { return rig_status_; }
  // Runs on another rig (0 twin, 1 virtual CAN, 2 SocketCAN on iface) without a restart: plots, gains,
  // profile, workspace and recorder stay. Refused while a trial is active; a rig that cannot be built
  // leaves the old one; one that does not come up is kept, not active, with the reason in the event
  // log. True when the new rig runs and is up.
  bool switchRigTo(int rig_index, const QString& iface = {});
  // Rig > Record CAN traffic: start (false and the reason in the event log when the file cannot be
  // written) and stop a candump -L recording of the CAN rig's traffic.
  bool startCanLog(const QString& file);
  void stopCanLog();
  // Tests: the file Record CAN traffic uses instead of asking.
  void setCanLogPathForTests(const QString& file) { can_log_path_override_ = file; }
  const std::array<LivePlot*, 5>& plots() const { return plots_; }
  QListWidget* eventLog() const { return events_; }
  QAction* eStopAction() const { return estop_; }
  QPushButton* eStopButton() const { return estop_button_; }
  EStopGuard* eStopGuard() const { return estop_guard_; }
  const std::array<QAction*, 5>& plotActions() const { return plot_actions_; }
  // Armed, running, stopping, or a trial still being written.
  bool trialActive() const;
  TrialInfoPanel* trialInfoPanel() const { return trial_info_; }
  TrialsView* trialsView() const { return trials_; }
  // The Durability tab (durability/durability_view.hpp).
  DurabilityView* durabilityView() const { return durability_; }
  Workspace& workspace() { return workspace_; }
  TrialRecording& recording() { return *recording_; }
  QTabWidget* centralTabs() const { return tabs_; }
  // The last message shown about the workspace or the recording (empty when none).
  QString lastWorkspaceMessage() const { return workspace_message_; }

 protected:
  void closeEvent(QCloseEvent* e) override;

 private:
  void buildPlots();
  void buildDocks(const QString& resources_dir);
  void buildDurabilityTab(const QString& resources_dir);
  void buildToolBar();
  void buildMenus();
  void switchRig(int rig_index);  // asks for the interface of a SocketCAN rig, then switchRigTo
  void bringUpRigAgain();         // Rig > Reconnect drives
  void rigChanged();              // the panels and actions that depend on the rig follow it
  void logEdsReport();            // each configured drive against its EDS, into the event log
  void showCurrentRig();
  void layoutPlots();
  void fitToScreen();
  void showDockTabsInFull();
  void askToQuitDuringTrial();
  void beginQuit();
  void showWorkspaceMessage(const QString& text, bool modal_box);
  void logEvents();
  void restoreSettings();
  void saveSettings();

  WorkbenchSession& session_;
  QString resources_dir_;
  Workspace workspace_;
  std::unique_ptr<TrialRecording> recording_;
  QTimer timer_;
  QTabWidget* tabs_ = nullptr;
  TrialInfoPanel* trial_info_ = nullptr;
  TrialsView* trials_ = nullptr;
  DurabilityView* durability_ = nullptr;
  QString workspace_message_;
  LabSyncDialog* sync_dialog_ = nullptr;
  LabStoreDialog* lab_dialog_ = nullptr;
  std::vector<QDockWidget*> hidden_docks_;  // while the Trials tab is shown
  std::array<LivePlot*, 5> plots_{};
  ControlPanel* control_ = nullptr;
  GainsPanel* gains_ = nullptr;
  ProfilePanel* profile_ = nullptr;
  StatusPanel* status_ = nullptr;
  RigStatusPanel* rig_status_ = nullptr;
  QString can_log_path_override_;
  QListWidget* events_ = nullptr;
  QAction* estop_ = nullptr;
  QPushButton* estop_button_ = nullptr;
  QDockWidget* operate_dock_ = nullptr;
  EStopGuard* estop_guard_ = nullptr;
  QGridLayout* plot_grid_ = nullptr;
  std::array<QAction*, 5> plot_actions_{};
  std::array<QAction*, 3> rig_actions_{};
  QAction* reconnect_action_ = nullptr;
  QAction* record_action_ = nullptr;
  QByteArray default_state_;
  QPointer<QMessageBox> quit_box_;  // the quit question while it is open
  bool quit_confirmed_ = false;
  QAction* pause_ = nullptr;
  QDoubleSpinBox* window_s_ = nullptr;
  std::uint64_t frames_ = 0;
};

}  // namespace rrf::gui
