#pragma once
// The Trials view: the workspace's trials in a table (multi-select; notes and tags editable; one trial
// can be marked the golden baseline), and for the selection, all computed by hrec's comparison API:
// the comparison table in the paper's Table 3 form (grouped by controller, footwear or tag), an overlay
// plot of the selected trials, a gait-cycle-locked view of one of them, and RMSE per trial as bars.
// Exports: the comparison as CSV, the selected trials' samples as CSV, each plot as PNG/SVG/PDF, and a
// report as HTML (with the plots as PNG files beside it) or PDF (report_pdf.hpp: the comparison, then
// the plots as vectors under their headings, two to a page).
//
// The comparison says what differed between the trials (a label over the table, and a warning row in
// every group whose trials differ in profile, gains, rig or controller; comparison_table.hpp).
//
// Deleting: the Delete button or the Delete key on the table asks in an inline bar under the buttons
// (not a modal dialog, so the window's E-stop stays reachable while it asks); Delete there deletes the
// selected trials with their samples (TrialStore::deleteTrial), Cancel leaves them. The golden trial
// and a trial being recorded are refused, saying why.
//
// Identify... opens the Identify dialog (identify_dialog.hpp) on the selected trials: the fit of the
// twin's CCM parameters, run off the GUI thread, its report, the session's results side by side and the
// identified twin saved as a file. Beside the gait cycles, the Hysteresis tab (hysteresis_view.hpp) draws
// a selected trial's transmission error against the joint's displacement, measured and as a model
// simulates it (the twin the trial recorded, or a result of the session).
//
// Sync... (shown when the window offers it, setSyncOffered, and the store is a workspace file) asks for
// the sync dialog (syncRequested; lab_sync_dialog.hpp). On a lab store the table is titled so, and
// every refusal of the store's roles (another operator's trial, an analyst's login) is its message.
//
// Filter (a toggle in the bar; shown at once on a lab store) shows the filter row (trial_filter_bar.hpp)
// under the bar: the table lists only the trials that match (rrf::matches, as `rrf-trial list`), and
// everything that picks trials from the table - selection, comparison, exports, Delete, Identify,
// "select all" - sees those. Trials the filter hides leave the selection; the golden baseline stays the
// baseline of the comparison even when hidden. The combos follow the trial list (trialsChanged).
//
// Every export returns the error (naming the file and why) or nothing; the menu actions show it.
// GUI thread only.
#include <QString>
#include <QWidget>
#include <chrono>
#include <memory>
#include <optional>
#include <vector>

#include "trial/trial_comparison.hpp"
#include "trials/cached_trial.hpp"
#include "trials/plot_export.hpp"
#include "trials/workspace.hpp"

class QComboBox;
class QFrame;
class QLabel;
class QLineEdit;
class QPushButton;
class QTabWidget;
class QTableView;
class QToolButton;

namespace rrf::gui {

class ComparisonTable;
class GaitCyclePlot;
class HysteresisView;
class IdentificationResults;
class IdentifyDialog;
class RmseBarChart;
class TrialFilterBar;
class TrialListModel;
class TrialOverlayPlot;

class TrialsView : public QWidget {
  Q_OBJECT
 public:
  explicit TrialsView(Workspace& workspace, QWidget* parent = nullptr);
  ~TrialsView() override;

  // Re-reads the trial list (keeps the selection where the trials are still there).
  void reload();
  // Selects these trials in the table (the comparison follows at once).
  void selectTrials(const std::vector<TrialId>& ids);
  std::vector<TrialId> selectedTrials() const;

  void setGroupBy(GroupBy g);
  GroupBy groupBy() const noexcept { return group_by_; }
  // Marks a trial golden (store tag), or clears the mark. Returns the error.
  std::optional<QString> setGolden(std::optional<TrialId> id);
  // Sets notes and tags of a trial in the store. Returns the error.
  std::optional<QString> editTrial(TrialId id, const QString& notes, const QStringList& tags);

  // Asks (in the inline bar) to delete the selected trials; refuses at once, with the reason, when one
  // of them may not be deleted.
  void requestDeleteSelected();
  // Deletes the trials now, without asking; refuses all when one may not be deleted. Returns the error.
  std::optional<QString> deleteTrials(const std::vector<TrialId>& ids);
  // Why the trial may not be deleted (the golden baseline, being recorded, not listed); nothing if it may.
  std::optional<QString> whyNotDeletable(TrialId id) const;

  // Opens the Identify dialog (not modal) on the selected trials and returns it; null when none is selected.
  IdentifyDialog* openIdentifyDialog();
  // The dialog once opened (null before), the session's identification results, the Hysteresis tab.
  IdentifyDialog* identifyDialog() const { return identify_dialog_; }
  IdentificationResults& identificationResults() const { return *results_; }
  HysteresisView* hysteresisView() const { return hysteresis_; }
  QPushButton* identifyButton() const { return identify_button_; }
  // The Sync... button: hidden unless offered and the store is a workspace file.
  QPushButton* syncButton() const { return sync_button_; }
  void setSyncOffered(bool offered);
  QTabWidget* cycleTabs() const { return cycle_tabs_; }
  // Shows the Hysteresis tab (it computes its series only while shown).
  void showHysteresis();

