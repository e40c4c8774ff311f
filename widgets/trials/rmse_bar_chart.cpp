#include "trials/rmse_bar_chart.hpp"

#include <QPalette>
#include <QVector>
#include <algorithm>
#include <cmath>

#include <qwt_column_symbol.h>
#include <qwt_legend.h>
#include <qwt_plot_grid.h>
#include <qwt_plot_multi_barchart.h>
#include <qwt_scale_draw.h>
#include <qwt_text.h>

#include "common/units.hpp"

namespace rrf::gui {
namespace {

const QColor kJointColors[] = {QColor(0x1f, 0x77, 0xb4), QColor(0xd6, 0x27, 0x28)};

// Trial labels under the bar groups, at the integer positions 0, 1, ...
class TrialScaleDraw final : public QwtScaleDraw {
 public:
  explicit TrialScaleDraw(QStringList labels) : labels_(std::move(labels)) {
    enableComponent(QwtScaleDraw::Ticks, false);
  }
  QwtText label(double v) const override {
    const double r = std::round(v);
    if (std::abs(v - r) > 1e-6 || r < 0 || r >= labels_.size()) return {};
    return QwtText(labels_[static_cast<int>(r)]);
  }

 private:
  QStringList labels_;
};

}  // namespace

RmseBarChart::RmseBarChart(QWidget* parent) : QwtPlot(parent) {
  setObjectName(QStringLiteral("rmse-bar-chart"));
  setAutoReplot(false);
  setCanvasBackground(QBrush(Qt::white));
  setTitle(tr("Steady-state RMSE per trial"));
  setAxisTitle(QwtPlot::yLeft, tr("RMSE (deg)"));
  auto* grid = new QwtPlotGrid;
  grid->enableX(false);
  grid->setMajorPen(QColor(215, 215, 215), 0.0, Qt::DotLine);
  grid->attach(this);
  chart_ = new QwtPlotMultiBarChart(tr("RMSE"));
  chart_->setStyle(QwtPlotMultiBarChart::Grouped);
  chart_->setLayoutPolicy(QwtPlotMultiBarChart::AutoAdjustSamples);
  chart_->setSpacing(12);
  chart_->attach(this);
  insertLegend(new QwtLegend, QwtPlot::BottomLegend);
  clearComparison();
}

void RmseBarChart::setJoints(const std::vector<Joint>& joints) {
  QList<QwtText> titles;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const std::string_view n = jointName(joints[i]);
    titles.push_back(QwtText(QString::fromUtf8(n.data(), static_cast<int>(n.size()))));
    auto* symbol = new QwtColumnSymbol(QwtColumnSymbol::Box);
    symbol->setLineWidth(1);
    symbol->setFrameStyle(QwtColumnSymbol::Plain);
    symbol->setPalette(QPalette(kJointColors[jointIndex(joints[i]) % 2]));
    chart_->setSymbol(static_cast<int>(i), symbol);  // the chart owns the symbol
  }
  chart_->setBarTitles(titles);
}

void RmseBarChart::clearComparison() {
  bars_.clear();
  labels_.clear();
  setJoints({kAllJoints.begin(), kAllJoints.end()});
  chart_->setSamples(QVector<QVector<double>>());
  setAxisScaleDraw(QwtPlot::xBottom, new TrialScaleDraw(labels_));
  setAxisScale(QwtPlot::xBottom, -0.5, 0.5, 1.0);
  replot();
}

void RmseBarChart::setComparison(const TrialComparison& c) {
  bars_.clear();
  labels_.clear();
  QVector<QVector<double>> samples;
  for (const ComparisonRow& r : c.rows) {
    std::vector<double> heights;
    QVector<double> q;
    for (Joint j : kAllJoints) {
      const TrialJointMetrics& m = r.metrics.joints[jointIndex(j)];
      const double v =
          m.present && std::isfinite(m.metrics.steady_rmse_rad) ? radToDeg(m.metrics.steady_rmse_rad) : std::nan("");
      heights.push_back(v);
      q.push_back(std::isfinite(v) ? v : 0.0);  // no bar for a missing joint
    }
    bars_.push_back(std::move(heights));
    samples.push_back(q);
    // Short: the groups are narrow; the comparison table says the rest.
    labels_.push_back(r.is_baseline ? tr("#%1*").arg(r.summary.id.value) : tr("#%1").arg(r.summary.id.value));
  }
  chart_->setSamples(samples);
  setAxisScaleDraw(QwtPlot::xBottom, new TrialScaleDraw(labels_));
  setAxisScale(QwtPlot::xBottom, -0.5, static_cast<double>(samples.size()) - 0.5, 1.0);
  setAxisAutoScale(QwtPlot::yLeft, true);
  setAxisTitle(QwtPlot::xBottom, c.baseline ? tr("trial (* golden baseline)") : tr("trial"));
  replot();
}

}  // namespace rrf::gui
