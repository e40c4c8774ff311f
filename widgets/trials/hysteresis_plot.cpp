#include "trials/hysteresis_plot.hpp"

#include <QPen>
#include <QVector>
#include <algorithm>
#include <cmath>

#include <qwt_plot_curve.h>
#include <qwt_plot_grid.h>
#include <qwt_plot_legenditem.h>
#include <qwt_plot_magnifier.h>
#include <qwt_plot_panner.h>

#include "common/units.hpp"

namespace rrf::gui {

QString HysteresisPlot::axesName(Axes a) {
  switch (a) {
    case Axes::ErrorVsDisplacement:
      return tr("transmission error vs displacement");
    case Axes::ErrorVsVelocity:
      return tr("transmission error vs velocity");
    case Axes::FrictionVsDisplacement:
      return tr("friction torque vs displacement");
  }
  return {};
}

HysteresisPlot::HysteresisPlot(QWidget* parent) : QwtPlot(parent) {
  setObjectName(QStringLiteral("hysteresis-plot"));
  setAutoReplot(false);
  setCanvasBackground(QBrush(Qt::white));
  auto* grid = new QwtPlotGrid;
  grid->setMajorPen(QColor(215, 215, 215), 0.0, Qt::DotLine);
  grid->attach(this);
  auto* legend = new QwtPlotLegendItem;  // inside the canvas, as the other Trials plots
  legend->setAlignment(Qt::AlignRight | Qt::AlignTop);
  legend->setMaxColumns(1);
  legend->setBackgroundBrush(QColor(255, 255, 255, 210));
  legend->setBorderRadius(3);
  legend->setBorderPen(QPen(QColor(190, 190, 190)));
  legend->setZ(100);
  legend->attach(this);
  magnifier_ = new QwtPlotMagnifier(canvas());
  magnifier_->setMouseButton(Qt::NoButton);
  panner_ = new QwtPlotPanner(canvas());
  empty_why_ = tr("Hysteresis: select a trial");
  rebuild();
}

HysteresisPlot::~HysteresisPlot() {
  delete magnifier_;
  delete panner_;
  detachItems(QwtPlotItem::Rtti_PlotCurve, true);
}

void HysteresisPlot::setSeries(std::shared_ptr<const HysteresisSeries> series, const QString& trial_label,
                               const QString& model_label) {
  series_ = std::move(series);
  trial_label_ = trial_label;
  model_label_ = model_label;
  rebuild();
}

void HysteresisPlot::clearSeries(const QString& why) {
  series_.reset();
  empty_why_ = why;
  rebuild();
}

void HysteresisPlot::setAxes(Axes a) {
  if (a == axes_) return;
  axes_ = a;
  rebuild();
}

void HysteresisPlot::setWindow(std::optional<std::pair<double, double>> window) {
  if (window == window_) return;
  window_ = window;
  rebuild();
}

namespace {

QVector<QPointF> pointsOf(const HysteresisSeries& s, const std::vector<double>& x, double xs,
                          const std::vector<double>& y, double ys, std::optional<std::pair<double, double>> w) {
  QVector<QPointF> pts;
  const std::size_t n = std::min({s.t_s.size(), x.size(), y.size()});
  pts.reserve(static_cast<int>(n));
  for (std::size_t i = 0; i < n; ++i) {
    if (w && (s.t_s[i] < w->first || s.t_s[i] >= w->second)) continue;
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    pts.push_back(QPointF(x[i] * xs, y[i] * ys));
  }
  return pts;
}

QwtPlotCurve* curveOf(const QString& title, QVector<QPointF> pts, const QPen& pen, double z) {
  auto* c = new QwtPlotCurve(title);
  c->setSamples(pts);
  c->setPen(pen);
  c->setRenderHint(QwtPlotItem::RenderAntialiased, false);
  c->setPaintAttribute(QwtPlotCurve::ClipPolygons, true);
  c->setPaintAttribute(QwtPlotCurve::FilterPoints, true);
  c->setZ(z);
  return c;
}

}  // namespace

void HysteresisPlot::rebuild() {
  detachItems(QwtPlotItem::Rtti_PlotCurve, true);
  curves_.clear();
  measured_ = model_ = nullptr;
  const bool vs_velocity = axes_ == Axes::ErrorVsVelocity;
  setAxisTitle(QwtPlot::xBottom, vs_velocity ? tr("joint velocity (deg/s)") : tr("joint displacement (deg)"));
  setAxisTitle(QwtPlot::yLeft, axes_ == Axes::FrictionVsDisplacement ? tr("CCM friction torque (N m)")
                                                                     : tr("transmission error (deg)"));
  if (!series_) {
    setTitle(empty_why_);
    resetView();
    return;
  }
  const HysteresisSeries& s = *series_;
  const double deg = radToDeg(1.0);
  const std::vector<double>& x = vs_velocity ? s.joint_velocity_rad_s : s.joint_angle_rad;
  QString title = tr("%1: %2").arg(trial_label_, axesName(axes_));
  if (window_) title += tr(", %1-%2 s").arg(window_->first, 0, 'f', 1).arg(window_->second, 0, 'f', 1);
  setTitle(title);
  if (axes_ == Axes::FrictionVsDisplacement) {
    model_ = curveOf(tr("model (%1)").arg(model_label_), pointsOf(s, x, deg, s.friction_torque_model_Nm, 1.0, window_),
                     QPen(QColor(0xd6, 0x27, 0x28), 0.0), 30);
    model_->attach(this);
    curves_.push_back(model_);
  } else {
    measured_ = curveOf(tr("measured"), pointsOf(s, x, deg, s.transmission_error_measured_rad, deg, window_),
                        QPen(QColor(0x1f, 0x77, 0xb4), 0.0), 20);
    measured_->attach(this);
    curves_.push_back(measured_);
    model_ =
        curveOf(tr("model (%1)").arg(model_label_), pointsOf(s, x, deg, s.transmission_error_model_rad, deg, window_),
                QPen(QColor(0xd6, 0x27, 0x28), 0.0), 30);
    model_->attach(this);
    curves_.push_back(model_);
  }
  resetView();
}

void HysteresisPlot::resetView() {
  setAxisAutoScale(QwtPlot::xBottom, true);
  setAxisAutoScale(QwtPlot::yLeft, true);
  replot();
}

}  // namespace rrf::gui
