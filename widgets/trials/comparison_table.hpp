#pragma once
// The comparison of the selected trials in the paper's Table 3 form, filled from hrec's
// TrialComparison (trial/trial_comparison.hpp) - no figure is computed here. Per group (controller,
// footwear or tag): one row per trial, then "mean", "SD" and "% of range" rows; per joint the columns
// steady RMSE, % of range, contact RMSE, swing RMSE and the deviation from the golden baseline
// (delta steady RMSE, and RMS angle difference of the mean gait cycles). Angles in degrees.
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
  enum class RowKind { GroupHeader, Trial, Mean, Sd, PctOfRange };
  // Per joint, in this order.
  enum JointColumn { SteadyRmse, PctRange, ContactRmse, SwingRmse, DeltaRmse, CycleAngleDiff, kJointColumns };
  static constexpr int kLeadingColumns = 4;  // trial, controller, footwear, tags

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

 private:
  void addRow(RowKind kind, const QString& group, std::int64_t trial);
  void setNumber(int row, int column, double value, int decimals);
};

}  // namespace rrf::gui
