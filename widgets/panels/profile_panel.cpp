#include "panels/profile_panel.hpp"

#include "plot/qwt_cxx20.hpp"  // before any Qwt header (Qwt 6.1 series headers are not C++20-clean)

#include <qwt_legend.h>
#include <qwt_plot.h>
#include <qwt_plot_curve.h>
#include <qwt_plot_grid.h>
#include <qwt_plot_marker.h>
#include <qwt_plot_zoneitem.h>
#include <qwt_text.h>

#include <QAbstractItemView>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QEvent>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QLineEdit>
#include <QPen>
#include <QPushButton>
#include <QSettings>
#include <QSignalBlocker>
#include <QStringList>
#include <QVBoxLayout>
#include <QVector>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "common/units.hpp"
#include "reference/gait_profile.hpp"
#include "reference/profile_csv.hpp"
#include "reference/sine_reference.hpp"
#include "trial/trial_metadata.hpp"

namespace rrf::gui {
namespace {

constexpr const char* kMeasuredAnkleFile = "profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv";
constexpr const char* kMeasuredAnkleMap = "pct=pct_gait_cycle,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms";
constexpr const char* kSyntheticMtpFile = "profiles/synthetic_mtp_running_3p5ms.csv";
constexpr const char* kSyntheticMtpMap = "pct=pct_gait_cycle,mtp=mtp_deg,contact=contact";
constexpr int kCsvItem = -1;  // item data of the "CSV file" entry of the source box
constexpr int kPreviewPoints = 400;

const QColor kJointColour[kJointCount] = {QColor(0x1f, 0x77, 0xb4), QColor(0xd6, 0x27, 0x28)};

QString jointLabel(Joint j) { return j == Joint::Ankle ? QObject::tr("ankle") : QObject::tr("MTP"); }
std::filesystem::path toPath(const QString& p) { return std::filesystem::path(QFile::encodeName(p).toStdString()); }
QString num(double v, int decimals) { return QString::number(v, 'f', decimals); }

// Peak |velocity| and |acceleration| over one cycle: exact for the spline of a profile and for a sine,
// sampled finely for any other reference.
struct Peaks {
  double min_rad;
  double max_rad;
  double velocity_rad_s;
  double accel_rad_s2;
};

Peaks peaksOf(const Reference& r, double period_s) {
  Peaks p{r.minAngleRad(), r.maxAngleRad(), 0.0, 0.0};
  if (const auto* profile = dynamic_cast<const ProfileJointReference*>(&r)) {
    p.velocity_rad_s = std::abs(profile->spline().maxAbsD1().value);
    p.accel_rad_s2 = std::abs(profile->spline().maxAbsD2().value);
  } else if (const auto* sine = dynamic_cast<const SineReference*>(&r)) {
    const double w = 2.0 * std::numbers::pi * sine->params().frequency_hz;
    p.velocity_rad_s = sine->params().amplitude_rad * w;
    p.accel_rad_s2 = sine->params().amplitude_rad * w * w;
  } else {
    constexpr int n = 4000;
    for (int i = 0; i < n; ++i) {
      const ReferenceSample s = r.at(period_s * static_cast<double>(i) / n);
      p.velocity_rad_s = std::max(p.velocity_rad_s, std::abs(s.velocity_rad_s));
      p.accel_rad_s2 = std::max(p.accel_rad_s2, std::abs(s.accel_rad_s2));
    }
  }
  return p;
}

QString hashText(std::uint64_t h) {
  return QStringLiteral("%1").arg(static_cast<qulonglong>(h), 16, 16, QLatin1Char('0'));
}

QString jointsText(const GaitProfile& p) {
  QStringList j;
  for (Joint joint : kAllJoints)
    if (p.hasJoint(joint)) j << jointLabel(joint);
  return j.join(QStringLiteral(" + "));
}

// "fukuchi...csv [pct=...,stride=0.864,...]: ankle, cycle 0.864 s, contact phases, fnv1a64 0123..."
QString describeProfile(const GaitProfile& p, const ColumnMapping& m) {
  return QObject::tr("%1 [%2]: %3, cycle %4 s, %5, fnv1a64 %6")
      .arg(QString::fromStdString(p.sourceName()), QString::fromStdString(formatColumnMapping(m)), jointsText(p),
           QString::number(p.periodS(), 'g', 6),
           p.hasContact() ? QObject::tr("contact phases") : QObject::tr("no contact phases"),
           hashText(p.contentHash()));
}

// Loads a profile file; nullopt with `error` set (the loader's message, with file, line and column).
// box_stride_s > 0 is the stride for a %-of-cycle file whose mapping gives none; a time file ignores it
// (it has its own time base), so one stride box serves both kinds of file. On success `m` is the
// mapping the file was read with (the stride it ran at included).
std::optional<GaitProfile> loadProfile(const QString& path, ColumnMapping& m, double box_stride_s, QString& error) {
  try {
    const std::filesystem::path file = toPath(path);
    const std::string bytes = readProfileFile(file);
    const std::string name = file.filename().string();
    if (box_stride_s > 0.0 && m.stride_period_s == 0.0 &&
        profileTimeAxis(bytes, name, m) == ProfileTimeAxis::PctOfCycle)
      m.stride_period_s = box_stride_s;
    return parseGaitProfileCsv(bytes, name, m);
  } catch (const ProfileError& e) {
    error = QObject::tr("Profile not loaded: %1").arg(QString::fromStdString(e.what()));
  } catch (const std::exception& e) {
    error = QObject::tr("Profile not loaded: %1: %2").arg(QFileInfo(path).fileName(), QString::fromStdString(e.what()));
  }
  return std::nullopt;
}

// What a mapping spec says about the stride box while it is being typed (so it need not parse yet):
// it gives the stride itself (stride=), or it reads a time file (time= or period=), where no stride
// applies; otherwise the box's stride is the one used.
struct SpecStride {
  enum class Kind { FromBox, FromSpec, TimeFile } kind = Kind::FromBox;
  double stride_s = 0.0;  // FromSpec: the value, 0 when it is not a number yet
};

SpecStride specStride(const QString& spec) {
  SpecStride r;
  QString text = spec;
  text.remove(QChar(0x200B));
  for (const QString& item : text.split(QLatin1Char(','))) {
    const int eq = item.indexOf(QLatin1Char('='));
    if (eq < 0) continue;
    const QString key = item.left(eq).trimmed();
    const QString value = item.mid(eq + 1).trimmed();
    if (value.isEmpty()) continue;
    if (key == QLatin1String("stride")) {
      bool ok = false;
      const double v = value.toDouble(&ok);
      r.kind = SpecStride::Kind::FromSpec;
      r.stride_s = ok && v > 0.0 ? v : 0.0;
      return r;
    }
    if (key == QLatin1String("time") || key == QLatin1String("period")) r.kind = SpecStride::Kind::TimeFile;
  }
  return r;
}

}  // namespace

// A run without a blank longer than kLongRun characters (a mapping spec, a long file name) gets
// zero-width spaces after its punctuation, and every kLongRun characters where it has none, so a
// word-wrapped label can break it instead of growing wider than the dock. Shorter runs are left alone.
// parseColumnMapping() drops zero-width spaces again from a spec copied out of such a label.
QString ProfilePanel::wrappable(const QString& text) {
  constexpr int kLongRun = 24;
  const QChar zwsp(0x200B);
  const auto isPunct = [](QChar c) { return QStringLiteral(",;=_.:/\\").contains(c); };
  QString out;
  out.reserve(text.size() + text.size() / 8);
  int i = 0;
  while (i < text.size()) {
    if (text[i].isSpace()) {
      out += text[i++];
      continue;
    }
    int end = i;
    while (end < text.size() && !text[end].isSpace()) ++end;
    const bool long_run = end - i > kLongRun;
    int since_break = 0;
    for (; i < end; ++i) {
      out += text[i];
      ++since_break;
      if (long_run && i + 1 < end && (isPunct(text[i]) || since_break >= kLongRun)) {
        out += zwsp;
        since_break = 0;
      }
    }
  }
  return out;
}

ProfilePanel::ProfilePanel(Engine& engine, const QString& resources_dir, QWidget* parent)
    : QWidget(parent), engine_(engine), resources_dir_(resources_dir) {
  setObjectName(QStringLiteral("ProfilePanel"));
  buildUi();
  restoreExcitationSettings();
  selectBuiltIn(BuiltIn::PaperSine);
}

void ProfilePanel::buildUi() {
  // Every row fits a dock about 360 px wide and the labels word-wrap, so the panel is never wider than
  // that; its height follows its width (heightForWidth), which a scroll area around it (the main
  // window's dock) honours, so the layout is never squeezed into drawing widgets over each other.
  auto* layout = new QVBoxLayout(this);
  // The label above the list, not beside it: beside it, label, list and Use would not fit 360 px.
  auto* reference_label = new QLabel(tr("Reference"), this);
  layout->addWidget(reference_label);
  auto* top = new QHBoxLayout;
  source_ = new QComboBox(this);
  source_->setObjectName(QStringLiteral("profile_source"));
  source_->addItem(tr("Paper sine: 25 deg, 1.157 Hz (ankle)"), static_cast<int>(BuiltIn::PaperSine));
  source_->addItem(tr("Measured ankle: Fukuchi 2017 RBDS001, 3.5 m/s, stride %1 s").arg(kBuiltInStrideS),
                   static_cast<int>(BuiltIn::MeasuredAnkle));
  source_->addItem(tr("SYNTHETIC MTP profile, stride %1 s").arg(kBuiltInStrideS),
                   static_cast<int>(BuiltIn::SyntheticMtp));
  source_->addItem(tr("Measured ankle + SYNTHETIC MTP, stride %1 s").arg(kBuiltInStrideS),
                   static_cast<int>(BuiltIn::MeasuredAnkleAndSyntheticMtp));
  // The excitations' entries name their fields' values (updateExcitationItems).
  source_->addItem(QString(), static_cast<int>(BuiltIn::ExcitationChirp));
  source_->addItem(QString(), static_cast<int>(BuiltIn::ExcitationMultisine));
  source_->addItem(tr("CSV file (load it below)"), kCsvItem);
  // Not as wide as the longest entry (the list opens as wide as it needs): the row must fit the dock.
  source_->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
  source_->setMinimumContentsLength(12);
  reference_label->setBuddy(source_);
  top->addWidget(source_, 1);
  use_ = new QPushButton(tr("Use"), this);
  use_->setObjectName(QStringLiteral("profile_use"));
  use_->setToolTip(tr("Give the selected reference to the engine (not during a trial)"));
  top->addWidget(use_);
  layout->addLayout(top);

  // Under the list, so the fields are on screen with the list that chose them; shown for an excitation.
  excitation_ = new ExcitationEditor(this);
  excitation_->setVisible(false);
  layout->addWidget(excitation_);
  updateExcitationItems();

  auto* csv = new QGroupBox(tr("CSV file"), this);
  csv->setObjectName(QStringLiteral("profile_csv_box"));
  csv_box_ = csv;
  auto* form = new QFormLayout(csv);
  form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
  auto* file_row = new QHBoxLayout;
  path_ = new QLineEdit(csv);
  path_->setObjectName(QStringLiteral("profile_path"));
  path_->setPlaceholderText(tr("profile .csv"));
  auto* browse = new QPushButton(tr("Browse..."), csv);
  browse->setObjectName(QStringLiteral("profile_browse"));
  file_row->addWidget(path_, 1);
  file_row->addWidget(browse);
  form->addRow(tr("File"), file_row);
  mapping_ = new QLineEdit(csv);
  mapping_->setObjectName(QStringLiteral("profile_mapping"));
  mapping_->setPlaceholderText(tr("e.g. pct=pct_gait_cycle,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms"));
  mapping_->setToolTip(
      tr("Column mapping, key=value separated by commas. Keys: time, pct, stride (s), period (s), "
         "ankle, mtp, contact, unit=deg|rad. Empty: the native columns (docs/profiles.md)."));
  form->addRow(tr("Mapping"), mapping_);
  auto* stride_row = new QHBoxLayout;
  stride_ = new QDoubleSpinBox(csv);
  stride_->setObjectName(QStringLiteral("profile_stride"));
  stride_->setRange(0.0, 60.0);
  stride_->setDecimals(3);
  stride_->setSingleStep(0.01);
  stride_->setSuffix(tr(" s"));
  stride_->setSpecialValueText(tr("from the mapping"));
  stride_->setValue(kBuiltInStrideS);
  auto* load = new QPushButton(tr("Load"), csv);
  load->setObjectName(QStringLiteral("profile_load"));
  load->setToolTip(tr("Load the file with the mapping and stride above (Enter in any of the fields does too)"));
  // Load on a row of its own: beside the stride box (which must have room for its "not used: time
  // file" text) the row would be wider than the dock.
  stride_row->addWidget(stride_, 1);
  form->addRow(tr("Stride"), stride_row);
  auto* load_row = new QHBoxLayout;
  load_row->addStretch(1);
  load_row->addWidget(load);
  form->addRow(load_row);
  layout->addWidget(csv);
  box_stride_s_ = stride_->value();
  syncStrideBox();

  description_ = new QLabel(this);
  description_->setObjectName(QStringLiteral("profile_description"));
  description_->setWordWrap(true);
  description_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(description_);

  plot_ = new QwtPlot(this);
  plot_->setObjectName(QStringLiteral("profile_preview"));
  plot_->setCanvasBackground(Qt::white);
  plot_->setAxisTitle(QwtPlot::xBottom, tr("% of the cycle"));
  plot_->setAxisTitle(QwtPlot::yLeft, tr("angle (deg)"));
  plot_->setAxisScale(QwtPlot::xBottom, 0.0, 100.0, 25.0);
  plot_->insertLegend(new QwtLegend(plot_), QwtPlot::BottomLegend);
  plot_->setMinimumHeight(220);
  auto* grid = new QwtPlotGrid;
  grid->setMajorPen(QColor(0xdd, 0xdd, 0xdd), 0.0, Qt::DotLine);
  grid->attach(plot_);
  layout->addWidget(plot_, 1);

  // The statistics go in their own label under the plot, never into the plot where the axis title
  // and the legend are drawn.
  peaks_label_ = new QLabel(this);
  peaks_label_->setObjectName(QStringLiteral("profile_statistics"));
  peaks_label_->setWordWrap(true);
  peaks_label_->setTextFormat(Qt::RichText);
  layout->addWidget(peaks_label_);

  error_ = new QLabel(this);
  error_->setObjectName(QStringLiteral("profile_error"));
  error_->setWordWrap(true);
  error_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  error_->setStyleSheet(QStringLiteral("color: #b00020; font-weight: bold;"));
  error_->setVisible(false);
  layout->addWidget(error_);

  in_use_label_ = new QLabel(tr("In the engine: its configured reference (none chosen here yet)."), this);
  in_use_label_->setObjectName(QStringLiteral("profile_in_use"));
  in_use_label_->setWordWrap(true);
  in_use_label_->setStyleSheet(QStringLiteral("color: #555;"));
  layout->addWidget(in_use_label_);

  connect(source_, QOverload<int>::of(&QComboBox::activated), this, &ProfilePanel::sourceActivated);
  connect(browse, &QPushButton::clicked, this, &ProfilePanel::browse);
  connect(load, &QPushButton::clicked, this, &ProfilePanel::loadFromFields);
  connect(mapping_, &QLineEdit::textChanged, this, &ProfilePanel::syncStrideBox);
  connect(stride_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this](double v) {
    if (stride_->isEnabled()) box_stride_s_ = v;  // the operator's own stride, kept while a mapping sets it
  });
  // Enter in any text field loads, as the Load button does. A spin box has no returnPressed of its
  // own, so its key presses are looked at first (also those that reach its inner line edit).
  connect(path_, &QLineEdit::returnPressed, this, &ProfilePanel::loadFromFields);
  connect(mapping_, &QLineEdit::returnPressed, this, &ProfilePanel::loadFromFields);
  stride_->installEventFilter(this);
  if (auto* inner = stride_->findChild<QLineEdit*>()) inner->installEventFilter(this);
  connect(use_, &QPushButton::clicked, this, &ProfilePanel::useSelected);
  connect(excitation_, &ExcitationEditor::changed, this, &ProfilePanel::excitationChanged);
}

