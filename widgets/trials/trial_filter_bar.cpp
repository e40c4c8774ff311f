#include "trials/trial_filter_bar.hpp"

#include <QAbstractItemView>
#include <QComboBox>
#include <QDate>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QVBoxLayout>
#include <algorithm>
#include <map>
#include <utility>

namespace rrf::gui {
namespace {

QString qs(const std::string& s) { return QString::fromStdString(s); }

// value -> shown text, for one field, from the trials (empty values are no choice: empty means any).
std::vector<std::pair<QString, QString>> valuesOf(TrialFilterBar::Field f, const std::vector<TrialSummary>& trials) {
  std::map<QString, QString> values;  // value -> text
  const auto add = [&](const std::string& v, const std::string& text) {
    if (!v.empty()) values.emplace(qs(v), qs(text.empty() ? v : text));
  };
  for (const TrialSummary& t : trials) switch (f) {
      case TrialFilterBar::Rig:
        // By id (a rig's name may be shared); shown by its name.
        add(t.rig_id.empty() ? t.rig_name : t.rig_id, t.rig_name);
        break;
      case TrialFilterBar::Footwear:
        add(t.footwear_id, {});
        break;
      case TrialFilterBar::Operator:
        add(t.operator_name, {});
        break;
      case TrialFilterBar::Tag:
        for (const std::string& tag : t.tags) add(tag, {});
        break;
      case TrialFilterBar::Controller:
        add(t.controller, {});
        break;
      case TrialFilterBar::Profile:
        add(t.profile_name, {});
        break;
      case TrialFilterBar::kFields:
        break;
    }
  std::vector<std::pair<QString, QString>> out(values.begin(), values.end());
  // Two rigs of one name are told apart by their ids.
  for (auto& [value, text] : out)
    if (text != value && std::count_if(out.begin(), out.end(), [&](const auto& o) { return o.second == text; }) > 1)
      text += QStringLiteral(" (%1)").arg(value);
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    const int c = QString::compare(a.second, b.second, Qt::CaseInsensitive);
    return c != 0 ? c < 0 : a.first < b.first;
  });
  return out;
}

}  // namespace

TrialFilterBar::TrialFilterBar(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("trials-filter-bar"));
  auto* rows = new QVBoxLayout(this);
  rows->setContentsMargins(0, 0, 0, 0);
  rows->setSpacing(2);
  auto* row = new QHBoxLayout;
  row->setSpacing(4);
  rows->addLayout(row);
  const std::array<QString, kFields> names = {tr("Rig"), tr("Footwear"),   tr("Operator"),
                                              tr("Tag"), tr("Controller"), tr("Profile")};
  const std::array<const char*, kFields> ids = {"rig", "footwear", "operator", "tag", "controller", "profile"};
  for (std::size_t i = 0; i < kFields; ++i) {
    auto* label = new QLabel(names[i], this);
    auto* c = new QComboBox(this);
    c->setObjectName(QStringLiteral("trials-filter-%1").arg(QLatin1String(ids[i])));
    // As wide as a few letters whatever the store holds (a lab store's names are long): the list
    // opens as wide as its entries.
    c->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
    c->setMinimumContentsLength(5);
    c->addItem(tr("any"), QString());
    label->setBuddy(c);
    connect(c, QOverload<int>::of(&QComboBox::currentIndexChanged), this, [this, c](int) {
      c->setToolTip(c->currentText());
      if (!refilling_) Q_EMIT filterChanged();
    });
    combos_[i] = c;
    row->addWidget(label);
    row->addWidget(c);
  }
  const QString date_tip =
      tr("UTC: a date (YYYY-MM-DD, the whole day) or a time (2026-01-31T14:05:00Z); empty: no bound");
  const int date_width = fontMetrics().horizontalAdvance(QStringLiteral("0000-00-00")) + 16;
  const auto date_edit = [&](const QString& label, const char* id) {
    row->addWidget(new QLabel(label, this));
    auto* e = new QLineEdit(this);
    e->setObjectName(QLatin1String(id));
    e->setPlaceholderText(tr("YYYY-MM-DD"));
    e->setToolTip(date_tip);
    e->setFixedWidth(date_width);
    e->setClearButtonEnabled(false);
    connect(e, &QLineEdit::textChanged, this, &TrialFilterBar::datesEdited);
    row->addWidget(e);
    return e;
  };
  from_ = date_edit(tr("From"), "trials-filter-from");
  to_ = date_edit(tr("To"), "trials-filter-to");
  row->addStretch(1);
  clear_ = new QPushButton(tr("Clear"), this);
  clear_->setObjectName(QStringLiteral("trials-filter-clear"));
  clear_->setToolTip(tr("Show every trial again"));
  connect(clear_, &QPushButton::clicked, this, &TrialFilterBar::clear);
  row->addWidget(clear_);
  count_ = new QLabel(this);
  count_->setObjectName(QStringLiteral("trials-filter-count"));
  row->addWidget(count_);
  // What is wrong with a date: under the fields, only while there is something (the row has no room).
  problem_ = new QLabel(this);
  problem_->setObjectName(QStringLiteral("trials-filter-problem"));
  problem_->setStyleSheet(QStringLiteral("color: #b71c1c;"));
  problem_->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
  problem_->hide();
  rows->addWidget(problem_);
}

