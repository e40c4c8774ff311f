#pragma once
// Steady-state RMSE per trial as grouped bars (one group per trial, one bar per joint), in degrees,
// from hrec's TrialComparison rows; the golden baseline trial's label is marked. QwtPlotMultiBarChart.
#include <QStringList>
#include <vector>

#include "plot/qwt_cxx20.hpp"  // before any Qwt series header

#include <qwt_plot.h>

#include "trial/trial_comparison.hpp"

class QwtPlotMultiBarChart;

namespace rrf::gui {

class RmseBarChart : public QwtPlot {
  Q_OBJECT
 public:
  explicit RmseBarChart(QWidget* parent = nullptr);

  void setComparison(const TrialComparison& c);
  void clearComparison();

  // What is shown: per trial (in the comparison's row order) the steady RMSE in degrees per joint (NaN
  // where the trial has no such joint; joints no selected trial has get no bars), and the labels.
  const std::vector<std::vector<double>>& bars() const noexcept { return bars_; }
  const QStringList& labels() const noexcept { return labels_; }

 private:
  void setJoints(const std::vector<Joint>& joints);

  QwtPlotMultiBarChart* chart_ = nullptr;
  std::vector<std::vector<double>> bars_;
  QStringList labels_;
};

}  // namespace rrf::gui
