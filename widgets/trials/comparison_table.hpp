#pragma once
// The comparison of the selected trials in the paper's Table 3 form, filled from hrec's
// TrialComparison (trial/trial_comparison.hpp) - no figure is computed here. Per group (controller,
// footwear or tag): one row per trial, then "mean", "SD" and "% of range" rows; per joint the columns
// steady RMSE, % of range, contact RMSE, swing RMSE and the deviation from the golden baseline
// (delta steady RMSE, and RMS angle difference of the mean gait cycles). Angles in degrees.
//
// What differed: per trial the outcome and the setup (profile, gains, rig; the controller column shows
// the law and mode), a cell tinted where the compared trials differ in that respect, and under the
// header of a group whose trials differ a warning row "these trials differ in: profile, gains" - its
// mean and SD then mix different setups.
//
// Each numeric cell holds its value in degrees (or %) under Qt::UserRole, exactly as converted from the
// comparison's SI value, so tests and copy/paste see the unrounded number.
#include <QStringList>
#include <QTableWidget>

#include "trial/trial_comparison.hpp"

namespace rrf::gui {

class ComparisonTable : public QTableWidget {
  Q_OBJECT
 public:
  enum class RowKind { GroupHeader, Warning, Trial, Mean, Sd, PctOfRange };
  // The leading columns, before the per-joint ones.
  enum LeadingColumn {
    TrialColumn,
    OutcomeColumn,
    ControllerColumn,
    FootwearColumn,
    TagsColumn,
    ProfileColumn,
    GainsColumn,
    RigColumn,
    kLeadingColumnCount
  };
  // Per joint, in this order.
  enum JointColumn { SteadyRmse, PctRange, ContactRmse, SwingRmse, DeltaRmse, CycleAngleDiff, kJointColumns };
  static constexpr int kLeadingColumns = kLeadingColumnCount;

  explicit ComparisonTable(QWidget* parent = nullptr);

  void setComparison(const TrialComparison& c);
  void clearComparison();

  static int columnOf(Joint j, JointColumn c) {
    return kLeadingColumns + static_cast<int>(jointIndex(j)) * kJointColumns + static_cast<int>(c);
  }
  RowKind rowKind(int row) const;
  // The group key a row belongs to.
  QString rowGroup(int row) const;
  // For a trial row, the trial id (0 otherwise).
  std::int64_t rowTrial(int row) const;
  // The value under Qt::UserRole; NaN for an empty cell.
  double value(int row, int column) const;
  // The rows of one kind (in table order).
  QList<int> rowsOf(RowKind kind) const;
  // The warning row's text of a group ("these trials differ in: profile, gains"); empty when its trials
  // are alike.
  QString groupWarning(const QString& group) const;
  // Whether a trial row's setup cell is marked as differing from the other compared trials.
  bool cellMarkedDiffering(int row, int column) const;

 private:
  void addRow(RowKind kind, const QString& group, std::int64_t trial);
  void setNumber(int row, int column, double value, int decimals);
};

}  // namespace rrf::gui
