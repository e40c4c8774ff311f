#pragma once
// The Trials view's Hysteresis page: a trial of the selection, a joint, the model (the twin the trial
// recorded, or any identification result of the session, identification_results.hpp), what to plot
// against what (hysteresis_plot.hpp) and the time window (the whole trial, or one excitation period or
// gait cycle when the trial recorded its period).
//
// The series is computed off the GUI thread: hysteresisOf simulates the whole record segment by
// segment (a 60 s trial takes longer than a frame), after the trial's samples are read from the
// workspace's store (TrialStore is thread-safe). A newer request replaces one still waiting; the result
// of a request that was overtaken is dropped. Nothing is computed while the page is hidden: a request
// then waits until it is shown.
#include <QWidget>
#include <memory>
#include <optional>
#include <vector>

#include "identify/trial_identification.hpp"
#include "trials/hysteresis_plot.hpp"
#include "trials/identification_results.hpp"

class QComboBox;
class QLabel;
class QThread;

namespace rrf::gui {

class Workspace;

class HysteresisView : public QWidget {
  Q_OBJECT
 public:
  HysteresisView(Workspace& workspace, IdentificationResults& results, QWidget* parent = nullptr);
  ~HysteresisView() override;

  struct TrialChoice {
    TrialId id;
    QString label;
    std::optional<double> period_s;  // the excitation period or gait cycle the trial recorded
    double duration_s = 0.0;         // trial time of its last sample
  };
  // The trials offered (the Trials view's selection); keeps the current one when it is still there.
  void setTrials(const std::vector<TrialChoice>& trials);
  void setJoint(Joint joint);
  // The model: -1 the twin the trial recorded, else the index of a session result.
  void setModel(int result_index);
  void setSegmentSeconds(double s);

  HysteresisPlot* plot() const { return plot_; }
  QComboBox* trialBox() const { return trial_box_; }
  QComboBox* jointBox() const { return joint_box_; }
  QComboBox* modelBox() const { return model_box_; }
  QComboBox* axesBox() const { return axes_box_; }
  QComboBox* windowBox() const { return window_box_; }
  QLabel* statusLabel() const { return status_; }
  // A series is being computed (or waits to be).
  bool busy() const noexcept { return running_ != nullptr || pending_; }
  // How long the last series took off the GUI thread (reading the trial and simulating), in ms.
  double lastComputeMs() const noexcept { return last_compute_ms_; }

 Q_SIGNALS:
  // The plot shows a new series, or the reason there is none.
  void seriesUpdated();

 private:
  struct Request {
    std::shared_ptr<const TrialStore> store;
    TrialId trial;
    QString trial_label;
    Joint joint = Joint::Ankle;
    std::optional<RigTwinParams> model;  // nothing: the trial's recorded twin
    QString model_label;
    double segment_s = 1.0;
  };
  void showEvent(QShowEvent* event) override;
  void refreshModels();
  void request();
  void startNext();
  void updateWindows();

  Workspace& workspace_;
  IdentificationResults& results_;
  std::vector<TrialChoice> trials_;
  double segment_s_ = 1.0;
  HysteresisPlot* plot_ = nullptr;
  QComboBox* trial_box_ = nullptr;
  QComboBox* joint_box_ = nullptr;
  QComboBox* model_box_ = nullptr;
  QComboBox* axes_box_ = nullptr;
  QComboBox* window_box_ = nullptr;
  QLabel* status_ = nullptr;
  std::unique_ptr<QThread> running_;
  std::optional<Request> pending_;
  bool stale_ = false;            // a request came while hidden: computed when shown
  std::uint64_t generation_ = 0;  // of the last request; a result of an older one is dropped
  double last_compute_ms_ = 0.0;
};

}  // namespace rrf::gui
