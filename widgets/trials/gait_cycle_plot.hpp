#pragma once
// The gait-cycle-locked view of one trial and joint: every cycle of the measured angle drawn over the
// others (thin, translucent), their mean +- SD as a band with the mean line, and the reference's mean
// cycle (dashed), against the phase 0..100 % of the cycle, in degrees. The cycles come from hrec's
// segmentation (trial/gait_cycles.hpp, via CachedTrial::gaitCycles); nothing is computed here.
#include <QString>
#include <memory>

#include "plot/qwt_cxx20.hpp"  // before any Qwt series header

#include <qwt_plot.h>

#include "common/joint.hpp"
#include "trials/cached_trial.hpp"

class QwtPlotCurve;
class QwtPlotIntervalCurve;

namespace rrf::gui {

class GaitCyclePlot : public QwtPlot {
  Q_OBJECT
 public:
  explicit GaitCyclePlot(QWidget* parent = nullptr);
  ~GaitCyclePlot() override;

  // Null: nothing to show.
  void setTrial(std::shared_ptr<const CachedTrial> trial, std::size_t color_index = 0);
  void setJoint(Joint joint);
  Joint joint() const noexcept { return joint_; }
  const CachedTrial* trial() const noexcept { return trial_.get(); }

  // How many per-cycle curves are drawn (the trial's cycles of the joint).
  std::size_t cycleCurveCount() const noexcept { return cycle_curves_; }
  bool hasBand() const noexcept { return band_ != nullptr; }
  bool hasReference() const noexcept { return reference_ != nullptr; }

 private:
  void rebuild();

  std::shared_ptr<const CachedTrial> trial_;
  std::size_t color_index_ = 0;
  Joint joint_ = Joint::Ankle;
  std::size_t cycle_curves_ = 0;
  QwtPlotIntervalCurve* band_ = nullptr;
  QwtPlotCurve* reference_ = nullptr;
};

}  // namespace rrf::gui