bool TrialFilterBar::sameFilter(const TrialFilter& a, const TrialFilter& b) {
  return a.rig == b.rig && a.footwear == b.footwear && a.operator_name == b.operator_name && a.tag == b.tag &&
         a.controller == b.controller && a.profile == b.profile && a.since_utc == b.since_utc &&
         a.until_utc == b.until_utc;
}

QString TrialFilterBar::dateProblem(const QString& text) {
  if (text.isEmpty()) return {};
  const std::string why = utcDateProblem(text.toStdString());
  if (!why.empty()) return QString::fromStdString(why);
  if (!QDate::fromString(text.left(10), Qt::ISODate).isValid()) return tr("no such day: %1").arg(text.left(10));
  return {};
}

void TrialFilterBar::datesEdited() {
  QStringList problems;
  for (auto [edit, name] : {std::pair{from_, tr("From")}, std::pair{to_, tr("To")}}) {
    const QString why = dateProblem(edit->text().trimmed());
    edit->setStyleSheet(why.isEmpty() ? QString() : QStringLiteral("QLineEdit { border: 1px solid #b71c1c; }"));
    if (!why.isEmpty()) problems << tr("%1: %2 (not filtering)").arg(name, why);
  }
  problem_->setText(problems.join(QStringLiteral("; ")));
  problem_->setToolTip(problem_->text());
  problem_->setVisible(!problems.isEmpty());
  if (!refilling_) Q_EMIT filterChanged();
}

TrialFilter TrialFilterBar::filter() const {
  TrialFilter f;
  const auto value = [this](Field field) { return combo(field)->currentData().toString().toStdString(); };
  f.rig = value(Rig);
  f.footwear = value(Footwear);
  f.operator_name = value(Operator);
  f.tag = value(Tag);
  f.controller = value(Controller);
  f.profile = value(Profile);
  const QString from = from_->text().trimmed(), to = to_->text().trimmed();
  if (dateProblem(from).isEmpty()) f.since_utc = from.toStdString();
  if (dateProblem(to).isEmpty()) f.until_utc = to.toStdString();
  return f;
}

void TrialFilterBar::setTrials(const std::vector<TrialSummary>& trials) {
  const TrialFilter before = filter();
  refilling_ = true;
  for (std::size_t i = 0; i < kFields; ++i) {
    QComboBox* c = combos_[i];
    const QString keep = c->currentData().toString();
    c->clear();
    c->addItem(tr("any"), QString());
    for (const auto& [value, text] : valuesOf(static_cast<Field>(i), trials)) c->addItem(text, value);
    const int at = c->findData(keep);
    c->setCurrentIndex(at >= 0 ? at : 0);
    c->view()->setMinimumWidth(c->view()->sizeHintForColumn(0) + 8);
  }
  refilling_ = false;
  if (!sameFilter(before, filter())) Q_EMIT filterChanged();
}

bool TrialFilterBar::choose(Field f, const QString& value) {
  QComboBox* c = combo(f);
  const int at = c->findData(value);
  if (at < 0) return false;
  c->setCurrentIndex(at);
  return true;
}

void TrialFilterBar::clear() {
  refilling_ = true;
  for (QComboBox* c : combos_) c->setCurrentIndex(0);
  from_->clear();
  to_->clear();
  refilling_ = false;
  datesEdited();  // the problem goes, and the filter is told once
}

void TrialFilterBar::setCounts(int shown, int total) { count_->setText(tr("%1 of %2 trials").arg(shown).arg(total)); }

}  // namespace rrf::gui
