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

namespace {

struct QuantityInfo {
  TrialOverlayPlot::Quantity q;
  PlotChannel channel;
  const char* name;  // in the quantity box
  const char* what;  // in the title: "<joint> <what> of the selected trials"
  const char* axis;
};

// The one list of what the overlay can show (the Trials view's box is filled from it).
const std::array<QuantityInfo, 9>& quantityTable() {
  using Q = TrialOverlayPlot::Quantity;
  static const std::array<QuantityInfo, 9> t{{
      {Q::Error, PlotChannel::Error, QT_TRANSLATE_NOOP("TrialOverlayPlot", "error"), "tracking error", "error (deg)"},
      {Q::Angle, PlotChannel::Angle, QT_TRANSLATE_NOOP("TrialOverlayPlot", "angle"), "angle", "angle (deg)"},
      {Q::TorqueCmd, PlotChannel::TorqueCmd, QT_TRANSLATE_NOOP("TrialOverlayPlot", "torque command"),
       "torque command u_c", "u_c (N m)"},
      {Q::Psi, PlotChannel::Psi, QT_TRANSLATE_NOOP("TrialOverlayPlot", "psi^ estimate"), "adaptive estimate psi^",
       "psi^ (N m s^2/rad)"},
      {Q::B, PlotChannel::B, QT_TRANSLATE_NOOP("TrialOverlayPlot", "b^ estimate"), "adaptive estimate b^", "b^ (1/s)"},
      {Q::H, PlotChannel::H, QT_TRANSLATE_NOOP("TrialOverlayPlot", "H^ estimate"), "adaptive estimate H^",
       "H^ (rad/s^2)"},
      {Q::Theta1, PlotChannel::Theta1, QT_TRANSLATE_NOOP("TrialOverlayPlot", "theta^_1 estimate"),
       "adaptive estimate theta^_1", "theta^_1 (1/s^2)"},
      {Q::Theta2, PlotChannel::Theta2, QT_TRANSLATE_NOOP("TrialOverlayPlot", "theta^_2 estimate"),
       "adaptive estimate theta^_2", "theta^_2 (1/s)"},
      {Q::Theta3, PlotChannel::Theta3, QT_TRANSLATE_NOOP("TrialOverlayPlot", "theta^_3 estimate"),
       "adaptive estimate theta^_3", "theta^_3 (1)"},
  }};
  return t;
}

const QuantityInfo& infoOf(TrialOverlayPlot::Quantity q) {
  for (const QuantityInfo& i : quantityTable())
    if (i.q == q) return i;
  return quantityTable().front();
}

}  // namespace

const std::vector<TrialOverlayPlot::Quantity>& TrialOverlayPlot::allQuantities() {
  static const std::vector<Quantity> all = [] {
    std::vector<Quantity> v;
    for (const QuantityInfo& i : quantityTable()) v.push_back(i.q);
    return v;
  }();
  return all;
}

QString TrialOverlayPlot::quantityName(Quantity q) { return tr(infoOf(q).name); }

void TrialOverlayPlot::rebuild() {
  detachItems(QwtPlotItem::Rtti_PlotCurve, true);
  curves_.clear();
  const QuantityInfo& info = infoOf(quantity_);
  const PlotChannel channel = info.channel;
  const double scale = PlotDataModel::displayScale(channel);
  setTitle(tr("%1 %2 of the selected trials").arg(jointText(joint_), QString::fromUtf8(info.what)));
  setAxisTitle(QwtPlot::yLeft, QString::fromUtf8(info.axis));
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
