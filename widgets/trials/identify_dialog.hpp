#pragma once
// Identify: fitting the twin's CCM parameters to trials of the workspace (rrf::identifyTrials,
// identify/trial_identification.hpp) from the Trials view. The dialog offers the trials selected in the
// view (each checked to be fitted), optionally one held-out trial (scored, not fitted), the joints, the
// prior twin (the twin the first fitted trial recorded when it recorded one, the calibrated twin, or a
// twin file), the multiple-shooting segment length and the solver's iteration limit.
//
// The fit runs off the GUI thread (identification_worker.hpp); the dialog shows the joint, the
// iteration out of the limit and the cost as it goes, and Cancel stops it after the current iteration.
// The dialog is not modal: the window, its E-stop and Esc stay usable while a fit runs. When the fit is
// done the dialog shows the report (identificationReportText), adds the result to the session's list
// (identification_results.hpp) and so to the side-by-side parameter table, and "Save identified
// twin..." writes identifiedTwinJson to a file. "Load identified twin..." adds a saved file's estimates
// to the table. A failure (an identification error, the store's, a corrupt trial) is a message naming
// the trials, in red.
//
// GUI thread only.
#include <QDialog>
#include <QString>
#include <array>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "identify/trial_identification.hpp"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QListWidget;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTabWidget;

namespace rrf::gui {

class IdentificationJob;
class IdentificationResults;
class IdentifiedParamsTable;
class Workspace;

class IdentifyDialog : public QDialog {
  Q_OBJECT
 public:
  // Where the prior comes from (the prior box's item data).
  enum class PriorSource { RecordedTwin, CalibratedTwin, File };

  IdentifyDialog(Workspace& workspace, IdentificationResults& results, QWidget* parent = nullptr);
  ~IdentifyDialog() override;

  // The trials to offer (the view's selection), each checked for the fit; the joints enabled in them
  // are checked, and the prior is the twin the first one recorded when there is one.
  void setTrials(const std::vector<TrialSummary>& trials);
  // Which trials to fit (checked) and which to hold out.
  void setFitTrials(const std::vector<TrialId>& ids);
  void setHeldOut(std::optional<TrialId> id);
  void setJoints(const std::vector<Joint>& joints);
  void setPrior(PriorSource source, const QString& file = {});

  // The request the controls describe, or why there is none (no trial, no joint, a bad prior file).
  std::optional<QString> buildRequest(IdentificationRequest& out) const;
  // Starts the fit off the GUI thread; returns the reason it cannot start.
  std::optional<QString> startFit();
  void cancelFit();
  bool fitRunning() const;

  // The last fit's result (also after a cancel); null before the first or after a failure.
  std::shared_ptr<const IdentificationResult> lastResult() const;
  // Writes identifiedTwinJson(lastResult()) to the file. Returns the error naming the file.
  std::optional<QString> saveIdentifiedTwin(const QString& path) const;
  // Adds a saved identified twin's estimates to the side-by-side table. Returns the error.
  std::optional<QString> loadIdentifiedTwin(const QString& path);

  IdentificationJob* job() const { return job_; }
  QListWidget* fitList() const { return fit_list_; }
  QComboBox* heldOutBox() const { return held_out_box_; }
  QCheckBox* jointBox(Joint j) const { return joint_boxes_[jointIndex(j)]; }
  QComboBox* priorBox() const { return prior_box_; }
  QLineEdit* priorFileEdit() const { return prior_file_; }
  QDoubleSpinBox* segmentBox() const { return segment_box_; }
  QSpinBox* iterationsBox() const { return iterations_box_; }
  QPushButton* identifyButton() const { return identify_button_; }
  QPushButton* cancelButton() const { return cancel_button_; }
  QPushButton* saveButton() const { return save_button_; }
  QPushButton* loadButton() const { return load_button_; }
  QProgressBar* progressBar() const { return progress_bar_; }
  QLabel* progressLabel() const { return progress_label_; }
  QLabel* messageLabel() const { return message_; }
  QPlainTextEdit* reportView() const { return report_; }
  IdentifiedParamsTable* paramsTable() const { return table_; }
  QTabWidget* tabs() const { return tabs_; }

 Q_SIGNALS:
  // The fit ended: finished (ok true) or failed (ok false, the message shown).
  void fitEnded(bool ok);
  void segmentChanged(double seconds);

 private:
  void buildUi();
  void showMessage(const QString& text, bool error);
  void updateButtons();
  void heldOutChanged();
  void onProgress(const FitProgress& p);
  void onFinished(std::shared_ptr<const IdentificationResult> result);
  void onFailed(const QString& message);

  Workspace& workspace_;
  IdentificationResults& results_;
  IdentificationJob* job_ = nullptr;
  std::vector<TrialSummary> trials_;
  std::map<std::int64_t, TrialMeta> metas_;
  std::vector<Joint> fit_joints_;  // of the running fit, for the progress line

  QListWidget* fit_list_ = nullptr;
  QComboBox* held_out_box_ = nullptr;
  std::array<QCheckBox*, kJointCount> joint_boxes_{};
  QComboBox* prior_box_ = nullptr;
  QLineEdit* prior_file_ = nullptr;
  QPushButton* prior_browse_ = nullptr;
  QDoubleSpinBox* segment_box_ = nullptr;
  QSpinBox* iterations_box_ = nullptr;
  QPushButton* identify_button_ = nullptr;
  QPushButton* cancel_button_ = nullptr;
  QPushButton* save_button_ = nullptr;
  QPushButton* load_button_ = nullptr;
  QPushButton* clear_button_ = nullptr;
  QProgressBar* progress_bar_ = nullptr;
  QLabel* progress_label_ = nullptr;
  QLabel* message_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  QPlainTextEdit* report_ = nullptr;
  IdentifiedParamsTable* table_ = nullptr;
};

}  // namespace rrf::gui
