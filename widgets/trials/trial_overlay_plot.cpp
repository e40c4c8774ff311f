#include "trials/trial_overlay_plot.hpp"

#include <QPen>

#include <qwt_plot_grid.h>
#include <qwt_plot_legenditem.h>
#include <qwt_plot_magnifier.h>
#include <qwt_plot_panner.h>

#include "trials/decimated_curve.hpp"
#include "trials/trial_palette.hpp"

namespace rrf::gui {
namespace {

QString jointText(Joint j) {
  const std::string_view n = jointName(j);
  return QString::fromUtf8(n.data(), static_cast<int>(n.size()));
}

}  // namespace

TrialOverlayPlot::TrialOverlayPlot(QWidget* parent) : QwtPlot(parent) {
  setObjectName(QStringLiteral("trial-overlay-plot"));
  setAutoReplot(false);
  setCanvasBackground(QBrush(Qt::white));
  setAxisTitle(QwtPlot::xBottom, tr("trial time (s)"));
  auto* grid = new QwtPlotGrid;
  grid->setMajorPen(QColor(215, 215, 215), 0.0, Qt::DotLine);
  grid->attach(this);
  // Inside the canvas (top right): a legend below a narrow plot would cut entries off.
  auto* legend = new QwtPlotLegendItem;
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
  rebuild();
}

TrialOverlayPlot::~TrialOverlayPlot() {
  delete magnifier_;
  delete panner_;
  detachItems(QwtPlotItem::Rtti_PlotCurve, true);
}

void TrialOverlayPlot::setTrials(std::vector<std::shared_ptr<const CachedTrial>> trials) {
  trials_ = std::move(trials);
  rebuild();
}

void TrialOverlayPlot::setJoint(Joint joint) {
  if (joint == joint_) return;
  joint_ = joint;
  rebuild();
}

void TrialOverlayPlot::setQuantity(Quantity q) {
  if (q == quantity_) return;
  quantity_ = q;
  rebuild();
}

void TrialOverlayPlot::rebuild() {
  detachItems(QwtPlotItem::Rtti_PlotCurve, true);
  curves_.clear();
  const PlotChannel channel = quantity_ == Quantity::Angle ? PlotChannel::Angle : PlotChannel::Error;
  const double scale = PlotDataModel::displayScale(channel);
  setTitle(quantity_ == Quantity::Angle ? tr("%1 angle of the selected trials").arg(jointText(joint_))
                                        : tr("%1 tracking error of the selected trials").arg(jointText(joint_)));
  setAxisTitle(QwtPlot::yLeft, quantity_ == Quantity::Angle ? tr("angle (deg)") : tr("error (deg)"));
  for (std::size_t i = 0; i < trials_.size(); ++i) {
    const auto& t = trials_[i];
    if (quantity_ == Quantity::Angle && i == 0) {
      auto* ref = new DecimatedCurve(tr("reference (#%1)").arg(t->id().value), t->signal(joint_, PlotChannel::RefAngle),
                                     PlotDataModel::displayScale(PlotChannel::RefAngle));
      ref->setPen(QColor(60, 60, 60), 0.0, Qt::DashLine);
      ref->setZ(30);
      ref->attach(this);
      curves_.push_back(ref);
    }
    auto* c = new DecimatedCurve(t->label(), t->signal(joint_, channel), scale);
    c->setPen(trialColor(i), 0.0);
    c->setZ(20);
    c->attach(this);
    curves_.push_back(c);
  }
  resetView();
}

void TrialOverlayPlot::resetView() {
  setAxisAutoScale(QwtPlot::xBottom, true);
  setAxisAutoScale(QwtPlot::yLeft, true);
  replot();
}

}  // namespace rrf::gui
