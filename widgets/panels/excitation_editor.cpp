#include "panels/excitation_editor.hpp"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QSignalBlocker>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <utility>

#include "common/units.hpp"
#include "reference/sine_reference.hpp"

namespace rrf::gui {
namespace {

QString num(double v) { return QString::number(v, 'g', 6); }
QString jointLabel(Joint j) { return j == Joint::Ankle ? QObject::tr("ankle") : QObject::tr("MTP"); }
Joint otherJoint(Joint j) { return j == Joint::Ankle ? Joint::Mtp : Joint::Ankle; }

// The harmonics k / period inside [low, high], counted as MultisineReference counts them.
long harmonicCount(double low_hz, double high_hz, double period_s) {
  const auto k_lo = static_cast<long>(std::ceil(low_hz * period_s - 1e-9));
  const auto k_hi = static_cast<long>(std::floor(high_hz * period_s + 1e-9));
  return k_hi - k_lo + 1;
}

// Peak |velocity| and |acceleration| over one sweep or period, on a grid of 32 points per period of
// the highest frequency (at most 1 - cos(pi / 32), 0.5 %, under the true peak).
struct Peaks {
  double velocity_rad_s = 0.0;
  double accel_rad_s2 = 0.0;
};
Peaks peaksOf(const Reference& r, double period_s, double high_hz) {
  const auto n = static_cast<long>(std::clamp(std::ceil(32.0 * high_hz * period_s), 4000.0, 400000.0));
  Peaks p;
  for (long i = 0; i < n; ++i) {
    const ReferenceSample s = r.at(period_s * static_cast<double>(i) / static_cast<double>(n));
    p.velocity_rad_s = std::max(p.velocity_rad_s, std::abs(s.velocity_rad_s));
    p.accel_rad_s2 = std::max(p.accel_rad_s2, std::abs(s.accel_rad_s2));
  }
  return p;
}

// The first field-level problem of a set, before any reference is built: what the references'
// constructors would refuse, said in the field's words.
struct Problem {
  QString field;
  QString message;
};

std::optional<Problem> checkFields(ExcitationKind kind, const ExcitationSettings& s) {
  const auto bad = [](const char* field, const QString& message) {
    return Problem{QString::fromLatin1(field), message};
  };
  if (!(s.low_hz > 0.0))
    return bad("excitation_low", QObject::tr("Band low: must be above 0 Hz, got %1 Hz").arg(num(s.low_hz)));
  if (s.high_hz > kMaxExcitationHz)
    return bad("excitation_high", QObject::tr("Band high: %1 Hz is above the highest frequency an excitation may ask "
                                              "of the rig, %2 Hz")
                                      .arg(num(s.high_hz), num(kMaxExcitationHz)));
  if (s.low_hz >= s.high_hz)
    return bad(
        "excitation_high",
        QObject::tr("Band: the low end (%1 Hz) must be below the high end (%2 Hz)").arg(num(s.low_hz), num(s.high_hz)));
  if (!(s.amplitude_deg > 0.0))
    return bad("excitation_amplitude",
               QObject::tr("Amplitude: must be above 0 deg, got %1 deg").arg(num(s.amplitude_deg)));
  if (s.amplitude_deg > 90.0)
    return bad("excitation_amplitude", QObject::tr("Amplitude: at most 90 deg, got %1 deg").arg(num(s.amplitude_deg)));
  if (kind == ExcitationKind::Chirp) {
    if (!(s.sweep_s >= 1.0 && s.sweep_s <= 3600.0))
      return bad("excitation_sweep", QObject::tr("Sweep: must last 1 to 3600 s, got %1 s").arg(num(s.sweep_s)));
    if (!(s.fade_s > 0.0))
      return bad("excitation_fade", QObject::tr("Fade: must be above 0 s, got %1 s").arg(num(s.fade_s)));
    if (2.0 * s.fade_s > s.sweep_s)
      return bad(
          "excitation_fade",
          QObject::tr("Fade: %1 s at each end is more than half the %2 s sweep").arg(num(s.fade_s), num(s.sweep_s)));
  } else {
    if (!(s.period_s >= 1.0 && s.period_s <= 600.0))
      return bad("excitation_period", QObject::tr("Period: must be 1 to 600 s, got %1 s").arg(num(s.period_s)));
    const long n = harmonicCount(s.low_hz, s.high_hz, s.period_s);
    if (n < 2)
      return bad("excitation_high",
                 QObject::tr("Band: %1 to %2 Hz holds %3 harmonic(s) of 1/%4 s, a multisine needs at "
                             "least 2: widen the band or lengthen the period")
                     .arg(num(s.low_hz), num(s.high_hz))
                     .arg(std::max(n, 0L))
                     .arg(num(s.period_s)));
    if (static_cast<std::size_t>(n) > kMaxMultisineHarmonics)
      return bad("excitation_period",
                 QObject::tr("Period: %1 to %2 Hz over %3 s is %4 harmonics, more than %5: shorten "
                             "the period or narrow the band")
                     .arg(num(s.low_hz), num(s.high_hz), num(s.period_s))
                     .arg(n)
                     .arg(kMaxMultisineHarmonics));
  }
  return std::nullopt;
}

// What the excited joint's limits allow (angle, then the peak velocity and acceleration).
std::optional<Problem> checkLimits(const ExcitationSettings& s, const Reference& r, double period_s) {
  const JointLimits lim = defaultJointLimits(s.joint);
  const QString joint = jointLabel(s.joint);
  const double lo_deg = radToDeg(lim.min_angle_rad), hi_deg = radToDeg(lim.max_angle_rad);
  if (s.offset_deg < lo_deg || s.offset_deg > hi_deg)
    return Problem{QStringLiteral("excitation_offset"),
                   QObject::tr("Offset: %1 deg is outside the %2's limits, %3 to %4 deg")
                       .arg(num(s.offset_deg), joint, num(lo_deg), num(hi_deg))};
  const double from = s.offset_deg - s.amplitude_deg, to = s.offset_deg + s.amplitude_deg;
  if (from < lo_deg || to > hi_deg)
    return Problem{
        QStringLiteral("excitation_amplitude"),
        QObject::tr("Amplitude: offset %1 +- %2 deg spans %3 to %4 deg, beyond the %5's limits %6 to %7 deg")
            .arg(num(s.offset_deg), num(s.amplitude_deg), num(from), num(to), joint, num(lo_deg), num(hi_deg))};
  const Peaks p = peaksOf(r, period_s, s.high_hz);
  if (p.velocity_rad_s > lim.max_velocity_rad_s)
    return Problem{QStringLiteral("excitation_amplitude"),
                   QObject::tr("Amplitude: %1 deg up to %2 Hz needs a peak velocity of %3 deg/s, beyond the %4's limit "
                               "of %5 deg/s: lower the amplitude or the band's high end")
                       .arg(num(s.amplitude_deg), num(s.high_hz), QString::number(radToDeg(p.velocity_rad_s), 'f', 0),
                            joint, QString::number(radToDeg(lim.max_velocity_rad_s), 'f', 0))};
  if (p.accel_rad_s2 > lim.max_accel_rad_s2)
    return Problem{QStringLiteral("excitation_amplitude"),
                   QObject::tr("Amplitude: %1 deg up to %2 Hz needs a peak acceleration of %3 deg/s², beyond the %4's "
                               "limit of %5 deg/s²: lower the amplitude or the band's high end")
                       .arg(num(s.amplitude_deg), num(s.high_hz), QString::number(radToDeg(p.accel_rad_s2), 'f', 0),
                            joint, QString::number(radToDeg(lim.max_accel_rad_s2), 'f', 0))};
  return std::nullopt;
}

std::string definitionText(ExcitationKind kind, const ExcitationSettings& s) {
  char text[320];
  const char* joint = jointName(s.joint).data();
  const char* held = jointName(otherJoint(s.joint)).data();
  if (kind == ExcitationKind::Chirp) {
    const ChirpParams p = chirpParams(s);
    std::snprintf(text, sizeof text,
                  "chirp joint=%s amplitude_rad=%.17g f_start_hz=%.17g f_end_hz=%.17g sweep_s=%.17g offset_rad=%.17g "
                  "fade_s=%.17g %s_held_rad=%.17g",
                  joint, p.amplitude_rad, p.f_start_hz, p.f_end_hz, p.sweep_s, p.offset_rad, p.fade_s, held,
                  degToRad(kHeldAngleDeg));
  } else {
    const MultisineParams p = multisineParams(s);
    std::snprintf(
        text, sizeof text,
        "multisine joint=%s amplitude_rad=%.17g f_low_hz=%.17g f_high_hz=%.17g period_s=%.17g offset_rad=%.17g "
        "%s_held_rad=%.17g",
        joint, p.amplitude_rad, p.f_low_hz, p.f_high_hz, p.period_s, p.offset_rad, held, degToRad(kHeldAngleDeg));
  }
  return text;
}

}  // namespace

ChirpParams chirpParams(const ExcitationSettings& s) {
  return ChirpParams{degToRad(s.amplitude_deg), s.low_hz, s.high_hz, s.sweep_s, degToRad(s.offset_deg), s.fade_s};
}

MultisineParams multisineParams(const ExcitationSettings& s) {
  return MultisineParams{degToRad(s.amplitude_deg), s.low_hz, s.high_hz, s.period_s, degToRad(s.offset_deg)};
}

QString excitationShortName(ExcitationKind kind, const ExcitationSettings& s) {
  const QString joint = jointLabel(s.joint);
  if (kind == ExcitationKind::Chirp)
    return QObject::tr("chirp %1-%2 Hz, %3 deg, sweep %4 s (%5)")
        .arg(num(s.low_hz), num(s.high_hz), num(s.amplitude_deg), num(s.sweep_s), joint);
  return QObject::tr("multisine %1-%2 Hz, %3 deg, period %4 s (%5)")
      .arg(num(s.low_hz), num(s.high_hz), num(s.amplitude_deg), num(s.period_s), joint);
}

BuiltExcitation buildExcitation(ExcitationKind kind, const ExcitationSettings& s) {
  BuiltExcitation b;
  b.period_s = kind == ExcitationKind::Chirp ? s.sweep_s : s.period_s;
  b.definition = definitionText(kind, s);
  const QString where = QObject::tr("%1; %2 held at %3 deg; identification excitation")
                            .arg(jointLabel(s.joint), jointLabel(otherJoint(s.joint)), num(kHeldAngleDeg));
  if (auto p = checkFields(kind, s)) {
    b.problem = p->message;
    b.problem_field = p->field;
  } else {
    try {
      if (kind == ExcitationKind::Chirp) {
        b.reference = std::make_shared<ChirpReference>(chirpParams(s));
        b.description = QObject::tr("chirp %1-%2 Hz, %3 deg, sweep %4 s, fade %5 s, offset %6 deg (%7)")
                            .arg(num(s.low_hz), num(s.high_hz), num(s.amplitude_deg), num(s.sweep_s), num(s.fade_s),
                                 num(s.offset_deg), where);
      } else {
        auto m = std::make_shared<MultisineReference>(multisineParams(s));
        b.harmonics = m->frequenciesHz().size();
        const double offset = degToRad(s.offset_deg);
        const double peak = std::max(m->maxAngleRad() - offset, offset - m->minAngleRad());
        const double rms = m->componentAmplitudeRad() * std::sqrt(static_cast<double>(b.harmonics) / 2.0);
        b.crest_factor = rms > 0.0 ? peak / rms : 0.0;
        b.description = QObject::tr(
                            "multisine %1-%2 Hz (%3 harmonics of 1/%4 s), %5 deg, offset %6 deg, crest factor "
                            "%7 (%8)")
                            .arg(num(s.low_hz), num(s.high_hz))
                            .arg(b.harmonics)
                            .arg(num(s.period_s), num(s.amplitude_deg), num(s.offset_deg),
                                 QString::number(b.crest_factor, 'f', 2), where);
        b.reference = std::move(m);
      }
    } catch (const std::exception& e) {  // anything the fields' checks did not foresee, in the core's words
      b.reference.reset();
      b.problem = QObject::tr("Not valid: %1").arg(QString::fromStdString(e.what()));
      b.problem_field.clear();
    }
  }
  if (b.reference) {
    b.held = std::make_shared<SineReference>(SineParams{0.0, 1.0, degToRad(kHeldAngleDeg)});
    if (auto p = checkLimits(s, *b.reference, b.period_s)) {
      b.problem = p->message;
      b.problem_field = p->field;
    }
  }
  if (b.description.isEmpty()) b.description = excitationShortName(kind, s);
  return b;
}

// ------------------------------------------------------------------------------------------ editor

namespace {

// A wheel turned to scroll the dock must not change a field it passes over: only a focused field takes
// it, otherwise it goes on to the scroll area around the panel.
template <class Base>
class FocusWheel final : public Base {
 public:
  using Base::Base;