bool ProfilePanel::eventFilter(QObject* watched, QEvent* event) {
  const bool in_stride = watched == stride_ || (stride_ != nullptr && watched->parent() == stride_);
  if (in_stride && event->type() == QEvent::KeyPress) {
    const int key = static_cast<QKeyEvent*>(event)->key();
    if (key == Qt::Key_Return || key == Qt::Key_Enter) {
      stride_->interpretText();  // the value as typed, before the spin box would take it
      loadFromFields();
      return true;
    }
  }
  return QWidget::eventFilter(watched, event);
}

// The stride box follows the mapping: a spec with stride= shows that stride (the box is then locked,
// so there is one stride and it is the one written), a time file's spec shows that no stride applies,
// any other spec leaves the box to the operator (their last value comes back).
void ProfilePanel::syncStrideBox() {
  const SpecStride spec = specStride(mapping_->text());
  const QSignalBlocker block(stride_);
  switch (spec.kind) {
    case SpecStride::Kind::FromSpec:
      stride_->setSpecialValueText(tr("from the mapping"));
      stride_->setValue(spec.stride_s);
      stride_->setEnabled(false);
      stride_->setToolTip(tr("Set by stride= in the mapping; remove it there to set the stride here"));
      break;
    case SpecStride::Kind::TimeFile:
      stride_->setSpecialValueText(tr("not used: time file"));
      stride_->setValue(0.0);
      stride_->setEnabled(false);
      stride_->setToolTip(tr("A time file has its own time base (period= in the mapping sets the cycle)"));
      break;
    case SpecStride::Kind::FromBox:
      stride_->setSpecialValueText(tr("from the mapping"));
      stride_->setValue(box_stride_s_);
      stride_->setEnabled(true);
      stride_->setToolTip(
          tr("Duration of one cycle of a %-of-cycle file (stride=); a time file ignores it; 0: as the mapping "
             "says"));
      break;
  }
}

