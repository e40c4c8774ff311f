#pragma once
// A per-cycle trend of a durability run: one point per gait cycle (x: the cycle number) for each
// series (a joint's figure), with the baseline band of the rule that watches it. Each series is an
// append-only vector read in place by its curve (no copy per frame); its bounding box grows as points
// come. Cycles without the figure (NaN) keep their place and are not drawn. Dots, not lines: a line
// would join cycles across a gap. refresh() replots only when
// something changed (the window's frame timer calls it).
#include <QColor>
#include <QString>
#include <memory>
#include <vector>

#include "plot/qwt_cxx20.hpp"  // before any Qwt series header

#include <qwt_plot.h>

class QwtPlotCurve;
class QwtPlotZoneItem;

namespace rrf::gui {

class CycleTrendPlot : public QwtPlot {
 public:
  // y_unit: the unit shown on the axis (the values are appended in it).
  CycleTrendPlot(const QString& title, const QString& y_unit, QWidget* parent = nullptr);
  ~CycleTrendPlot() override;

  // A new series; returns its index.
  std::size_t addSeries(const QString& name, const QColor& color);
  void append(std::size_t series, double cycle, double value);
  void clearPoints();
  // The band [lo, hi] of the series' rule (its baseline and limits); NaN hides it.
  void setBand(std::size_t series, double lo, double hi);
  std::size_t points(std::size_t series) const;
  std::size_t seriesCount() const noexcept { return series_.size(); }
  bool bandShown(std::size_t series) const;
  // Replots when points or bands changed since the last refresh.
  void refresh();

 private:
  struct Series;
  std::vector<std::unique_ptr<Series>> series_;
  bool dirty_ = true;
};

}  // namespace rrf::gui
