#include "panels/control_panel.hpp"

#include "panels/status_panel.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QShortcut>
#include <QSignalBlocker>
#include <QVBoxLayout>

namespace rrf::gui {

ControlPanel::ControlPanel(Engine& engine, QWidget* parent) : QWidget(parent), engine_(engine) {
  auto* layout = new QVBoxLayout(this);
  auto* form = new QFormLayout;
  rig_ = new QComboBox(this);
  rig_->setObjectName(QStringLiteral("rig-selector"));
  rig_->addItem(tr("Digital twin (in-process)"));
  rig_->addItem(tr("Digital twin over virtual CAN (simulated CiA 402 drives)"));
  rig_->addItem(tr("CiA 402 drives on SocketCAN..."));
  rig_->setToolTip(tr("Rig: %1").arg(QString::fromUtf8(engine.io().describe())));
  form->addRow(tr("Rig"), rig_);

  law_ = new QComboBox(this);
  law_->addItem(tr("PID (Eq. 9-10)"), static_cast<int>(PositionLaw::Pid));
  law_->addItem(tr("Robust adaptive (Eq. 12-16)"), static_cast<int>(PositionLaw::Adaptive));
  law_->setCurrentIndex(engine.acceptedConfig().axes[0].law == PositionLaw::Pid ? 0 : 1);
  form->addRow(tr("Position law"), law_);

  auto* friction_row = new QHBoxLayout;
  friction_ = new QCheckBox(tr("on, gain"), this);
  friction_->setObjectName(QStringLiteral("friction-compensation"));
  friction_->setToolTip(
      tr("Add the CCM friction torque estimated by a Bouc-Wen observer on the proximal encoder to the "
         "position law's command (the paper compensates nothing; docs/friction-compensation.md). Switching "
         "it mid-trial ramps it in or out without a step."));
  friction_gain_ = new QDoubleSpinBox(this);
  friction_gain_->setObjectName(QStringLiteral("friction-compensation-gain"));
  friction_gain_->setRange(0.0, 1.0);
  friction_gain_->setSingleStep(0.05);
  friction_gain_->setDecimals(2);
  friction_gain_->setKeyboardTracking(false);  // one change per value, not per keystroke
  friction_gain_->setToolTip(tr("Share of the estimated friction torque added to the command, 0-1"));
  friction_row->addWidget(friction_);
  friction_row->addWidget(friction_gain_);
  friction_row->addStretch(1);
  form->addRow(tr("Friction comp."), friction_row);
  showFrictionFromEngine();

  mode_ = new QComboBox(this);
  mode_->addItem(tr("Position (swing)"), static_cast<int>(ControlMode::Position));
  mode_->addItem(tr("Torque (contact)"), static_cast<int>(ControlMode::Torque));
  mode_->addItem(tr("Hybrid (per gait phase)"), static_cast<int>(ControlMode::Hybrid));
  mode_->setCurrentIndex(static_cast<int>(engine.acceptedConfig().mode));
  form->addRow(tr("Mode"), mode_);
  length_ = new QDoubleSpinBox(this);
  length_->setObjectName(QStringLiteral("trial-length"));
  length_->setRange(0.0, 24.0 * 3600.0);
  length_->setDecimals(0);
  length_->setSuffix(tr(" s"));
  length_->setSpecialValueText(tr("until stopped"));
  length_->setToolTip(
      tr("The trial's planned length: it stops itself when it is reached and is recorded as "
         "completed (0: runs until Stop)"));
  form->addRow(tr("Length"), length_);
  progress_ = new QLabel(this);
  progress_->setObjectName(QStringLiteral("trial-progress"));
  form->addRow(tr("Trial time"), progress_);
  layout->addLayout(form);

  auto* buttons = new QHBoxLayout;
  arm_ = new QPushButton(tr("Arm"), this);
  start_ = new QPushButton(tr("Start"), this);
  stop_ = new QPushButton(tr("Stop"), this);
  reset_ = new QPushButton(tr("Reset"), this);
  // Keys for the three steps of a trial, anywhere in the workbench (Esc is the E-stop); a key does
  // what its button does, and nothing while the button is disabled.
  const std::pair<QPushButton*, QKeySequence> keys[] = {
      {arm_, QKeySequence(Qt::Key_F5)}, {start_, QKeySequence(Qt::Key_F6)}, {stop_, QKeySequence(Qt::Key_F7)}};
  const QString what[] = {tr("Arm: enable the drives, hold the start pose"), tr("Start the trial"),
                          tr("Stop: ramp the torque down and end the trial")};
  for (std::size_t i = 0; i < 3; ++i) {
    auto* sc = new QShortcut(keys[i].second, this);
    sc->setContext(Qt::ApplicationShortcut);
    QPushButton* b = keys[i].first;
    connect(sc, &QShortcut::activated, b, [b] {
      if (b->isEnabled()) b->click();
    });
    b->setToolTip(QStringLiteral("%1 (%2)").arg(what[i], keys[i].second.toString(QKeySequence::NativeText)));
  }
  reset_->setToolTip(tr("Reset after an E-stop or a trip (the reason stays in the Status panel)"));
  for (auto* b : {arm_, start_, stop_, reset_}) buttons->addWidget(b);
  layout->addLayout(buttons);

  error_ = new QLabel(this);
  error_->setWordWrap(true);
  error_->setStyleSheet(QStringLiteral("color: #b00020;"));
  layout->addWidget(error_);
  // As narrow as the side panel: the selectors show what fits and their lists show it all.
  for (QComboBox* box : {rig_, law_, mode_}) {
    box->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
    box->setMinimumContentsLength(16);
  }
  // Only as tall as its controls: the side panel's tabs below it get the rest.
  setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Maximum);

