#include "window/main_window.hpp"

#include <QActionGroup>
#include <QApplication>
#include <QCoreApplication>
#include <QDateTime>
#include <QInputDialog>
#include <QLineEdit>

#include <QAction>
#include <QCloseEvent>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QGridLayout>
#include <QGuiApplication>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QScreen>
#include <QScrollArea>
#include <QSettings>
#include <QSignalBlocker>
#include <QSplitter>
#include <QStatusBar>
#include <QTabBar>
#include <QTabWidget>
#include <QToolBar>
#include <QToolButton>

#include "common/version.hpp"
#include "durability/durability_view.hpp"
#include "engine/param_change.hpp"
#include "panels/control_panel.hpp"
#include "panels/gains_panel.hpp"
#include "panels/profile_panel.hpp"
#include "panels/rig_status_panel.hpp"
#include "panels/status_panel.hpp"
#include "plot/live_curves.hpp"
#include "plot/live_plot.hpp"
#include "reference/contact_torque.hpp"
#include "reference/sine_reference.hpp"
#include "trial/store/trial_outcome.hpp"
#include "trials/lab_store_dialog.hpp"
#include "trials/lab_store_window.hpp"
#include "trials/lab_sync_dialog.hpp"
#include "trials/trial_info_panel.hpp"
#include "trials/trials_view.hpp"
#include "window/about_box.hpp"
#include "window/estop_guard.hpp"

