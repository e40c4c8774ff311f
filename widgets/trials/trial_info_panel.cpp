#include "trials/trial_info_panel.hpp"

#include <QFormLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QRegularExpression>
#include <QSettings>
#include <QSignalBlocker>

namespace rrf::gui {
namespace {

const QString kOperator = QStringLiteral("trial_info/operator");
const QString kFootwear = QStringLiteral("trial_info/footwear_id");
const QString kTags = QStringLiteral("trial_info/tags");
const QString kNotes = QStringLiteral("trial_info/notes");

}  // namespace

QStringList parseTags(const QString& text) {
  QStringList out;
  for (const QString& part : text.split(QRegularExpression(QStringLiteral("[,;]")))) {
    const QString t = part.trimmed();
    if (!t.isEmpty() && !out.contains(t)) out.push_back(t);
  }
  return out;
}

TrialInfoPanel::TrialInfoPanel(QWidget* parent) : QWidget(parent) {
  auto* form = new QFormLayout(this);
  operator_ = new QLineEdit(this);
  operator_->setObjectName(QStringLiteral("trial-info-operator"));
  footwear_ = new QLineEdit(this);
  footwear_->setObjectName(QStringLiteral("trial-info-footwear"));
  footwear_->setPlaceholderText(tr("shoe model / sample id"));
  tags_ = new QLineEdit(this);
  tags_->setObjectName(QStringLiteral("trial-info-tags"));
  tags_->setPlaceholderText(tr("comma separated, e.g. baseline, wet"));
  notes_ = new QPlainTextEdit(this);
  notes_->setObjectName(QStringLiteral("trial-info-notes"));
  notes_->setMaximumHeight(70);
  form->addRow(tr("Operator"), operator_);
  form->addRow(tr("Footwear"), footwear_);
  form->addRow(tr("Tags"), tags_);
  form->addRow(tr("Notes"), notes_);
  auto* hint = new QLabel(tr("Recorded with every trial started from Operate."), this);
  hint->setWordWrap(true);
  hint->setStyleSheet(QStringLiteral("color: #666;"));
  form->addRow(hint);
  restoreSettings();
  for (QLineEdit* e : {operator_, footwear_, tags_})
    connect(e, &QLineEdit::editingFinished, this, &TrialInfoPanel::saveSettings);
  connect(notes_, &QPlainTextEdit::textChanged, this, &TrialInfoPanel::saveSettings);
}

TrialInfo TrialInfoPanel::info() const {
  return TrialInfo{operator_->text().trimmed(), footwear_->text().trimmed(), parseTags(tags_->text()),
                   notes_->toPlainText().trimmed()};
}

void TrialInfoPanel::setInfo(const TrialInfo& info) {
  {
    const QSignalBlocker block(notes_);
    operator_->setText(info.operator_name);
    footwear_->setText(info.footwear_id);
    tags_->setText(info.tags.join(QStringLiteral(", ")));
    notes_->setPlainText(info.notes);
  }
  saveSettings();
}

void TrialInfoPanel::saveSettings() const {
  QSettings s;
  s.setValue(kOperator, operator_->text());
  s.setValue(kFootwear, footwear_->text());
  s.setValue(kTags, tags_->text());
  s.setValue(kNotes, notes_->toPlainText());
}

void TrialInfoPanel::restoreSettings() {
  const QSettings s;
  const QSignalBlocker block(notes_);
  operator_->setText(s.value(kOperator).toString());
  footwear_->setText(s.value(kFootwear).toString());
  tags_->setText(s.value(kTags).toString());
  notes_->setPlainText(s.value(kNotes).toString());
}

}  // namespace rrf::gui