  connect(arm_, &QPushButton::clicked, this, [this] {
    if (arm_guard_)
      if (auto why = arm_guard_()) return show(why->toStdString());
    show(engine_.arm());
  });
  connect(rig_, QOverload<int>::of(&QComboBox::activated), this, [this](int index) { Q_EMIT rigRequested(index); });
  connect(start_, &QPushButton::clicked, this, [this] {
    // A trip while armed (a joint past its limit, a sensor, the bus) is said here, not left to the
    // Status tab: Start is refused with the reason.
    const EngineStatus st = engine_.status();
    if (st.state == EngineState::Faulted && st.last_trip)
      return show(tr("Start refused: the engine stopped while armed: %1. Find the cause, Reset, then Arm again.")
                      .arg(describeTrip(*st.last_trip))
                      .toStdString());
    show(engine_.start());
  });
  connect(stop_, &QPushButton::clicked, this, [this] { show(engine_.stop()); });
  connect(reset_, &QPushButton::clicked, this, [this] { show(engine_.reset()); });
  connect(law_, QOverload<int>::of(&QComboBox::activated), this, [this](int) {
    const auto law = static_cast<PositionLaw>(law_->currentData().toInt());
    for (Joint j : kAllJoints) {
      const auto why = engine_.setPositionLaw(j, law);
      if (why) return show(why);
    }
    show(std::nullopt);
  });
  connect(friction_, &QCheckBox::toggled, this, [this](bool) { applyFriction(); });
  connect(friction_gain_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this,
          [this](double) { applyFriction(); });
  connect(mode_, QOverload<int>::of(&QComboBox::activated), this, [this](int) {
    const auto why = engine_.setMode(static_cast<ControlMode>(mode_->currentData().toInt()));
    if (why) mode_->setCurrentIndex(static_cast<int>(engine_.acceptedConfig().mode));  // the old mode stays
    show(why);
  });
  refresh();
}

void ControlPanel::show(const std::optional<std::string>& refusal) {
  error_->setText(refusal ? QString::fromStdString(*refusal) : QString());
  if (refusal) Q_EMIT errorShown(error_->text());
}

QString ControlPanel::lastError() const { return error_->text(); }

void ControlPanel::showFrictionFromEngine() {
  const FrictionCompensation& f = engine_.acceptedConfig().axes[0].friction;
  const QSignalBlocker b1(friction_), b2(friction_gain_);
  friction_->setChecked(f.enabled);
  friction_gain_->setValue(f.gain);
}

void ControlPanel::applyFriction() {
  for (Joint j : kAllJoints) {
    FrictionCompensation c = engine_.acceptedConfig().axes[jointIndex(j)].friction;
    c.enabled = friction_->isChecked();
    c.gain = friction_gain_->value();
    if (auto why = engine_.setFrictionCompensation(j, c)) {
      showFrictionFromEngine();
      return show(why);
    }
  }
  show(std::nullopt);
}

void ControlPanel::setLengthS(double s) { length_->setValue(s); }

double ControlPanel::trialTimeS() const {
  if (!running_since_cycle_) return 0.0;
  return static_cast<double>(last_cycle_ - *running_since_cycle_) * engine_.periodS();
}

void ControlPanel::refresh() {
  const EngineStatus st = engine_.status();
  const EngineState s = st.state;
  last_cycle_ = st.cycle;
  // A trip or an E-stop is said where the operator's hands are, with what to do; it stays until Reset.
  if (s == EngineState::Faulted && st.last_trip && st.last_trip->cycle != shown_trip_cycle_) {
    shown_trip_cycle_ = st.last_trip->cycle;
    show(tr("Stopped: %1. Find the cause, then Reset.").arg(describeTrip(*st.last_trip)).toStdString());
  }
  if (s == EngineState::Running) {
    if (!running_since_cycle_) running_since_cycle_ = st.cycle;
    const double t = trialTimeS();
    const double planned = length_->value();
    progress_->setText(planned > 0.0 ? tr("%1 s of %2 s").arg(t, 0, 'f', 0).arg(planned, 0, 'f', 0)
                                     : tr("%1 s").arg(t, 0, 'f', 0));
    if (planned > 0.0 && t >= planned && !length_stop_sent_) {
      length_stop_sent_ = true;
      Q_EMIT lengthReached();
      show(length_stop_ ? length_stop_() : engine_.stop());
    }
  } else if (s != EngineState::Stopping) {
    running_since_cycle_.reset();
    length_stop_sent_ = false;
    progress_->setText(tr("-"));
  }
  arm_->setEnabled(s == EngineState::Idle);
  start_->setEnabled(s == EngineState::Armed);
  stop_->setEnabled(s == EngineState::Armed || s == EngineState::Running);
  reset_->setEnabled(s == EngineState::Faulted);
}

void ControlPanel::setRigChoice(int index, const QString& description) {
  const QSignalBlocker block(rig_);
  rig_->setCurrentIndex(index);
  rig_->setToolTip(tr("Rig: %1").arg(description));
}

}  // namespace rrf::gui
