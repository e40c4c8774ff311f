#include "trials/decimated_curve.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <qwt_scale_map.h>
#include <qwt_series_data.h>

namespace rrf::gui {
namespace {

// Reads the painted polyline in place; reports the whole signal's bounding rectangle.
class PaintedSeries final : public QwtSeriesData<QPointF> {
 public:
  PaintedSeries(const Polyline* line, double scale, const QRectF& full) : line_(line), scale_(scale) {
    d_boundingRect = full;
  }
  size_t size() const override { return line_->size(); }
  QPointF sample(size_t i) const override { return {line_->t[i], line_->v[i] * scale_}; }
  QRectF boundingRect() const override { return d_boundingRect; }

 private:
  const Polyline* line_;
  double scale_;
};

QRectF boundsOf(const SignalBuffer& s, double scale) {
  if (s.empty()) return QRectF(1.0, 1.0, -2.0, -2.0);  // invalid: no data
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double v = s.v(i) * scale;
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (!(hi >= lo)) lo = hi = 0.0;
  return QRectF(QPointF(s.earliestT(), lo), QPointF(s.latestT(), hi));
}

}  // namespace

DecimatedCurve::DecimatedCurve(const QString& title, std::shared_ptr<const SignalBuffer> signal, double display_scale)
    : QwtPlotCurve(title), signal_(std::move(signal)), scale_(display_scale) {
  setRenderHint(QwtPlotItem::RenderAntialiased, false);
  setPaintAttribute(QwtPlotCurve::ClipPolygons, true);
  setData(new PaintedSeries(&painted_, scale_, boundsOf(*signal_, scale_)));  // the item owns the series
}

void DecimatedCurve::drawSeries(QPainter* painter, const QwtScaleMap& xMap, const QwtScaleMap& yMap,
                                const QRectF& canvasRect, int, int) const {
  const double t0 = std::min(xMap.s1(), xMap.s2());
  const double t1 = std::max(xMap.s1(), xMap.s2());
  const auto columns = static_cast<std::size_t>(std::max(1.0, std::ceil(canvasRect.width())));
  decimateMinMax(*signal_, t0, t1, columns, painted_);
  ++paints_;
  if (painted_.empty()) return;
  QwtPlotCurve::drawSeries(painter, xMap, yMap, canvasRect, 0, static_cast<int>(painted_.size()) - 1);
}

}  // namespace rrf::gui
