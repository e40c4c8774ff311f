#include "panels/gains_panel.hpp"

#include <QComboBox>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QFrame>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QLocale>
#include <QPushButton>
#include <QTabWidget>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/gain_limits.hpp"

namespace rrf::gui {
namespace {

// The fields, in the order of fieldNames(); index into JointGainFields through fieldRef().
constexpr std::size_t kFieldCount = 29;
const char* const kFieldNames[kFieldCount] = {"K",
                                              "K_I",
                                              "K_D",
                                              "derivative_cutoff_hz",
                                              "output_limit_Nm",
                                              "k",
                                              "lambda",
                                              "delta",
                                              "mu",
                                              "rho",
                                              "gamma_1",
                                              "gamma_2",
                                              "gamma_3",
                                              "sigma",
                                              "psi_upper_factor",
                                              "boundary_layer_deg_s",
                                              "sigma_theta",
                                              "dead_zone_deg_s",
                                              "psi_lower_factor",
                                              "b_lower_per_s",
                                              "b_upper_per_s",
                                              "H_lower_deg_s2",
                                              "H_upper_deg_s2",
                                              "theta_1_lower",
                                              "theta_2_lower",
                                              "theta_3_lower",
                                              "theta_1_upper",
                                              "theta_2_upper",
                                              "theta_3_upper"};

double& fieldRef(JointGainFields& f, std::size_t i) {
  switch (i) {
    case 0:
      return f.pid.K_cmd_per_deg;
    case 1:
      return f.pid.K_I_cmd_per_deg_s;
    case 2:
      return f.pid.K_D_cmd_s_per_deg;
    case 3:
      return f.pid.derivative_cutoff_hz;
    case 4:
      return f.pid.output_limit_Nm;
    case 5:
      return f.adaptive.k_per_s;
    case 6:
      return f.adaptive.lambda_per_s;
    case 7:
      return f.adaptive.delta;
    case 8:
      return f.adaptive.mu;
    case 9:
      return f.adaptive.rho;
    case 10:
      return f.adaptive.gamma[0];
    case 11:
      return f.adaptive.gamma[1];
    case 12:
      return f.adaptive.gamma[2];
    case 13:
      return f.adaptive.sigma_per_s;
    case 14:
      return f.adaptive.psi_upper_factor;
    case 15:
      return f.adaptive.boundary_layer_deg_s;
    case 16:
      return f.adaptive.sigma_theta_per_s;
    case 17:
      return f.adaptive.dead_zone_deg_s;
    case 18:
      return f.adaptive.psi_lower_factor;
    case 19:
      return f.adaptive.b_lower_per_s;
    case 20:
      return f.adaptive.b_upper_per_s;
    case 21:
      return f.adaptive.H_lower_deg_s2;
    case 22:
      return f.adaptive.H_upper_deg_s2;
    case 23:
    case 24:
    case 25:
      return f.adaptive.theta_lower[i - 23];
    case 26:
    case 27:
      return f.adaptive.theta_upper[i - 26];
    default:
      return f.adaptive.theta_upper[2];
  }
}

double fieldGet(const JointGainFields& f, std::size_t i) { return fieldRef(const_cast<JointGainFields&>(f), i); }

std::size_t fieldIndex(const QString& name) {
  for (std::size_t i = 0; i < kFieldCount; ++i)
    if (name == QLatin1String(kFieldNames[i])) return i;
  return kFieldCount;
}

bool close(double a, double b) {
  if (a == b) return true;
  return std::abs(a - b) <= 1e-11 * std::max(std::abs(a), std::abs(b));
}

constexpr std::size_t kFirstAdaptiveFieldIndex() { return 5; }
// Whether the fields [from, to) of a and b hold the same gains (up to the round trip through SI).
// The variant is not a number: it counts with the adaptive fields.
bool sameFields(const JointGainFields& a, const JointGainFields& b, std::size_t from, std::size_t to) {
  for (std::size_t i = from; i < to; ++i)
    if (!close(fieldGet(a, i), fieldGet(b, i))) return false;
  return to <= kFirstAdaptiveFieldIndex() || a.adaptive.variant == b.adaptive.variant;
}
constexpr std::size_t kFirstAdaptiveField = 5;

QString qstr(std::string_view s) { return QString::fromUtf8(s.data(), static_cast<int>(s.size())); }
QString jointLabel(Joint j) { return j == Joint::Ankle ? QObject::tr("ankle") : QObject::tr("MTP"); }

std::filesystem::path toPath(const QString& p) { return std::filesystem::path(QFile::encodeName(p).toStdString()); }

}  // namespace

// ------------------------------------------------------------------------------------------ GainSpinBox

GainSpinBox::GainSpinBox(QWidget* parent) : QDoubleSpinBox(parent) {
  // '.' shown as the decimal point whatever the desktop's locale (as in the paper, the gain set files and
  // the profile files), a typed ',' taken as one, and no thousands separators: "0,432" is 0.432, never 432.
  QLocale c = QLocale::c();
  c.setNumberOptions(QLocale::OmitGroupSeparator | QLocale::RejectGroupSeparator);
  setLocale(c);
  setDecimals(15);      // the value is kept to 1e-15; the text shows only the digits it needs
  setRange(-1e9, 1e9);  // signs and magnitudes are the engine's to judge, with its reason
  setKeyboardTracking(false);
  setStepType(QAbstractSpinBox::AdaptiveDecimalStepType);
  setFocusPolicy(Qt::StrongFocus);
  setMinimumWidth(110);
  connect(lineEdit(), &QLineEdit::textEdited, this, &GainSpinBox::userEdited);
}

QString GainSpinBox::textFromValue(double value) const {
  QLocale loc = locale();
  loc.setNumberOptions(loc.numberOptions() | QLocale::OmitGroupSeparator);
  return loc.toString(value, 'g', 12);  // as fillEditors rounds: the text reads back as the value
}

bool GainSpinBox::parse(const QString& text, double& value) const {
  // A decimal comma is taken as the decimal point (gains have no thousands separators).
  const QString t = text.trimmed().replace(QLatin1Char(','), QLatin1Char('.'));
  if (t.isEmpty()) return false;
  bool ok = false;
  const double v = locale().toDouble(t, &ok);
  if (!ok || !std::isfinite(v)) return false;
  value = v;
  return true;
}

double GainSpinBox::valueFromText(const QString& text) const {
  double v = value();
  parse(text, v);
  return v;
}

QValidator::State GainSpinBox::validate(QString& input, int& /*pos*/) const {
  double v = 0.0;
  if (parse(input, v)) return v >= minimum() && v <= maximum() ? QValidator::Acceptable : QValidator::Intermediate;
  const QLocale loc = locale();
  for (const QChar ch : input) {
    const bool ok = ch.isDigit() || ch.isSpace() || ch == QLatin1Char('+') || ch == QLatin1Char('-') ||
                    ch == QLatin1Char('.') || ch == QLatin1Char(',') || ch == QLatin1Char('e') ||
                    ch == QLatin1Char('E') || ch == loc.decimalPoint() || ch == loc.exponential() ||
                    ch == loc.negativeSign();
    if (!ok) return QValidator::Invalid;
  }
  return QValidator::Intermediate;  // "", "-", "1e", "1e-": on the way to a number
}

void GainSpinBox::fixup(QString& /*input*/) const {}  // an unfinished number falls back to the last value

void GainSpinBox::wheelEvent(QWheelEvent* event) {
  if (hasFocus())
    QDoubleSpinBox::wheelEvent(event);
  else
    event->ignore();  // scroll the panel, not the gain under the mouse
}

// ------------------------------------------------------------------------------------------ GainsPanel

QStringList GainsPanel::fieldNames() {
  QStringList names;
  for (const char* n : kFieldNames) names << QLatin1String(n);
  return names;
}

GainsPanel::GainsPanel(Engine& engine, QWidget* parent) : QWidget(parent), engine_(engine) {
  setObjectName(QStringLiteral("GainsPanel"));
  for (Joint j : kAllJoints) {
    const AxisConfig& a = engine_.acceptedConfig().axes[jointIndex(j)];
    draft_[jointIndex(j)] = fieldsOf(a.pid, a.adaptive, units_);
  }
  buildUi();
  fillEditors(draft_[jointIndex(current_)]);
  updateStatus();
}

GainSpinBox* GainsPanel::addField(QFormLayout* form, const QString& name, const QString& label, const QString& tip) {
  const GainLimit* lim = findGainLimit(name.toStdString());
  const QString unit = lim ? qstr(lim->unit) : QString();
  auto* box = new GainSpinBox(this);
  box->setObjectName(QStringLiteral("gain_") + name);
  // Its size hint is as wide as the largest value it could hold; the values shown are short.
  box->setMinimumWidth(90);
  QString full_tip = tip;
  if (lim)
    full_tip += tr("\nPlausible: %1 (outside it Apply asks to confirm). Refused beyond: %2.")
                    .arg(qstr(formatGainRange(*lim, lim->plausible_min, lim->plausible_max)),
                         qstr(formatGainRange(*lim, lim->hard_min, lim->hard_max)));
  box->setToolTip(full_tip);
  auto* row = new QHBoxLayout;
  row->addWidget(box, 1);
  auto* u = new QLabel(unit, this);
  u->setMinimumWidth(std::max(72, u->sizeHint().width()));  // aligned, never cut
  row->addWidget(u);
  form->addRow(label, row);
  fields_[field_count_++] = Field{name, box};
  connect(box, &GainSpinBox::userEdited, this, [this] {
    if (!filling_) markEdited();
  });
  connect(box, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this](double) {
    if (filling_) return;
    draft_[jointIndex(current_)] = readEditors();
    markEdited();
  });
  return box;
}

