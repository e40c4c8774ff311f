#include "trials/comparison_table.hpp"

#include <QHeaderView>
#include <algorithm>
#include <cmath>
#include <limits>

#include "common/units.hpp"

namespace rrf::gui {
namespace {

constexpr int kKindRole = Qt::UserRole + 10;
constexpr int kGroupRole = Qt::UserRole + 11;
constexpr int kTrialRole = Qt::UserRole + 12;
constexpr int kDiffersRole = Qt::UserRole + 13;
const QColor kDiffersColor(0xff, 0xf3, 0xcd);

QString jointText(Joint j) {
  const std::string_view n = jointName(j);
  return QString::fromUtf8(n.data(), static_cast<int>(n.size()));
}

QString tagsText(const std::vector<std::string>& tags) {
  QStringList l;
  for (const auto& t : tags)
    if (t != kGoldenTag) l.push_back(QString::fromStdString(t));  // the trial column says "(golden)"
  return l.join(QStringLiteral(", "));
}

double deg(double rad) { return std::isfinite(rad) ? radToDeg(rad) : std::numeric_limits<double>::quiet_NaN(); }

}  // namespace

ComparisonTable::ComparisonTable(QWidget* parent) : QTableWidget(parent) {
  setObjectName(QStringLiteral("comparison-table"));
  setEditTriggers(QAbstractItemView::NoEditTriggers);
  setSelectionBehavior(QAbstractItemView::SelectRows);
  setAlternatingRowColors(true);
  verticalHeader()->setVisible(false);
  verticalHeader()->setDefaultSectionSize(fontMetrics().height() + 6);
  QStringList headers{tr("Trial"), tr("Outcome"), tr("Controller"), tr("Footwear"),
                      tr("Tags"),  tr("Profile"), tr("Gains"),      tr("Rig")};
  for (Joint j : kAllJoints) {
    const QString n = jointText(j);
    headers << tr("%1 RMSE (deg)").arg(n) << tr("%1 % of range").arg(n) << tr("%1 contact RMSE (deg)").arg(n)
            << tr("%1 swing RMSE (deg)").arg(n) << tr("%1 delta RMSE vs golden (deg)").arg(n)
            << tr("%1 cycle angle diff vs golden (deg)").arg(n);
  }
  setColumnCount(static_cast<int>(headers.size()));
  setHorizontalHeaderLabels(headers);
  horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  horizontalHeader()->setDefaultAlignment(Qt::AlignLeft | Qt::AlignVCenter);
  // The numbers first, beside the trial: the long setup texts (profile, gains, rig) are shown after them.
  for (const int c : {ProfileColumn, GainsColumn, RigColumn})
    horizontalHeader()->moveSection(horizontalHeader()->visualIndex(c), horizontalHeader()->count() - 1);
}

void ComparisonTable::clearComparison() {
  clearSpans();
  setRowCount(0);
}

void ComparisonTable::addRow(RowKind kind, const QString& group, std::int64_t trial) {
  const int row = rowCount();
  insertRow(row);
  for (int c = 0; c < columnCount(); ++c) {
    auto* item = new QTableWidgetItem;
    item->setData(kKindRole, static_cast<int>(kind));
    item->setData(kGroupRole, group);
    item->setData(kTrialRole, QVariant::fromValue<qlonglong>(trial));
    if (kind == RowKind::GroupHeader) item->setBackground(QColor(0xe8, 0xee, 0xf6));
    if (kind == RowKind::Mean || kind == RowKind::Sd || kind == RowKind::PctOfRange) {
      QFont f = item->font();
      f.setItalic(true);
      item->setFont(f);
    }
    setItem(row, c, item);
  }
}

void ComparisonTable::setNumber(int row, int column, double v, int decimals) {
  QTableWidgetItem* it = item(row, column);
  if (!std::isfinite(v)) return;  // empty: does not apply
  it->setData(Qt::UserRole, v);
  it->setText(QString::number(v, 'f', decimals));
  it->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
}

void ComparisonTable::setComparison(const TrialComparison& c) {
  setUpdatesEnabled(false);
  clearSpans();
  setRowCount(0);
  for (const ComparisonGroup& g : c.groups) {
    const QString key = QString::fromStdString(g.key);
    addRow(RowKind::GroupHeader, key, 0);
    int row = rowCount() - 1;
    item(row, 0)->setText(c.group_by == GroupBy::None
                              ? tr("All trials")
                              : tr("%1: %2").arg(QString::fromUtf8(groupByName(c.group_by)), key));
    QFont bold = item(row, 0)->font();
    bold.setBold(true);
    item(row, 0)->setFont(bold);
    if (!g.differs_in.empty()) {
      addRow(RowKind::Warning, key, 0);
      row = rowCount() - 1;
      QTableWidgetItem* w = item(row, 0);
      w->setText(tr("\u26a0 these trials differ in: %1").arg(QString::fromStdString(setupAspectList(g.differs_in))));
      w->setToolTip(tr("The group's mean and SD mix trials of different setups."));
      w->setForeground(QColor(0x8a, 0x4b, 0x00));
      w->setFont(bold);
      for (int col = 0; col < columnCount(); ++col) item(row, col)->setBackground(kDiffersColor);
      setSpan(row, 0, 1, kLeadingColumns);
    }
    for (std::size_t r : g.rows) {
      const ComparisonRow& cr = c.rows[r];
      addRow(RowKind::Trial, key, cr.summary.id.value);
      row = rowCount() - 1;
      item(row, TrialColumn)
          ->setText(cr.is_baseline ? tr("#%1 (golden)").arg(cr.summary.id.value) : tr("#%1").arg(cr.summary.id.value));
      const TrialEnd& end = cr.summary.end;
      item(row, OutcomeColumn)
          ->setText(end.outcome == TrialOutcome::Unknown
                        ? tr("recording")
                        : QString::fromUtf8(trialOutcomeName(end.outcome).data(),
                                            static_cast<int>(trialOutcomeName(end.outcome).size())));
      item(row, OutcomeColumn)->setToolTip(QString::fromStdString(describeTrialEnd(end)));
      item(row, FootwearColumn)->setText(QString::fromStdString(cr.summary.footwear_id));
      item(row, TagsColumn)->setText(tagsText(cr.summary.tags));
      const std::pair<int, SetupAspect> setup_columns[] = {{ControllerColumn, SetupAspect::Controller},
                                                           {ProfileColumn, SetupAspect::Profile},
                                                           {GainsColumn, SetupAspect::Gains},
                                                           {RigColumn, SetupAspect::Rig}};
      for (const auto& [col, aspect] : setup_columns) {
        QTableWidgetItem* it = item(row, col);
        it->setText(QString::fromStdString(cr.setup[aspect].text));
        it->setToolTip(it->text());
        const bool differs = std::find(c.differs_in.begin(), c.differs_in.end(), aspect) != c.differs_in.end();
        if (differs) {
          it->setData(kDiffersRole, true);
          it->setBackground(kDiffersColor);
        }
      }
      for (Joint j : kAllJoints) {
        const TrialJointMetrics& m = cr.metrics.joints[jointIndex(j)];
        if (!m.present) continue;
        setNumber(row, columnOf(j, SteadyRmse), deg(m.metrics.steady_rmse_rad), 4);
        setNumber(row, columnOf(j, PctRange), m.metrics.steady_pct_of_range, 2);
        setNumber(row, columnOf(j, ContactRmse), deg(m.metrics.contact_rmse_rad), 4);
        setNumber(row, columnOf(j, SwingRmse), deg(m.metrics.swing_rmse_rad), 4);
        if (const auto& d = cr.deviation[jointIndex(j)]) {
          setNumber(row, columnOf(j, DeltaRmse), deg(d->delta_steady_rmse_rad), 4);
          setNumber(row, columnOf(j, CycleAngleDiff), deg(d->rms_angle_diff_cycle_rad), 4);
        }
      }
    }
    const int mean_row = rowCount();
    addRow(RowKind::Mean, key, 0);
    item(mean_row, 0)->setText(tr("mean"));
    addRow(RowKind::Sd, key, 0);
    item(mean_row + 1, 0)->setText(tr("SD"));
    addRow(RowKind::PctOfRange, key, 0);
    item(mean_row + 2, 0)->setText(tr("% of range"));
    for (Joint j : kAllJoints) {
      const GroupJointStatistics& s = g.joints[jointIndex(j)];
      if (s.steady_rmse_rad.n == 0) continue;
      setNumber(mean_row, columnOf(j, SteadyRmse), deg(s.steady_rmse_rad.mean), 4);
      setNumber(mean_row, columnOf(j, ContactRmse), deg(s.contact_rmse_rad.mean), 4);
      setNumber(mean_row, columnOf(j, SwingRmse), deg(s.swing_rmse_rad.mean), 4);
      setNumber(mean_row + 1, columnOf(j, SteadyRmse), deg(s.steady_rmse_rad.sd), 4);
      setNumber(mean_row + 1, columnOf(j, ContactRmse), deg(s.contact_rmse_rad.sd), 4);
      setNumber(mean_row + 1, columnOf(j, SwingRmse), deg(s.swing_rmse_rad.sd), 4);
      setNumber(mean_row + 2, columnOf(j, PctRange), s.pct_of_range, 2);
    }
  }
  // Columns with nothing in them (no MTP in these trials, no contact phases, no golden trial) are hidden.
  for (int col = kLeadingColumns; col < columnCount(); ++col) {
    bool any = false;
    for (int r = 0; r < rowCount() && !any; ++r) any = item(r, col) && item(r, col)->data(Qt::UserRole).isValid();
    setColumnHidden(col, !any);
  }
  setUpdatesEnabled(true);
}

ComparisonTable::RowKind ComparisonTable::rowKind(int row) const {
  const QTableWidgetItem* it = item(row, 0);
  return it ? static_cast<RowKind>(it->data(kKindRole).toInt()) : RowKind::GroupHeader;
}

QString ComparisonTable::rowGroup(int row) const {
  const QTableWidgetItem* it = item(row, 0);
  return it ? it->data(kGroupRole).toString() : QString();
}

std::int64_t ComparisonTable::rowTrial(int row) const {
  const QTableWidgetItem* it = item(row, 0);
  return it ? it->data(kTrialRole).toLongLong() : 0;
}

double ComparisonTable::value(int row, int column) const {
  const QTableWidgetItem* it = item(row, column);
  const QVariant v = it ? it->data(Qt::UserRole) : QVariant();
  return v.isValid() ? v.toDouble() : std::numeric_limits<double>::quiet_NaN();
}

QString ComparisonTable::groupWarning(const QString& group) const {
  for (int r = 0; r < rowCount(); ++r)
    if (rowKind(r) == RowKind::Warning && rowGroup(r) == group) return item(r, 0)->text();
  return {};
}

bool ComparisonTable::cellMarkedDiffering(int row, int column) const {
  const QTableWidgetItem* it = item(row, column);
  return it && it->data(kDiffersRole).toBool();
}

QList<int> ComparisonTable::rowsOf(RowKind kind) const {
  QList<int> rows;
  for (int r = 0; r < rowCount(); ++r)
    if (rowKind(r) == kind) rows.push_back(r);
  return rows;
}

}  // namespace rrf::gui
