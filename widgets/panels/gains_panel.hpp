#pragma once
// The controller gains of each joint, edited in the paper's units (Table 2: K, K_I, K_D in drive
// command units per degree; Table 1 for the robust adaptive law) and sent to the engine as SI gains
// through its validated setters (gain_set_file.hpp holds the one conversion).
//
// Editing only marks the panel modified: nothing reaches the engine until Apply, and nothing from the
// engine overwrites a field being edited. Apply checks every field of every modified joint against its
// descriptor (control/gain_limits.hpp), in the field's own unit:
// - all within their plausible ranges: sent to the engine;
// - one beyond its hard limit: refused with the field, its value and the limit;
// - one outside its plausible range but within the hard limit: nothing is sent yet; a warning banner
//   inside the panel names each such field, its value, its plausible range and the risk, with "Apply
//   anyway" and "Cancel". The banner is not a modal dialog: the window, its E-stop (Esc) included,
//   stays live while it shows. Any edit withdraws it.
// A refusal (the descriptor's or the engine's) leaves the engine on its old gains and the fields keep
// the refused values so they can be corrected; Revert refills the fields from engine.acceptedConfig().
// Presets (Tables 1-2) and gain set files fill the fields too, and are applied the same way.
//
// GUI thread only: the engine is touched through its front-end calls, never from another thread.
#include <QDoubleSpinBox>
#include <QString>
#include <QStringList>
#include <QWidget>
#include <array>

#include "common/joint.hpp"
#include "control/paper_presets.hpp"
#include "engine/engine.hpp"
#include "panels/gain_set_file.hpp"

class QComboBox;
class QFormLayout;
class QLabel;
class QLineEdit;
class QPushButton;

namespace rrf::gui {

// A gain field: shows as many significant digits as the value needs (18, 0.432, 0.0001, 1e-05) with '.'
// as the decimal point, takes exponents and a decimal comma, reports typing (userEdited) without
// committing each keystroke, and ignores the mouse wheel unless it has the focus.
class GainSpinBox : public QDoubleSpinBox {
  Q_OBJECT
 public:
  explicit GainSpinBox(QWidget* parent = nullptr);

  QString textFromValue(double value) const override;
  double valueFromText(const QString& text) const override;
  QValidator::State validate(QString& input, int& pos) const override;
  void fixup(QString& input) const override;

 Q_SIGNALS:
  void userEdited();

 protected:
  void wheelEvent(QWheelEvent* event) override;  // only with the focus: no change by scrolling past

 private:
  bool parse(const QString& text, double& value) const;
};

class GainsPanel : public QWidget {
  Q_OBJECT
 public:
  enum class Preset { PaperTable2Pid, PaperTable1Adaptive };

  explicit GainsPanel(Engine& engine, QWidget* parent = nullptr);

  // The fields, by name: K, K_I, K_D (paper units), derivative_cutoff_hz, output_limit_Nm; k, lambda,
  // delta, mu, rho, gamma_1, gamma_2, gamma_3, sigma, psi_upper_factor, boundary_layer_deg_s; the
  // Adaptation tab's sigma_theta, dead_zone_deg_s, psi_lower_factor, b_lower_per_s, b_upper_per_s,
  // H_lower_deg_s2, H_upper_deg_s2, theta_{1,2,3}_lower, theta_{1,2,3}_upper. The adaptation variant is
  // a choice, not a number: variant().
  static QStringList fieldNames();

  Joint currentJoint() const noexcept { return current_; }
  void setCurrentJoint(Joint j);

  // Sets a field of the current joint as if the user had typed it (marks the panel modified).
  // Returns false for an unknown name.
  bool setFieldForTest(const QString& name, double value);
  // The value in a field of the current joint (NaN for an unknown name); of another joint's draft.
  double fieldValue(const QString& name) const;
  double fieldValue(Joint j, const QString& name) const;
  GainSpinBox* field(const QString& name) const;  // nullptr for an unknown name
  // The current joint's adaptation variant as shown; set as if the user had chosen it.
  AdaptationVariant variant() const;
  void setVariantForTest(AdaptationVariant v);