namespace rrf::gui {
namespace {

// The saved layout's version: a layout saved with other docks is not restored.
constexpr int kLayoutVersion = 2;
// The side panel's width: the panels are laid out for it (and scroll when the screen is short).
constexpr int kSidePanelWidth = 410;

QString paramKindText(std::uint32_t kind) {
  switch (static_cast<ParamKind>(kind)) {
    case ParamKind::Pid:
      return QObject::tr("PID gains");
    case ParamKind::Adaptive:
      return QObject::tr("adaptive gains");
    case ParamKind::Torque:
      return QObject::tr("torque-loop gains");
    case ParamKind::Law:
      return QObject::tr("position law");
    case ParamKind::Mode:
      return QObject::tr("control mode");
    case ParamKind::Reference:
      return QObject::tr("reference");
    case ParamKind::TorqueReference:
      return QObject::tr("torque reference");
    case ParamKind::Limits:
      return QObject::tr("safety limits");
    case ParamKind::Enabled:
      return QObject::tr("axis enabled");
    case ParamKind::Command:
      return QObject::tr("command (arm/start/stop/reset)");
    case ParamKind::FrictionCompensation:
      return QObject::tr("friction compensation");
  }
  return QObject::tr("kind %1").arg(kind);
}

QString eventText(const EngineEvent& e) {
  const QString joint = QString::fromUtf8(jointName(e.joint).data(), static_cast<int>(jointName(e.joint).size()));
  switch (e.kind) {
    case EventKind::StateChanged:
      return QObject::tr("engine %1").arg(QString::fromUtf8(stateName(static_cast<EngineState>(e.a))));
    case EventKind::ParamsApplied:
      return QObject::tr("applied: %1 (%2)").arg(paramKindText(e.a), joint);
    case EventKind::ParamsRejected:
      return QObject::tr("parameters rejected (%1)").arg(joint);
    case EventKind::ModeSwitched:
      return QObject::tr("mode: %1").arg(QString::fromUtf8(modeName(static_cast<ControlMode>(e.a))));
    case EventKind::GaitPhaseSwitch:
      return QObject::tr("%1: %2 phase").arg(joint, e.a ? QObject::tr("contact") : QObject::tr("swing"));
    case EventKind::Trip:
      return QObject::tr("TRIP: %1").arg(describeTrip(e.trip));
    case EventKind::OverrunsDropped:
      return QObject::tr("%1 samples dropped").arg(e.value);
  }
  return {};
}

}  // namespace

MainWindow::MainWindow(WorkbenchSession& session, const QString& resources_dir, QWidget* parent)
    : MainWindow(session, resources_dir, QString(), TrialStoreOptions{}, parent) {}

MainWindow::MainWindow(WorkbenchSession& session, const QString& resources_dir, const QString& workspace_path,
                       const TrialStoreOptions& store_options, QWidget* parent)
    : QMainWindow(parent), session_(session), resources_dir_(resources_dir) {
  setObjectName(QStringLiteral("RrfWorkbenchMainWindow"));
  const QString ws = workspace_path.isEmpty() ? Workspace::defaultPath() : workspace_path;
  const auto ws_error = workspace_.open(ws, store_options);
  recording_ = std::make_unique<TrialRecording>(session_.engine(), session_.hub(), workspace_);
  recording_->setContextProvider([this] { return trialContext(); });
  buildPlots();
  buildDocks(resources_dir);
  buildDurabilityTab(resources_dir);
  buildToolBar();
  buildMenus();
  rigChanged();
  if (!session_.bringUpFailure().empty())
    events_->addItem(tr("Rig: %1").arg(QString::fromStdString(session_.bringUpFailure())));
  logEdsReport();
  restoreSettings();
  connect(recording_.get(), &TrialRecording::recordingFailed, this,
          [this](const QString& message) { showWorkspaceMessage(message, true); });
  connect(recording_.get(), &TrialRecording::trialStarted, this, [this](TrialId id) {
    events_->addItem(tr("recording trial #%1 into %2").arg(id.value).arg(workspace_.path()));
  });
  connect(recording_.get(), &TrialRecording::trialFinished, this, [this](TrialId id, bool complete) {
    const QString how =
        recording_->lastEnd()
            ? QStringLiteral(" (%1)").arg(QString::fromStdString(describeTrialEnd(*recording_->lastEnd())))
            : QString();
    events_->addItem(complete ? tr("trial #%1 recorded%2").arg(id.value).arg(how)
                              : tr("trial #%1 recorded INCOMPLETE%2 (see the message above)").arg(id.value).arg(how));
  });
  if (ws_error)
    showWorkspaceMessage(tr("No workspace: trials are not recorded. %1").arg(*ws_error), false);
  else
    statusBar()->showMessage(tr("Workspace: %1").arg(workspace_.path()));
  timer_.setInterval(30);  // 33 frames per second: the target is 30 frames per second or more
  connect(&timer_, &QTimer::timeout, this, &MainWindow::frame);
  timer_.start();
}

MainWindow::~MainWindow() {
  delete estop_guard_;  // off the application's events before the button it watches goes
}

void MainWindow::buildPlots() {
  // A grid, so all five fit a 1920x1080 screen without scrolling: the angles (the plot operators watch)
  // across the top, the other four two by two below. View > Plots hides any of them; the Live tab
  // scrolls only when the window is smaller than the plots' minimum.
  auto* grid_host = new QWidget(this);
  grid_host->setObjectName(QStringLiteral("live-plot-grid"));
  plot_grid_ = new QGridLayout(grid_host);
  plot_grid_->setContentsMargins(0, 0, 0, 0);
  plot_grid_->setSpacing(4);
  const PlotDataModel& model = session_.data();
  for (auto& p : plots_) {
    p = new LivePlot(model, grid_host);
    // Qwt plots take their size hint as their minimum (MinimumExpanding); here the minimum is small (a
    // readable canvas with its legend) and the grid shares the room out.
    p->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
    p->setMinimumSize(320, 160);
  }
  layoutPlots();
  addLiveCurves(plots_);
  tabs_ = new QTabWidget(this);
  tabs_->setObjectName(QStringLiteral("central-tabs"));
  auto* live = new QScrollArea(this);
  live->setObjectName(QStringLiteral("live-plots"));
  live->setWidgetResizable(true);
  live->setFrameShape(QFrame::NoFrame);
  live->setWidget(grid_host);
  tabs_->addTab(live, tr("Live"));
  trials_ = new TrialsView(workspace_, tabs_);
  tabs_->addTab(trials_, tr("Trials"));
  connect(trials_, &TrialsView::errorShown, this, [this](const QString& m) { statusBar()->showMessage(m, 10000); });
  trials_->setSyncOffered(true);
  connect(trials_, &TrialsView::syncRequested, this, [this] { (void)openSyncDialog(); });
  // The Trials view gets the whole window: the operating docks step aside while it is shown and come
  // back with the Live tab (View lists them to bring one back meanwhile).
  connect(tabs_, &QTabWidget::currentChanged, this, [this](int index) {
    const bool trials = tabs_->widget(index) == trials_;
    // The live plots' own controls, shown with them only.
    if (QWidget* controls = tabs_->cornerWidget(Qt::TopRightCorner)) controls->setVisible(index == 0);
    if (trials) {
      hidden_docks_.clear();
      for (QDockWidget* d : findChildren<QDockWidget*>())
        if (d->isVisible()) {
          hidden_docks_.push_back(d);
          d->hide();
        }
    } else {
      for (QDockWidget* d : hidden_docks_) d->show();
      hidden_docks_.clear();
    }
  });
  setCentralWidget(tabs_);
}

void MainWindow::buildDocks(const QString& resources_dir) {
  auto dock = [this](QWidget* w, const QString& title, const char* name, Qt::DockWidgetArea area) {
    auto* d = new QDockWidget(title, this);
    d->setObjectName(QString::fromUtf8(name));
    d->setWidget(w);
    addDockWidget(area, d);
    return d;
  };
  auto scrolled = [this](QWidget* panel) {
    auto* area = new QScrollArea(this);
    area->setWidgetResizable(true);
    area->setFrameShape(QFrame::NoFrame);
    area->setHorizontalScrollBarPolicy(Qt::ScrollBarAsNeeded);
    area->setWidget(panel);
    return area;
  };
  control_ = new ControlPanel(session_.engine(), this);
  gains_ = new GainsPanel(session_.engine(), this);
  profile_ = new ProfilePanel(session_.engine(), resources_dir, this);
  status_ = new StatusPanel(session_.engine(), this);
  events_ = new QListWidget(this);
  rig_status_ = new RigStatusPanel(this);
  control_->setRigChoice(static_cast<int>(session_.options().rig), QString::fromStdString(session_.rigDescription()));
  // A CAN rig arms only once its drives are up (bring-up: NMT, SDO configuration, PDO mapping).
  control_->setArmGuard([this]() -> std::optional<QString> {
    hw::cia402::CanRigIo* can = session_.canRig();
    const bool active = session_.engine().io().lifecycleState() == RigLifecycle::Active;
    if (can == nullptr || (active && can->ready())) return std::nullopt;
    const hw::cia402::RigStatus st = can->status();
    QString why = tr("The drives are not ready yet:");
    for (std::size_t i = 0; i < st.drive_count; ++i)
      why += QStringLiteral(" ") + describeDrive(st.drives[i]) + QStringLiteral(";");
    return why;
  });
  connect(control_, &ControlPanel::rigRequested, this, &MainWindow::switchRig);
  control_->setLengthStop([this] { return recording_->stopAsCompleted(); });
  connect(control_, &ControlPanel::lengthReached, this, [this] {
    events_->addItem(tr("the trial reached its planned length of %1 s: stopping").arg(control_->lengthBox()->value()));
  });
  // One side panel: Operate on top (Arm, Start, Stop are never behind a tab), below it every other
  // panel as a tab, so the plots get the rest of the screen. Each panel scrolls inside its dock when the
  // screen is short, instead of making the window taller than the screen.
  auto* operate = dock(control_, tr("Operate"), "dock-operate", Qt::RightDockWidgetArea);
  operate_dock_ = operate;
  operate->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
  auto* gains = dock(scrolled(gains_), tr("Gains"), "dock-gains", Qt::RightDockWidgetArea);
  auto* profile = dock(scrolled(profile_), tr("Profile"), "dock-profile", Qt::RightDockWidgetArea);
  trial_info_ = new TrialInfoPanel(this);
  auto* info = dock(scrolled(trial_info_), tr("Trial info"), "dock-trial-info", Qt::RightDockWidgetArea);
  auto* status = dock(scrolled(status_), tr("Status"), "dock-status", Qt::RightDockWidgetArea);
  auto* rig = dock(scrolled(rig_status_), tr("Rig"), "dock-rig", Qt::RightDockWidgetArea);
  auto* events = dock(events_, tr("Events"), "dock-events", Qt::RightDockWidgetArea);
  for (QDockWidget* d : {profile, info, status, rig, events}) tabifyDockWidget(gains, d);
  gains->raise();  // the panel operators touch during a run
  setTabPosition(Qt::RightDockWidgetArea, QTabWidget::North);
  showDockTabsInFull();
  resizeDocks({operate}, {kSidePanelWidth}, Qt::Horizontal);
  resizeDocks({operate, gains}, {control_->sizeHint().height(), 2000}, Qt::Vertical);
  // A profile with contact phases brings its own torque reference for torque and hybrid modes: the
  // synthetic half-sine plantarflexion moment over its contact phases (peak 5 N m, scaled to the rig).
  connect(profile_, &ProfilePanel::referenceChanged, this, [this](const QString&) {
    for (Joint j : kAllJoints) {
      const auto ref = std::dynamic_pointer_cast<const ProfileJointReference>(profile_->selectedReference(j));
      if (!ref) continue;
      if (auto tq = syntheticContactTorque(*ref, 5.0)) {
        const auto why = session_.engine().setTorqueReference(j, tq);
        events_->addItem(why ? tr("torque reference not changed: %1").arg(QString::fromStdString(*why))
                             : tr("%1 torque reference: SYNTHETIC half-sine, 5 N m over the profile's contact phases")
                                   .arg(QString::fromUtf8(jointName(j).data(), static_cast<int>(jointName(j).size()))));
      }
    }
  });
}

void MainWindow::buildDurabilityTab(const QString& resources_dir) {
  // Durability runs beside Live and Trials; the docks (Operate, the Profile panel it loads protocols'
  // profiles into) stay, and the E-STOP is in the menu bar's corner as always.
  DurabilityView::Hooks hooks;
  hooks.profile = profile_;
  hooks.control = control_;
  hooks.context = [this] { return trialContext(); };
  hooks.gains_set_name = [this] { return gains_->gainSetName(); };
  hooks.resources_dir = resources_dir;
  durability_ = new DurabilityView(session_, workspace_, *recording_, hooks, tabs_);
  tabs_->addTab(durability_, tr("Durability"));
  connect(durability_, &DurabilityView::attention, this, [this](const QString& text, bool) {
    events_->addItem(tr("durability: %1").arg(text));
    events_->scrollToBottom();
    statusBar()->showMessage(tr("Durability: %1").arg(QString(text).replace(QLatin1Char('\n'), QLatin1Char(' '))),
                             60000);
  });
}

void MainWindow::buildToolBar() {
  // The E-STOP is not on a toolbar (a toolbar can be hidden, moved or pushed into its overflow menu):
  // it sits in the menu bar's corner, which no menu drops over, no context menu hides and every window
  // width keeps. The application-wide guard (EStopGuard) makes Esc and a click on it work whatever
  // dialog, menu or popup is open, and puts an E-STOP strip on every dialog.
  estop_ = new QAction(tr("E-STOP"), this);
  estop_->setObjectName(QStringLiteral("action-estop"));
  estop_->setToolTip(tr("Software emergency stop (Esc): torque off at once; a reset is needed before the next arm"));
  connect(estop_, &QAction::triggered, this, &MainWindow::eStop);
  addAction(estop_);
  estop_button_ = new QPushButton(tr("E-STOP (Esc)"), this);
  estop_button_->setObjectName(QStringLiteral("estop-button"));
  estop_button_->setToolTip(estop_->toolTip());
  estop_button_->setFocusPolicy(Qt::NoFocus);
  estop_button_->setMinimumHeight(34);
  estop_button_->setStyleSheet(QStringLiteral(
      "QPushButton { background: #c62828; color: white; font-weight: bold; padding: 4px 22px; border: none; }"
      "QPushButton:pressed { background: #8e0000; }"));
  connect(estop_button_, &QPushButton::clicked, estop_, &QAction::trigger);
  menuBar()->setNativeMenuBar(false);  // a desktop's global menu bar would take the corner with it
  menuBar()->setCornerWidget(estop_button_, Qt::TopRightCorner);
  estop_guard_ =
      new EStopGuard([this] { estop_->trigger(); },
                     [this] {
                       const EngineState st = session_.engine().status().state;
                       return st == EngineState::Armed || st == EngineState::Running || st == EngineState::Stopping;
                     },
                     this);
  estop_guard_->setMainButton(estop_button_);

  // The plots' controls sit beside the Live and Trials tabs (room a toolbar row would take from the
  // plots).
  auto* plot_controls = new QWidget(this);
  plot_controls->setObjectName(QStringLiteral("plot-controls"));
  auto* controls = new QHBoxLayout(plot_controls);
  controls->setContentsMargins(0, 0, 4, 0);
  pause_ = new QAction(tr("Pause plots"), this);
  auto* pause_button = new QToolButton(plot_controls);
  pause_button->setDefaultAction(pause_);
  controls->addWidget(pause_button);
  pause_->setObjectName(QStringLiteral("action-pause-plots"));
  pause_->setCheckable(true);
  connect(pause_, &QAction::toggled, this, [this](bool on) {
    for (auto* p : plots_) p->setPaused(on);
    pause_->setText(on ? tr("Resume plots") : tr("Pause plots"));
  });
  // A plot paused by zoom or pan shows in the action too, so "Resume plots" brings them all back.
  for (auto* p : plots_)
    connect(p, &LivePlot::pausedChanged, this, [this](bool on) {
      if (!on || pause_->isChecked()) return;
      const QSignalBlocker block(pause_);
      pause_->setChecked(true);
      pause_->setText(tr("Resume plots"));
    });
  controls->addWidget(new QLabel(tr("Window"), plot_controls));
  window_s_ = new QDoubleSpinBox(plot_controls);
  window_s_->setObjectName(QStringLiteral("plot-window-seconds"));
  window_s_->setRange(2.0, 60.0);
  window_s_->setSuffix(tr(" s"));
  window_s_->setValue(10.0);
  connect(window_s_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this](double s) {
    for (auto* p : plots_) p->setWindowSeconds(s);
  });
  controls->addWidget(window_s_);
  tabs_->setCornerWidget(plot_controls, Qt::TopRightCorner);
  for (auto* p : plots_) p->setWindowSeconds(window_s_->value());
}

