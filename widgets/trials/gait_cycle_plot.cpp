#include "trials/gait_cycle_plot.hpp"

#include <QPen>
#include <QVector>

#include <qwt_plot_curve.h>
#include <qwt_plot_grid.h>
#include <qwt_plot_intervalcurve.h>
#include <qwt_plot_legenditem.h>
#include <qwt_series_data.h>

#include "common/units.hpp"
#include "trials/trial_palette.hpp"

namespace rrf::gui {
namespace {

QString jointText(Joint j) {
  const std::string_view n = jointName(j);
  return QString::fromUtf8(n.data(), static_cast<int>(n.size()));
}

QVector<QPointF> degPoints(const std::vector<double>& phase, const std::vector<double>& rad) {
  QVector<QPointF> pts;
  const std::size_t n = std::min(phase.size(), rad.size());
  pts.reserve(static_cast<int>(n));
  for (std::size_t i = 0; i < n; ++i) pts.push_back(QPointF(phase[i], radToDeg(rad[i])));
  return pts;
}

}  // namespace

GaitCyclePlot::GaitCyclePlot(QWidget* parent) : QwtPlot(parent) {
  setObjectName(QStringLiteral("gait-cycle-plot"));
  setAutoReplot(false);
  setCanvasBackground(QBrush(Qt::white));
  setAxisTitle(QwtPlot::xBottom, tr("gait cycle (%)"));
  setAxisTitle(QwtPlot::yLeft, tr("angle (deg)"));
  setAxisScale(QwtPlot::xBottom, 0.0, 100.0, 10.0);
  auto* grid = new QwtPlotGrid;
  grid->setMajorPen(QColor(215, 215, 215), 0.0, Qt::DotLine);
  grid->attach(this);
  auto* legend = new QwtPlotLegendItem;  // inside the canvas: nothing cut off in a narrow plot
  legend->setAlignment(Qt::AlignRight | Qt::AlignTop);
  legend->setMaxColumns(1);
  legend->setBackgroundBrush(QColor(255, 255, 255, 210));
  legend->setBorderRadius(3);
  legend->setBorderPen(QPen(QColor(190, 190, 190)));
  legend->setZ(100);
  legend->attach(this);
  rebuild();
}

GaitCyclePlot::~GaitCyclePlot() {
  detachItems(QwtPlotItem::Rtti_PlotCurve, true);
  detachItems(QwtPlotItem::Rtti_PlotIntervalCurve, true);
}

void GaitCyclePlot::setTrial(std::shared_ptr<const CachedTrial> trial, std::size_t color_index) {
  trial_ = std::move(trial);
  color_index_ = color_index;
  rebuild();
}

void GaitCyclePlot::setJoint(Joint joint) {
  if (joint == joint_) return;
  joint_ = joint;
  rebuild();
}

void GaitCyclePlot::rebuild() {
  detachItems(QwtPlotItem::Rtti_PlotCurve, true);
  detachItems(QwtPlotItem::Rtti_PlotIntervalCurve, true);
  cycle_curves_ = 0;
  band_ = nullptr;
  reference_ = nullptr;
  const GaitCycleSet* set = trial_ ? &trial_->gaitCycles() : nullptr;
  const auto* jc = set ? &set->joints[jointIndex(joint_)] : nullptr;
  if (!jc || !jc->has_value()) {
    setTitle(trial_ ? tr("%1 %2: no whole gait cycle").arg(trial_->label(), jointText(joint_))
                    : tr("Gait cycles: select a trial"));
    replot();
    return;
  }
  const JointGaitCycles& j = **jc;
  const QColor color = trialColor(color_index_);
  setTitle(tr("%1 %2: %3 cycles (%4, mean period %5 s)")
               .arg(trial_->label(), jointText(joint_))
               .arg(j.cycles.size())
               .arg(QString::fromUtf8(cycleSourceName(j.source)))
               .arg(j.mean_period_s, 0, 'f', 3));
  // Every cycle, thin and translucent, under the summary; one legend entry for all of them.
  QColor thin = color;
  thin.setAlpha(60);
  for (std::size_t k = 0; k < j.cycles.size(); ++k) {
    auto* c = new QwtPlotCurve(tr("cycles"));
    c->setSamples(degPoints(set->phase_pct, j.cycles[k].measured_rad));
    c->setPen(thin, 0.0);
    c->setItemAttribute(QwtPlotItem::Legend, k == 0);
    c->setZ(10);
    c->attach(this);
    ++cycle_curves_;
  }
  QVector<QwtIntervalSample> band;
  const std::size_t n = std::min({set->phase_pct.size(), j.measured_rad.mean.size(), j.measured_rad.sd.size()});
  band.reserve(static_cast<int>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const double m = j.measured_rad.mean[i];
    const double s = j.measured_rad.sd[i];
    band.push_back(QwtIntervalSample(set->phase_pct[i], radToDeg(m - s), radToDeg(m + s)));
  }
  band_ = new QwtPlotIntervalCurve(tr("mean +- SD"));
  band_->setSamples(band);
  QColor fill = color;
  fill.setAlpha(70);
  band_->setBrush(fill);
  band_->setPen(QPen(Qt::NoPen));
  band_->setZ(20);
  band_->attach(this);
  auto* mean = new QwtPlotCurve(tr("mean"));
  mean->setSamples(degPoints(set->phase_pct, j.measured_rad.mean));
  mean->setPen(color.darker(130), 2.0);
  mean->setItemAttribute(QwtPlotItem::Legend, false);
  mean->setZ(30);
  mean->attach(this);
  reference_ = new QwtPlotCurve(tr("reference"));
  reference_->setSamples(degPoints(set->phase_pct, j.reference_rad.mean));
  reference_->setPen(QColor(40, 40, 40), 1.5, Qt::DashLine);
  reference_->setZ(40);
  reference_->attach(this);
  setAxisAutoScale(QwtPlot::yLeft, true);
  replot();
}

}  // namespace rrf::gui
