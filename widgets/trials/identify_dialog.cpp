#include "trials/identify_dialog.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFontDatabase>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QTabWidget>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "trials/identification_results.hpp"
#include "trials/identification_worker.hpp"
#include "trials/identified_params_table.hpp"
#include "trials/plot_export.hpp"
#include "trials/workspace.hpp"
#include "twin/twin_params_file.hpp"

namespace rrf::gui {
namespace {

QString jointText(Joint j) {
  const std::string_view n = jointName(j);
  return QString::fromUtf8(n.data(), static_cast<int>(n.size()));
}

QString trialLabel(const TrialSummary& t) {
  QString s = QStringLiteral("#%1 %2").arg(t.id.value).arg(QString::fromStdString(t.controller));
  if (!t.profile_name.empty()) s += QStringLiteral(" - ") + QString::fromStdString(t.profile_name);
  if (std::isfinite(t.last_t_s)) s += QStringLiteral(" (%1 s)").arg(t.last_t_s, 0, 'f', 1);
  return s;
}

// Which joints the trial's configuration enabled (nothing known: none).
std::array<bool, kJointCount> enabledJoints(const TrialMeta& m) {
  std::array<bool, kJointCount> on{};
  const auto j = nlohmann::json::parse(m.config_json, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return on;
  const auto axes = j.find("axes");
  if (axes == j.end() || !axes->is_object()) return on;
  for (Joint jt : kAllJoints) {
    const auto ax = axes->find(std::string(jointName(jt)));
    if (ax == axes->end() || !ax->is_object()) continue;
    const auto en = ax->find("enabled");
    on[jointIndex(jt)] = en != ax->end() && en->is_boolean() && en->get<bool>();
  }
  return on;
}

}  // namespace

IdentifyDialog::IdentifyDialog(Workspace& workspace, IdentificationResults& results, QWidget* parent)
    : QDialog(parent), workspace_(workspace), results_(results) {
  setObjectName(QStringLiteral("identify-dialog"));
  setWindowTitle(tr("Identify the twin's CCM parameters"));
  setModal(false);  // the window's E-stop stays reachable while a fit runs
  job_ = new IdentificationJob(this);
  buildUi();
  connect(job_, &IdentificationJob::progress, this, &IdentifyDialog::onProgress);
  connect(job_, &IdentificationJob::finished, this, &IdentifyDialog::onFinished);
  connect(job_, &IdentificationJob::failed, this, &IdentifyDialog::onFailed);
  connect(&results_, &IdentificationResults::changed, this, [this] {
    table_->setColumns(results_.columns());
    updateButtons();
  });
  table_->setColumns(results_.columns());
  updateButtons();
}

IdentifyDialog::~IdentifyDialog() = default;  // the job (a child) cancels and waits

void IdentifyDialog::buildUi() {
  auto* layout = new QVBoxLayout(this);
  auto* top = new QHBoxLayout;

  auto* trials_box = new QGroupBox(tr("Trials"), this);
  auto* tl = new QVBoxLayout(trials_box);
  tl->addWidget(new QLabel(tr("Fit (checked):"), trials_box));
  fit_list_ = new QListWidget(trials_box);
  fit_list_->setObjectName(QStringLiteral("identify-fit-trials"));
  fit_list_->setMinimumWidth(280);
  tl->addWidget(fit_list_, 1);
  auto* ho = new QHBoxLayout;
  ho->addWidget(new QLabel(tr("Held out:"), trials_box));
  held_out_box_ = new QComboBox(trials_box);
  held_out_box_->setObjectName(QStringLiteral("identify-held-out"));
  held_out_box_->setToolTip(tr("A trial not fitted: predicted by the identified and by the prior twin"));
  ho->addWidget(held_out_box_, 1);
  tl->addLayout(ho);
  connect(held_out_box_, QOverload<int>::of(&QComboBox::activated), this, [this](int) { heldOutChanged(); });
  connect(fit_list_, &QListWidget::itemChanged, this, [this] { updateButtons(); });
  top->addWidget(trials_box, 3);

  auto* fit_box = new QGroupBox(tr("Fit"), this);
  auto* form = new QFormLayout(fit_box);
  auto* joints = new QHBoxLayout;
  for (Joint j : kAllJoints) {
    auto* b = new QCheckBox(jointText(j), fit_box);
    b->setObjectName(QStringLiteral("identify-joint-%1").arg(jointText(j)));
    connect(b, &QCheckBox::toggled, this, [this] { updateButtons(); });
    joint_boxes_[jointIndex(j)] = b;
    joints->addWidget(b);
  }
  joints->addStretch(1);
  form->addRow(tr("Joints"), joints);
  prior_box_ = new QComboBox(fit_box);
  prior_box_->setObjectName(QStringLiteral("identify-prior"));
  prior_box_->setToolTip(tr("The starting point of the fit, and every parameter it holds"));
  form->addRow(tr("Prior twin"), prior_box_);
  auto* file_row = new QHBoxLayout;
  prior_file_ = new QLineEdit(fit_box);
  prior_file_->setObjectName(QStringLiteral("identify-prior-file"));
  prior_file_->setPlaceholderText(tr("twin parameter file (.json)"));
  prior_browse_ = new QPushButton(tr("Browse..."), fit_box);
  file_row->addWidget(prior_file_, 1);
  file_row->addWidget(prior_browse_);
  form->addRow(QString(), file_row);
  connect(prior_box_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, [this](int) { updateButtons(); });
  connect(prior_browse_, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, tr("Prior twin"), prior_file_->text(),
                                                   tr("Twin parameters (*.json);;All files (*)"));
    if (f.isEmpty()) return;
    prior_file_->setText(f);
    setPrior(PriorSource::File, f);
  });
  segment_box_ = new QDoubleSpinBox(fit_box);
  segment_box_->setObjectName(QStringLiteral("identify-segment"));
  segment_box_->setRange(0.1, 10.0);
  segment_box_->setSingleStep(0.1);
  segment_box_->setDecimals(2);
  segment_box_->setValue(FitOptions{}.segment_s);
  segment_box_->setSuffix(QStringLiteral(" s"));
  segment_box_->setToolTip(
      tr("Multiple shooting: each record is cut into segments of this length, each simulated "
         "from a state of its own"));
  connect(segment_box_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this,
          [this](double s) { Q_EMIT segmentChanged(s); });
  form->addRow(tr("Segment length"), segment_box_);
  iterations_box_ = new QSpinBox(fit_box);
  iterations_box_->setObjectName(QStringLiteral("identify-iterations"));
  iterations_box_->setRange(1, 1000);
  iterations_box_->setValue(FitOptions{}.max_iterations);
  form->addRow(tr("Max iterations"), iterations_box_);
  auto* run_row = new QHBoxLayout;
  identify_button_ = new QPushButton(tr("Identify"), fit_box);
  identify_button_->setObjectName(QStringLiteral("identify-run"));
  identify_button_->setDefault(true);
  cancel_button_ = new QPushButton(tr("Cancel fit"), fit_box);
  cancel_button_->setObjectName(QStringLiteral("identify-cancel"));
  run_row->addWidget(identify_button_);
  run_row->addWidget(cancel_button_);
  run_row->addStretch(1);
  form->addRow(QString(), run_row);
  connect(identify_button_, &QPushButton::clicked, this, [this] {
    if (auto err = startFit()) showMessage(*err, true);
  });
  connect(cancel_button_, &QPushButton::clicked, this, &IdentifyDialog::cancelFit);
  top->addWidget(fit_box, 2);
  layout->addLayout(top);