void MainWindow::buildMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* create = file->addAction(tr("New workspace..."));
  create->setObjectName(QStringLiteral("action-new-workspace"));
  create->setShortcut(QKeySequence::New);
  connect(create, &QAction::triggered, this, [this] {
    QString f = QFileDialog::getSaveFileName(this, tr("New workspace"), QFileInfo(workspace_.path()).absolutePath(),
                                             tr("RRF workspaces (*.rrfw)"));
    if (f.isEmpty()) return;
    if (!f.endsWith(QStringLiteral(".rrfw"))) f += QStringLiteral(".rrfw");
    (void)newWorkspace(f);
  });
  QAction* open = file->addAction(tr("Open workspace..."));
  open->setObjectName(QStringLiteral("action-open-workspace"));
  open->setShortcut(QKeySequence::Open);
  connect(open, &QAction::triggered, this, [this] {
    const QString f = QFileDialog::getOpenFileName(
        this, tr("Open workspace"), QFileInfo(workspace_.path()).absolutePath(),
        tr("RRF workspaces (*.rrfw);;All files (*)"), nullptr, QFileDialog::DontConfirmOverwrite);
    if (!f.isEmpty()) (void)openWorkspace(f);
  });
  file->addSeparator();
  QAction* sync = file->addAction(tr("Sync to lab store..."));
  sync->setObjectName(QStringLiteral("action-sync-lab-store"));
  sync->setToolTip(tr("Push the workspace's finished trials to the lab store"));
  connect(sync, &QAction::triggered, this, [this] { (void)openSyncDialog(); });
  QAction* lab = file->addAction(tr("Connect to lab store..."));
  lab->setObjectName(QStringLiteral("action-connect-lab-store"));
  lab->setToolTip(tr("Browse every rig's trials in the lab store, in a window of its own"));
  connect(lab, &QAction::triggered, this, [this] { (void)openLabStoreDialog(); });
  file->addSeparator();
  QAction* quit = file->addAction(tr("Quit"));
  quit->setShortcut(QKeySequence::Quit);
  connect(quit, &QAction::triggered, this, &QWidget::close);
  QMenu* rig = menuBar()->addMenu(tr("&Rig"));
  auto* rig_group = new QActionGroup(this);
  rig_group->setExclusive(true);
  const char* names[] = {"action-rig-twin", "action-rig-virtual-can", "action-rig-socketcan"};
  const QString labels[] = {tr("Digital twin (in-process)"), tr("Digital twin over virtual CAN"),
                            tr("CiA 402 drives on SocketCAN...")};
  for (int i = 0; i < 3; ++i) {
    QAction* a = rig->addAction(labels[i]);
    a->setObjectName(QString::fromUtf8(names[i]));
    a->setCheckable(true);
    rig_group->addAction(a);
    rig_actions_[static_cast<std::size_t>(i)] = a;
    connect(a, &QAction::triggered, this, [this, i] { switchRig(i); });
  }
  showCurrentRig();
  rig->addSeparator();
  QAction* reconnect = rig->addAction(tr("Reconnect drives"));
  reconnect_action_ = reconnect;
  reconnect->setObjectName(QStringLiteral("action-reconnect-drives"));
  reconnect->setToolTip(
      tr("Bring the drives up again (reset communication, configure, fault reset) - only while idle"));
  connect(reconnect, &QAction::triggered, this, &MainWindow::bringUpRigAgain);

  QAction* record = rig->addAction(tr("Record CAN traffic..."));
  record_action_ = record;
  record->setObjectName(QStringLiteral("action-record-can-traffic"));
  record->setCheckable(true);
  record->setToolTip(
      tr("Record every CAN frame in can-utils' candump -L format (rrf-trial can-replay FILE decodes it)"));
  connect(record, &QAction::toggled, this, [this, record](bool on) {
    hw::TrafficTap* tap = session_.trafficTap();
    if (tap == nullptr) return;
    if (on) {
      const QString dir = QFileInfo(workspace_.path()).absolutePath();
      const QString name = QStringLiteral("%1/can-%2.log")
                               .arg(dir, QDateTime::currentDateTime().toString(QStringLiteral("yyyyMMdd-HHmmss")));
      const QString log_file = can_log_path_override_.isEmpty()
                                   ? QFileDialog::getSaveFileName(this, tr("Record CAN traffic to"), name,
                                                                  tr("candump logs (*.log);;All files (*)"))
                                   : can_log_path_override_;
      if (log_file.isEmpty() || !startCanLog(log_file)) {
        const QSignalBlocker block(record);
        record->setChecked(false);
      }
    } else {
      stopCanLog();
    }
  });

  QMenu* view = menuBar()->addMenu(tr("&View"));
  connect(view->addAction(tr("Live plots")), &QAction::triggered, this, [this] { showTrialsView(false); });
  connect(view->addAction(tr("Trials")), &QAction::triggered, this, [this] { showTrialsView(true); });
  view->addSeparator();
  QMenu* shown = view->addMenu(tr("Plots"));
  for (std::size_t i = 0; i < plots_.size(); ++i) {
    QAction* a = shown->addAction(plots_[i]->title().text());
    a->setObjectName(QStringLiteral("action-show-plot-%1").arg(i));
    a->setCheckable(true);
    a->setChecked(true);
    plot_actions_[i] = a;
    connect(a, &QAction::toggled, this, [this] { layoutPlots(); });
  }
  // The docks and the toolbar can be hidden to give the plots or the Trials view the room, and are
  // brought back here; Reset layout puts everything where it was on the first start.
  for (QToolBar* t : findChildren<QToolBar*>()) view->addAction(t->toggleViewAction());
  for (QDockWidget* d : findChildren<QDockWidget*>()) view->addAction(d->toggleViewAction());
  view->addSeparator();
  QAction* reset = view->addAction(tr("Reset layout"));
  reset->setObjectName(QStringLiteral("action-reset-layout"));
  connect(reset, &QAction::triggered, this, &MainWindow::resetLayout);
  QMenu* help = menuBar()->addMenu(tr("&Help"));
  QAction* about = help->addAction(tr("About RRF Workbench"));
  about->setObjectName(QStringLiteral("action-about"));
  connect(about, &QAction::triggered, this, [this] { showAboutBox(this); });
}