 protected:
  void wheelEvent(QWheelEvent* e) override {
    if (this->hasFocus())
      Base::wheelEvent(e);
    else
      e->ignore();
  }
};

QDoubleSpinBox* spinBox(QWidget* parent, const char* name, double lo, double hi, int decimals, double step,
                        const QString& suffix, const QString& tip) {
  auto* b = new FocusWheel<QDoubleSpinBox>(parent);
  b->setObjectName(QString::fromLatin1(name));
  b->setRange(lo, hi);
  b->setDecimals(decimals);
  b->setSingleStep(step);
  b->setSuffix(suffix);
  b->setToolTip(tip);
  b->setAccelerated(true);
  b->setFocusPolicy(Qt::StrongFocus);
  // Checked when a value is entered (Enter, leaving the field, the arrows), not at every key: typing 0.5
  // would otherwise pass through 0 and flash a wrong band.
  b->setKeyboardTracking(false);
  // A spin box will not shrink below its size hint by default; two side by side would then widen the dock.
  b->setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Fixed);
  return b;
}

}  // namespace

ExcitationEditor::ExcitationEditor(QWidget* parent) : QGroupBox(tr("Excitation"), parent) {
  setObjectName(QStringLiteral("excitation_editor"));
  auto* outer = new QVBoxLayout(this);
  auto* form = new QFormLayout;
  form_ = form;
  outer->addLayout(form);
  form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
  form->setRowWrapPolicy(QFormLayout::WrapLongRows);  // a label over its field rather than a dock too wide
  joint_ = new FocusWheel<QComboBox>(this);
  joint_->setFocusPolicy(Qt::StrongFocus);
  joint_->setObjectName(QStringLiteral("excitation_joint"));
  joint_->addItem(tr("ankle"), static_cast<int>(Joint::Ankle));
  joint_->addItem(tr("MTP"), static_cast<int>(Joint::Mtp));
  joint_->setToolTip(tr("The joint the excitation drives; the other is held at %1 deg").arg(num(kHeldAngleDeg)));
  form->addRow(tr("Joint"), joint_);

  // The spin boxes reach beyond what may be used, so a wrong value is said, not silently clamped.
  auto* band = new QHBoxLayout;
  low_ = spinBox(this, "excitation_low", 0.0, 100.0, 2, 0.1, tr(" Hz"), tr("Lowest frequency of the band"));
  high_ = spinBox(this, "excitation_high", 0.0, 100.0, 2, 0.5, tr(" Hz"),
                  tr("Highest frequency of the band (at most %1 Hz)").arg(num(kMaxExcitationHz)));
  band->addWidget(low_, 1);
  band->addWidget(new QLabel(tr("to"), this));
  band->addWidget(high_, 1);
  form->addRow(tr("Band"), band);
  amplitude_ = spinBox(this, "excitation_amplitude", 0.0, 90.0, 1, 1.0, tr(" deg"),
                       tr("Peak angle about the offset; offset +- amplitude must stay inside the joint's limits"));
  form->addRow(tr("Amplitude"), amplitude_);
  offset_ = spinBox(this, "excitation_offset", -90.0, 90.0, 1, 1.0, tr(" deg"), tr("The angle the joint moves about"));
  form->addRow(tr("Offset"), offset_);
  sweep_ = spinBox(this, "excitation_sweep", 0.0, 3600.0, 1, 1.0, tr(" s"),
                   tr("One sweep from the low to the high frequency (1 to 3600 s); then it repeats"));
  sweep_label_ = new QLabel(tr("Sweep"), this);
  fade_ = spinBox(this, "excitation_fade", 0.0, 600.0, 2, 0.1, tr(" s"),
                  tr("Fade in and out at both ends of each sweep (at most half the sweep)"));
  fade_label_ = new QLabel(tr("Fade"), this);
  period_ = spinBox(this, "excitation_period", 0.0, 600.0, 1, 1.0, tr(" s"),
                    tr("The period (1 to 600 s): the harmonics are k / period inside the band"));
  period_label_ = new QLabel(tr("Period"), this);

  info_ = new QLabel(this);
  info_->setObjectName(QStringLiteral("excitation_info"));
  info_->setWordWrap(true);
  // Under the form, not in it: a word-wrapped label in a form row would widen the form to its whole text.
  outer->addWidget(info_);
  message_ = new QLabel(this);
  message_->setObjectName(QStringLiteral("excitation_message"));
  message_->setWordWrap(true);
  message_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  message_->setStyleSheet(QStringLiteral("color: #b00020; font-weight: bold;"));
  message_->setVisible(false);
  outer->addWidget(message_);

  setSettings(ExcitationSettings{});
  setKind(ExcitationKind::Chirp);

  connect(joint_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, [this] { check(); });
  for (QDoubleSpinBox* b : {low_, high_, amplitude_, offset_, sweep_, fade_, period_}) {
    connect(b, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this] { check(); });
  }
}