void GainsPanel::buildUi() {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(6, 6, 6, 6);

  auto* top = new QHBoxLayout;
  top->addWidget(new QLabel(tr("Joint"), this));
  joint_ = new QComboBox(this);
  joint_->setObjectName(QStringLiteral("gains_joint"));
  for (Joint j : kAllJoints) joint_->addItem(jointLabel(j), static_cast<int>(j));
  top->addWidget(joint_, 1);
  auto* table2 = new QPushButton(tr("Table 2 (PID)"), this);
  table2->setObjectName(QStringLiteral("gains_preset_table2"));
  table2->setToolTip(tr("Fill this joint's PID fields with the paper's Table 2: K 18, K_I 3, K_D 0.432 (then Apply)"));
  auto* table1 = new QPushButton(tr("Table 1 (adaptive)"), this);
  table1->setObjectName(QStringLiteral("gains_preset_table1"));
  table1->setToolTip(tr("Fill this joint's adaptive fields with the paper's Table 1 (then Apply)"));
  layout->addLayout(top);
  // The presets on a row of their own: the panel fits the side panel's width.
  auto* presets = new QHBoxLayout;
  presets->addWidget(new QLabel(tr("Paper"), this));
  presets->addWidget(table2);
  presets->addWidget(table1);
  layout->addLayout(presets);

  const QString c_unit = QLocale().toString(units_.command_unit_Nm, 'g', 6);
  auto* tabs = new QTabWidget(this);
  auto* pid_page = new QWidget(tabs);
  auto* pid = new QFormLayout(pid_page);
  addField(pid, QStringLiteral("K"), tr("K"),
           tr("Proportional gain (Eq. 9), paper units: 1 cmd = %1 N m of drive command per degree. Table 2: 18")
               .arg(c_unit));
  addField(pid, QStringLiteral("K_I"), tr("K_I"), tr("Integral gain (Eq. 9), paper units. Table 2: 3"));
  addField(pid, QStringLiteral("K_D"), tr("K_D"), tr("Derivative gain (Eq. 9), paper units. Table 2: 0.432"));
  addField(pid, QStringLiteral("derivative_cutoff_hz"), tr("Derivative cutoff"),
           tr("Bandwidth of the joint velocity filter (at most half the control rate)"));
  addField(pid, QStringLiteral("output_limit_Nm"), tr("Output limit"), tr("|u_c| is clamped to this"));
  tabs->addTab(pid_page, tr("PID (Eq. 9-10)"));

  auto* ad_page = new QWidget(tabs);
  auto* ad = new QFormLayout(ad_page);
  addField(ad, QStringLiteral("k"), tr("k"), tr("Feedback gain (Eq. 15). Table 1: 300"));
  addField(ad, QStringLiteral("lambda"), tr("λ"), tr("Sliding variable z2 = z1' + λ z1 (Eq. 12). Table 1: 3.5"));
  addField(ad, QStringLiteral("delta"), tr("δ"), tr("ψ^ adaptation (Eq. 16). Table 1: 0.0001"));
  addField(ad, QStringLiteral("mu"), tr("μ"), tr("H^ adaptation (Eq. 16). Table 1: 0.4"));
  addField(ad, QStringLiteral("rho"), tr("ρ"), tr("b^ adaptation (Eq. 16). Table 1: 0.05"));
  addField(ad, QStringLiteral("gamma_1"), tr("γ₁"), tr("θ^₁ adaptation, ξ in rad (Eq. 16). Table 1: 0.1"));
  addField(ad, QStringLiteral("gamma_2"), tr("γ₂"), tr("θ^₂ adaptation, ξ in rad (Eq. 16). Table 1: 0.05"));
  addField(ad, QStringLiteral("gamma_3"), tr("γ₃"), tr("θ^₃ adaptation, ξ in rad (Eq. 16). Table 1: 0.01"));
  addField(ad, QStringLiteral("sigma"), tr("Leakage σ"),
           tr("σ-modification of ψ^, b^ and H^ (\"1 %\" in the paper; θ^: Adaptation tab). Table 1: 0.01"));
  addField(ad, QStringLiteral("psi_upper_factor"), tr("ψ^ upper bound"),
           tr("Projection bound of ψ^ as a multiple of its initial value (not in the paper; 1.2 by default: "
              "above about 1.3 ψ₀ the inner loop limit-cycles at the torque clamp)"));
  addField(ad, QStringLiteral("boundary_layer_deg_s"), tr("Boundary layer"),
           tr("sgn(z2) becomes sat(z2 / φ) when > 0 (not in the paper: 0 = the paper's sign function)"));
  tabs->addTab(ad_page, tr("Adaptive (Eq. 12-16)"));
  tabs->setTabToolTip(1, tr("The robust adaptive law (Eq. 12-16)"));

  // How the estimates adapt (AdaptationVariant) and the projection bounds: docs/adaptive-law.md.
  auto* law_page = new QWidget(tabs);
  auto* law = new QFormLayout(law_page);
  variant_ = new QComboBox(law_page);
  variant_->setObjectName(QStringLiteral("gain_adaptation_variant"));
  for (AdaptationVariant v : kAllAdaptationVariants)
    variant_->addItem(QString::fromLatin1(adaptationVariantName(v)), static_cast<int>(v));
  variant_->setToolTip(
      tr("literal: Eq. 16 as printed, no bounds (it diverges on the twin); projection: Eq. 16 "
         "held within the bounds below; desired-compensation: the regressors of ψ^ and b^ from "
         "the reference, leakage toward the initial values, the dead zone and the bounds "
         "(recommended; docs/adaptive-law.md)"));
  law->addRow(tr("Adaptation"), variant_);
  connect(variant_, QOverload<int>::of(&QComboBox::activated), this, [this](int) {
    if (filling_) return;
    draft_[jointIndex(current_)] = readEditors();
    markEdited();
  });
  addField(law, QStringLiteral("dead_zone_deg_s"), tr("Dead zone"),
           tr("No adaptation while |z2| is below it (not the control): about three times the velocity noise"));
  addField(law, QStringLiteral("sigma_theta"), tr("Leakage σ_θ"), tr("σ-modification of θ^ (σ above: ψ^, b^, H^)"));
  addField(law, QStringLiteral("psi_lower_factor"), tr("ψ^ min"),
           tr("Projection bound of ψ^ as a multiple of its initial value"));
  addField(law, QStringLiteral("b_lower_per_s"), tr("b^ min"), tr("Projection bound of b^"));
  addField(law, QStringLiteral("b_upper_per_s"), tr("b^ max"), tr("Projection bound of b^"));
  addField(law, QStringLiteral("H_lower_deg_s2"), tr("H^ min"), tr("Projection bound of H^"));
  addField(law, QStringLiteral("H_upper_deg_s2"), tr("H^ max"), tr("Projection bound of H^"));
  for (int i = 1; i <= 3; ++i) {
    addField(law, QStringLiteral("theta_%1_lower").arg(i), tr("θ^%1 min").arg(i),
             tr("Projection bound of θ^%1, so that θ^%1 ξ%1 is in deg/s² with ξ in rad").arg(i));
    addField(law, QStringLiteral("theta_%1_upper").arg(i), tr("θ^%1 max").arg(i),
             tr("Projection bound of θ^%1, so that θ^%1 ξ%1 is in deg/s² with ξ in rad").arg(i));
  }
  // Row labels short ("min", "max"): a label, a spin box and a unit must fit the side panel at 1366 px.
  tabs->addTab(law_page, tr("Adaptation"));
  tabs->setTabToolTip(2, tr("How the adaptive law's estimates adapt, and their bounds"));
  layout->addWidget(tabs);

  auto* note = new QLabel(tr("Paper units (Tables 1-2): angles in deg, proximal ξ in rad, 1 cmd = %1 N m; the "
                             "engine gets SI.")
                              .arg(c_unit),
                          this);
  note->setWordWrap(true);
  note->setStyleSheet(QStringLiteral("color: #555;"));
  layout->addWidget(note);

  auto* sets = new QHBoxLayout;
  sets->addWidget(new QLabel(tr("Gain set"), this));
  set_name_ = new QLineEdit(this);
  set_name_->setObjectName(QStringLiteral("gain_set_name"));
  set_name_->setPlaceholderText(tr("name"));
  set_name_->setText(tr("paper tables"));
  sets->addWidget(set_name_, 1);
  auto* save = new QPushButton(tr("Save..."), this);
  auto* load = new QPushButton(tr("Load..."), this);
  sets->addWidget(save);
  sets->addWidget(load);
  layout->addLayout(sets);

  status_ = new QLabel(this);
  status_->setWordWrap(true);
  layout->addWidget(status_);
  error_ = new QLabel(this);
  error_->setObjectName(QStringLiteral("gains_error"));
  error_->setWordWrap(true);
  error_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  error_->setStyleSheet(QStringLiteral("color: #b00020; font-weight: bold;"));
  error_->setVisible(false);
  layout->addWidget(error_);
  info_ = new QLabel(this);
  info_->setWordWrap(true);
  info_->setStyleSheet(QStringLiteral("color: #555;"));
  info_->setVisible(false);
  layout->addWidget(info_);

  // The confirmation banner (inline, never a modal dialog: the E-stop stays reachable meanwhile).
  auto* banner = new QFrame(this);
  banner->setObjectName(QStringLiteral("gains_confirm"));
  banner->setFrameShape(QFrame::StyledPanel);
  banner->setStyleSheet(QStringLiteral("#gains_confirm { background: #fff3e0; border: 1px solid #e65100; }"));
  auto* banner_layout = new QVBoxLayout(banner);
  confirm_text_ = new QLabel(banner);
  confirm_text_->setObjectName(QStringLiteral("gains_confirm_text"));
  confirm_text_->setWordWrap(true);
  confirm_text_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  banner_layout->addWidget(confirm_text_);
  auto* banner_buttons = new QHBoxLayout;
  auto* anyway = new QPushButton(tr("Apply anyway"), banner);
  anyway->setObjectName(QStringLiteral("gains_apply_anyway"));
  auto* cancel = new QPushButton(tr("Cancel"), banner);
  cancel->setObjectName(QStringLiteral("gains_cancel_apply"));
  banner_buttons->addStretch();
  banner_buttons->addWidget(cancel);
  banner_buttons->addWidget(anyway);
  banner_layout->addLayout(banner_buttons);
  banner->setVisible(false);
  confirm_ = banner;
  layout->addWidget(banner);
  connect(anyway, &QPushButton::clicked, this, &GainsPanel::applyConfirmed);
  connect(cancel, &QPushButton::clicked, this, &GainsPanel::cancelConfirmation);

  auto* buttons = new QHBoxLayout;
  apply_ = new QPushButton(tr("Apply"), this);
  apply_->setToolTip(tr("Send the modified gains of every joint to the engine"));
  revert_ = new QPushButton(tr("Revert"), this);
  revert_->setToolTip(tr("Show the gains the engine has accepted again, dropping the edits"));
  buttons->addStretch();
  buttons->addWidget(revert_);
  buttons->addWidget(apply_);
  layout->addLayout(buttons);
  layout->addStretch();

  connect(joint_, QOverload<int>::of(&QComboBox::activated), this,
          [this](int) { setCurrentJoint(static_cast<Joint>(joint_->currentData().toInt())); });
  connect(table2, &QPushButton::clicked, this, [this] { loadPreset(Preset::PaperTable2Pid); });
  connect(table1, &QPushButton::clicked, this, [this] { loadPreset(Preset::PaperTable1Adaptive); });
  connect(save, &QPushButton::clicked, this, &GainsPanel::saveDialog);
  connect(load, &QPushButton::clicked, this, &GainsPanel::loadDialog);
  connect(apply_, &QPushButton::clicked, this, &GainsPanel::apply);
  connect(revert_, &QPushButton::clicked, this, &GainsPanel::revert);
}