LabSyncDialog* MainWindow::openSyncDialog() {
  if (!sync_dialog_) sync_dialog_ = new LabSyncDialog(workspace_, this);
  sync_dialog_->show();
  sync_dialog_->raise();
  sync_dialog_->activateWindow();
  return sync_dialog_;
}

LabStoreDialog* MainWindow::openLabStoreDialog() {
  if (!lab_dialog_) {
    lab_dialog_ = new LabStoreDialog(this);
    connect(lab_dialog_, &LabStoreDialog::connected, this, [this](LabStoreWindow* w) {
      events_->addItem(tr("browsing %1 in its own window").arg(w->workspace().describe()));
    });
  }
  lab_dialog_->show();
  lab_dialog_->raise();
  lab_dialog_->activateWindow();
  return lab_dialog_;
}

std::optional<QString> MainWindow::openWorkspace(const QString& path) {
  if (recording_->recording()) {
    const QString m = tr("The workspace is not changed while a trial is recorded; stop the trial first.");
    showWorkspaceMessage(m, false);
    return m;
  }
  // The workbench records into a file on this PC; the control loop's recorder never waits on a
  // network. The lab store is browsed in its own window and filled by a sync.
  if (TrialStore::isLabStoreLocation(path.toStdString())) {
    const QString m =
        tr("Trials are recorded into a workspace file on this PC, not into the lab store: open a file "
           "here, and use File > Connect to lab store... to browse it and File > Sync to lab store... to "
           "push the finished trials.");
    showWorkspaceMessage(m, true);
    return m;
  }
  if (auto err = workspace_.open(path)) {
    // The store refused the file before writing to it: it is left as it was; the old workspace stays.
    const QString m = tr("The workspace was not opened (the file is left unchanged): %1").arg(*err);
    showWorkspaceMessage(m, true);
    return m;
  }
  workspace_message_.clear();
  statusBar()->showMessage(tr("Workspace: %1").arg(workspace_.path()));
  return std::nullopt;
}