  auto* progress_row = new QHBoxLayout;
  progress_bar_ = new QProgressBar(this);
  progress_bar_->setObjectName(QStringLiteral("identify-progress"));
  progress_bar_->setRange(0, iterations_box_->value());
  progress_bar_->setValue(0);
  progress_bar_->setFormat(tr("%v / %m iterations"));
  progress_label_ = new QLabel(this);
  progress_label_->setObjectName(QStringLiteral("identify-progress-text"));
  progress_row->addWidget(progress_bar_, 1);
  progress_row->addWidget(progress_label_, 2);
  layout->addLayout(progress_row);
  message_ = new QLabel(this);
  message_->setObjectName(QStringLiteral("identify-message"));
  message_->setWordWrap(true);
  message_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(message_);

  tabs_ = new QTabWidget(this);
  report_ = new QPlainTextEdit(tabs_);
  report_->setObjectName(QStringLiteral("identify-report"));
  report_->setReadOnly(true);
  report_->setLineWrapMode(QPlainTextEdit::NoWrap);
  report_->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
  report_->setPlaceholderText(tr("The report of the fit appears here."));
  tabs_->addTab(report_, tr("Report"));
  auto* side = new QWidget(tabs_);
  auto* sl = new QVBoxLayout(side);
  sl->setContentsMargins(0, 0, 0, 0);
  table_ = new IdentifiedParamsTable(side);
  sl->addWidget(table_, 1);
  auto* side_buttons = new QHBoxLayout;
  load_button_ = new QPushButton(tr("Load identified twin..."), side);
  load_button_->setObjectName(QStringLiteral("identify-load"));
  load_button_->setToolTip(tr("Add the estimates of a saved identified twin (its provenance) as a column"));
  clear_button_ = new QPushButton(tr("Clear the list"), side);
  side_buttons->addWidget(load_button_);
  side_buttons->addWidget(clear_button_);
  side_buttons->addStretch(1);
  auto* legend = new QLabel(tr("First column: the baseline. Bold on yellow: a change larger than the combined "
                               "standard error. Grey: held at the prior."),
                            side);
  legend->setWordWrap(true);
  side_buttons->addWidget(legend, 1);
  sl->addLayout(side_buttons);
  tabs_->addTab(side, tr("Parameters side by side"));
  layout->addWidget(tabs_, 1);
  connect(iterations_box_, QOverload<int>::of(&QSpinBox::valueChanged), this, [this](int n) {
    if (!job_->isRunning() && progress_bar_->value() <= 0) progress_bar_->setRange(0, n);
  });
  connect(load_button_, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getOpenFileName(
        this, tr("Identified twin"), workspace_.isOpen() ? QFileInfo(workspace_.path()).absolutePath() : QString(),
        tr("Twin parameters (*.json)"));
    if (f.isEmpty()) return;
    if (auto err = loadIdentifiedTwin(f))
      showMessage(*err, true);
    else
      showMessage(tr("Loaded %1.").arg(f), false);
  });
  connect(clear_button_, &QPushButton::clicked, this, [this] { results_.clear(); });

  auto* bottom = new QHBoxLayout;
  save_button_ = new QPushButton(tr("Save identified twin..."), this);
  save_button_->setObjectName(QStringLiteral("identify-save"));
  auto* close = new QPushButton(tr("Close"), this);
  close->setAutoDefault(false);
  bottom->addWidget(save_button_);
  bottom->addStretch(1);
  bottom->addWidget(close);
  layout->addLayout(bottom);
  connect(save_button_, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getSaveFileName(
        this, tr("Save identified twin"), QStringLiteral("identified-twin.json"), tr("Twin parameters (*.json)"));
    if (f.isEmpty()) return;
    if (auto err = saveIdentifiedTwin(f))
      showMessage(*err, true);
    else
      showMessage(tr("Saved the identified twin to %1 (rrf-trial run --twin and the workbench read it).").arg(f),
                  false);
  });
  connect(close, &QPushButton::clicked, this, &QDialog::hide);
  resize(980, 680);
}

