#pragma once
// The fields of the Profile panel's excitations (reference/excitation_reference.hpp): the joint, the
// band, the amplitude and offset, the chirp's sweep and fade or the multisine's period. Degrees, Hz and
// seconds in the fields, SI in the references built from them (common/units.hpp).
//
// buildExcitation() checks a set of fields before anything reaches the engine: a wrong set names the
// field and says why (a band beyond kMaxExcitationHz, low >= high, offset +- amplitude beyond the
// joint's defaultJointLimits, a peak velocity or acceleration beyond them, too few or too many
// multisine harmonics, a fade longer than half the sweep), and such a set cannot be used. The joint
// that is not excited is held still at kHeldAngleDeg, so an identification sees one joint move.
//
// GUI thread only.
#include <QGroupBox>
#include <QString>
#include <cstddef>
#include <memory>
#include <string>

#include "common/joint.hpp"
#include "reference/excitation_reference.hpp"
#include "reference/reference.hpp"

class QComboBox;
class QDoubleSpinBox;
class QFormLayout;
class QLabel;

namespace rrf::gui {

enum class ExcitationKind { Chirp, Multisine };

// What the operator set, in the fields' units. The defaults are the built-in excitations'.
struct ExcitationSettings {
  Joint joint = Joint::Ankle;
  double low_hz = 0.2;
  double high_hz = 3.0;
  double amplitude_deg = 15.0;
  double offset_deg = 0.0;
  double sweep_s = 20.0;   // chirp: one sweep low -> high
  double fade_s = 0.5;     // chirp: fade in and out of each sweep
  double period_s = 10.0;  // multisine: the harmonics are k / period
  bool operator==(const ExcitationSettings&) const = default;
};

// The angle the joint that is not excited is held at.
inline constexpr double kHeldAngleDeg = 0.0;

ChirpParams chirpParams(const ExcitationSettings& s);
MultisineParams multisineParams(const ExcitationSettings& s);

// A set of fields checked and, where it can be, built.
struct BuiltExcitation {
  // The excited joint's reference; null when the fields cannot make one. With a problem about the
  // joint's limits it is built (so it can be previewed against them) but must not be used.
  std::shared_ptr<const Reference> reference;
  // The other joint's: still at kHeldAngleDeg (null with reference).
  std::shared_ptr<const Reference> held;
  double period_s = 0.0;  // one sweep or one period
  // Empty when the set may be used; else "Field: why", and problem_field the field's object name.
  QString problem;
  QString problem_field;
  // Multisine: the number of harmonics and the crest factor (peak / rms); 0 for a chirp.
  std::size_t harmonics = 0;
  double crest_factor = 0.0;
  // For the trial record: a description that names every parameter, and the canonical definition text
  // whose hash identifies the excitation.
  QString description;
  std::string definition;
  bool ok() const { return reference != nullptr && problem.isEmpty(); }
};

BuiltExcitation buildExcitation(ExcitationKind kind, const ExcitationSettings& s);
// "chirp 0.2-3 Hz, 15 deg, sweep 20 s (ankle)": the short name the source list shows.
QString excitationShortName(ExcitationKind kind, const ExcitationSettings& s);

class ExcitationEditor : public QGroupBox {
  Q_OBJECT
 public:
  explicit ExcitationEditor(QWidget* parent = nullptr);

  // Shows the fields of that kind (the chirp's sweep and fade, or the multisine's period) and checks
  // them again.
  void setKind(ExcitationKind kind);
  ExcitationKind kind() const noexcept { return kind_; }
  ExcitationSettings settings() const;
  // Sets every field (clamped to the fields' ranges), then checks once and emits changed() once.
  void setSettings(const ExcitationSettings& s);
  // The fields as last checked.
  const BuiltExcitation& current() const noexcept { return current_; }

  QComboBox* jointBox() const { return joint_; }
  QDoubleSpinBox* lowBox() const { return low_; }
  QDoubleSpinBox* highBox() const { return high_; }
  QDoubleSpinBox* amplitudeBox() const { return amplitude_; }
  QDoubleSpinBox* offsetBox() const { return offset_; }
  QDoubleSpinBox* sweepBox() const { return sweep_; }
  QDoubleSpinBox* fadeBox() const { return fade_; }
  QDoubleSpinBox* periodBox() const { return period_; }
  QLabel* messageLabel() const { return message_; }
  QLabel* infoLabel() const { return info_; }

 Q_SIGNALS:
  // A field changed and the set was checked again (current() holds the result).
  void changed();

 private:
  void check();

  ExcitationKind kind_ = ExcitationKind::Chirp;
  BuiltExcitation current_;
  bool quiet_ = false;  // while setSettings sets the fields one by one
  QComboBox* joint_ = nullptr;
  QDoubleSpinBox* low_ = nullptr;
  QDoubleSpinBox* high_ = nullptr;
  QDoubleSpinBox* amplitude_ = nullptr;
  QDoubleSpinBox* offset_ = nullptr;
  QDoubleSpinBox* sweep_ = nullptr;
  QDoubleSpinBox* fade_ = nullptr;
  QDoubleSpinBox* period_ = nullptr;
  QLabel* sweep_label_ = nullptr;
  QLabel* fade_label_ = nullptr;
  QLabel* period_label_ = nullptr;
  QFormLayout* form_ = nullptr;
  QLabel* info_ = nullptr;
  QLabel* message_ = nullptr;
};

}  // namespace rrf::gui