// ------------------------------------------------------------------------------------------ selecting

namespace {

// The content hash of a profile file; empty when it cannot be read (the load reports that itself).
std::string fileHash(const QString& path) {
  try {
    return profileHashOfFile(std::filesystem::path(path.toStdString()));
  } catch (const std::exception&) {
    return {};
  }
}

}  // namespace

std::string ProfilePanel::sineDefinition(const SineParams& p) {
  char text[160];
  std::snprintf(text, sizeof text, "sine amplitude_rad=%.15g frequency_hz=%.15g offset_rad=%.15g", p.amplitude_rad,
                p.frequency_hz, p.offset_rad);
  return text;
}

ChirpParams ProfilePanel::builtInChirp() { return chirpParams(ExcitationSettings{}); }
MultisineParams ProfilePanel::builtInMultisine() { return multisineParams(ExcitationSettings{}); }

std::optional<ProfilePanel::Selection> ProfilePanel::loadBuiltIn(BuiltIn b, QString& error) const {
  Selection s;
  if (b == BuiltIn::PaperSine) {
    const SineParams p = paperSine();
    s.joints[jointIndex(Joint::Ankle)] = JointSelection{std::make_shared<SineReference>(p), 1.0 / p.frequency_hz};
    s.description = tr("paper sine: %1 deg, %2 Hz (ankle)").arg(radToDeg(p.amplitude_rad)).arg(p.frequency_hz);
    s.hash = profileHashOfDefinition(sineDefinition(p));
    return s;
  }
  const QDir dir(resources_dir_);
  QStringList parts;
  std::string hashes;
  auto take = [&](const char* file, const char* spec, Joint j, const QString& what) {
    ColumnMapping m = parseColumnMapping(spec);
    m.stride_period_s = kBuiltInStrideS;
    auto p = loadProfile(dir.filePath(QString::fromLatin1(file)), m, 0.0, error);
    if (!p) return false;
    s.joints[jointIndex(j)] = JointSelection{p->joint(j), p->periodS()};
    parts << what + QStringLiteral(" ") + describeProfile(*p, m);
    hashes += (hashes.empty() ? "" : " ") + fileHash(dir.filePath(QString::fromLatin1(file)));
    return true;
  };
  const bool ankle = b == BuiltIn::MeasuredAnkle || b == BuiltIn::MeasuredAnkleAndSyntheticMtp;
  const bool mtp = b == BuiltIn::SyntheticMtp || b == BuiltIn::MeasuredAnkleAndSyntheticMtp;
  if (ankle && !take(kMeasuredAnkleFile, kMeasuredAnkleMap, Joint::Ankle, tr("measured ankle:"))) return std::nullopt;
  if (mtp && !take(kSyntheticMtpFile, kSyntheticMtpMap, Joint::Mtp, tr("SYNTHETIC MTP:"))) return std::nullopt;
  s.description = parts.join(QStringLiteral("; "));
  // One file: its own hash; two: the hash of their hashes, so the pair has one fingerprint.
  s.hash = hashes.find(' ') == std::string::npos ? hashes : profileHashOfBytes(hashes);
  return s;
}

