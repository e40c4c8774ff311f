#pragma once
// Identified parameters side by side: one column per identification result (identification_results.hpp;
// e.g. before and after re-routing a conduit), one row per joint and parameter, with the parameter's
// unit. A cell reads "value +- standard error" with the status (identified / poorly determined; a fixed
// parameter shows its value alone, greyed). Every column after the first also gives the relative change
// against the first column, and that cell is highlighted (bold, tinted) when the change is larger than
// the combined uncertainty of the two, sqrt(se_1^2 + se_2^2): a change the fits' own standard errors do
// not explain. The standard errors assume white residuals (ccm_identification.hpp), so a highlighted
// change is a hint to look, not a test.
//
// Each value cell holds the value under Qt::UserRole, the standard error under StdErrorRole and
// whether the change is marked under ChangeMarkedRole, for tests and copy/paste.
#include <QTableWidget>
#include <vector>

#include "trials/identification_results.hpp"

namespace rrf::gui {

class IdentifiedParamsTable : public QTableWidget {
  Q_OBJECT
 public:
  enum Role { StdErrorRole = Qt::UserRole + 1, ChangeMarkedRole, StatusRole };
  enum LeadingColumn { ParameterColumnIndex, UnitColumn, kLeadingColumns };

  explicit IdentifiedParamsTable(QWidget* parent = nullptr);

  void setColumns(const std::vector<ParameterColumn>& columns);

  // The row of a joint's parameter (its twin file key, "ccm.kappa_eta_Nm"), or -1.
  int rowOf(Joint joint, const QString& key) const;
  // The table column of the i-th result.
  static int resultColumn(std::size_t i) { return kLeadingColumns + static_cast<int>(i); }
  std::size_t resultCount() const noexcept { return result_count_; }
  // Whether the cell's change against the first column is marked as larger than the combined uncertainty.
  bool changeMarked(int row, int column) const;
  QString cellText(int row, int column) const;

  // The rule: |value - base| > sqrt(se^2 + se_base^2), and the values differ.
  static bool significantChange(const IdentifiedParameter& base, const IdentifiedParameter& p) noexcept;

 private:
  std::size_t result_count_ = 0;
};

}  // namespace rrf::gui