// ------------------------------------------------------------------------------------------ fields

void GainsPanel::fillEditors(const JointGainFields& f) {
  filling_ = true;
  for (std::size_t i = 0; i < field_count_; ++i) {
    // 12 significant digits: what the SI round trip adds beyond them (18.000000000000004) is noise.
    const double v = fieldGet(f, fieldIndex(fields_[i].name));
    fields_[i].box->setValue(std::isfinite(v) ? QString::number(v, 'g', 12).toDouble() : v);
  }
  if (variant_) variant_->setCurrentIndex(variant_->findData(static_cast<int>(f.adaptive.variant)));
  filling_ = false;
}

JointGainFields GainsPanel::readEditors() const {
  JointGainFields f = draft_[jointIndex(current_)];
  for (std::size_t i = 0; i < field_count_; ++i) fieldRef(f, fieldIndex(fields_[i].name)) = fields_[i].box->value();
  if (variant_ && variant_->currentIndex() >= 0)
    f.adaptive.variant = static_cast<AdaptationVariant>(variant_->currentData().toInt());
  return f;
}

void GainsPanel::commitEditors() {
  // Text typed but not yet committed (no Enter, focus still in the field) counts as entered.
  for (std::size_t i = 0; i < field_count_; ++i) fields_[i].box->interpretText();
  if (modified_[jointIndex(current_)]) draft_[jointIndex(current_)] = readEditors();
}