bool ProfilePanel::selectBuiltIn(BuiltIn b) {
  if (b == BuiltIn::ExcitationChirp || b == BuiltIn::ExcitationMultisine) {
    {
      const QSignalBlocker block(excitation_);  // selected below, once
      excitation_->setKind(b == BuiltIn::ExcitationChirp ? ExcitationKind::Chirp : ExcitationKind::Multisine);
    }
    select(excitationSelection(), source_->findData(static_cast<int>(b)));
    last_error_ = selection_->unusable;  // said next to the fields, not under the preview
    return last_error_.isEmpty();
  }
  QString error;
  auto s = loadBuiltIn(b, error);
  if (!s) {
    showError(error);
    if (selection_) source_->setCurrentIndex(source_->findData(source_->property("selected").toInt()));
    return false;
  }
  select(std::move(*s), source_->findData(static_cast<int>(b)));
  return true;
}

bool ProfilePanel::loadFile(const QString& path, const QString& mapping_spec, double stride_s) {
  ColumnMapping m;
  try {
    m = parseColumnMapping(mapping_spec.toStdString());
  } catch (const std::invalid_argument& e) {
    showError(tr("Profile not loaded: the mapping '%1' is not understood: %2")
                  .arg(mapping_spec, QString::fromStdString(e.what())));
    return false;
  }
  if (stride_s > 0.0 && m.stride_period_s > 0.0 && m.stride_period_s != stride_s) {
    showError(tr("Profile not loaded: the stride is given twice, %1 s in the mapping and %2 s in the stride box")
                  .arg(m.stride_period_s)
                  .arg(stride_s));
    return false;
  }
  QString error;
  auto p = loadProfile(path, m, stride_s, error);
  if (!p) {
    showError(error);
    return false;
  }
  Selection s;
  for (Joint j : kAllJoints)
    if (p->hasJoint(j)) s.joints[jointIndex(j)] = JointSelection{p->joint(j), p->periodS()};
  s.description = describeProfile(*p, m);
  s.hash = fileHash(path);
  csv_selection_ = s;
  const int csv_index = source_->findData(kCsvItem);
  source_->setItemText(csv_index, tr("CSV file: %1").arg(QFileInfo(path).fileName()));
  select(std::move(s), csv_index);
  return true;
}