bool MainWindow::startCanLog(const QString& file) {
  hw::TrafficTap* tap = session_.trafficTap();
  if (tap == nullptr) return false;
  if (auto err = tap->startLog(file.toStdString())) {
    events_->addItem(tr("CAN traffic not recorded: %1").arg(QString::fromStdString(*err)));
    return false;
  }
  events_->addItem(tr("recording the CAN traffic into %1").arg(file));
  return true;
}

void MainWindow::stopCanLog() {
  hw::TrafficTap* tap = session_.trafficTap();
  if (tap == nullptr) return;
  if (const auto s = tap->stopLog()) {
    QString text = tr("CAN traffic: %1 frames written to %2").arg(s->written).arg(QString::fromStdString(s->path));
    if (s->dropped != 0) text += tr(" (%1 frames could not be queued)").arg(s->dropped);
    if (!s->write_error.empty()) text += tr(" - write error: %1").arg(QString::fromStdString(s->write_error));
    events_->addItem(text);
  }
}

void MainWindow::switchRig(int rig_index) {
  if (rig_index == static_cast<int>(session_.options().rig) && rig_index != 2) return;
  QString iface = QString::fromStdString(session_.options().iface);
  if (rig_index == 2) {
    bool ok = false;
    iface = QInputDialog::getText(this, tr("SocketCAN interface"), tr("Interface (e.g. can0, vcan0):"),
                                  QLineEdit::Normal, iface, &ok);
    if (!ok || iface.trimmed().isEmpty()) {
      showCurrentRig();
      return;
    }
  }
  (void)switchRigTo(rig_index, iface.trimmed());
}

