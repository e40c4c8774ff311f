#include "durability/durability_view.hpp"

#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QListWidget>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSplitter>
#include <QTableWidget>
#include <QVBoxLayout>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "common/units.hpp"
#include "durability/cycle_trend_plot.hpp"
#include "durability/durability_pdf.hpp"
#include "durability/durability_segment.hpp"
#include "footwear/durability_recorder.hpp"
#include "footwear/durability_report.hpp"
#include "panels/control_panel.hpp"
#include "panels/profile_panel.hpp"
#include "panels/status_panel.hpp"
#include "reference/contact_torque.hpp"
#include "reference/gait_profile.hpp"
#include "window/workbench_session.hpp"

namespace rrf::gui {
namespace {

// The live figures: what the plots show, in the units they show it.
struct LiveFigure {
  CycleQuantity quantity;
  const char* title;
  const char* unit;
  double scale;  // SI -> shown
};
const std::array<LiveFigure, 3> kLiveFigures{{
    {CycleQuantity::BendingStiffness, "Bending stiffness", "N m/deg", degToRad(1.0)},
    {CycleQuantity::EnergyLoop, "Energy loop per cycle", "J", 1.0},
    {CycleQuantity::ContactCommandRms, "CCM health: contact command RMS", "N m", 1.0},
}};

QString megabytes(double bytes) { return QStringLiteral("%1 MB").arg(bytes / 1e6, 0, 'f', bytes < 1e7 ? 2 : 0); }

QString duration(double s) {
  const auto t = static_cast<long long>(std::llround(std::max(0.0, s)));
  return QStringLiteral("%1:%2:%3")
      .arg(t / 3600)
      .arg((t / 60) % 60, 2, 10, QLatin1Char('0'))
      .arg(t % 60, 2, 10, QLatin1Char('0'));
}

QString str(const std::string& s) { return QString::fromStdString(s); }

bool isWarning(NoticeKind k) {
  return k == NoticeKind::Detection || k == NoticeKind::Maintenance || k == NoticeKind::Failure ||
         k == NoticeKind::Interrupted;
}

QString pausesText(const DurabilityProtocol& p) {
  if (p.pauses.empty()) return QObject::tr("none");
  QStringList parts;
  for (const PlannedPause& q : p.pauses)
    parts << (q.every_cycles > 0 ? QObject::tr("every %1 cycles").arg(q.every_cycles)
                                 : QObject::tr("at cycle %1").arg(q.at_cycle)) +
                 (q.prompt.empty() ? QString() : QStringLiteral(" (\"%1\")").arg(str(q.prompt)));
  return parts.join(QStringLiteral("; "));
}

QString rawText(const RawRetention& r) {
  if (r.full) return QObject::tr("every cycle");
  return QObject::tr("first %1, every %2th, last %3 of each segment%4")
      .arg(r.first_cycles)
      .arg(r.every_cycles)
      .arg(r.last_cycles)
      .arg(r.flagged ? QObject::tr(", flagged cycles") : QString());
}

}  // namespace

DurabilityView::DurabilityView(WorkbenchSession& session, Workspace& workspace, TrialRecording& recording, Hooks hooks,
                               QWidget* parent)
    : QWidget(parent), session_(session), workspace_(workspace), recording_(recording), hooks_(std::move(hooks)) {
  setObjectName(QStringLiteral("durability-view"));
  buildUi();
  openLog();
  connect(&workspace_, &Workspace::opened, this, [this] {
    if (phase_ == Phase::Idle) {
      run_ = 0;
      openLog();
    }
  });
  updateSummary();
  updateButtons();
}

DurabilityView::~DurabilityView() {
  recording_.setFilter(nullptr);  // the recorder finishes a segment still recording without it
}

void DurabilityView::buildUi() {
  auto* root = new QHBoxLayout(this);
  root->setContentsMargins(4, 4, 4, 4);
  auto* splitter = new QSplitter(Qt::Horizontal, this);
  root->addWidget(splitter);

  // The controls: a column that scrolls when the screen is short.
  auto* side = new QWidget(this);
  auto* col = new QVBoxLayout(side);
  col->setContentsMargins(0, 0, 4, 0);
  banner_ = new QLabel(side);
  banner_->setObjectName(QStringLiteral("durability-banner"));
  banner_->setWordWrap(true);
  banner_->setVisible(false);
  banner_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  col->addWidget(banner_);

  auto* proto = new QGroupBox(tr("Protocol"), side);
  auto* pl = new QVBoxLayout(proto);
  open_ = new QPushButton(tr("Open protocol..."), proto);
  open_->setObjectName(QStringLiteral("durability-open"));
  pl->addWidget(open_);
  path_ = new QLabel(tr("No protocol opened."), proto);
  path_->setWordWrap(true);
  pl->addWidget(path_);
  error_ = new QLabel(proto);
  error_->setObjectName(QStringLiteral("durability-error"));
  error_->setWordWrap(true);
  error_->setStyleSheet(QStringLiteral("color: #c62828;"));
  error_->setVisible(false);
  error_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  pl->addWidget(error_);
  summary_ = new QLabel(proto);
  summary_->setObjectName(QStringLiteral("durability-summary"));
  summary_->setWordWrap(true);
  summary_->setTextFormat(Qt::RichText);
  pl->addWidget(summary_);
  disk_ = new QLabel(proto);
  disk_->setObjectName(QStringLiteral("durability-disk"));
  disk_->setWordWrap(true);
  pl->addWidget(disk_);
  col->addWidget(proto);

  auto* run = new QGroupBox(tr("Run"), side);
  auto* rl = new QVBoxLayout(run);
  auto* buttons = new QGridLayout;
  start_ = new QPushButton(tr("Start"), run);
  pause_ = new QPushButton(tr("Pause"), run);
  resume_ = new QPushButton(tr("Resume"), run);
  stop_ = new QPushButton(tr("Stop run"), run);
  start_->setObjectName(QStringLiteral("durability-start"));
  pause_->setObjectName(QStringLiteral("durability-pause"));
  resume_->setObjectName(QStringLiteral("durability-resume"));
  stop_->setObjectName(QStringLiteral("durability-stop"));
  pause_->setToolTip(tr("Pause at the end of the cycle in progress (resumable)"));
  stop_->setToolTip(tr("End the run at the end of the cycle in progress, as 'stopped' (resumable later)"));
  buttons->addWidget(start_, 0, 0);
  buttons->addWidget(pause_, 0, 1);
  buttons->addWidget(resume_, 1, 0);
  buttons->addWidget(stop_, 1, 1);
  rl->addLayout(buttons);
  bar_ = new QProgressBar(run);
  bar_->setRange(0, 1000);
  bar_->setValue(0);
  bar_->setTextVisible(false);
  bar_->setMaximumHeight(10);
  rl->addWidget(bar_);
  progress_ = new QLabel(tr("No run."), run);
  progress_->setObjectName(QStringLiteral("durability-progress"));
  progress_->setWordWrap(true);
  rl->addWidget(progress_);
  col->addWidget(run);

  auto* notes = new QGroupBox(tr("Notices"), side);
  auto* nl = new QVBoxLayout(notes);
  notices_ = new QListWidget(notes);
  notices_->setObjectName(QStringLiteral("durability-notices"));
  notices_->setWordWrap(true);
  notices_->setMinimumHeight(90);
  nl->addWidget(notices_);
  col->addWidget(notes, 1);

  auto* list = new QGroupBox(tr("Runs in this workspace"), side);
  auto* ll = new QVBoxLayout(list);
  runs_ = new QTableWidget(0, 4, list);
  runs_->setObjectName(QStringLiteral("durability-runs"));
  runs_->setHorizontalHeaderLabels({tr("Run"), tr("Status"), tr("Cycles"), tr("Protocol")});
  runs_->verticalHeader()->setVisible(false);
  runs_->setSelectionBehavior(QAbstractItemView::SelectRows);
  runs_->setSelectionMode(QAbstractItemView::SingleSelection);
  runs_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  runs_->horizontalHeader()->setStretchLastSection(true);
  runs_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
  runs_->horizontalHeader()->setSectionResizeMode(1, QHeaderView::ResizeToContents);
  runs_->horizontalHeader()->setSectionResizeMode(2, QHeaderView::ResizeToContents);
  runs_->setMinimumHeight(90);
  ll->addWidget(runs_);
  auto* lb = new QGridLayout;
  resume_selected_ = new QPushButton(tr("Resume selected"), list);
  resume_selected_->setObjectName(QStringLiteral("durability-resume-selected"));
  export_html_ = new QPushButton(tr("Export report..."), list);
  export_pdf_ = new QPushButton(tr("Export PDF..."), list);
  export_csv_ = new QPushButton(tr("Export CSV..."), list);
  export_html_->setObjectName(QStringLiteral("durability-export-html"));
  export_pdf_->setObjectName(QStringLiteral("durability-export-pdf"));
  export_csv_->setObjectName(QStringLiteral("durability-export-csv"));
  for (QPushButton* b : {export_html_, export_pdf_, export_csv_})
    b->setToolTip(tr("The selected run's footwear report (the run in hand when none is selected)"));
  lb->addWidget(resume_selected_, 0, 0);
  lb->addWidget(export_html_, 0, 1);
  lb->addWidget(export_pdf_, 1, 0);
  lb->addWidget(export_csv_, 1, 1);
  ll->addLayout(lb);
  col->addWidget(list, 1);

  auto* scroll = new QScrollArea(this);
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  scroll->setWidget(side);
  scroll->setMinimumWidth(340);
  splitter->addWidget(scroll);

  // The trends, one plot per figure, both joints in each.
  auto* plots = new QWidget(this);
  auto* pv = new QVBoxLayout(plots);
  pv->setContentsMargins(0, 0, 0, 0);
  for (std::size_t i = 0; i < kLiveFigures.size(); ++i) {
    const LiveFigure& f = kLiveFigures[i];
    auto* p = new CycleTrendPlot(tr("%1 (%2)").arg(tr(f.title), tr(f.unit)), tr(f.unit), plots);
    p->setObjectName(QStringLiteral("durability-plot-%1").arg(i));
    // Series by joint index (ankle 0, MTP 1).
    for (Joint j : kAllJoints)
      p->addSeries(j == Joint::Mtp ? tr("MTP") : tr("ankle"),
                   j == Joint::Mtp ? QColor(0x1f, 0x77, 0xb4) : QColor(0xd6, 0x27, 0x28));
    pv->addWidget(p, 1);
    plots_[i] = p;
  }
  splitter->addWidget(plots);
  splitter->setStretchFactor(0, 0);
  splitter->setStretchFactor(1, 1);
  splitter->setSizes({380, 900});

  connect(open_, &QPushButton::clicked, this, [this] {
    const QString start = protocol_path_.isEmpty() ? QDir(hooks_.resources_dir).filePath(QStringLiteral("protocols"))
                                                   : QFileInfo(protocol_path_).absolutePath();
    const QString f = QFileDialog::getOpenFileName(this, tr("Durability protocol"), start,
                                                   tr("Durability protocols (*.json);;All files (*)"));
    if (!f.isEmpty()) (void)openProtocol(f);
  });
  connect(start_, &QPushButton::clicked, this, [this] { (void)startRun(); });
  connect(pause_, &QPushButton::clicked, this, [this] { (void)pauseRun(); });
  connect(resume_, &QPushButton::clicked, this, [this] { (void)resumeRun(); });
  connect(stop_, &QPushButton::clicked, this, [this] { (void)stopRun(); });
  connect(resume_selected_, &QPushButton::clicked, this, [this] {
    const std::int64_t id = selectedRun();
    if (id == 0) {
      showError(tr("Select a run in the list first."));
      return;
    }
    (void)resumeRunId(id);
  });
  connect(runs_, &QTableWidget::itemSelectionChanged, this, [this] {
    updateButtons();
    // A run chosen in the list shows its trends (read once from the log); not while a segment runs.
    if (phase_ == Phase::Idle && selectedRun() != 0) loadPlots(selectedRun());
  });
  const auto exporter = [this](int kind, const QString& title, const QString& filter, const QString& suffix) {
    const std::int64_t id = selectedRun() != 0 ? selectedRun() : run_;
    if (id == 0) {
      showError(tr("No run to export: select one in the list."));
      return;
    }
    const QString dir = QFileInfo(workspace_.path()).absolutePath();
    const QString name = QDir(dir).filePath(QStringLiteral("durability-run-%1.%2").arg(id).arg(suffix));
    const QString f = QFileDialog::getSaveFileName(this, title, name, filter);
    if (f.isEmpty()) return;
    if (auto err = exportReport(f, id, kind)) showError(*err);
  };
  connect(export_html_, &QPushButton::clicked, this,
          [exporter, this] { exporter(0, tr("Export footwear report"), tr("HTML (*.html)"), QStringLiteral("html")); });
  connect(export_pdf_, &QPushButton::clicked, this, [exporter, this] {
    exporter(1, tr("Export footwear report as PDF"), tr("PDF (*.pdf)"), QStringLiteral("pdf"));
  });
  connect(export_csv_, &QPushButton::clicked, this, [exporter, this] {
    exporter(2, tr("Export the per-cycle table"), tr("CSV (*.csv)"), QStringLiteral("csv"));
  });
}

void DurabilityView::openLog() {
  log_.reset();
  if (!workspace_.isOpen()) {
    reloadRuns();
    return;
  }
  try {
    log_ = std::make_unique<DurabilityLog>(DurabilityLog::open(workspace_.path().toStdString()));
  } catch (const std::exception& e) {
    showError(tr("The workspace's durability runs cannot be read: %1").arg(str(e.what())));
  }
  reloadRuns();
}

void DurabilityView::reloadRuns() {
  runs_->setRowCount(0);
  if (!log_) return;
  std::vector<DurabilityRun> runs;
  try {
    runs = log_->listRuns();
  } catch (const std::exception& e) {
    showError(str(e.what()));
    return;
  }
  runs_->setRowCount(static_cast<int>(runs.size()));
  for (int i = 0; i < static_cast<int>(runs.size()); ++i) {
    const DurabilityRun& r = runs[static_cast<std::size_t>(i)];
    auto* id = new QTableWidgetItem(QString::number(r.id));
    id->setData(Qt::UserRole, static_cast<qlonglong>(r.id));
    runs_->setItem(i, 0, id);
    auto* st = new QTableWidgetItem(
        QString::fromUtf8(runStatusName(r.status).data(), static_cast<int>(runStatusName(r.status).size())));
    if (!r.status_reason.empty()) st->setToolTip(str(r.status_reason));
    if (r.status == RunStatus::Failed || r.status == RunStatus::Interrupted)
      st->setForeground(QColor(0xc6, 0x28, 0x28));
    runs_->setItem(i, 1, st);
    runs_->setItem(i, 2, new QTableWidgetItem(QStringLiteral("%1/%2").arg(r.cycles_done).arg(r.planned_cycles)));
    auto* name = new QTableWidgetItem(
        str(r.name) + (r.footwear_id.empty() ? QString() : tr(" (footwear %1)").arg(str(r.footwear_id))));
    name->setToolTip(name->text());
    runs_->setItem(i, 3, name);
  }
  updateButtons();
}

std::int64_t DurabilityView::selectedRun() const {
  const auto rows = runs_->selectionModel()->selectedRows();
  if (rows.isEmpty()) return 0;
  const QTableWidgetItem* it = runs_->item(rows.front().row(), 0);
  return it ? it->data(Qt::UserRole).toLongLong() : 0;
}

void DurabilityView::showError(const QString& text) {
  error_->setText(ProfilePanel::wrappable(text));
  error_->setToolTip(text);
  error_->setVisible(true);
}

void DurabilityView::clearError() {
  error_->clear();
  error_->setVisible(false);
}

void DurabilityView::showBanner(const QString& text, const char* colour) {
  if (text.isEmpty()) {
    banner_->setVisible(false);
    return;
  }
  banner_->setText(text);
  banner_->setStyleSheet(QStringLiteral("QLabel { background: %1; color: black; font-weight: bold; padding: 8px; "
                                        "border: 2px solid #555; }")
                             .arg(QLatin1String(colour)));
  banner_->setVisible(true);
}

void DurabilityView::addNotice(const QString& text, NoticeKind kind, std::uint64_t cycle) {
  auto* item = new QListWidgetItem(tr("cycle %1: %2").arg(cycle).arg(text), notices_);
  item->setToolTip(item->text());
  if (isWarning(kind)) item->setForeground(QColor(0xc6, 0x28, 0x28));
  if (kind == NoticeKind::Pause) item->setForeground(QColor(0xa0, 0x52, 0x00));
  notices_->scrollToBottom();
}

// ------------------------------------------------------------------------------------------ protocol

bool DurabilityView::openProtocol(const QString& path) {
  if (phase_ != Phase::Idle) {
    showError(tr("A segment is running: stop or pause the run before opening another protocol."));
    return false;
  }
  try {
    protocol_ = loadDurabilityProtocol(std::filesystem::absolute(path.toStdString()));
  } catch (const std::exception& e) {
    // The loader names the file and the key ("pauses[0].every_cycle: unknown key").
    showError(tr("Protocol not opened: %1").arg(str(e.what())));
    return false;
  }
  protocol_path_ = QFileInfo(path).absoluteFilePath();
  path_->setText(ProfilePanel::wrappable(tr("File: %1").arg(QDir::toNativeSeparators(protocol_path_))));
  clearError();
  // The protocol's own profile into the Profile panel, used, so the plan below is at its stride.
  if (auto why = applyProtocolSetup(*protocol_)) showError(*why);
  updateSummary();
  updateButtons();
  return true;
}

std::optional<QString> DurabilityView::applyProtocolSetup(const DurabilityProtocol& p) {
  Engine& e = session_.engine();
  if (!p.profile_file.empty() || !p.mtp_profile_file.empty()) {
    if (hooks_.profile == nullptr) return tr("no Profile panel to load the protocol's profile into");
    const double stride = p.stride_s.value_or(0.0);
    if (!hooks_.profile->loadFiles(str(p.profile_file), str(p.profile_map), str(p.mtp_profile_file),
                                   str(p.mtp_profile_map), stride))
      return tr("The protocol's profile was not loaded: %1").arg(hooks_.profile->lastError());
    if (!hooks_.profile->useSelected())
      return tr("The protocol's profile is selected in the Profile panel but not in the engine: %1")
          .arg(hooks_.profile->lastError());
  }
  // The contact torque (the window sets the synthetic 5 N m one when a profile is used).
  if (p.contact_torque_Nm && hooks_.profile != nullptr)
    for (Joint j : kAllJoints) {
      const auto ref = std::dynamic_pointer_cast<const ProfileJointReference>(hooks_.profile->selectedReference(j));
      if (!ref) continue;
      if (auto tq = syntheticContactTorque(*ref, *p.contact_torque_Nm))
        if (auto why = e.setTorqueReference(j, tq)) return tr("Contact torque not set: %1").arg(str(*why));
    }
  return std::nullopt;
}

void DurabilityView::updateSummary() {
  const TrialContext c = hooks_.context ? hooks_.context() : TrialContext{};
  const double stride = c.reference_period_s.value_or(0.0);
  const DurabilityProtocol* p = run_protocol_ && run_ != 0 ? &*run_protocol_ : protocol_ ? &*protocol_ : nullptr;
  if (p == nullptr) {
    summary_->setText(tr("Open a protocol file (resources/protocols/ has an example) to plan a run."));
    disk_->clear();
    return;
  }
  const std::uint64_t planned = stride > 0.0 ? p->plannedCycles(stride) : 0;
  QString text = tr("<b>%1</b><br>Planned: %2 cycles at the %3 s stride of the profile in use (%4), ramp-in %5 "
                    "cycles per segment<br>Pauses: %6<br>Raw samples: %7")
                     .arg(str(p->name).toHtmlEscaped())
                     .arg(planned)
                     .arg(stride, 0, 'g', 4)
                     .arg(duration(static_cast<double>(planned) * stride))
                     .arg(p->ramp_in_cycles)
                     .arg(pausesText(*p).toHtmlEscaped(), rawText(p->raw).toHtmlEscaped());
  if (!p->controller.empty()) text += tr("<br>Controller: %1 (mode: hybrid)").arg(str(p->controller));
  summary_->setText(text);
  if (planned == 0) {
    disk_->setText(tr("Disk: no whole gait cycle at this stride (use a gait profile)"));
    return;
  }
  // A run in hand that is not completed: what the rest of it needs; else a new run of the protocol.
  std::uint64_t from = 0;
  if (run_ != 0 && log_) {
    try {
      const DurabilityRun r = log_->run(run_);
      if (r.status != RunStatus::Completed) from = r.cycles_done;
    } catch (const std::exception&) {
    }
  }
  const DurabilityDiskEstimate est =
      durabilityDiskEstimate(*p, from, planned, stride, 1.0 / session_.engine().periodS());
  QString disk = (from > 0 ? tr("Disk needed for the rest of the run (cycles %3 to %4): about %1 (raw samples of "
                                "about %2 cycles)")
                           : tr("Disk needed before the run starts: about %1 (raw samples of about %2 cycles)"))
                     .arg(megabytes(est.bytes))
                     .arg(est.raw_cycles);
  if (from > 0) disk = disk.arg(from).arg(planned);
  std::error_code ec;
  const auto space = workspace_.isOpen()
                         ? std::filesystem::space(QFileInfo(workspace_.path()).absolutePath().toStdString(), ec)
                         : std::filesystem::space_info{};
  if (workspace_.isOpen() && !ec) {
    disk += tr("; %1 free").arg(megabytes(static_cast<double>(space.available)));
    if (est.bytes > static_cast<double>(space.available)) disk += tr(" - NOT ENOUGH");
  }
  disk_->setText(disk);
}

void DurabilityView::updateButtons() {
  const bool idle = phase_ == Phase::Idle;
  RunStatus st = RunStatus::Completed;
  if (run_ != 0 && log_) {
    try {
      st = log_->run(run_).status;
    } catch (const std::exception&) {
    }
  }
  const bool resumable = run_ != 0 && st != RunStatus::Completed && st != RunStatus::Running;
  // A paused run is continued with Resume; Start (a new run, a new shoe) once it is stopped or done.
  start_->setEnabled(idle && protocol_.has_value() && !(run_ != 0 && st == RunStatus::Paused));
  start_->setToolTip(run_ != 0 && st == RunStatus::Paused
                         ? tr("The run in hand is paused: Resume continues it (Stop run ends it first)")
                         : tr("A new run of the protocol: hybrid mode, arm and start (the E-STOP stops it at once)"));
  pause_->setEnabled(!idle && request_ == Request::None);
  stop_->setEnabled((!idle && request_ != Request::Stop) || (idle && run_ != 0 && st == RunStatus::Paused));
  resume_->setEnabled(idle && resumable);
  resume_selected_->setEnabled(idle && selectedRun() != 0);
}

// ------------------------------------------------------------------------------------------ run control

bool DurabilityView::startRun() {
  clearError();
  if (phase_ != Phase::Idle) {
    showError(tr("A segment is running already."));
    return false;
  }
  if (!protocol_) {
    showError(tr("Open a protocol first."));
    return false;
  }
  return beginSegment(0, *protocol_, true);
}

bool DurabilityView::resumeRun() {
  const std::int64_t id = run_ != 0 ? run_ : selectedRun();
  if (id == 0) {
    showError(tr("No run to resume: select one in the list."));
    return false;
  }
  return resumeRunId(id);
}

bool DurabilityView::resumeRunId(std::int64_t id) {
  clearError();
  if (phase_ != Phase::Idle) {
    showError(tr("A segment is running already."));
    return false;
  }
  if (!log_) {
    showError(tr("No workspace is open."));
    return false;
  }
  DurabilityRun r;
  DurabilityProtocol p;
  try {
    r = log_->run(id);
    p = parseDurabilityProtocol(r.protocol_json, "durability run " + std::to_string(id) + " protocol");
  } catch (const std::exception& e) {
    showError(tr("Run %1 cannot be resumed: %2").arg(id).arg(str(e.what())));
    return false;
  }
  if (r.status == RunStatus::Completed) {
    showError(tr("Run %1 is completed (%2 cycles): there is nothing to resume.").arg(id).arg(r.cycles_done));
    return false;
  }
  if (r.status == RunStatus::Running) {
    showError(tr("Run %1 is running.").arg(id));
    return false;
  }
  return beginSegment(id, p, false);
}

bool DurabilityView::beginSegment(std::int64_t id, const DurabilityProtocol& p, bool new_run) {
  Engine& e = session_.engine();
  if (!log_ || !workspace_.isOpen()) {
    showError(tr("No workspace is open: a durability run is stored in one (File > Open workspace...)."));
    return false;
  }
  if (e.status().state != EngineState::Idle) {
    showError(tr("The engine is not idle (%1): stop the trial or Reset first.").arg(str(stateName(e.status().state))));
    return false;
  }
  if (auto why = applyProtocolSetup(p)) {
    showError(*why);
    return false;
  }
  const TrialContext ctx = hooks_.context ? hooks_.context() : TrialContext{};
  const double stride = ctx.reference_period_s.value_or(0.0);
  const double rate = 1.0 / e.periodS();
  const std::uint64_t planned = stride > 0.0 ? p.plannedCycles(stride) : 0;
  if (planned == 0) {
    showError(tr("The protocol plans no whole gait cycle at the stride of the profile in use: use a gait profile."));
    return false;
  }
  DurabilityRun existing;
  if (!new_run) {
    existing = log_->run(id);
    if (std::abs(existing.stride_s - stride) > 1e-9) {
      showError(tr("Run %1 runs at a %2 s stride; the profile in use has %3 s. Use the run's profile first.")
                    .arg(id)
                    .arg(existing.stride_s)
                    .arg(stride));
      return false;
    }
  }
  const std::uint64_t done = new_run ? 0 : existing.cycles_done;
  const DurabilityDiskEstimate est = durabilityDiskEstimate(p, done, planned, stride, rate);
  std::error_code ec;
  const auto space = std::filesystem::space(QFileInfo(workspace_.path()).absolutePath().toStdString(), ec);
  if (!ec && est.bytes > static_cast<double>(space.available)) {
    showError(tr("Not started: the run needs about %1 of disk, the workspace's disk has %2 free (raw_samples in "
                 "the protocol keeps fewer cycles).")
                  .arg(megabytes(est.bytes), megabytes(static_cast<double>(space.available))));
    return false;
  }
  // The run's mode and law, in the engine and on Operate.
  if (auto why = e.setMode(ControlMode::Hybrid)) {
    showError(tr("Hybrid mode refused: %1").arg(str(*why)));
    return false;
  }
  if (!p.controller.empty())
    for (Joint j : kAllJoints)
      if (auto why = e.setPositionLaw(j, p.controller == "adaptive" ? PositionLaw::Adaptive : PositionLaw::Pid)) {
        showError(tr("Controller refused: %1").arg(str(*why)));
        return false;
      }
  if (ControlPanel* cp = hooks_.control) {
    cp->modeBox()->setCurrentIndex(static_cast<int>(ControlMode::Hybrid));
    const int law = cp->lawBox()->findData(static_cast<int>(e.acceptedConfig().axes[0].law));
    if (law >= 0) cp->lawBox()->setCurrentIndex(law);
    if (cp->lengthBox()->value() > 0.0) cp->setLengthS(0.0);  // the protocol says how long
  }
  if (auto why = e.arm()) {
    showError(tr("Not armed: %1").arg(str(*why)));
    return false;
  }
  const auto pause = p.nextPause(done, planned);
  const std::uint64_t seg_end = pause ? pause->first : planned;
  try {
    if (new_run) {
      DurabilityRun r;
      r.name = p.name;
      r.footwear_id = ctx.footwear_id;
      r.operator_name = ctx.operator_name;
      r.planned_cycles = planned;
      r.stride_s = stride;
      r.protocol_json = durabilityProtocolJson(p);
      nlohmann::json setup{{"source", "rrf-workbench"},
                           {"protocol_file", protocol_path_.toStdString()},
                           {"profile", ctx.profile_name},
                           {"profile_hash", ctx.profile_hash},
                           {"controller", lawName(e.acceptedConfig().axes[0].law)},
                           {"mode", "hybrid"},
                           {"gains", hooks_.gains_set_name ? hooks_.gains_set_name().toStdString() : std::string()},
                           {"rig", session_.rigDescription()}};
      r.setup_json = setup.dump();
      id = log_->createRun(r);
      log_->addNotice(id, DurabilityNotice{0, {}, NoticeKind::Start, "started: " + p.name, "{}"});
      notices_->clear();
      addNotice(tr("started: %1").arg(str(p.name)), NoticeKind::Start, 0);
    } else {
      if (existing.status == RunStatus::Interrupted) {
        log_->addNotice(id, DurabilityNotice{done, {}, NoticeKind::Interrupted, existing.status_reason, "{}"});
        addNotice(tr("found interrupted: %1").arg(str(existing.status_reason)), NoticeKind::Interrupted, done);
      }
      const std::string why = "resumed after " + std::string(runStatusName(existing.status)) +
                              (existing.status_reason.empty() ? "" : " (" + existing.status_reason + ")");
      log_->addNotice(id, DurabilityNotice{done, {}, NoticeKind::Resume, why, "{}"});
      addNotice(str(why), NoticeKind::Resume, done);
      // A resume runs with the workbench's setup as it is now: say so when it is not the first segment's.
      const auto segs = log_->segments(id);
      if (!segs.empty() && segs.front().trial) {
        if (const auto store = workspace_.store()) {
          const std::string first_profile = store->meta(*segs.front().trial).profile_name;
          if (first_profile != ctx.profile_name)
            addNotice(tr("NOTE: resumed with the profile in use (%1), not the first segment's (%2)")
                          .arg(str(ctx.profile_name), str(first_profile)),
                      NoticeKind::Failure, done);
        }
      }
      const auto sj = nlohmann::json::parse(existing.setup_json, nullptr, false);
      if (!sj.is_discarded() && sj.value("source", std::string()) != "rrf-workbench")
        addNotice(tr("NOTE: this run was started by %1; the workbench resumes it with its own setup")
                      .arg(str(sj.value("source", std::string("another program")))),
                  NoticeKind::Operator, done);
    }
    log_->setStatus(id, RunStatus::Running);
  } catch (const std::exception& ex) {
    (void)e.stop();
    showError(tr("The run could not be stored: %1").arg(str(ex.what())));
    return false;
  }
  run_ = id;
  run_protocol_ = p;
  planned_ = planned;
  stride_s_ = stride;
  planned_pause_ = pause;
  DurabilitySegmentPlan plan;
  plan.run = id;
  plan.first_cycle = done;
  plan.end_cycle = seg_end;
  plan.period_s = stride;
  plan.rate_hz = rate;
  const std::string notes =
      "durability run " + std::to_string(id) + " (" + p.name + "), from cycle " + std::to_string(done);
  segment_ = std::make_unique<DurabilitySegmentFilter>(p, plan, *log_, notes,
                                                       [this](const StoredCycle& c) { appendCycle(c); });
  recording_.setFilter(segment_.get());
  loadPlots(id);
  notices_seen_ = 0;
  request_ = Request::None;
  stop_sent_ = false;
  phase_ = Phase::Arming;
  showBanner(tr("RUNNING: %1 - cycle %2 to %3 of %4").arg(str(p.name)).arg(done).arg(seg_end).arg(planned), "#c8e6c9");
  reloadRuns();
  updateSummary();
  updateButtons();
  return true;
}

bool DurabilityView::pauseRun() {
  if (phase_ == Phase::Idle) {
    showError(tr("No segment is running."));
    return false;
  }
  request_ = Request::Pause;
  request_at_ = segment_ && segment_->recorder() ? segment_->recorder()->cyclesDone() : 0;
  addNotice(tr("pause asked: the run stops at the end of the cycle in progress"), NoticeKind::Operator, request_at_);
  if (phase_ == Phase::Arming) (void)session_.engine().stop();
  updateButtons();
  return true;
}

bool DurabilityView::stopRun() {
  if (phase_ == Phase::Idle) {
    if (run_ == 0 || !log_) {
      showError(tr("No run to stop."));
      return false;
    }
    const std::uint64_t done = log_->cyclesDone(run_);
    log_->setStatus(run_, RunStatus::Stopped, "stopped by the operator while paused");
    log_->addNotice(run_, DurabilityNotice{done, {}, NoticeKind::Stop, "stopped by the operator while paused", "{}"});
    addNotice(tr("stopped by the operator (resumable later)"), NoticeKind::Stop, done);
    showBanner(
        tr("STOPPED at cycle %1 of %2 (resumable later: select the run, Resume selected)").arg(done).arg(planned_),
        "#e0e0e0");
    reloadRuns();
    updateButtons();
    return true;
  }
  request_ = Request::Stop;
  request_at_ = segment_ && segment_->recorder() ? segment_->recorder()->cyclesDone() : 0;
  addNotice(tr("stop asked: the run stops at the end of the cycle in progress"), NoticeKind::Operator, request_at_);
  if (phase_ == Phase::Arming) (void)session_.engine().stop();
  updateButtons();
  return true;
}

void DurabilityView::refresh() {
  if (phase_ == Phase::Idle) return;
  Engine& e = session_.engine();
  const EngineState st = e.status().state;
  if (phase_ == Phase::Arming) {
    if (st == EngineState::Armed && request_ == Request::None) {
      if (auto why = e.start())
        showError(tr("Not started: %1").arg(str(*why)));
      else
        phase_ = Phase::Running;
    } else if (st == EngineState::Running) {
      phase_ = Phase::Running;
    } else if (st == EngineState::Idle || st == EngineState::Faulted) {
      if (!segment_->attached()) {  // disarmed or tripped before the segment's trial began
        concludeSegment();
        return;
      }
      phase_ = Phase::Running;
    }
  }
  DurabilityRecorder* rec = segment_->recorder();
  if (rec != nullptr && !stop_sent_ && st == EngineState::Running) {
    const std::uint64_t done = rec->cyclesDone();
    const bool at_boundary = request_ != Request::None && done > request_at_;
    if (rec->endReached() || at_boundary || !segment_->error().empty()) {
      stop_sent_ = true;
      if (auto why = e.stop()) showError(tr("Stop refused: %1").arg(str(*why)));
    }
  }
  if (rec != nullptr) {
    const auto& ns = rec->notices();
    for (; notices_seen_ < ns.size(); ++notices_seen_) {
      const DurabilityNotice& n = ns[notices_seen_];
      addNotice(str(n.text), n.kind, n.cycle);
      if (n.kind == NoticeKind::Maintenance || n.kind == NoticeKind::Detection) Q_EMIT attention(str(n.text), true);
    }
  }
  updateProgress();
  updateBands();
  for (CycleTrendPlot* p : plots_) p->refresh();
  if (segment_->finished()) concludeSegment();
}

void DurabilityView::updateProgress() {
  if (run_ == 0) return;
  const DurabilityRecorder* rec = segment_ ? segment_->recorder() : nullptr;
  const std::uint64_t done = rec ? rec->cyclesDone() : (log_ ? log_->cyclesDone(run_) : 0);
  const std::uint64_t left = planned_ > done ? planned_ - done : 0;
  const std::int64_t seg = segment_ && segment_->attached() ? segment_->plan().segment : -1;
  progress_->setText(tr("Cycles %1 / %2 - time left %3 (%4 cycles x %5 s)\nSegment %6%7 - raw cycles kept %8")
                         .arg(done)
                         .arg(planned_)
                         .arg(duration(static_cast<double>(left) * stride_s_))
                         .arg(left)
                         .arg(stride_s_, 0, 'g', 4)
                         .arg(seg >= 0 ? QString::number(seg) : tr("(arming)"))
                         .arg(planned_pause_ ? tr(", pauses at cycle %1").arg(planned_pause_->first) : QString())
                         .arg(rec ? rec->rawCyclesKept() : 0));
  bar_->setValue(planned_ > 0 ? static_cast<int>(1000.0 * static_cast<double>(done) / static_cast<double>(planned_))
                              : 0);
}

void DurabilityView::updateBands() {
  const DurabilityRecorder* rec = segment_ ? segment_->recorder() : nullptr;
  if (rec == nullptr) return;
  for (std::size_t f = 0; f < kLiveFigures.size(); ++f) {
    const CycleTrendMonitor& mon = f < 2 ? rec->trends() : rec->maintenance();
    for (std::size_t r = 0; r < mon.rules().size(); ++r) {
      const TrendRule& rule = mon.rules()[r];
      if (rule.quantity != kLiveFigures[f].quantity) continue;
      const TrendState s = mon.state(r);
      double lo = std::numeric_limits<double>::quiet_NaN(), hi = lo;
      if (s.baseline_n >= rule.baseline_cycles && std::isfinite(s.baseline_mean)) {
        const double m = s.baseline_mean * kLiveFigures[f].scale;
        const double d = std::abs(m) * rule.limit_fraction;
        lo = rule.direction > 0 ? m : m - d;
        hi = rule.direction < 0 ? m : m + d;
      }
      plots_[f]->setBand(jointIndex(rule.joint), lo, hi);
    }
  }
}

void DurabilityView::loadPlots(std::int64_t run) {
  for (CycleTrendPlot* p : plots_) p->clearPoints();
  if (!log_) return;
  // Once per segment: the cycles stored before it (a resumed run's plot shows the whole run).
  try {
    for (const StoredCycle& c : log_->cycles(run)) appendCycle(c);
  } catch (const std::exception& e) {
    showError(str(e.what()));
  }
  for (CycleTrendPlot* p : plots_) p->refresh();
}

void DurabilityView::appendCycle(const StoredCycle& c) {
  const auto x = static_cast<double>(c.metrics.index);
  for (std::size_t f = 0; f < kLiveFigures.size(); ++f)
    for (Joint j : kAllJoints)
      plots_[f]->append(
          jointIndex(j), x,
          cycleQuantityValue(c.metrics.joints[jointIndex(j)], kLiveFigures[f].quantity) * kLiveFigures[f].scale);
}

void DurabilityView::concludeSegment() {
  recording_.setFilter(nullptr);
  const bool began = segment_ && segment_->attached();
  const std::string seg_error = segment_ ? segment_->error() : std::string();
  const std::uint64_t raw = segment_ && segment_->recorder() ? segment_->recorder()->rawCyclesKept() : 0;
  const Request request = request_;
  phase_ = Phase::Idle;
  request_ = Request::None;
  std::uint64_t done = 0;
  try {
    done = log_->cyclesDone(run_);
    const auto end = recording_.lastEnd();
    const EngineStatus es = session_.engine().status();
    const bool tripped =
        (began && end && (end->outcome == TrialOutcome::Trip || end->outcome == TrialOutcome::EStop)) ||
        (!began && es.state == EngineState::Faulted);
    const RecorderStatus rs = recording_.status();
    std::string failure = seg_error;
    if (failure.empty() && began && rs.state == RecorderState::Failed) failure = rs.error;
    if (failure.empty() && tripped) {
      const std::string reason = end && !end->reason.empty() ? end->reason
                                 : es.last_trip              ? describeTrip(*es.last_trip).toStdString()
                                                             : std::string("a trip");
      failure = "the supervisor stopped the segment: " + reason;
    }
    if (!failure.empty()) {
      log_->setStatus(run_, RunStatus::Failed, failure);
      log_->addNotice(run_, DurabilityNotice{done, {}, NoticeKind::Failure, failure, "{}"});
      addNotice(str(failure), NoticeKind::Failure, done);
      const QString text = tr("FAILED at cycle %1 of %2: %3. What was stored stays; find the cause, Reset, then "
                              "Resume.")
                               .arg(done)
                               .arg(planned_)
                               .arg(str(failure));
      showBanner(text, "#ffcdd2");
      Q_EMIT attention(text, true);
    } else if (done >= planned_) {
      log_->setStatus(run_, RunStatus::Completed);
      log_->addNotice(
          run_, DurabilityNotice{done, {}, NoticeKind::End, "completed " + std::to_string(done) + " cycles", "{}"});
      addNotice(tr("completed %1 cycles").arg(done), NoticeKind::End, done);
      const QString text = tr("COMPLETED: %1 cycles. Export the report below.").arg(done);
      showBanner(text, "#bbdefb");
      Q_EMIT attention(text, false);
    } else if ((planned_pause_ && done >= planned_pause_->first) || request == Request::Pause) {
      const bool planned_pause = planned_pause_ && done >= planned_pause_->first;
      const std::string prompt = planned_pause
                                     ? (planned_pause_->second.empty() ? "planned pause" : planned_pause_->second)
                                     : "paused by the operator";
      log_->setStatus(run_, RunStatus::Paused, prompt);
      log_->addNotice(run_, DurabilityNotice{done, {}, NoticeKind::Pause, prompt, "{}"});
      addNotice(str(prompt), NoticeKind::Pause, done);
      const QString text = tr("PAUSED after cycle %1 of %2: %3\nDo what it asks, then press Resume.")
                               .arg(done)
                               .arg(planned_)
                               .arg(str(prompt));
      showBanner(text, "#fff59d");
      Q_EMIT attention(text, false);
    } else {
      const std::string why = request == Request::Stop ? "stopped by the operator" : "stopped from Operate (Stop)";
      log_->setStatus(run_, RunStatus::Stopped, why);
      log_->addNotice(run_, DurabilityNotice{done, {}, NoticeKind::Stop, why, "{}"});
      addNotice(str(why) + tr(" (resumable later)"), NoticeKind::Stop, done);
      const QString text =
          tr("STOPPED at cycle %1 of %2 (%3); Resume continues it.").arg(done).arg(planned_).arg(str(why));
      showBanner(text, "#e0e0e0");
      Q_EMIT attention(text, false);
    }
  } catch (const std::exception& e) {
    showError(tr("The run's status could not be stored: %1").arg(str(e.what())));
  }
  raw_kept_before_ += raw;
  segment_.reset();
  progress_->setText(
      tr("Cycles %1 / %2 - time left %3 (%4 cycles x %5 s)\nLast segment ended: raw cycles kept in it %6")
          .arg(done)
          .arg(planned_)
          .arg(duration(static_cast<double>(planned_ > done ? planned_ - done : 0) * stride_s_))
          .arg(planned_ > done ? planned_ - done : 0)
          .arg(stride_s_, 0, 'g', 4)
          .arg(raw));
  updateSummary();
  reloadRuns();
  updateButtons();
}

// ------------------------------------------------------------------------------------------ export

std::optional<QString> DurabilityView::exportHtml(const QString& path, std::int64_t run) {
  return exportReport(path, run, 0);
}
std::optional<QString> DurabilityView::exportPdf(const QString& path, std::int64_t run) {
  return exportReport(path, run, 1);
}
std::optional<QString> DurabilityView::exportCsv(const QString& path, std::int64_t run) {
  return exportReport(path, run, 2);
}

std::optional<QString> DurabilityView::exportReport(const QString& path, std::int64_t run, int kind) {
  if (run == 0) run = run_;
  if (run == 0 || !log_) return tr("No run to export.");
  try {
    const auto store = workspace_.store();
    const DurabilityReportData report = loadDurabilityReport(*log_, run, store.get());
    const std::filesystem::path file(path.toStdString());
    if (kind == 0) {
      writeDurabilityHtmlFile(file, {report});
    } else if (kind == 2) {
      writeDurabilityCsvFile(file, report);
    } else {
      const QByteArray pdf = durabilityPdf(report);
      QFile f(path);
      if (!f.open(QIODevice::WriteOnly) || f.write(pdf) != pdf.size())
        return tr("%1 cannot be written: %2").arg(path, f.errorString());
    }
  } catch (const std::exception& e) {
    return tr("Not exported: %1").arg(str(e.what()));
  }
  addNotice(tr("exported %1").arg(QDir::toNativeSeparators(path)), NoticeKind::Operator, log_->cyclesDone(run));
  return std::nullopt;
}

}  // namespace rrf::gui