bool ProfilePanel::loadFiles(const QString& path, const QString& mapping_spec, const QString& mtp_path,
                             const QString& mtp_mapping_spec, double stride_s) {
  if (mtp_path.isEmpty()) return loadFile(path, mapping_spec, stride_s);
  Selection s;
  QStringList parts;
  std::string hashes;
  auto take = [&](const QString& file, const QString& spec, bool mtp_only) {
    ColumnMapping m;
    try {
      m = parseColumnMapping(spec.toStdString());
    } catch (const std::invalid_argument& e) {
      showError(
          tr("Profile not loaded: the mapping '%1' is not understood: %2").arg(spec, QString::fromStdString(e.what())));
      return false;
    }
    QString error;
    auto p = loadProfile(file, m, stride_s, error);
    if (!p) {
      showError(error);
      return false;
    }
    for (Joint j : kAllJoints)
      if (p->hasJoint(j) && (!mtp_only || j == Joint::Mtp))
        s.joints[jointIndex(j)] = JointSelection{p->joint(j), p->periodS()};
    parts << describeProfile(*p, m);
    hashes += (hashes.empty() ? "" : " ") + fileHash(file);
    return true;
  };
  if (!path.isEmpty() && !take(path, mapping_spec, false)) return false;
  if (!take(mtp_path, mtp_mapping_spec, true)) return false;
  s.description = parts.join(QStringLiteral("; "));
  s.hash = hashes.find(' ') == std::string::npos ? hashes : profileHashOfBytes(hashes);
  csv_selection_ = s;
  const int csv_index = source_->findData(kCsvItem);
  source_->setItemText(csv_index,
                       tr("CSV files: %1 + %2").arg(QFileInfo(path).fileName(), QFileInfo(mtp_path).fileName()));
  select(std::move(s), csv_index);
  return true;
}