GainSpinBox* GainsPanel::field(const QString& name) const {
  for (std::size_t i = 0; i < field_count_; ++i)
    if (fields_[i].name == name) return fields_[i].box;
  return nullptr;
}

bool GainsPanel::setFieldForTest(const QString& name, double value) {
  GainSpinBox* box = field(name);
  if (!box) return false;
  box->setValue(value);  // as a user's committed entry (valueChanged marks the panel modified)
  draft_[jointIndex(current_)] = readEditors();
  markEdited();  // also when the value was already there: the user entered it
  return true;
}

double GainsPanel::fieldValue(const QString& name) const {
  const GainSpinBox* box = field(name);
  return box ? box->value() : std::numeric_limits<double>::quiet_NaN();
}

double GainsPanel::fieldValue(Joint j, const QString& name) const {
  if (j == current_) return fieldValue(name);
  const std::size_t i = fieldIndex(name);
  return i < kFieldCount ? fieldGet(draft_[jointIndex(j)], i) : std::numeric_limits<double>::quiet_NaN();
}

AdaptationVariant GainsPanel::variant() const {
  return static_cast<AdaptationVariant>(variant_->currentData().toInt());
}

void GainsPanel::setVariantForTest(AdaptationVariant v) {
  variant_->setCurrentIndex(variant_->findData(static_cast<int>(v)));
  draft_[jointIndex(current_)] = readEditors();
  markEdited();
}