  // The fields of each joint as they stand (the current joint's editors included), in paper units.
  GainFieldsByJoint fields() const;
  const PaperUnitConvention& units() const noexcept { return units_; }

  bool isModified() const noexcept;
  bool isModified(Joint j) const noexcept { return modified_[jointIndex(j)]; }
  QString lastError() const { return last_error_; }
  // The warning banner: shown while Apply waits for the operator to confirm gains outside their
  // plausible ranges; its text names every such field.
  bool confirmationPending() const noexcept { return confirm_pending_; }
  QString confirmationText() const;
  QString gainSetName() const;

 public Q_SLOTS:
  // Sends every modified joint to the engine. True when everything was accepted (or nothing was
  // modified); false with lastError() set when a gain or the engine refused (then nothing more is
  // sent), or false with confirmationPending() when a gain needs the operator's confirmation first.
  bool apply();
  // "Apply anyway" on the banner: applies the fields the banner warned about (false, with nothing sent,
  // when no confirmation is pending).
  bool applyConfirmed();
  // "Cancel" on the banner: nothing is sent, the fields stay as they are.
  void cancelConfirmation();
  // Refills every field from engine.acceptedConfig() and clears modified and the error.
  void revert();
  // Fills the current joint's fields with a table of the paper (then Apply).
  void loadPreset(Preset p);
  // Refreshes the joints that are not being edited from engine.acceptedConfig() (gains changed by
  // someone else); a modified joint is left as the user has it.
  void syncFromEngine();
  // Gain set files. Save writes the fields as they stand; load fills both joints' fields (then Apply).
  // On failure lastError() says why (naming the file and the key) and nothing changes.
  bool saveGainSetTo(const QString& path);
  bool loadGainSetFrom(const QString& path);

 Q_SIGNALS:
  void gainsApplied(rrf::Joint joint);
  void errorShown(const QString& message);
  void confirmationRequested(const QString& message);
  void modifiedChanged(bool modified);

 private:
  struct Field {
    QString name;
    GainSpinBox* box = nullptr;
  };

  void buildUi();
  // The unit label and the ranges in the tip come from the field's descriptor (gain_limits.hpp).
  GainSpinBox* addField(QFormLayout* form, const QString& name, const QString& label, const QString& tip);
  bool applyChecked(bool confirmed);
  void showConfirmation(const QString& message);
  void hideConfirmation();
  void fillEditors(const JointGainFields& f);
  JointGainFields readEditors() const;
  void commitEditors();  // the current joint's editors into its draft (typed text included)
  void setModified(Joint j, bool on);
  void markEdited();
  void showError(const QString& message);
  void showInfo(const QString& message);
  void clearMessages();
  void updateStatus();
  void saveDialog();
  void loadDialog();

  Engine& engine_;
  PaperUnitConvention units_;
  Joint current_ = Joint::Ankle;
  GainFieldsByJoint draft_{};
  std::array<bool, kJointCount> modified_{};
  bool filling_ = false;  // editors being filled by the program, not the user
  QString last_error_;

  QComboBox* joint_ = nullptr;
  QLineEdit* set_name_ = nullptr;
  std::array<Field, 29> fields_{};
  QComboBox* variant_ = nullptr;
  std::size_t field_count_ = 0;
  QLabel* status_ = nullptr;
  QLabel* error_ = nullptr;
  QLabel* info_ = nullptr;
  QPushButton* apply_ = nullptr;
  QPushButton* revert_ = nullptr;
  QWidget* confirm_ = nullptr;  // the warning banner
  QLabel* confirm_text_ = nullptr;
  bool confirm_pending_ = false;
};

}  // namespace rrf::gui