void ExcitationEditor::setKind(ExcitationKind kind) {
  kind_ = kind;
  const bool chirp = kind == ExcitationKind::Chirp;
  setTitle(chirp ? tr("Excitation: chirp") : tr("Excitation: multisine"));
  // The rows of the kind are in the form, the others out of it (hidden rows would leave gaps behind).
  const std::pair<QLabel*, QDoubleSpinBox*> rows[] = {
      {sweep_label_, sweep_}, {fade_label_, fade_}, {period_label_, period_}};
  for (const auto& [label, field] : rows) {
    if (form_->indexOf(field) >= 0) form_->takeRow(field);
    label->hide();
    field->hide();
  }
  for (const auto& [label, field] : rows) {
    if ((field == period_) == chirp) continue;
    form_->addRow(label, field);
    label->show();
    field->show();
  }
  check();
}

namespace {

// A spin box's value as it shows it: stepping by 0.1 leaves 2.8e-17 where it shows 0.00.
double shown(const QDoubleSpinBox* b) {
  const double scale = std::pow(10.0, b->decimals());
  return std::round(b->value() * scale) / scale;
}

}  // namespace

ExcitationSettings ExcitationEditor::settings() const {
  ExcitationSettings s;
  s.joint = static_cast<Joint>(joint_->currentData().toInt());
  s.low_hz = shown(low_);
  s.high_hz = shown(high_);
  s.amplitude_deg = shown(amplitude_);
  s.offset_deg = shown(offset_);
  s.sweep_s = shown(sweep_);
  s.fade_s = shown(fade_);
  s.period_s = shown(period_);
  return s;
}