GainFieldsByJoint GainsPanel::fields() const {
  GainFieldsByJoint f = draft_;
  f[jointIndex(current_)] = readEditors();
  return f;
}

void GainsPanel::setCurrentJoint(Joint j) {
  if (j != current_) {
    commitEditors();
    current_ = j;
    fillEditors(draft_[jointIndex(j)]);
  }
  const int index = joint_->findData(static_cast<int>(j));
  if (joint_->currentIndex() != index) joint_->setCurrentIndex(index);
  updateStatus();
}

bool GainsPanel::isModified() const noexcept {
  return std::any_of(modified_.begin(), modified_.end(), [](bool m) { return m; });
}

QString GainsPanel::gainSetName() const { return set_name_->text(); }

void GainsPanel::setModified(Joint j, bool on) {
  const bool before = isModified();
  modified_[jointIndex(j)] = on;
  if (isModified() != before) Q_EMIT modifiedChanged(isModified());
  updateStatus();
}

void GainsPanel::markEdited() {
  hideConfirmation();  // the banner spoke of the values before this edit
  setModified(current_, true);
}

// ------------------------------------------------------------------------------------------ actions

bool GainsPanel::apply() { return applyChecked(false); }

bool GainsPanel::applyConfirmed() {
  if (!confirm_pending_) return false;
  return applyChecked(true);
}

