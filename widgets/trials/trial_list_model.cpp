#include "trials/trial_list_model.hpp"

#include <QBrush>
#include <QColor>
#include <QFont>
#include <QStringList>
#include <cmath>

#include "trial/trial_comparison.hpp"

namespace rrf::gui {
namespace {

QString qs(const std::string& s) { return QString::fromStdString(s); }
QString qs(std::string_view s) { return QString::fromUtf8(s.data(), static_cast<int>(s.size())); }

QString tagsText(const std::vector<std::string>& tags) {
  QStringList l;
  for (const auto& t : tags)
    if (t != kGoldenTag) l.push_back(qs(t));  // the Golden column shows that one
  return l.join(QStringLiteral(", "));
}

}  // namespace

TrialListModel::TrialListModel(QObject* parent) : QAbstractTableModel(parent) {}

void TrialListModel::setTrials(std::vector<TrialSummary> trials, std::optional<TrialId> golden) {
  beginResetModel();
  all_ = std::move(trials);
  golden_ = golden;
  applyFilter();
  endResetModel();
}

void TrialListModel::setFilter(const TrialFilter& filter) {
  beginResetModel();
  filter_ = filter;
  applyFilter();
  endResetModel();
}

void TrialListModel::applyFilter() {
  trials_.clear();
  if (filter_.empty()) {
    trials_ = all_;
    return;
  }
  for (const TrialSummary& t : all_)
    if (matches(t, filter_)) trials_.push_back(t);
}

const TrialSummary* TrialListModel::findTrial(TrialId id) const {
  for (const TrialSummary& t : all_)
    if (t.id == id) return &t;
  return nullptr;
}

void TrialListModel::setGolden(std::optional<TrialId> golden) {
  golden_ = golden;
  if (!trials_.empty()) Q_EMIT dataChanged(index(0, 0), index(static_cast<int>(trials_.size()) - 1, kColumns - 1));
}

const TrialSummary* TrialListModel::trialAt(int row) const {
  if (row < 0 || static_cast<std::size_t>(row) >= trials_.size()) return nullptr;
  return &trials_[static_cast<std::size_t>(row)];
}

int TrialListModel::rowOf(TrialId id) const {
  for (std::size_t i = 0; i < trials_.size(); ++i)
    if (trials_[i].id == id) return static_cast<int>(i);
  return -1;
}

int TrialListModel::rowCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : static_cast<int>(trials_.size());
}

int TrialListModel::columnCount(const QModelIndex& parent) const { return parent.isValid() ? 0 : kColumns; }

QString TrialListModel::durationText(const TrialSummary& t) {
  // The recorded time: committed samples over the rate (a recording may hold samples from before the
  // start or after the stop, whose trial time is 0, so the last sample's time is not it).
  if (t.sample_count == 0 || !(t.rate_hz > 0.0)) return QStringLiteral("-");
  return QStringLiteral("%1 s").arg(static_cast<double>(t.sample_count) / t.rate_hz, 0, 'f', 3);
}

QString TrialListModel::outcomeText(const TrialEnd& end) {
  if (end.outcome == TrialOutcome::Unknown) return QStringLiteral("-");
  QString s = qs(trialOutcomeName(end.outcome));
  if (end.outcome == TrialOutcome::Trip) s += QStringLiteral(": ") + QString::fromUtf8(tripName(end.trip_cause));
  return s;
}

QString TrialListModel::startedText(const std::string& iso_utc) {
  QString s = qs(iso_utc);
  s.replace(QLatin1Char('T'), QLatin1Char(' '));
  const int dot = s.indexOf(QLatin1Char('.'));
  if (dot > 0) s.truncate(dot);
  if (s.endsWith(QLatin1Char('Z'))) s.chop(1);
  return s;
}

QString TrialListModel::syncedText(const TrialSummary& t) {
  return t.synced_to.empty() ? QString() : QString(QChar(0x2713));  // CHECK MARK
}