void ProfilePanel::select(Selection s, int source_index) {
  selection_ = std::move(s);
  source_->setCurrentIndex(source_index);
  source_->setProperty("selected", source_->itemData(source_index));
  // The entry in full (a narrow dock cuts the list's text, the stride at its end first).
  source_->setToolTip(tr("%1\nThe shipped profiles are in %2 (see profiles/README.md for their sources)")
                          .arg(source_->itemText(source_index), QDir::toNativeSeparators(resources_dir_)));
  description_->setText(wrappable(tr("Selected: %1").arg(selection_->description)));
  // An excitation's fields take the CSV box's place, so they and the preview fit a short screen.
  excitation_->setVisible(excitationSelected());
  csv_box_->setVisible(!excitationSelected());
  use_->setEnabled(selection_->unusable.isEmpty());
  use_->setToolTip(selection_->unusable.isEmpty() ? tr("Give the selected reference to the engine (not during a trial)")
                                                  : tr("Not usable: %1").arg(selection_->unusable));
  updatePreview();
  clearError();
  Q_EMIT selectionChanged(selection_->description);
}

void ProfilePanel::sourceActivated(int index) {
  const int item = source_->itemData(index).toInt();
  if (item != kCsvItem) {
    selectBuiltIn(static_cast<BuiltIn>(item));
  } else if (csv_selection_) {
    select(*csv_selection_, index);
  } else {  // nothing loaded yet: stay on the current selection and go to the file field
    source_->setCurrentIndex(source_->findData(source_->property("selected").toInt()));
    csv_box_->setVisible(true);  // put away while an excitation is selected
    path_->setFocus();
  }
}

void ProfilePanel::browse() {
  const QString start =
      path_->text().isEmpty() ? QDir(resources_dir_).filePath(QStringLiteral("profiles")) : path_->text();
  const QString path =
      QFileDialog::getOpenFileName(this, tr("Gait profile"), start, tr("Profiles (*.csv *.txt *.tsv);;All files (*)"));
  if (path.isEmpty()) return;
  path_->setText(path);
  loadFromFields();
}

void ProfilePanel::loadFromFields() {
  if (path_->text().trimmed().isEmpty()) {
    showError(tr("Profile not loaded: choose a file first"));
    return;
  }
  // A locked box shows the mapping's own stride (or that none applies): the mapping alone decides.
  loadFile(path_->text().trimmed(), mapping_->text(), stride_->isEnabled() ? stride_->value() : 0.0);
}

QString ProfilePanel::selectedDescription() const { return selection_ ? selection_->description : QString(); }

std::shared_ptr<const Reference> ProfilePanel::selectedReference(Joint j) const {
  return selection_ ? selection_->joints[jointIndex(j)].reference : nullptr;
}

// ------------------------------------------------------------------------------------------ preview

int ProfilePanel::previewCurveCount() const { return plot_->itemList(QwtPlotItem::Rtti_PlotCurve).size(); }

QString ProfilePanel::peaksText() const { return peaks_; }

