#pragma once
// The hysteresis of one joint's transmission in a trial (rrf::hysteresisOf, ccm_identification.hpp):
// the transmission error (proximal angle / n - joint angle, referred to the joint) against the joint
// displacement, measured and as the model simulates it (two curves); or the same against the joint
// velocity; or the CCM friction torque the model puts at the proximal pulley against the displacement
// (one curve). Angles in degrees, velocity in deg/s, torque in N m. A time window (one excitation period
// or gait cycle) limits the points drawn; by default the whole trial.
//
// The curves hold every point of the window; Qwt's FilterPoints drops, when painting, the consecutive
// points that fall on the same pixel, so a whole 60 s trial at 1 kHz redraws at once and zooming
// (wheel) and panning (drag) still reach every sample.
#include <QString>
#include <memory>
#include <vector>

#include "plot/qwt_cxx20.hpp"  // before any Qwt series header

#include <qwt_plot.h>

#include "identify/ccm_identification.hpp"

class QwtPlotCurve;
class QwtPlotMagnifier;
class QwtPlotPanner;

namespace rrf::gui {

class HysteresisPlot : public QwtPlot {
  Q_OBJECT
 public:
  enum class Axes { ErrorVsDisplacement, ErrorVsVelocity, FrictionVsDisplacement };
  static QString axesName(Axes a);

  explicit HysteresisPlot(QWidget* parent = nullptr);
  ~HysteresisPlot() override;

  // What the curves are named after ("#3 pid ankle", "identified #3 #4").
  void setSeries(std::shared_ptr<const HysteresisSeries> series, const QString& trial_label,
                 const QString& model_label);
  // Nothing to draw, with the reason in the title.
  void clearSeries(const QString& why);
  void setAxes(Axes a);
  Axes axes() const noexcept { return axes_; }
  // Only the samples with t0 <= t_s < t1; nothing: the whole trial.
  void setWindow(std::optional<std::pair<double, double>> window);
  const std::shared_ptr<const HysteresisSeries>& series() const noexcept { return series_; }

  // The curves drawn: measured then model for the transmission error, the model alone for the friction.
  const std::vector<QwtPlotCurve*>& curves() const noexcept { return curves_; }
  QwtPlotCurve* measuredCurve() const noexcept { return measured_; }
  QwtPlotCurve* modelCurve() const noexcept { return model_; }
  void resetView();

 private:
  void rebuild();

  std::shared_ptr<const HysteresisSeries> series_;
  QString trial_label_, model_label_, empty_why_;
  Axes axes_ = Axes::ErrorVsDisplacement;
  std::optional<std::pair<double, double>> window_;
  std::vector<QwtPlotCurve*> curves_;
  QwtPlotCurve* measured_ = nullptr;
  QwtPlotCurve* model_ = nullptr;
  QwtPlotMagnifier* magnifier_ = nullptr;
  QwtPlotPanner* panner_ = nullptr;
};

}  // namespace rrf::gui