void IdentifyDialog::showMessage(const QString& text, bool error) {
  message_->setText(text);
  message_->setStyleSheet(error ? QStringLiteral("color: #b71c1c;") : QStringLiteral("color: #2e7d32;"));
}

void IdentifyDialog::setTrials(const std::vector<TrialSummary>& trials) {
  trials_ = trials;
  metas_.clear();
  const auto store = workspace_.store();
  std::array<bool, kJointCount> enabled{};
  if (store)
    for (const TrialSummary& t : trials_) {
      try {
        TrialMeta m = store->meta(t.id);
        const auto on = enabledJoints(m);
        for (std::size_t j = 0; j < kJointCount; ++j) enabled[j] = enabled[j] || on[j];
        metas_.emplace(t.id.value, std::move(m));
      } catch (const std::exception& e) {
        showMessage(tr("Trial #%1: %2").arg(t.id.value).arg(QString::fromStdString(e.what())), true);
      }
    }
  {
    const QSignalBlocker block(fit_list_);
    fit_list_->clear();
    for (const TrialSummary& t : trials_) {
      auto* item = new QListWidgetItem(trialLabel(t), fit_list_);
      item->setData(Qt::UserRole, QVariant::fromValue<qlonglong>(t.id.value));
      item->setFlags(Qt::ItemIsEnabled | Qt::ItemIsUserCheckable);
      item->setCheckState(Qt::Checked);
    }
  }
  held_out_box_->clear();
  held_out_box_->addItem(tr("none"));
  for (const TrialSummary& t : trials_)
    held_out_box_->addItem(trialLabel(t), QVariant::fromValue<qlonglong>(t.id.value));
  if (enabled[0] || enabled[1])
    for (Joint j : kAllJoints) joint_boxes_[jointIndex(j)]->setChecked(enabled[jointIndex(j)]);
  else
    joint_boxes_[jointIndex(Joint::Ankle)]->setChecked(true);
  // The prior: the twin the first trial recorded, when it recorded one.
  const QString file = prior_file_->text();
  prior_box_->clear();
  const auto first = trials_.empty() ? metas_.end() : metas_.find(trials_.front().id.value);
  if (first != metas_.end() && !first->second.twin_params_json.empty())
    prior_box_->addItem(tr("the twin trial #%1 recorded").arg(first->first),
                        static_cast<int>(PriorSource::RecordedTwin));
  prior_box_->addItem(tr("the calibrated twin"), static_cast<int>(PriorSource::CalibratedTwin));
  prior_box_->addItem(tr("a twin file"), static_cast<int>(PriorSource::File));
  prior_box_->setCurrentIndex(0);
  prior_file_->setText(file);
  message_->clear();
  updateButtons();
}