bool MainWindow::switchRigTo(int rig_index, const QString& iface) {
  static constexpr hw::RigKind kinds[] = {hw::RigKind::Twin, hw::RigKind::VirtualCan, hw::RigKind::SocketCan};
  if (rig_index < 0 || rig_index > 2) return false;
  if (trialActive()) {
    events_->addItem(tr("The rig is switched only while the engine is idle or faulted: stop the trial first."));
    showCurrentRig();
    return false;
  }
  stopCanLog();  // the tap goes with the old rig
  const void* const before = &session_.engine().io();
  std::optional<std::string> why;
  QApplication::setOverrideCursor(Qt::WaitCursor);  // the bring-up blocks for up to its timeout
  why = session_.switchRig(kinds[rig_index], iface.toStdString());
  QApplication::restoreOverrideCursor();
  const bool switched = &session_.engine().io() != before;
  rigChanged();  // also when refused: the recording of the old rig was stopped above
  if (switched) {
    logEdsReport();
    events_->addItem(tr("rig: now %1").arg(QString::fromStdString(session_.rigDescription())));
  }
  if (why) showWorkspaceMessage(tr("Rig: %1").arg(QString::fromStdString(*why)), false);
  showCurrentRig();
  return switched && !why;
}

void MainWindow::bringUpRigAgain() {
  if (trialActive()) {
    events_->addItem(tr("drives: brought up again only while the engine is idle or faulted"));
    return;
  }
  QApplication::setOverrideCursor(Qt::WaitCursor);
  const auto why = session_.bringUpRig();
  QApplication::restoreOverrideCursor();
  if (why)
    showWorkspaceMessage(tr("Rig: %1").arg(QString::fromStdString(*why)), false);
  else
    events_->addItem(tr("drives: brought up again (%1)").arg(QString::fromStdString(session_.rigDescription())));
  logEdsReport();
}

void MainWindow::logEdsReport() {
  for (const std::string& line : session_.edsReport())
    events_->addItem(tr("EDS: %1").arg(QString::fromStdString(line)));
}

void MainWindow::rigChanged() {
  // The title names the rig the window runs on now.
  setWindowTitle(tr("RRF Workbench %1 - %2")
                     .arg(QString::fromUtf8(kVersion), QString::fromUtf8(session_.engine().io().describe())));
  if (hw::cia402::CanRigIo* can = session_.canRig())
    rig_status_->setSource([can]() -> std::optional<hw::cia402::RigStatus> { return can->status(); },
                           QString::fromStdString(session_.rigDescription()));
  else
    rig_status_->setSource({}, QString::fromStdString(session_.rigDescription()));
  if (reconnect_action_ != nullptr) reconnect_action_->setEnabled(session_.canRig() != nullptr);
  if (record_action_ != nullptr) {
    const QSignalBlocker block(record_action_);
    record_action_->setEnabled(session_.trafficTap() != nullptr);
    record_action_->setChecked(session_.trafficTap() != nullptr && session_.trafficTap()->logging());
  }
}