void ExcitationEditor::setSettings(const ExcitationSettings& s) {
  quiet_ = true;
  joint_->setCurrentIndex(joint_->findData(static_cast<int>(s.joint)));
  low_->setValue(s.low_hz);
  high_->setValue(s.high_hz);
  amplitude_->setValue(s.amplitude_deg);
  offset_->setValue(s.offset_deg);
  sweep_->setValue(s.sweep_s);
  fade_->setValue(s.fade_s);
  period_->setValue(s.period_s);
  quiet_ = false;
  check();
}

void ExcitationEditor::check() {
  if (quiet_) return;
  const ExcitationSettings s = settings();
  current_ = buildExcitation(kind_, s);
  const QString held = tr("the %1 is held at %2 deg").arg(jointLabel(otherJoint(s.joint)), num(kHeldAngleDeg));
  if (kind_ == ExcitationKind::Chirp) {
    info_->setText(tr("Sweeps %1 to %2 Hz in %3 s, faded over %4 s at each end; %5.")
                       .arg(num(s.low_hz), num(s.high_hz), num(s.sweep_s), num(s.fade_s), held));
  } else if (current_.harmonics > 0) {
    info_->setText(tr("%1 harmonics, every %2 Hz; crest factor %3 (one sine: 1.41); %4.")
                       .arg(current_.harmonics)
                       .arg(num(1.0 / s.period_s), QString::number(current_.crest_factor, 'f', 2), held));
  } else {
    info_->setText(tr("Harmonics and crest factor: - (see below); %1.").arg(held));
  }
  // The field at fault is marked as well as named.
  for (QWidget* w : std::initializer_list<QWidget*>{low_, high_, amplitude_, offset_, sweep_, fade_, period_})
    w->setStyleSheet(w->objectName() == current_.problem_field && !current_.problem.isEmpty()
                         ? QStringLiteral("QDoubleSpinBox { border: 2px solid #b00020; }")
                         : QString());
  message_->setText(current_.problem);
  message_->setVisible(!current_.problem.isEmpty());
  Q_EMIT changed();
}

}  // namespace rrf::gui