void GainsPanel::cancelConfirmation() {
  if (!confirm_pending_) return;
  hideConfirmation();
  showInfo(tr("Not applied: the fields keep your values; correct them or Apply again."));
}

bool GainsPanel::applyChecked(bool confirmed) {
  commitEditors();
  const EngineConfig& accepted = engine_.acceptedConfig();
  struct Pending {
    Joint joint;
    PidGains pid;
    AdaptiveGains adaptive;
    bool send_pid;
    bool send_adaptive;
  };
  std::vector<Pending> todo;
  QStringList warnings;
  // Everything is checked before anything is sent, with the engine's own checks and words, so that a
  // refused joint does not leave the other one half applied.
  for (Joint j : kAllJoints) {
    const std::size_t i = jointIndex(j);
    if (!modified_[i]) continue;
    const AxisConfig& a = accepted.axes[i];
    const JointGainFields now = fieldsOf(a.pid, a.adaptive, units_);
    Pending p{j, pidGainsFromFields(draft_[i].pid, a.pid, units_),
              adaptiveGainsFromFields(draft_[i].adaptive, a.adaptive, units_),
              !sameFields(draft_[i], now, 0, kFirstAdaptiveField),
              !sameFields(draft_[i], now, kFirstAdaptiveField, kFieldCount)};
    // The descriptors first, in the fields' own units; then the engine's own checks (filter cutoff
    // against the control rate, ...), with its words.
    for (std::size_t f = 0; f < kFieldCount; ++f) {
      if (!(f < kFirstAdaptiveField ? p.send_pid : p.send_adaptive)) continue;
      const GainLimit* lim = findGainLimit(kFieldNames[f]);
      if (!lim) continue;
      const GainCheck c = checkGain(*lim, fieldGet(draft_[i], f));
      const QString line = qstr(jointName(j)) + QStringLiteral(": ") + QString::fromStdString(c.message);
      if (c.verdict == GainVerdict::Refused) {
        hideConfirmation();
        showError(tr("Not applied: %1. The engine keeps its previous gains.").arg(line));
        return false;
      }
      if (c.verdict == GainVerdict::NeedsConfirmation) warnings << line;
    }
    std::optional<std::string> why;
    if (p.send_pid) why = validate(p.pid, accepted.rate_hz);
    if (!why && p.send_adaptive) why = validate(p.adaptive, accepted.rate_hz);
    if (why) {
      hideConfirmation();
      showError(tr("Not applied: %1. The engine keeps its previous gains.")
                    .arg(qstr(jointName(j)) + QStringLiteral(": ") + QString::fromStdString(*why)));
      return false;
    }
    todo.push_back(p);
  }
  if (!warnings.isEmpty() && !confirmed) {
    showConfirmation(tr("Confirm before applying: %1. Apply anyway sends these gains to the engine (the "
                        "supervisor stops a trial whose torque chatters at its clamp); Cancel keeps the engine "
                        "on its gains.")
                         .arg(warnings.join(QStringLiteral("; "))));
    return false;
  }
  hideConfirmation();
  QStringList applied;
  for (const Pending& p : todo) {
    std::optional<std::string> why;
    if (p.send_pid) why = engine_.setPidGains(p.joint, p.pid);
    if (!why && p.send_adaptive) why = engine_.setAdaptiveGains(p.joint, p.adaptive);
    if (why) {
      showError(tr("Not applied: %1. The engine keeps its previous gains.").arg(QString::fromStdString(*why)));
      return false;
    }
    const std::size_t i = jointIndex(p.joint);
    const AxisConfig& a = engine_.acceptedConfig().axes[i];
    draft_[i] = fieldsOf(a.pid, a.adaptive, units_);  // what the engine has now
    if (p.joint == current_) fillEditors(draft_[i]);
    setModified(p.joint, false);
    if (p.send_pid || p.send_adaptive) {
      applied << jointLabel(p.joint);
      Q_EMIT gainsApplied(p.joint);
    }
  }
  clearMessages();
  if (!applied.isEmpty()) showInfo(tr("Applied: %1.").arg(applied.join(QStringLiteral(", "))));
  return true;
}

