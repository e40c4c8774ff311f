#include "durability/cycle_trend_plot.hpp"

#include <QPen>
#include <cmath>
#include <limits>

#include <qwt_legend.h>
#include <qwt_plot_canvas.h>
#include <qwt_plot_curve.h>
#include <qwt_plot_grid.h>
#include <qwt_plot_zoneitem.h>
#include <qwt_series_data.h>
#include <qwt_text.h>

namespace rrf::gui {
namespace {

// The series' vectors, read in place; the bounding box kept as points come.
class VectorSeries final : public QwtSeriesData<QPointF> {
 public:
  VectorSeries(const std::vector<double>* x, const std::vector<double>* y, const QRectF* bounds)
      : x_(x), y_(y), bounds_(bounds) {}
  size_t size() const override { return x_->size(); }
  QPointF sample(size_t i) const override { return {(*x_)[i], (*y_)[i]}; }
  QRectF boundingRect() const override { return *bounds_; }

 private:
  const std::vector<double>* x_;
  const std::vector<double>* y_;
  const QRectF* bounds_;
};

}  // namespace

struct CycleTrendPlot::Series {
  std::vector<double> x, y;
  double x0 = 0.0, x1 = 0.0, y0 = std::numeric_limits<double>::infinity(),
         y1 = -std::numeric_limits<double>::infinity();
  QRectF bounds{1.0, 1.0, -2.0, -2.0};  // invalid: no point yet
  QwtPlotCurve* curve = nullptr;        // owned by the plot
  QwtPlotZoneItem* band = nullptr;      // owned by the plot
};

CycleTrendPlot::CycleTrendPlot(const QString& title, const QString& y_unit, QWidget* parent) : QwtPlot(parent) {
  QwtText t(title);
  QFont f = t.font();
  f.setPointSizeF(10.0);
  f.setBold(true);
  t.setFont(f);
  setTitle(t);
  setCanvasBackground(Qt::white);
  QFont axis_font = axisFont(QwtPlot::xBottom);
  axis_font.setPointSizeF(8.5);
  for (int a : {QwtPlot::xBottom, QwtPlot::yLeft}) setAxisFont(a, axis_font);
  QwtText xt(tr("cycle"));
  xt.setFont(axis_font);
  setAxisTitle(QwtPlot::xBottom, xt);
  QwtText yt(y_unit);
  yt.setFont(axis_font);
  setAxisTitle(QwtPlot::yLeft, yt);
  auto* grid = new QwtPlotGrid;
  grid->setMajorPen(QColor(220, 220, 220), 0.0, Qt::DotLine);
  grid->attach(this);
  auto* legend = new QwtLegend;
  insertLegend(legend, QwtPlot::TopLegend);
  setMinimumSize(280, 150);
}

CycleTrendPlot::~CycleTrendPlot() = default;

std::size_t CycleTrendPlot::addSeries(const QString& name, const QColor& color) {
  auto s = std::make_unique<Series>();
  s->band = new QwtPlotZoneItem;
  s->band->setOrientation(Qt::Horizontal);
  QColor fill = color;
  fill.setAlpha(40);
  s->band->setBrush(fill);
  QColor edge = color;
  edge.setAlpha(110);
  s->band->setPen(edge, 0.0, Qt::DashLine);
  s->band->setItemAttribute(QwtPlotItem::AutoScale, false);
  s->band->setVisible(false);
  s->band->attach(this);
  s->curve = new QwtPlotCurve(name);
  s->curve->setStyle(QwtPlotCurve::Dots);
  s->curve->setPen(color, 4.0);
  // Not FilterPoints: Qwt 6.1 weeds points out by the screen's pixels, which loses points when the plot is
  // drawn into a PDF. One dot per cycle redrawn only when a cycle comes (about once a second) is cheap.
  s->curve->setRenderHint(QwtPlotItem::RenderAntialiased, false);
  s->curve->setData(new VectorSeries(&s->x, &s->y, &s->bounds));  // the curve owns the adapter only
  s->curve->attach(this);
  series_.push_back(std::move(s));
  dirty_ = true;
  return series_.size() - 1;
}

void CycleTrendPlot::append(std::size_t i, double cycle, double value) {
  Series& s = *series_.at(i);
  s.x.push_back(cycle);
  s.y.push_back(std::isfinite(value) ? value : std::numeric_limits<double>::quiet_NaN());
  if (s.x.size() == 1) s.x0 = cycle;
  s.x1 = cycle;
  if (std::isfinite(value)) {
    s.y0 = std::min(s.y0, value);
    s.y1 = std::max(s.y1, value);
  }
  const double lo = std::isfinite(s.y0) ? s.y0 : 0.0;
  const double hi = std::isfinite(s.y1) ? s.y1 : 0.0;
  s.bounds = QRectF(QPointF(s.x0, lo), QPointF(s.x1, hi));
  dirty_ = true;
}

void CycleTrendPlot::clearPoints() {
  for (auto& s : series_) {
    s->x.clear();
    s->y.clear();
    s->y0 = std::numeric_limits<double>::infinity();
    s->y1 = -std::numeric_limits<double>::infinity();
    s->bounds = QRectF(1.0, 1.0, -2.0, -2.0);
    s->band->setVisible(false);
  }
  dirty_ = true;
}

void CycleTrendPlot::setBand(std::size_t i, double lo, double hi) {
  Series& s = *series_.at(i);
  const bool show = std::isfinite(lo) && std::isfinite(hi) && hi >= lo;
  if (show && s.band->isVisible() && s.band->interval().minValue() == lo && s.band->interval().maxValue() == hi) return;
  if (!show && !s.band->isVisible()) return;
  if (show) s.band->setInterval(lo, hi);
  s.band->setVisible(show);
  dirty_ = true;
}

std::size_t CycleTrendPlot::points(std::size_t i) const { return series_.at(i)->curve->dataSize(); }

bool CycleTrendPlot::bandShown(std::size_t i) const { return series_.at(i)->band->isVisible(); }

void CycleTrendPlot::refresh() {
  if (!dirty_) return;
  dirty_ = false;
  replot();
}

}  // namespace rrf::gui