void IdentifyDialog::setFitTrials(const std::vector<TrialId>& ids) {
  for (int i = 0; i < fit_list_->count(); ++i) {
    QListWidgetItem* item = fit_list_->item(i);
    const TrialId id{item->data(Qt::UserRole).toLongLong()};
    if (item->flags() & Qt::ItemIsUserCheckable)
      item->setCheckState(std::find(ids.begin(), ids.end(), id) != ids.end() ? Qt::Checked : Qt::Unchecked);
  }
  updateButtons();
}

void IdentifyDialog::setHeldOut(std::optional<TrialId> id) {
  const int at = id ? held_out_box_->findData(QVariant::fromValue<qlonglong>(id->value)) : 0;
  held_out_box_->setCurrentIndex(at >= 0 ? at : 0);
  heldOutChanged();
}

void IdentifyDialog::setJoints(const std::vector<Joint>& joints) {
  for (Joint j : kAllJoints)
    joint_boxes_[jointIndex(j)]->setChecked(std::find(joints.begin(), joints.end(), j) != joints.end());
}

void IdentifyDialog::setPrior(PriorSource source, const QString& file) {
  const int at = prior_box_->findData(static_cast<int>(source));
  if (at >= 0) prior_box_->setCurrentIndex(at);
  if (!file.isEmpty()) prior_file_->setText(file);
  updateButtons();
}

