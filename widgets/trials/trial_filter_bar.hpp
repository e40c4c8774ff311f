#pragma once
// The Trials view's filter row: one combo box per field of a TrialFilter (Rig, Footwear, Operator, Tag,
// Controller, Profile), filled from the values the store's trials have ("any" first), the From and To
// dates (UTC, YYYY-MM-DD or a full ISO 8601 time; empty is open), Clear, and "N of M trials".
//
// A date that is not one is said so under the fields and does not filter (the bound stays open).
// setTrials refills the combos from a new trial list, keeping each choice while a trial still has it
// (a choice no trial has any more falls back to "any"). The rule itself is rrf::matches; the bar only
// builds the TrialFilter. GUI thread only.
#include <QString>
#include <QWidget>
#include <array>
#include <vector>

#include "trial/store/trial_store.hpp"
#include "trial/trial_filter.hpp"

class QComboBox;
class QLabel;
class QLineEdit;
class QPushButton;

namespace rrf::gui {

class TrialFilterBar : public QWidget {
  Q_OBJECT
 public:
  enum Field { Rig, Footwear, Operator, Tag, Controller, Profile, kFields };

  explicit TrialFilterBar(QWidget* parent = nullptr);

  // Refills the combos from these trials (every trial of the store, shown or not).
  void setTrials(const std::vector<TrialSummary>& trials);
  // The filter the bar says, without a date that is not one.
  TrialFilter filter() const;
  // Back to "any" everywhere and no dates.
  void clear();
  // "N of M trials".
  void setCounts(int shown, int total);

  QComboBox* combo(Field f) const { return combos_[static_cast<std::size_t>(f)]; }
  QLineEdit* fromEdit() const { return from_; }
  QLineEdit* toEdit() const { return to_; }
  QLabel* problemLabel() const { return problem_; }
  QLabel* countLabel() const { return count_; }
  QPushButton* clearButton() const { return clear_; }
  // Selects the entry whose value is `value` ("" for "any"); false when there is none.
  bool choose(Field f, const QString& value);
  static bool sameFilter(const TrialFilter& a, const TrialFilter& b);

 Q_SIGNALS:
  // The filter changed (a choice, a date, Clear, or a choice gone from the list).
  void filterChanged();

 private:
  void datesEdited();
  // Why the text is not a date or time; empty when it is (or is empty).
  static QString dateProblem(const QString& text);

  std::array<QComboBox*, kFields> combos_{};
  QLineEdit* from_ = nullptr;
  QLineEdit* to_ = nullptr;
  QLabel* problem_ = nullptr;
  QLabel* count_ = nullptr;
  QPushButton* clear_ = nullptr;
  bool refilling_ = false;
};

}  // namespace rrf::gui