void MainWindow::showWorkspaceMessage(const QString& text, bool modal_box) {
  workspace_message_ = text;
  events_->addItem(text);
  events_->scrollToBottom();
  statusBar()->showMessage(text, 20000);
  if (modal_box) {
    // Not exec(): the frame timer (plots, E-stop state) keeps running while the box is up.
    auto* box = new QMessageBox(QMessageBox::Warning, tr("Trial recording"), text, QMessageBox::Ok, this);
    box->setObjectName(QStringLiteral("recording-message"));
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->open();
  }
}

void MainWindow::showTrialsView(bool trials) {
  tabs_->setCurrentWidget(trials ? static_cast<QWidget*>(trials_) : tabs_->widget(0));
}

TrialContext MainWindow::trialContext() const {
  TrialContext c;
  const TrialInfo info = trial_info_->info();
  c.operator_name = info.operator_name.toStdString();
  c.footwear_id = info.footwear_id.toStdString();
  c.notes = info.notes.toStdString();
  for (const QString& t : info.tags) c.tags.push_back(t.toStdString());
  if (!profile_->inUseDescription().isEmpty()) {
    c.profile_name = profile_->inUseDescription().toStdString();
    c.profile_hash = profile_->inUseHash();
    if (profile_->inUsePeriodS() > 0.0) c.reference_period_s = profile_->inUsePeriodS();
  } else {
    // The session's own references (no profile chosen yet): the paper's sine on the ankle, a sine on the MTP.
    const SineParams ankle = paperSine();
    const SineParams mtp = WorkbenchSession::defaultMtpSine();
    c.profile_name = "paper sine (ankle) + 15 deg sine (MTP)";
    c.profile_hash = profileHashOfDefinition("ankle: " + ProfilePanel::sineDefinition(ankle) +
                                             "; mtp: " + ProfilePanel::sineDefinition(mtp));
    c.reference_period_s = 1.0 / ankle.frequency_hz;
  }
  // A CAN rig names itself (the in-process twin is told by its stored parameters alone), so trials on
  // the twin, the virtual CAN rig and real drives are told apart in the record and the comparison.
  if (session_.canRig() != nullptr) c.drive_identity = session_.rigDescription();
  c.twin = session_.options().twin;
  c.seed = session_.options().seed;
  c.paper_units = gains_->units();
  return c;
}

void MainWindow::eStop() {
  session_.engine().eStop();
  events_->addItem(tr("E-stop pressed"));
}

void MainWindow::logEvents() {
  // Through the hub (SampleSink::onEvents), which is the engine's only event reader: the recorder sees
  // the same events.
  const std::vector<EngineEvent> events = session_.events().take();
  for (const EngineEvent& e : events) events_->addItem(QStringLiteral("[%1] %2").arg(e.cycle).arg(eventText(e)));
  while (events_->count() > 2000) delete events_->takeItem(0);
  if (!events.empty()) events_->scrollToBottom();
}

void MainWindow::frame() {
  ++frames_;
  session_.pump();
  recording_->poll();
  durability_->refresh();
  for (auto* p : plots_) p->refresh();
  control_->refresh();
  status_->refresh();
  rig_status_->refresh();
  logEvents();
}

bool MainWindow::saveScreenshot(const QString& png_path) { return grab().save(png_path, "PNG"); }

void MainWindow::showCurrentRig() {
  // The rig this window runs on, never one that was asked for and refused (a trial running, a cancelled
  // interface prompt, a restart that failed): the menu's check and the Operate selector agree.
  const int current = static_cast<int>(session_.options().rig);
  for (std::size_t i = 0; i < rig_actions_.size(); ++i)
    if (rig_actions_[i] != nullptr) rig_actions_[i]->setChecked(static_cast<int>(i) == current);
  control_->setRigChoice(current, QString::fromStdString(session_.rigDescription()));
}

void MainWindow::layoutPlots() {
  // The shown plots in order; with an odd count the first spans both columns.
  std::vector<LivePlot*> shown;
  for (std::size_t i = 0; i < plots_.size(); ++i) {
    const bool on = plot_actions_[i] == nullptr || plot_actions_[i]->isChecked();
    plot_grid_->removeWidget(plots_[i]);
    plots_[i]->setVisible(on);
    if (on) shown.push_back(plots_[i]);
  }
  int row = 0;
  std::size_t k = 0;
  if (shown.size() % 2 == 1) plot_grid_->addWidget(shown[k++], row++, 0, 1, 2);
  for (; k < shown.size(); k += 2, ++row) {
    plot_grid_->addWidget(shown[k], row, 0);
    plot_grid_->addWidget(shown[k + 1], row, 1);
  }
  // The wide plot on top needs less height for the same canvas (its legend is one line) than the pairs,
  // whose legends wrap: it gets a little less of the height.
  const bool wide_top = shown.size() % 2 == 1 && shown.size() > 1;
  for (int r = 0; r < plot_grid_->rowCount(); ++r)
    plot_grid_->setRowStretch(r, r >= row ? 0 : (wide_top && r == 0) ? 4 : 5);
}

void MainWindow::showDockTabsInFull() {
  // The dock tabs' titles are short words: shown whole, with scroll arrows if the panel is narrower than
  // they are (QMainWindow's tab bars elide them by default, "Gai..." for Gains).
  for (QTabBar* bar : findChildren<QTabBar*>(QString(), Qt::FindDirectChildrenOnly)) {
    bar->setElideMode(Qt::ElideNone);
    bar->setUsesScrollButtons(true);
  }
}

