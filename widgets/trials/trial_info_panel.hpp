#pragma once
// "Trial info": what the operator says about the next trial - operator, footwear id, tags, notes. The
// recorder takes these when a trial starts. The last values are kept (QSettings) so a series of trials
// with the same shoe needs no retyping.
#include <QString>
#include <QStringList>
#include <QWidget>

class QLineEdit;
class QPlainTextEdit;

namespace rrf::gui {

struct TrialInfo {
  QString operator_name;
  QString footwear_id;
  QStringList tags;  // trimmed, non-empty, without duplicates
  QString notes;
};

// "a, b ,, c" -> {"a", "b", "c"}: comma or semicolon separated, trimmed, empty and repeated ones dropped.
QStringList parseTags(const QString& text);

class TrialInfoPanel : public QWidget {
  Q_OBJECT
 public:
  explicit TrialInfoPanel(QWidget* parent = nullptr);

  TrialInfo info() const;
  void setInfo(const TrialInfo& info);
  // Writes the fields to the settings (also done on every edit).
  void saveSettings() const;

  QLineEdit* operatorEdit() const { return operator_; }
  QLineEdit* footwearEdit() const { return footwear_; }
  QLineEdit* tagsEdit() const { return tags_; }
  QPlainTextEdit* notesEdit() const { return notes_; }

 private:
  void restoreSettings();

  QLineEdit* operator_ = nullptr;
  QLineEdit* footwear_ = nullptr;
  QLineEdit* tags_ = nullptr;
  QPlainTextEdit* notes_ = nullptr;
};

}  // namespace rrf::gui
