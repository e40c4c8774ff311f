#pragma once
// The selected trials drawn over each other against trial time: one joint's angle (each trial's
// feedback, with the first trial's reference dashed) or its tracking error, in degrees; the torque
// command; or one of the adaptive law's estimates (psi^, b^, H^, theta^_1..3 in SI, as recorded every
// cycle), so that an estimate that drifts or sits at a bound shows after the trial as it did live. Curves are
// DecimatedCurves: min/max-decimated at paint time for the canvas width, so 60 s x 1 kHz x several
// trials redraws at once while zoom (wheel) and pan (drag) still reach every sample.
#include <QString>
#include <memory>
#include <vector>

#include "plot/qwt_cxx20.hpp"  // before any Qwt series header

#include <qwt_plot.h>

#include "common/joint.hpp"
#include "trials/cached_trial.hpp"

class QwtPlotMagnifier;
class QwtPlotPanner;

namespace rrf::gui {

class DecimatedCurve;

class TrialOverlayPlot : public QwtPlot {
  Q_OBJECT
 public:
  enum class Quantity { Angle, Error, TorqueCmd, Psi, B, H, Theta1, Theta2, Theta3 };
  // Every quantity, in the order the Trials view offers them, with the name it shows.
  static const std::vector<Quantity>& allQuantities();
  static QString quantityName(Quantity q);

  explicit TrialOverlayPlot(QWidget* parent = nullptr);
  ~TrialOverlayPlot() override;

  void setTrials(std::vector<std::shared_ptr<const CachedTrial>> trials);
  void setJoint(Joint joint);
  void setQuantity(Quantity q);
  Joint joint() const noexcept { return joint_; }
  Quantity quantity() const noexcept { return quantity_; }

  // The curves drawn (one per trial, plus the reference in Angle view).
  const std::vector<DecimatedCurve*>& curves() const noexcept { return curves_; }
  // Back to the whole time range of the trials, autoscaled.
  void resetView();

 private:
  void rebuild();

  std::vector<std::shared_ptr<const CachedTrial>> trials_;
  std::vector<DecimatedCurve*> curves_;  // owned by the plot
  Joint joint_ = Joint::Ankle;
  Quantity quantity_ = Quantity::Error;  // the tracking error is what tells trials apart
  QwtPlotMagnifier* magnifier_ = nullptr;
  QwtPlotPanner* panner_ = nullptr;
};

}  // namespace rrf::gui