void IdentifyDialog::heldOutChanged() {
  const QVariant held = held_out_box_->currentData();
  // The held-out trial is not fitted: unchecked and not checkable while it is held out.
  const QSignalBlocker block(fit_list_);
  for (int i = 0; i < fit_list_->count(); ++i) {
    QListWidgetItem* item = fit_list_->item(i);
    const bool is_held = held.isValid() && item->data(Qt::UserRole) == held;
    const bool was_checkable = item->flags() & Qt::ItemIsUserCheckable;
    if (is_held) {
      item->setCheckState(Qt::Unchecked);
      item->setFlags(Qt::NoItemFlags);
    } else if (!was_checkable) {
      item->setFlags(Qt::ItemIsEnabled | Qt::ItemIsUserCheckable);
      item->setCheckState(Qt::Checked);
    }
  }
  updateButtons();
}

std::optional<QString> IdentifyDialog::buildRequest(IdentificationRequest& out) const {
  IdentificationRequest r;
  for (int i = 0; i < fit_list_->count(); ++i) {
    const QListWidgetItem* item = fit_list_->item(i);
    if (item->checkState() == Qt::Checked) r.fit_trials.push_back(TrialId{item->data(Qt::UserRole).toLongLong()});
  }
  if (r.fit_trials.empty()) return tr("Check at least one trial to fit.");
  if (const QVariant h = held_out_box_->currentData(); h.isValid()) r.held_out = TrialId{h.toLongLong()};
  r.joints.clear();
  for (Joint j : kAllJoints)
    if (joint_boxes_[jointIndex(j)]->isChecked()) r.joints.push_back(j);
  if (r.joints.empty()) return tr("Check a joint to identify.");
  const auto source = static_cast<PriorSource>(prior_box_->currentData().toInt());
  try {
    switch (source) {
      case PriorSource::RecordedTwin: {
        const auto it = metas_.find(trials_.empty() ? 0 : trials_.front().id.value);
        if (it == metas_.end() || it->second.twin_params_json.empty())
          return tr("The first trial recorded no twin: choose the calibrated twin or a file.");
        r.prior =
            parseTwinParams(it->second.twin_params_json, "the twin trial #" + std::to_string(it->first) + " recorded");
        break;
      }
      case PriorSource::CalibratedTwin:
        r.prior = RigTwinParams{};
        break;
      case PriorSource::File:
        if (prior_file_->text().trimmed().isEmpty()) return tr("Choose the prior twin file (Browse...).");
        r.prior = loadTwinParamsFile(prior_file_->text().trimmed().toStdString());
        break;
    }
  } catch (const std::exception& e) {
    return tr("The prior twin cannot be read: %1").arg(QString::fromStdString(e.what()));
  }
  r.options.segment_s = segment_box_->value();
  r.options.max_iterations = iterations_box_->value();
  out = std::move(r);
  return std::nullopt;
}

std::optional<QString> IdentifyDialog::startFit() {
  if (job_->isRunning()) return tr("A fit is running: cancel it first.");
  const auto store = workspace_.store();
  if (!store) return tr("No workspace is open.");
  IdentificationRequest request;
  if (auto err = buildRequest(request)) return err;
  fit_joints_ = request.joints;
  progress_bar_->setRange(0, request.options.max_iterations);
  progress_bar_->setValue(0);
  QStringList ids;
  for (TrialId t : request.fit_trials) ids << QStringLiteral("#%1").arg(t.value);
  progress_label_->setText(tr("reading trial(s) %1...").arg(ids.join(QStringLiteral(", "))));
  report_->clear();
  if (!job_->start(store, std::move(request))) return tr("A fit is running: cancel it first.");
  showMessage(tr("Fitting trial(s) %1 off the GUI thread; Cancel fit stops it after the current iteration.")
                  .arg(ids.join(QStringLiteral(", "))),
              false);
  updateButtons();
  return std::nullopt;
}

void IdentifyDialog::cancelFit() {
  if (!job_->isRunning()) return;
  job_->cancel();
  progress_label_->setText(progress_label_->text() + tr(" - cancelling..."));
  updateButtons();
}

