#include "trials/hysteresis_view.hpp"

#include <QComboBox>
#include <QElapsedTimer>
#include <QHBoxLayout>
#include <QLabel>
#include <QMetaObject>
#include <QSignalBlocker>
#include <QThread>
#include <QVBoxLayout>
#include <cmath>

#include "trials/workspace.hpp"
#include "twin/twin_params_file.hpp"

namespace rrf::gui {
namespace {

QString jointText(Joint j) {
  const std::string_view n = jointName(j);
  return QString::fromUtf8(n.data(), static_cast<int>(n.size()));
}

}  // namespace

HysteresisView::HysteresisView(Workspace& workspace, IdentificationResults& results, QWidget* parent)
    : QWidget(parent), workspace_(workspace), results_(results) {
  setObjectName(QStringLiteral("hysteresis-view"));
  auto* v = new QVBoxLayout(this);
  v->setContentsMargins(0, 0, 0, 0);
  trial_box_ = new QComboBox(this);
  trial_box_->setObjectName(QStringLiteral("hysteresis-trial"));
  joint_box_ = new QComboBox(this);
  joint_box_->setObjectName(QStringLiteral("hysteresis-joint"));
  for (Joint j : kAllJoints) joint_box_->addItem(jointText(j), static_cast<int>(jointIndex(j)));
  model_box_ = new QComboBox(this);
  model_box_->setObjectName(QStringLiteral("hysteresis-model"));
  model_box_->setToolTip(tr("The twin the model curve is simulated with"));
  axes_box_ = new QComboBox(this);
  axes_box_->setObjectName(QStringLiteral("hysteresis-axes"));
  for (HysteresisPlot::Axes a : {HysteresisPlot::Axes::ErrorVsDisplacement, HysteresisPlot::Axes::ErrorVsVelocity,
                                 HysteresisPlot::Axes::FrictionVsDisplacement})
    axes_box_->addItem(HysteresisPlot::axesName(a), static_cast<int>(a));
  window_box_ = new QComboBox(this);
  window_box_->setObjectName(QStringLiteral("hysteresis-window"));
  window_box_->setToolTip(tr("The whole trial, or one excitation period or gait cycle"));
  status_ = new QLabel(this);
  status_->setObjectName(QStringLiteral("hysteresis-status"));
  status_->setWordWrap(true);
  status_->setMinimumWidth(60);
  // Long trial and model names must not widen the page beyond the plots beside it.
  for (QComboBox* b : {trial_box_, model_box_, axes_box_, window_box_}) {
    b->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
    b->setMinimumContentsLength(6);
  }
  // Two rows: the page shares its width with the overlay and the RMSE bars.
  auto* what = new QHBoxLayout;
  what->addWidget(trial_box_, 1);
  what->addWidget(joint_box_);
  what->addWidget(model_box_, 2);
  v->addLayout(what);
  auto* how = new QHBoxLayout;
  how->addWidget(axes_box_, 2);
  how->addWidget(window_box_, 1);
  how->addWidget(status_, 1);
  v->addLayout(how);
  plot_ = new HysteresisPlot(this);
  plot_->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
  plot_->setMinimumSize(240, 200);
  v->addWidget(plot_, 1);

  connect(trial_box_, QOverload<int>::of(&QComboBox::activated), this, [this](int) {
    updateWindows();
    request();
  });
  connect(joint_box_, QOverload<int>::of(&QComboBox::activated), this, [this](int) { request(); });
  connect(model_box_, QOverload<int>::of(&QComboBox::activated), this, [this](int) { request(); });
  connect(axes_box_, QOverload<int>::of(&QComboBox::activated), this,
          [this](int i) { plot_->setAxes(static_cast<HysteresisPlot::Axes>(axes_box_->itemData(i).toInt())); });
  connect(window_box_, QOverload<int>::of(&QComboBox::activated), this, [this](int i) {
    const QVariant d = window_box_->itemData(i);
    if (!d.isValid()) {
      plot_->setWindow(std::nullopt);
      return;
    }
    const QPointF w = d.toPointF();
    plot_->setWindow(std::make_pair(w.x(), w.y()));
  });
  connect(&results_, &IdentificationResults::changed, this, [this] {
    const int before = model_box_->count();
    refreshModels();
    // A new result is what the operator wants to see against the measurement.
    if (model_box_->count() > before) setModel(static_cast<int>(results_.size()) - 1);
  });
  refreshModels();
}

HysteresisView::~HysteresisView() {
  pending_.reset();
  if (running_) running_->wait();
}

void HysteresisView::refreshModels() {
  const QVariant keep = model_box_->currentData();
  model_box_->clear();
  model_box_->addItem(tr("model: the twin the trial recorded"), -1);
  for (std::size_t i = 0; i < results_.size(); ++i)
    model_box_->addItem(tr("model: %1").arg(results_.entries()[i].title), static_cast<int>(i));
  const int at = model_box_->findData(keep);
  model_box_->setCurrentIndex(at >= 0 ? at : 0);
}

void HysteresisView::setTrials(const std::vector<TrialChoice>& trials) {
  const QVariant keep = trial_box_->currentData();
  trials_ = trials;
  trial_box_->clear();
  for (const TrialChoice& t : trials_) trial_box_->addItem(t.label, QVariant::fromValue<qlonglong>(t.id.value));
  const int at = trial_box_->findData(keep);
  trial_box_->setCurrentIndex(at >= 0 ? at : 0);
  updateWindows();
  if (at < 0 || !plot_->series()) request();
}

void HysteresisView::setJoint(Joint joint) {
  joint_box_->setCurrentIndex(joint_box_->findData(static_cast<int>(jointIndex(joint))));
  request();
}

void HysteresisView::setModel(int result_index) {
  const int at = model_box_->findData(result_index);
  model_box_->setCurrentIndex(at >= 0 ? at : 0);
  request();
}

void HysteresisView::setSegmentSeconds(double s) {
  if (s > 0.0 && s != segment_s_) {
    segment_s_ = s;
    request();
  }
}

void HysteresisView::updateWindows() {
  // The window chosen stays chosen when the new trial has it too; otherwise the whole trial.
  const QVariant keep = window_box_->currentData();
  const QSignalBlocker block(window_box_);
  window_box_->clear();
  window_box_->addItem(tr("whole trial"));
  const int i = trial_box_->currentIndex();
  if (i >= 0 && static_cast<std::size_t>(i) < trials_.size()) {
    const TrialChoice& t = trials_[static_cast<std::size_t>(i)];
    if (t.period_s && *t.period_s > 0.0 && std::isfinite(t.duration_s)) {
      const double T = *t.period_s;
      // Whole periods of the trial time, at most 200 of them offered.
      const int n = std::min(200, static_cast<int>(std::floor(t.duration_s / T + 1e-9)));
      for (int k = 0; k < n; ++k)
        window_box_->addItem(tr("period %1 (%2-%3 s)").arg(k + 1).arg(k * T, 0, 'f', 1).arg((k + 1) * T, 0, 'f', 1),
                             QPointF(k * T, (k + 1) * T));
    }
  }
  const int at = keep.isValid() ? window_box_->findData(keep) : -1;
  window_box_->setCurrentIndex(at >= 0 ? at : 0);
  if (at < 0) plot_->setWindow(std::nullopt);
}

void HysteresisView::showEvent(QShowEvent* event) {
  QWidget::showEvent(event);
  if (stale_) request();
}

void HysteresisView::request() {
  ++generation_;
  if (!isVisible()) {
    stale_ = true;
    pending_.reset();
    return;
  }
  stale_ = false;
  const int ti = trial_box_->currentIndex();
  const auto store = workspace_.store();
  if (ti < 0 || static_cast<std::size_t>(ti) >= trials_.size() || !store) {
    pending_.reset();
    plot_->clearSeries(tr("Hysteresis: select a trial"));
    status_->clear();
    Q_EMIT seriesUpdated();
    return;
  }
  Request r;
  r.store = store;
  r.trial = trials_[static_cast<std::size_t>(ti)].id;
  r.joint = kAllJoints[static_cast<std::size_t>(joint_box_->currentData().toInt())];
  r.trial_label = trials_[static_cast<std::size_t>(ti)].label + QLatin1Char(' ') + jointText(r.joint);
  const int mi = model_box_->currentData().toInt();
  if (mi >= 0 && static_cast<std::size_t>(mi) < results_.size()) {
    r.model = results_.entries()[static_cast<std::size_t>(mi)].twin;
    r.model_label = results_.entries()[static_cast<std::size_t>(mi)].title;
  } else {
    r.model_label = tr("recorded twin");
  }
  r.segment_s = segment_s_;
  pending_ = std::move(r);
  status_->setText(tr("computing..."));
  if (!running_) startNext();
}

void HysteresisView::startNext() {
  if (!pending_) return;
  Request r = std::move(*pending_);
  pending_.reset();
  const std::uint64_t g = generation_;
  running_.reset(QThread::create([this, r, g] {
    QElapsedTimer clock;
    clock.start();
    std::shared_ptr<const HysteresisSeries> series;
    QString error;
    try {
      const TrialMeta meta = r.store->meta(r.trial);
      const std::vector<EngineSample> samples = r.store->loadSamples(r.trial);
      const RigTwinParams twin =
          r.model
              ? *r.model
              : (meta.twin_params_json.empty()
                     ? RigTwinParams{}
                     : parseTwinParams(meta.twin_params_json, "the twin of trial " + std::to_string(r.trial.value)));
      const AxisTwinParams& axis = twin.axis(r.joint);
      const AxisRecord record =
          axisRecordOf(samples, r.joint, meta.rate_hz, axis, "trial " + std::to_string(r.trial.value));
      FitOptions o;
      o.segment_s = r.segment_s;
      series = std::make_shared<const HysteresisSeries>(hysteresisOf(record, axis, o));
    } catch (const std::exception& e) {
      error = QString::fromStdString(e.what());
    }
    const double ms = 1e-6 * static_cast<double>(clock.nsecsElapsed());
    QMetaObject::invokeMethod(
        this,
        [this, r, g, series, error, ms] {
          running_->wait();
          running_.reset();
          last_compute_ms_ = ms;
          if (g == generation_) {
            if (series) {
              plot_->setSeries(series, r.trial_label, r.model_label);
              status_->setText(tr("%1 points, %2 ms").arg(series->t_s.size()).arg(ms, 0, 'f', 0));
              status_->setStyleSheet(QString());
            } else {
              plot_->clearSeries(tr("%1: no hysteresis").arg(r.trial_label));
              status_->setText(error);
              status_->setStyleSheet(QStringLiteral("color: #b71c1c;"));
            }
            Q_EMIT seriesUpdated();
          }
          startNext();
        },
        Qt::QueuedConnection);
  }));
  running_->setObjectName(QStringLiteral("rrf-hysteresis"));
  running_->start(QThread::LowPriority);
}

}  // namespace rrf::gui