void GainsPanel::revert() {
  for (Joint j : kAllJoints) {
    const AxisConfig& a = engine_.acceptedConfig().axes[jointIndex(j)];
    draft_[jointIndex(j)] = fieldsOf(a.pid, a.adaptive, units_);
  }
  fillEditors(draft_[jointIndex(current_)]);
  for (Joint j : kAllJoints) setModified(j, false);
  hideConfirmation();
  clearMessages();
}

void GainsPanel::syncFromEngine() {
  for (Joint j : kAllJoints) {
    const std::size_t i = jointIndex(j);
    if (modified_[i]) continue;
    const AxisConfig& a = engine_.acceptedConfig().axes[i];
    const JointGainFields now = fieldsOf(a.pid, a.adaptive, units_);
    if (sameFields(draft_[i], now, 0, kFieldCount)) continue;
    draft_[i] = now;
    if (j == current_) fillEditors(now);
  }
}

void GainsPanel::loadPreset(Preset p) {
  commitEditors();
  JointGainFields& f = draft_[jointIndex(current_)];
  if (p == Preset::PaperTable2Pid)
    f.pid = paperTable2Fields();
  else
    f.adaptive = paperTable1Fields();
  fillEditors(f);
  setModified(current_, true);
  hideConfirmation();
  clearMessages();
  showInfo(tr("%1 filled in for the %2: press Apply to send it.")
               .arg(p == Preset::PaperTable2Pid ? tr("Paper Table 2 (PID)") : tr("Paper Table 1 (adaptive)"),
                    jointLabel(current_)));
}