bool IdentifyDialog::fitRunning() const { return job_->isRunning(); }

std::shared_ptr<const IdentificationResult> IdentifyDialog::lastResult() const { return job_->result(); }

void IdentifyDialog::onProgress(const FitProgress& p) {
  std::size_t k = 0;
  while (k < fit_joints_.size() && fit_joints_[k] != p.joint) ++k;
  const QString of = fit_joints_.size() > 1 ? tr(" (joint %1 of %2)").arg(k + 1).arg(fit_joints_.size()) : QString();
  progress_bar_->setRange(0, std::max(1, p.max_iterations));
  progress_bar_->setValue(std::min(p.iteration, std::max(1, p.max_iterations)));
  progress_label_->setText(tr("%1%2: iteration %3 / %4, cost %5, %6 s")
                               .arg(jointText(p.joint), of)
                               .arg(p.iteration)
                               .arg(p.max_iterations)
                               .arg(p.cost, 0, 'g', 5)
                               .arg(p.elapsed_s, 0, 'f', 1));
}

void IdentifyDialog::onFinished(std::shared_ptr<const IdentificationResult> result) {
  report_->setPlainText(QString::fromStdString(identificationReportText(*result)));
  if (result->cancelled) {
    progress_label_->setText(progress_label_->text().remove(tr(" - cancelling...")) + tr(" - cancelled"));
    showMessage(tr("The fit was cancelled: the report shows where it stopped; it is not added to the comparison."),
                true);
  } else {
    progress_bar_->setValue(progress_bar_->maximum());
    const std::size_t i = results_.addResult(result);
    showMessage(
        tr("Identified: %1. Save identified twin... writes it as a twin file.").arg(results_.entries()[i].title),
        false);
  }
  tabs_->setCurrentIndex(0);
  updateButtons();
  Q_EMIT fitEnded(true);
}

void IdentifyDialog::onFailed(const QString& message) {
  progress_label_->setText(tr("failed"));
  showMessage(message, true);
  updateButtons();
  Q_EMIT fitEnded(false);
}

std::optional<QString> IdentifyDialog::saveIdentifiedTwin(const QString& path) const {
  const auto r = job_->result();
  if (!r) return tr("could not write '%1': no fit has finished").arg(path);
  std::string text;
  try {
    text = identifiedTwinJson(*r);
  } catch (const std::exception& e) {
    return tr("could not write '%1': %2").arg(path, QString::fromStdString(e.what()));
  }
  return writeFileBytes(path, QByteArray(text.data(), static_cast<int>(text.size())));
}

std::optional<QString> IdentifyDialog::loadIdentifiedTwin(const QString& path) {
  if (auto err = results_.addFile(path)) return err;
  tabs_->setCurrentIndex(1);
  return std::nullopt;
}

void IdentifyDialog::updateButtons() {
  const bool running = job_->isRunning();
  bool any = false;
  for (int i = 0; i < fit_list_->count(); ++i) any = any || fit_list_->item(i)->checkState() == Qt::Checked;
  bool joint = false;
  for (QCheckBox* b : joint_boxes_) joint = joint || b->isChecked();
  identify_button_->setEnabled(!running && any && joint);
  cancel_button_->setEnabled(running && !job_->cancelRequested());
  save_button_->setEnabled(!running && job_->result() != nullptr);
  const bool file = static_cast<PriorSource>(prior_box_->currentData().toInt()) == PriorSource::File;
  prior_file_->setEnabled(file && !running);
  prior_browse_->setEnabled(file && !running);
  for (QWidget* w :
       std::initializer_list<QWidget*>{fit_list_, held_out_box_, prior_box_, segment_box_, iterations_box_})
    w->setEnabled(!running);
  for (QCheckBox* b : joint_boxes_) b->setEnabled(!running);
  clear_button_->setEnabled(results_.size() > 0);
}

}  // namespace rrf::gui
