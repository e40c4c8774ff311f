#pragma once
// A Qwt curve over a complete stored signal (a whole trial, e.g. 60 s at 1 kHz) that is min/max-
// decimated when it is painted: each paint decimates the points inside the x range being drawn for the
// width of the canvas (plot/min_max_decimator.hpp) and draws only those, at most 4 per pixel column.
// The stored signal is never thinned: zooming in shows every sample again. Its bounding rectangle is
// the full signal's, so autoscaling sees all of it.
#include <QRectF>
#include <memory>

#include "plot/qwt_cxx20.hpp"  // before any Qwt series header

#include <qwt_plot_curve.h>

#include "plot/min_max_decimator.hpp"
#include "plot/signal_buffer.hpp"

namespace rrf::gui {

class DecimatedCurve : public QwtPlotCurve {
 public:
  // display_scale converts the signal's SI values for drawing (e.g. rad -> deg).
  DecimatedCurve(const QString& title, std::shared_ptr<const SignalBuffer> signal, double display_scale = 1.0);

  const SignalBuffer& signal() const noexcept { return *signal_; }
  // How many points the last paint drew (for tests and the timing figures).
  std::size_t lastPaintedPoints() const noexcept { return painted_.size(); }
  std::size_t paints() const noexcept { return paints_; }

 protected:
  void drawSeries(QPainter* painter, const QwtScaleMap& xMap, const QwtScaleMap& yMap, const QRectF& canvasRect,
                  int from, int to) const override;

 private:
  std::shared_ptr<const SignalBuffer> signal_;
  double scale_;
  // The points of the last paint, which the series reads (mutable: decimated in the const paint).
  mutable Polyline painted_;
  mutable std::size_t paints_ = 0;
};

}  // namespace rrf::gui
