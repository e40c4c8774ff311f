#pragma once
// The workspace's trials as a table (one row per trial, newest last): id, start time, status (with
// 'incomplete' for a trial whose process died), outcome (how it ended: completed, stopped, e-stop,
// trip, quit, incomplete; the tooltip says it in full, e.g. the trip's reason), controller, mode,
// profile, operator, footwear, rig (the rig PC that recorded it, "-" when unknown), tags, duration,
// golden mark, synced (a check mark when the workspace pushed the trial to a lab store; the tooltip
// names the stores). Reads TrialStore::listTrials() - no samples are loaded.
//
// A TrialFilter (trial_filter.hpp, the rule `rrf-trial list` applies) narrows the rows: the model holds
// every trial of the list (allTrials) and shows those that match (trials, rowCount, trialAt, rowOf).
#include <QAbstractTableModel>
#include <optional>
#include <vector>

#include "trial/store/trial_store.hpp"
#include "trial/trial_filter.hpp"

namespace rrf::gui {

class TrialListModel : public QAbstractTableModel {
  Q_OBJECT
 public:
  enum Column {
    Id,
    Started,
    Status,
    Outcome,
    Controller,
    Mode,
    Profile,
    Operator,
    Footwear,
    Rig,
    Tags,
    Duration,
    Golden,
    Synced,
    kColumns
  };
  // The trial id of a row, for Qt::UserRole.
  static constexpr int kTrialIdRole = Qt::UserRole + 1;

  explicit TrialListModel(QObject* parent = nullptr);

  // Replaces the trials (from listTrials) and the golden mark; the filter stays.
  void setTrials(std::vector<TrialSummary> trials, std::optional<TrialId> golden);
  void setGolden(std::optional<TrialId> golden);
  std::optional<TrialId> golden() const noexcept { return golden_; }
  // Shows only the trials that match (rrf::matches); an empty filter shows all.
  void setFilter(const TrialFilter& filter);
  const TrialFilter& filter() const noexcept { return filter_; }

  // The rows shown (those the filter lets through), in the list's order.
  const std::vector<TrialSummary>& trials() const noexcept { return trials_; }
  // Every trial of the list, shown or not.
  const std::vector<TrialSummary>& allTrials() const noexcept { return all_; }
  const TrialSummary* trialAt(int row) const;
  // The row of a trial; -1 when it is not shown (not listed, or filtered out).
  int rowOf(TrialId id) const;
  // A trial of the list, shown or not; null when it is not listed.
  const TrialSummary* findTrial(TrialId id) const;

  int rowCount(const QModelIndex& parent = {}) const override;
  int columnCount(const QModelIndex& parent = {}) const override;
  QVariant data(const QModelIndex& index, int role = Qt::DisplayRole) const override;
  QVariant headerData(int section, Qt::Orientation orientation, int role = Qt::DisplayRole) const override;

  // "12.345 s": the committed samples over the rate; "-" without samples.
  static QString durationText(const TrialSummary& t);
  // "e-stop", "trip: torque limit", ...: the outcome's code with a trip's cause; "-" while recording.
  static QString outcomeText(const TrialEnd& end);
  // "2025-01-31 14:05:09" (UTC, no milliseconds) from the store's ISO 8601 text.
  static QString startedText(const std::string& iso_utc);
  // The Synced cell: a check mark when the trial was synced to a lab store, empty otherwise.
  static QString syncedText(const TrialSummary& t);
  // "Synced to lab store db.lab:5432/rrf", or "Synced to:" and one line per store; empty when not synced.
  static QString syncedToolTip(const TrialSummary& t);

 private:
  void applyFilter();  // trials_ from all_ and filter_

  std::vector<TrialSummary> all_;
  std::vector<TrialSummary> trials_;
  TrialFilter filter_;
  std::optional<TrialId> golden_;
};

}  // namespace rrf::gui