void MainWindow::resetLayout() {
  showTrialsView(false);
  restoreState(default_state_, kLayoutVersion);
  showDockTabsInFull();
  for (QAction* a : plot_actions_) a->setChecked(true);
  window_s_->setValue(10.0);
  fitToScreen();
}

void MainWindow::fitToScreen() {
  // Never larger than the screen's free area (the window manager's panels excluded), however the
  // saved geometry or the docks would have it.
  const QScreen* screen = this->screen() != nullptr ? this->screen() : QGuiApplication::primaryScreen();
  if (screen == nullptr) return;
  const QRect avail = screen->availableGeometry();
  const QSize frame_extra = frameGeometry().size() - geometry().size();
  const QSize room(avail.width() - frame_extra.width(), avail.height() - frame_extra.height());
  if (width() > room.width() || height() > room.height())
    resize(std::min(width(), room.width()), std::min(height(), room.height()));
  if (!avail.contains(frameGeometry().topLeft())) move(avail.topLeft());
}

std::optional<QString> MainWindow::newWorkspace(const QString& path) {
  if (QFileInfo::exists(path)) {
    const QString m =
        tr("A file %1 already exists: New workspace makes a new file only (use Open workspace).").arg(path);
    showWorkspaceMessage(m, false);
    return m;
  }
  return openWorkspace(path);
}

bool MainWindow::trialActive() const {
  const EngineState st = session_.engine().status().state;
  return st == EngineState::Armed || st == EngineState::Running || st == EngineState::Stopping ||
         recording_->recording();
}

void MainWindow::askToQuitDuringTrial() {
  if (QMessageBox* open_box = quit_box_.data(); open_box != nullptr) {
    open_box->raise();
    return;
  }
  // Not exec(): the frame timer keeps the plots, the recorder and the E-stop state going meanwhile.
  auto* box = new QMessageBox(QMessageBox::Warning, tr("Quit during a trial"),
                              tr("A trial is armed or running. Quit stops it the normal way (the torque ramps "
                                 "down), records it as ended by quitting, and then closes the workbench."),
                              QMessageBox::NoButton, this);
  box->setObjectName(QStringLiteral("quit-during-trial"));
  QPushButton* stop_quit = box->addButton(tr("Stop the trial and quit"), QMessageBox::AcceptRole);
  stop_quit->setObjectName(QStringLiteral("quit-confirm"));
  box->addButton(tr("Keep running"), QMessageBox::RejectRole);
  box->setAttribute(Qt::WA_DeleteOnClose);
  connect(box, &QMessageBox::buttonClicked, this, [this, stop_quit](QAbstractButton* b) {
    if (b == stop_quit) beginQuit();
  });
  box->open();
  quit_box_ = box;
}

void MainWindow::beginQuit() {
  quit_confirmed_ = true;
  events_->addItem(tr("quit asked during a trial: stopping it first"));
  // A controlled stop (the torque ramps down), the hub pumped until the engine has left Running and
  // Stopping, the trial recorded as ended by quitting; then the window closes.
  recording_->stopForQuit();
  close();
}

void MainWindow::restoreSettings() {
  // The layout as built is the one View > Reset layout brings back.
  default_state_ = saveState(kLayoutVersion);
  QSettings s;
  if (!restoreGeometry(s.value(QStringLiteral("window/geometry")).toByteArray())) {
    const QScreen* screen = QGuiApplication::primaryScreen();
    const QRect avail = screen != nullptr ? screen->availableGeometry() : QRect(0, 0, 1500, 950);
    // A first start takes the screen's free area (less the window frame), up to 1920x1080.
    resize(std::min(1920, avail.width() - 8), std::min(1080, avail.height() - 32));
  }
  // A layout saved by another version of the window is not restored (its docks may no longer exist).
  (void)restoreState(s.value(QStringLiteral("window/state")).toByteArray(), kLayoutVersion);
  showDockTabsInFull();
  // Arm, Start and Stop are there on every start, whatever was hidden when the workbench was closed.
  operate_dock_->show();
  for (std::size_t i = 0; i < plot_actions_.size(); ++i)
    plot_actions_[i]->setChecked(s.value(QStringLiteral("plots/shown/%1").arg(i), true).toBool());
  window_s_->setValue(s.value(QStringLiteral("plots/window_s"), 10.0).toDouble());
  fitToScreen();
}

void MainWindow::saveSettings() {
  QSettings s;
  s.setValue(QStringLiteral("window/geometry"), saveGeometry());
  s.setValue(QStringLiteral("window/state"), saveState(kLayoutVersion));
  for (std::size_t i = 0; i < plot_actions_.size(); ++i)
    s.setValue(QStringLiteral("plots/shown/%1").arg(i), plot_actions_[i]->isChecked());
  s.setValue(QStringLiteral("plots/window_s"), window_s_->value());
}

void MainWindow::closeEvent(QCloseEvent* e) {
  if (!quit_confirmed_ && trialActive()) {
    e->ignore();
    askToQuitDuringTrial();
    return;
  }
  showTrialsView(false);  // the docks back first, so the saved layout has them
  saveSettings();
  QMainWindow::closeEvent(e);
}

}  // namespace rrf::gui
