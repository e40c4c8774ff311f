#include "trials/identified_params_table.hpp"

#include <QBrush>
#include <QFont>
#include <QHeaderView>
#include <cmath>
#include <map>

namespace rrf::gui {
namespace {

QString jointText(Joint j) {
  const std::string_view n = jointName(j);
  return QString::fromUtf8(n.data(), static_cast<int>(n.size()));
}

QString number(double v) { return QString::number(v, 'g', 4); }

QString statusText(ParameterStatus s) {
  const std::string_view n = parameterStatusName(s);
  return QString::fromUtf8(n.data(), static_cast<int>(n.size()));
}

}  // namespace

IdentifiedParamsTable::IdentifiedParamsTable(QWidget* parent) : QTableWidget(parent) {
  setObjectName(QStringLiteral("identified-params-table"));
  setEditTriggers(QAbstractItemView::NoEditTriggers);
  setSelectionBehavior(QAbstractItemView::SelectItems);
  verticalHeader()->setVisible(false);
  verticalHeader()->setDefaultSectionSize(fontMetrics().height() + 6);
  horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  setColumns({});
}

bool IdentifiedParamsTable::significantChange(const IdentifiedParameter& base, const IdentifiedParameter& p) noexcept {
  const double d = std::abs(p.value - base.value);
  if (!(d > 0.0)) return false;
  const double combined = std::hypot(base.std_error, p.std_error);
  return d > combined;
}

void IdentifiedParamsTable::setColumns(const std::vector<ParameterColumn>& columns) {
  clear();
  result_count_ = columns.size();
  // Rows: every (joint, key) in the order the columns first name them, ankle before MTP.
  struct RowKey {
    Joint joint;
    std::string key;
    std::string unit;
  };
  std::vector<RowKey> rows;
  std::map<std::pair<std::size_t, std::string>, int> row_of;
  for (Joint j : kAllJoints)
    for (const ParameterColumn& c : columns)
      for (const auto& [joint, params] : c.joints) {
        if (joint != j) continue;
        for (const IdentifiedParameter& p : params) {
          const auto k = std::make_pair(jointIndex(j), p.key);
          if (row_of.count(k)) continue;
          row_of[k] = static_cast<int>(rows.size());
          rows.push_back({j, p.key, p.unit});
        }
      }
  setRowCount(static_cast<int>(rows.size()));
  setColumnCount(kLeadingColumns + static_cast<int>(columns.size()));
  QStringList headers{tr("parameter"), tr("unit")};
  for (std::size_t i = 0; i < columns.size(); ++i)
    headers << (i == 0 ? tr("%1\n(baseline)").arg(columns[i].title) : columns[i].title);
  setHorizontalHeaderLabels(headers);
  for (int r = 0; r < static_cast<int>(rows.size()); ++r) {
    auto* name = new QTableWidgetItem(jointText(rows[static_cast<std::size_t>(r)].joint) + QLatin1Char(' ') +
                                      QString::fromStdString(rows[static_cast<std::size_t>(r)].key));
    name->setData(Qt::UserRole, QString::fromStdString(rows[static_cast<std::size_t>(r)].key));
    setItem(r, ParameterColumnIndex, name);
    setItem(r, UnitColumn, new QTableWidgetItem(QString::fromStdString(rows[static_cast<std::size_t>(r)].unit)));
  }
  // The baseline's parameter of each row, for the changes.
  std::vector<const IdentifiedParameter*> base(rows.size(), nullptr);
  for (std::size_t ci = 0; ci < columns.size(); ++ci) {
    for (const auto& [joint, params] : columns[ci].joints)
      for (const IdentifiedParameter& p : params) {
        const auto it = row_of.find({jointIndex(joint), p.key});
        if (it == row_of.end()) continue;
        const int r = it->second;
        if (ci == 0) base[static_cast<std::size_t>(r)] = &p;
        const IdentifiedParameter* b = base[static_cast<std::size_t>(r)];
        QString text = p.status == ParameterStatus::Fixed
                           ? tr("%1 (fixed)").arg(number(p.value))
                           : tr("%1 \u00b1 %2 (%3)").arg(number(p.value), number(p.std_error), statusText(p.status));
        bool marked = false;
        QString change;
        if (ci > 0 && b) {
          if (b->value != 0.0)
            change = tr("%1%2 %")
                         .arg(p.value >= b->value ? QStringLiteral("+") : QString())
                         .arg(100.0 * (p.value - b->value) / std::abs(b->value), 0, 'f', 1);
          marked = significantChange(*b, p);
          if (!change.isEmpty()) text += QStringLiteral("  [") + change + QLatin1Char(']');
        }
        auto* item = new QTableWidgetItem(text);
        item->setData(Qt::UserRole, p.value);
        item->setData(StdErrorRole, p.std_error);
        item->setData(ChangeMarkedRole, marked);
        item->setData(StatusRole, static_cast<int>(p.status));
        QString tip = tr("%1 %2: %3 %4, prior %5")
                          .arg(jointText(joint), QString::fromStdString(p.key), number(p.value),
                               QString::fromStdString(p.unit), number(p.prior));
        if (p.status != ParameterStatus::Fixed)
          tip += tr("; standard error %1 (%2 %)")
                     .arg(number(p.std_error))
                     .arg(p.value != 0.0 ? 100.0 * p.std_error / std::abs(p.value) : 0.0, 0, 'f', 1);
        tip += tr("; %1").arg(statusText(p.status));
        if (!p.note.empty()) tip += QStringLiteral("; ") + QString::fromStdString(p.note);
        if (ci > 0 && b)
          tip += marked
                     ? tr("\nchanged by %1 against the baseline: more than the combined uncertainty %2")
                           .arg(change, number(std::hypot(b->std_error, p.std_error)))
                     : tr("\nchange against the baseline %1: within the combined uncertainty %2")
                           .arg(change.isEmpty() ? tr("none") : change, number(std::hypot(b->std_error, p.std_error)));
        item->setToolTip(tip);
        if (p.status == ParameterStatus::Fixed) item->setForeground(QBrush(QColor(140, 140, 140)));
        if (p.status == ParameterStatus::PoorlyDetermined) item->setForeground(QBrush(QColor(138, 75, 0)));
        if (marked) {
          QFont f = item->font();
          f.setBold(true);
          item->setFont(f);
          item->setBackground(QBrush(QColor(255, 236, 179)));
        }
        setItem(r, resultColumn(ci), item);
      }
  }
}

int IdentifiedParamsTable::rowOf(Joint joint, const QString& key) const {
  const QString name = jointText(joint) + QLatin1Char(' ') + key;
  for (int r = 0; r < rowCount(); ++r)
    if (const QTableWidgetItem* i = item(r, ParameterColumnIndex); i && i->text() == name) return r;
  return -1;
}

bool IdentifiedParamsTable::changeMarked(int row, int column) const {
  const QTableWidgetItem* i = item(row, column);
  return i && i->data(ChangeMarkedRole).toBool();
}

QString IdentifiedParamsTable::cellText(int row, int column) const {
  const QTableWidgetItem* i = item(row, column);
  return i ? i->text() : QString();
}

}  // namespace rrf::gui