QString TrialListModel::syncedToolTip(const TrialSummary& t) {
  if (t.synced_to.empty()) return {};
  QStringList stores;
  for (const auto& s : t.synced_to) stores << qs(s);
  if (stores.size() == 1) return tr("Synced to %1").arg(stores.front());
  return tr("Synced to:\n%1").arg(stores.join(QStringLiteral("\n")));
}

QVariant TrialListModel::data(const QModelIndex& index, int role) const {
  const TrialSummary* t = trialAt(index.row());
  if (t == nullptr || index.column() < 0 || index.column() >= kColumns) return {};
  const bool golden = golden_ && *golden_ == t->id;
  if (role == kTrialIdRole) return QVariant::fromValue<qlonglong>(t->id.value);
  if (role == Qt::ForegroundRole && index.column() == Status && t->status == TrialStatus::Incomplete)
    return QBrush(QColor(0xb7, 0x1c, 0x1c));
  if (role == Qt::ForegroundRole && index.column() == Outcome &&
      (t->end.outcome == TrialOutcome::EStop || t->end.outcome == TrialOutcome::Trip ||
       t->end.outcome == TrialOutcome::Incomplete))
    return QBrush(QColor(0xb7, 0x1c, 0x1c));
  if (role == Qt::ToolTipRole && index.column() == Outcome) return qs(describeTrialEnd(t->end));
  if (role == Qt::ToolTipRole && index.column() == Synced) return syncedToolTip(*t);
  if (role == Qt::ToolTipRole && index.column() == Rig && !t->rig_id.empty()) return tr("Rig PC %1").arg(qs(t->rig_id));
  if (role == Qt::FontRole && golden) {
    QFont f;
    f.setBold(true);
    return f;
  }
  if (role == Qt::ToolTipRole && index.column() == Status && t->status == TrialStatus::Incomplete)
    return tr(
        "The recording stopped without finishing (the process ended or the disk was full); the samples "
        "committed before are kept.");
  if (role == Qt::TextAlignmentRole && (index.column() == Id || index.column() == Duration))
    return QVariant(Qt::AlignRight | Qt::AlignVCenter);
  if (role == Qt::TextAlignmentRole && index.column() == Synced) return QVariant(Qt::AlignCenter);
  if (role != Qt::DisplayRole) return {};
  switch (static_cast<Column>(index.column())) {
    case Id:
      return QVariant::fromValue<qlonglong>(t->id.value);
    case Started:
      return startedText(t->started_utc);
    case Status:
      return qs(trialStatusName(t->status));
    case Outcome:
      return outcomeText(t->end);
    case Controller:
      return qs(t->controller);
    case Mode:
      return qs(t->mode);
    case Profile:
      return qs(t->profile_name);
    case Operator:
      return qs(t->operator_name);
    case Footwear:
      return qs(t->footwear_id);
    case Rig:
      return t->rig_name.empty() ? QStringLiteral("-") : qs(t->rig_name);
    case Tags:
      return tagsText(t->tags);
    case Duration:
      return durationText(*t);
    case Golden:
      return golden ? tr("golden") : QString();
    case Synced:
      return syncedText(*t);
    case kColumns:
      break;
  }
  return {};
}

QVariant TrialListModel::headerData(int section, Qt::Orientation orientation, int role) const {
  if (orientation != Qt::Horizontal || role != Qt::DisplayRole)
    return QAbstractTableModel::headerData(section, orientation, role);
  switch (static_cast<Column>(section)) {
    case Id:
      return tr("Id");
    case Started:
      return tr("Started (UTC)");
    case Status:
      return tr("Status");
    case Outcome:
      return tr("Outcome");
    case Controller:
      return tr("Controller");
    case Mode:
      return tr("Mode");
    case Profile:
      return tr("Profile");
    case Operator:
      return tr("Operator");
    case Footwear:
      return tr("Footwear");
    case Rig:
      return tr("Rig");
    case Tags:
      return tr("Tags");
    case Duration:
      return tr("Duration");
    case Golden:
      return tr("Golden");
    case Synced:
      return tr("Synced");
    case kColumns:
      break;
  }
  return {};
}

}  // namespace rrf::gui