void ProfilePanel::updatePreview() {
  plot_->detachItems(QwtPlotItem::Rtti_PlotCurve, true);
  plot_->detachItems(QwtPlotItem::Rtti_PlotMarker, true);
  plot_->detachItems(QwtPlotItem::Rtti_PlotZone, true);
  QStringList plain;
  QStringList rich;
  within_limits_ = true;
  double lo = 0.0;
  double hi = 0.0;
  bool zones_done = false;
  for (Joint j : kAllJoints) {
    const JointSelection& js = selection_->joints[jointIndex(j)];
    if (!js.reference) continue;
    const Reference& r = *js.reference;
    const QColor colour = kJointColour[jointIndex(j)];
    // A gait cycle needs a few hundred points; an excitation of many seconds, 200 per second to show
    // its highest frequencies.
    const int preview_points = std::clamp(static_cast<int>(js.period_s * 200.0), kPreviewPoints, 8000);
    QVector<QPointF> points;
    points.reserve(preview_points + 1);
    for (int i = 0; i <= preview_points; ++i) {
      const double frac = static_cast<double>(i) / preview_points;
      points.append(QPointF(100.0 * frac, radToDeg(r.at(frac * js.period_s).angle_rad)));
    }
    auto* curve = new QwtPlotCurve(jointLabel(j));
    curve->setPen(colour, 2.0);
    curve->setRenderHint(QwtPlotItem::RenderAntialiased, true);
    curve->setSamples(points);
    curve->attach(plot_);

    const JointLimits lim = defaultJointLimits(j);
    for (const auto& [value, word] :
         {std::pair{lim.min_angle_rad, tr("min")}, std::pair{lim.max_angle_rad, tr("max")}}) {
      auto* m = new QwtPlotMarker;
      m->setLineStyle(QwtPlotMarker::HLine);
      m->setYValue(radToDeg(value));
      m->setLinePen(colour, 1.0, Qt::DashLine);
      QwtText label(tr("%1 %2 %3 deg").arg(jointLabel(j), word, num(radToDeg(value), 0)));
      label.setColor(colour);
      m->setLabel(label);
      m->setLabelAlignment(Qt::AlignRight | (value > 0.0 ? Qt::AlignBottom : Qt::AlignTop));  // inside the band
      m->attach(plot_);
    }
    lo = std::min({lo, radToDeg(lim.min_angle_rad), radToDeg(r.minAngleRad())});
    hi = std::max({hi, radToDeg(lim.max_angle_rad), radToDeg(r.maxAngleRad())});

    // Stance shaded, from the first joint that has contact phases.
    if (!zones_done && r.hasContactPhases()) {
      zones_done = true;
      constexpr int n = 1000;
      int start = -1;
      for (int i = 0; i <= n; ++i) {
        const bool c = i < n && r.at(js.period_s * static_cast<double>(i) / n).in_contact;
        if (c && start < 0) start = i;
        if (!c && start >= 0) {
          auto* z = new QwtPlotZoneItem;
          z->setOrientation(Qt::Vertical);
          z->setInterval(100.0 * start / n, 100.0 * i / n);
          z->setBrush(QColor(0, 0, 0, 18));
          z->setPen(QPen(Qt::NoPen));
          z->attach(plot_);
          start = -1;
        }
      }
    }

    const Peaks p = peaksOf(r, js.period_s);
    const double v_pct = 100.0 * p.velocity_rad_s / lim.max_velocity_rad_s;
    const double a_pct = 100.0 * p.accel_rad_s2 / lim.max_accel_rad_s2;
    const bool angle_ok = p.min_rad >= lim.min_angle_rad && p.max_rad <= lim.max_angle_rad;
    const bool ok = angle_ok && v_pct <= 100.0 && a_pct <= 100.0;
    within_limits_ = within_limits_ && ok;
    const QString line =
        tr("%1: %2 to %3 deg (limits %4 to %5 deg); peak velocity %6 deg/s, %7 % of the limit %8 deg/s; peak "
           "acceleration %9 deg/s², %10 % of the limit %11 deg/s²; cycle %12 s%13")
            .arg(jointLabel(j), num(radToDeg(p.min_rad), 1), num(radToDeg(p.max_rad), 1),
                 num(radToDeg(lim.min_angle_rad), 0), num(radToDeg(lim.max_angle_rad), 0),
                 num(radToDeg(p.velocity_rad_s), 0), num(v_pct, 0), num(radToDeg(lim.max_velocity_rad_s), 0),
                 num(radToDeg(p.accel_rad_s2), 0))
            .arg(num(a_pct, 0), num(radToDeg(lim.max_accel_rad_s2), 0), QString::number(js.period_s, 'g', 6),
                 r.hasContactPhases() ? tr(", contact phases shaded") : QString())
            .append(ok ? QString() : tr(" - BEYOND THE LIMITS"));
    plain << line;
    rich << QStringLiteral("<span style=\"color:%1\">%2</span>")
                .arg(ok ? colour.name() : QStringLiteral("#b00020"), line.toHtmlEscaped());
  }
  if (hi - lo < 1.0) {  // nothing to show (an excitation whose fields are wrong)
    lo -= 10.0;
    hi += 10.0;
  }
  const bool excitation = excitationSelected();
  plot_->setAxisTitle(QwtPlot::xBottom, !excitation ? tr("% of the cycle")
                                        : excitation_->kind() == ExcitationKind::Chirp
                                            ? tr("% of one sweep (%1 s)").arg(excitation_->settings().sweep_s)
                                            : tr("% of one period (%1 s)").arg(excitation_->settings().period_s));
  peaks_ = plain.join(QLatin1Char('\n'));
  peaks_label_->setText(rich.join(QStringLiteral("<br>")));
  const double margin = 0.08 * (hi - lo);
  plot_->setAxisScale(QwtPlot::yLeft, lo - margin, hi + margin);
  plot_->replot();
}

// ------------------------------------------------------------------------------------------ using

bool ProfilePanel::useSelected() {
  if (!selection_) {
    showError(tr("Not used: nothing is selected"));
    return false;
  }
  if (!selection_->unusable.isEmpty()) {
    showError(tr("Not used: %1").arg(selection_->unusable));
    return false;
  }
  if (!within_limits_) {
    showError(tr("Not used: the selection goes beyond the joint limits (see under the preview)"));
    return false;
  }
  QStringList done;
  for (Joint j : kAllJoints) {
    const auto& ref = selection_->joints[jointIndex(j)].reference;
    if (!ref) continue;
    if (auto why = engine_.setReference(j, ref)) {
      QString msg = tr("Not used: %1").arg(QString::fromStdString(*why));
      if (!done.isEmpty())
        msg += tr(" (the %1 reference was already set; the %2 keeps its old one)")
                   .arg(done.join(QStringLiteral(", ")), jointLabel(j));
      showError(msg);
      return false;
    }
    done << jointLabel(j);
  }
  in_use_ = selection_->description;
  in_use_hash_ = selection_->hash;
  in_use_period_s_ = 0.0;
  for (const auto& js : selection_->joints)
    if (js.reference) in_use_period_s_ = std::max(in_use_period_s_, js.period_s);
  QString text = tr("In the engine: %1").arg(in_use_);
  for (Joint j : kAllJoints)
    if (selection_->joints[jointIndex(j)].reference && !engine_.acceptedConfig().axes[jointIndex(j)].enabled)
      text += tr(" (the %1 axis is disabled: it will not move)").arg(jointLabel(j));
  in_use_label_->setText(wrappable(text));
  clearError();
  Q_EMIT referenceChanged(in_use_);
  return true;
}