bool GainsPanel::saveGainSetTo(const QString& path) {
  commitEditors();
  QString name = set_name_->text().trimmed();
  if (name.isEmpty()) name = QFileInfo(path).completeBaseName();
  try {
    saveGainSet(toPath(path), name.toStdString(), fields(), units_);
  } catch (const std::exception& e) {
    showError(tr("Gain set not saved: %1").arg(QString::fromStdString(e.what())));
    return false;
  }
  clearMessages();
  showInfo(tr("Saved gain set '%1' to %2.").arg(name, path));
  return true;
}

bool GainsPanel::loadGainSetFrom(const QString& path) {
  GainSet set;
  try {
    set = loadGainSet(toPath(path));
  } catch (const std::exception& e) {
    showError(tr("Gain set not loaded (nothing changed): %1").arg(QString::fromStdString(e.what())));
    return false;
  }
  commitEditors();
  const bool same_units =
      set.units.command_unit_Nm == units_.command_unit_Nm && set.units.xi_in_degrees == units_.xi_in_degrees;
  for (Joint j : kAllJoints) {
    const std::size_t i = jointIndex(j);
    draft_[i] = same_units ? set.joints[i] : convertFields(set.joints[i], set.units, units_);
  }
  fillEditors(draft_[jointIndex(current_)]);
  for (Joint j : kAllJoints) setModified(j, true);
  hideConfirmation();
  set_name_->setText(QString::fromStdString(set.name));
  clearMessages();
  showInfo(tr("Loaded gain set '%1' for both joints: press Apply to send it.").arg(QString::fromStdString(set.name)));
  return true;
}

void GainsPanel::saveDialog() {
  QString path = QFileDialog::getSaveFileName(this, tr("Save gain set"), set_name_->text() + QStringLiteral(".json"),
                                              tr("Gain sets (*.json);;All files (*)"));
  if (path.isEmpty()) return;
  if (QFileInfo(path).suffix().isEmpty()) path += QStringLiteral(".json");
  saveGainSetTo(path);
}

void GainsPanel::loadDialog() {
  const QString path =
      QFileDialog::getOpenFileName(this, tr("Load gain set"), QString(), tr("Gain sets (*.json);;All files (*)"));
  if (!path.isEmpty()) loadGainSetFrom(path);
}

// ------------------------------------------------------------------------------------------ messages

void GainsPanel::showError(const QString& message) {
  last_error_ = message;
  error_->setText(message);
  error_->setVisible(true);
  info_->setVisible(false);
  Q_EMIT errorShown(message);
}

void GainsPanel::showInfo(const QString& message) {
  info_->setText(message);
  info_->setVisible(!message.isEmpty());
}

void GainsPanel::clearMessages() {
  last_error_.clear();
  error_->clear();
  error_->setVisible(false);
  info_->clear();
  info_->setVisible(false);
}

QString GainsPanel::confirmationText() const { return confirm_pending_ ? confirm_text_->text() : QString(); }

void GainsPanel::showConfirmation(const QString& message) {
  confirm_pending_ = true;
  confirm_text_->setText(message);
  confirm_->setVisible(true);
  info_->setVisible(false);
  Q_EMIT confirmationRequested(message);
}

void GainsPanel::hideConfirmation() {
  confirm_pending_ = false;
  confirm_->setVisible(false);
  confirm_text_->clear();
}

void GainsPanel::updateStatus() {
  const bool any = isModified();
  apply_->setEnabled(any);
  revert_->setEnabled(any);
  if (!any) {
    status_->setText(tr("The fields show the gains the engine has accepted."));
    status_->setStyleSheet(QStringLiteral("color: #2e7d32;"));
    return;
  }
  QStringList which;
  for (Joint j : kAllJoints)
    if (modified_[jointIndex(j)]) which << jointLabel(j);
  status_->setText(
      tr("Modified, not applied (%1): Apply sends, Revert drops the edits.").arg(which.join(QStringLiteral(", "))));
  status_->setStyleSheet(QStringLiteral("color: #e65100; font-weight: bold;"));
}

}  // namespace rrf::gui