  // The comparison last shown (of the selection), as hrec's API computed it.
  const std::optional<TrialComparison>& comparison() const noexcept { return comparison_; }
  // How long the last selection took from the change to the painted view, in ms: loading the trials
  // (or finding them in the cache), hrec's comparison, filling the tables and plots, painting.
  struct Timings {
    double load_ms = 0.0, compare_ms = 0.0, fill_ms = 0.0, paint_ms = 0.0, total_ms = 0.0;
  };
  const Timings& lastTimings() const noexcept { return timings_; }

  // Exports. Each returns the error message (naming the file) or nothing.
  std::optional<QString> exportComparisonCsv(const QString& path) const;
  // One file per selected trial in `folder`, trial-<id>.csv; or, for one trial, exactly `path` when it
  // ends in .csv. Returns the files written in written (when given).
  std::optional<QString> exportSelectedSamplesCsv(const QString& path, QStringList* written = nullptr) const;
  std::optional<QString> exportPlots(const QString& folder, PlotFileFormat format,
                                     QStringList* written = nullptr) const;
  std::optional<QString> exportHtmlReport(const QString& html_path) const;
  std::optional<QString> exportPdfReport(const QString& pdf_path) const;

  TrialListModel* listModel() const { return model_; }
  TrialFilterBar* filterBar() const { return filter_bar_; }
  QToolButton* filterToggle() const { return filter_toggle_; }
  QTableView* trialTable() const { return table_; }
  ComparisonTable* comparisonTable() const { return comparison_table_; }
  TrialOverlayPlot* overlayPlot() const { return overlay_; }
  GaitCyclePlot* gaitCyclePlot() const { return cycles_; }
  RmseBarChart* barChart() const { return bars_; }
  QComboBox* groupByBox() const { return group_box_; }
  QComboBox* cycleTrialBox() const { return cycle_trial_box_; }
  QLabel* messageLabel() const { return message_; }
  QLabel* differenceLabel() const { return differs_; }
  QPushButton* deleteButton() const { return delete_button_; }
  QFrame* deleteConfirmBar() const { return confirm_bar_; }
  QLabel* deleteConfirmText() const { return confirm_text_; }
  QPushButton* confirmDeleteButton() const { return confirm_delete_; }
  QPushButton* cancelDeleteButton() const { return cancel_delete_; }

 Q_SIGNALS:
  void errorShown(const QString& message);
  void syncRequested();
  void selectionUpdated();

 private:
  void buildUi();
  void updateSelection();
  void updateEditor();
  void updateGaitCycleView();
  void showMessage(const QString& text, bool error);
  void showStoreKind();
  // The bar's filter to the table (keeping the selected trials that still show), and the counts.
  void applyFilter();
  void updateFilterCounts();
  void hideDeleteConfirmation();
  bool eventFilter(QObject* watched, QEvent* event) override;
  // Renders the three plots to PNG bytes for a report.
  struct RenderedPlot {
    QString name;
    QString caption;
    QByteArray png;
  };
  std::vector<RenderedPlot> renderPlots() const;

  Workspace& workspace_;
  TrialCache cache_;
  std::vector<std::shared_ptr<const CachedTrial>> selected_;
  std::optional<TrialComparison> comparison_;
  GroupBy group_by_ = GroupBy::Controller;
  Timings timings_;

  TrialListModel* model_ = nullptr;
  TrialFilterBar* filter_bar_ = nullptr;
  QToolButton* filter_toggle_ = nullptr;
  QTableView* table_ = nullptr;
  QLineEdit* notes_edit_ = nullptr;
  QLineEdit* tags_edit_ = nullptr;
  QPushButton* save_edit_ = nullptr;
  QPushButton* golden_button_ = nullptr;
  QPushButton* delete_button_ = nullptr;
  QFrame* confirm_bar_ = nullptr;
  QLabel* confirm_text_ = nullptr;
  QPushButton* confirm_delete_ = nullptr;
  QPushButton* cancel_delete_ = nullptr;
  std::vector<TrialId> pending_delete_;  // what the confirmation bar asks about
  QLabel* differs_ = nullptr;
  QToolButton* export_button_ = nullptr;
  QComboBox* group_box_ = nullptr;
  QComboBox* overlay_joint_ = nullptr;
  QComboBox* overlay_quantity_ = nullptr;
  QComboBox* cycle_trial_box_ = nullptr;
  QComboBox* cycle_joint_ = nullptr;
  QLabel* message_ = nullptr;
  ComparisonTable* comparison_table_ = nullptr;
  TrialOverlayPlot* overlay_ = nullptr;
  GaitCyclePlot* cycles_ = nullptr;
  RmseBarChart* bars_ = nullptr;
  QPushButton* identify_button_ = nullptr;
  QPushButton* sync_button_ = nullptr;
  bool sync_offered_ = false;
  QLabel* list_title_ = nullptr;
  IdentificationResults* results_ = nullptr;
  IdentifyDialog* identify_dialog_ = nullptr;
  QTabWidget* cycle_tabs_ = nullptr;
  HysteresisView* hysteresis_ = nullptr;
};

}  // namespace rrf::gui