// ------------------------------------------------------------------------------------------ excitations

namespace {

constexpr const char* kExcitationJoint = "joint";
constexpr const char* kExcitationKeys[] = {"low_hz",  "high_hz", "amplitude_deg", "offset_deg",
                                           "sweep_s", "fade_s",  "period_s"};

std::array<double*, 7> fieldsOf(ExcitationSettings& s) {
  return {&s.low_hz, &s.high_hz, &s.amplitude_deg, &s.offset_deg, &s.sweep_s, &s.fade_s, &s.period_s};
}

}  // namespace

bool ProfilePanel::excitationSelected() const {
  const int item = source_->property("selected").isValid() ? source_->property("selected").toInt() : kCsvItem;
  return item == static_cast<int>(BuiltIn::ExcitationChirp) || item == static_cast<int>(BuiltIn::ExcitationMultisine);
}

// The excited joint gets the excitation, the other one a reference that holds it still, so the pair
// is one selection that Use hands over whole (and the trial record names both).
ProfilePanel::Selection ProfilePanel::excitationSelection() const {
  const BuiltExcitation& e = excitation_->current();
  const Joint j = excitation_->settings().joint;
  Selection s;
  if (e.reference) {
    s.joints[jointIndex(j)] = JointSelection{e.reference, e.period_s};
    s.joints[jointIndex(j == Joint::Ankle ? Joint::Mtp : Joint::Ankle)] = JointSelection{e.held, e.period_s};
  }
  s.description = e.description;
  s.hash = profileHashOfDefinition(e.definition);
  s.unusable = e.problem;
  return s;
}

void ProfilePanel::excitationChanged() {
  updateExcitationItems();
  if (excitation_->current().ok()) saveExcitationSettings();
  if (!excitationSelected()) return;
  select(excitationSelection(), source_->findData(source_->property("selected").toInt()));
  last_error_ = selection_->unusable;
}

void ProfilePanel::updateExcitationItems() {
  const ExcitationSettings s = excitation_->settings();
  source_->setItemText(source_->findData(static_cast<int>(BuiltIn::ExcitationChirp)),
                       tr("Excitation: %1").arg(excitationShortName(ExcitationKind::Chirp, s)));
  source_->setItemText(source_->findData(static_cast<int>(BuiltIn::ExcitationMultisine)),
                       tr("Excitation: %1").arg(excitationShortName(ExcitationKind::Multisine, s)));
  source_->view()->setMinimumWidth(source_->view()->sizeHintForColumn(0) + 8);  // entries in full, stride too
}

ExcitationSettings ProfilePanel::excitationSettings() const { return excitation_->settings(); }

void ProfilePanel::setExcitationSettings(const ExcitationSettings& s) { excitation_->setSettings(s); }

QString ProfilePanel::excitationProblem() const { return excitation_->current().problem; }

void ProfilePanel::saveExcitationSettings() const {
  QSettings q;
  q.beginGroup(excitationSettingsGroup());
  ExcitationSettings s = excitation_->settings();
  q.setValue(QString::fromLatin1(kExcitationJoint), QString::fromUtf8(jointName(s.joint).data()));
  const auto fields = fieldsOf(s);
  for (std::size_t i = 0; i < fields.size(); ++i) q.setValue(QString::fromLatin1(kExcitationKeys[i]), *fields[i]);
}

void ProfilePanel::restoreExcitationSettings() {
  const QSettings q;
  const QString group = excitationSettingsGroup() + QLatin1Char('/');
  ExcitationSettings s;  // what is not stored, or not a number, keeps its default
  if (q.value(group + QString::fromLatin1(kExcitationJoint)).toString() == QLatin1String("mtp")) s.joint = Joint::Mtp;
  const auto fields = fieldsOf(s);
  for (std::size_t i = 0; i < fields.size(); ++i) {
    bool ok = false;
    const double v = q.value(group + QString::fromLatin1(kExcitationKeys[i])).toDouble(&ok);
    if (ok && std::isfinite(v)) *fields[i] = v;
  }
  {
    const QSignalBlocker block(excitation_);  // nothing is selected yet, and what was read need not be written
    excitation_->setSettings(s);
  }
  updateExcitationItems();
}

// ------------------------------------------------------------------------------------------ messages

void ProfilePanel::showError(const QString& message) {
  last_error_ = message;
  error_->setText(wrappable(message));
  error_->setVisible(true);
  Q_EMIT errorShown(message);
}

void ProfilePanel::clearError() {
  last_error_.clear();
  error_->clear();
  error_->setVisible(false);
}

}  // namespace rrf::gui
