#include "panels/status_panel.hpp"

#include <QFormLayout>
#include <QLabel>
#include <QStringList>

#include "common/units.hpp"
#include "engine/io_fault.hpp"

namespace rrf::gui {

QString describeTrip(const TripRecord& t) {
  const QString where = QString::fromUtf8(jointName(t.joint).data(), static_cast<int>(jointName(t.joint).size()));
  QString values;
  switch (t.cause) {
    case TripCause::JointAngleLimit:
    case TripCause::TrackingError:
    case TripCause::SensorJump:
      values = QObject::tr("%1 deg (limit %2 deg)").arg(radToDeg(t.value), 0, 'f', 2).arg(radToDeg(t.limit), 0, 'f', 2);
      break;
    case TripCause::MotorSpeedLimit:
      values = QObject::tr("%1 rad/s (limit %2 rad/s)").arg(t.value, 0, 'f', 1).arg(t.limit, 0, 'f', 1);
      break;
    case TripCause::TorqueLimit:
      values = QObject::tr("%1 N m (limit %2 N m)").arg(t.value, 0, 'f', 2).arg(t.limit, 0, 'f', 2);
      break;
    case TripCause::SensorStuck:
      values = QObject::tr("stuck for %1 s (limit %2 s)").arg(t.value, 0, 'f', 2).arg(t.limit, 0, 'f', 2);
      break;
    case TripCause::Overrun:
      values = QObject::tr(
                   "the control cycle ran %1 ms late (limit %2 ms, the drives' command deadline): close "
                   "other programs, give the workbench real-time priority (docs/engine.md)")
                   .arg(t.value * 1e3, 0, 'f', 1)
                   .arg(t.limit * 1e3, 0, 'f', 1);
      break;
    case TripCause::TorqueChattering:
      values = QObject::tr(
                   "the command sat at the torque clamp %1 % of the window (limit %2 %) and swung from clamp "
                   "to clamp %3 times: a limit cycle, the gains are too high for the rig; lower them "
                   "(Gains panel) before the next trial")
                   .arg(100.0 * t.value, 0, 'f', 0)
                   .arg(100.0 * t.limit, 0, 'f', 0)
                   .arg(t.detail);
      break;
    case TripCause::IoFault:
      // The rig says why (a lost heartbeat, a drive's emergency decoded, bus-off...): see docs/rig-setup.md.
      if (t.detail != 0) values = QString::fromStdString(describeIoFault(t.detail));
      break;
    case TripCause::EStop:
    case TripCause::None:
      break;
  }
  return QObject::tr("%1 on the %2 at t = %3 s (cycle %4)%5")
      .arg(QString::fromUtf8(tripName(t.cause)), where)
      .arg(t.t_s, 0, 'f', 3)
      .arg(t.cycle)
      .arg(values.isEmpty() ? QString() : QStringLiteral(": ") + values);
}

StatusPanel::StatusPanel(Engine& engine, QWidget* parent) : QWidget(parent), engine_(engine) {
  auto* form = new QFormLayout(this);
  state_ = new QLabel(this);
  trip_ = new QLabel(this);
  trip_->setWordWrap(true);
  loop_ = new QLabel(this);
  loop_->setWordWrap(true);
  drops_ = new QLabel(this);
  rt_ = new QLabel(this);
  rt_->setWordWrap(true);
  form->addRow(tr("Engine"), state_);
  form->addRow(tr("Last trip"), trip_);
  form->addRow(tr("Loop"), loop_);
  form->addRow(tr("Dropped"), drops_);
  form->addRow(tr("Real-time"), rt_);
  overrun_warning_ = new QLabel(this);
  overrun_warning_->setObjectName(QStringLiteral("overrun-warning"));
  overrun_warning_->setWordWrap(true);
  overrun_warning_->setStyleSheet(QStringLiteral("color: #a05a00;"));
  overrun_warning_->hide();
  form->addRow(overrun_warning_);
  limiter_ = new QLabel(this);
  limiter_->setObjectName(QStringLiteral("speed-limiter"));
  limiter_->setWordWrap(true);
  form->addRow(tr("Speed limit"), limiter_);
  clock_.start();
  refresh();
}

QString StatusPanel::stateText() const { return state_->text(); }
QString StatusPanel::tripText() const { return trip_->text(); }
QString StatusPanel::speedLimiterText() const { return limiter_->text(); }
QString StatusPanel::overrunWarning() const {
  return overrun_warning_->isHidden() ? QString() : overrun_warning_->text();
}

void StatusPanel::refresh() {
  const EngineStatus s = engine_.status();
  state_->setText(
      QStringLiteral("%1, %2 mode").arg(QString::fromUtf8(stateName(s.state)), QString::fromUtf8(modeName(s.mode))));
  state_->setStyleSheet(s.state == EngineState::Faulted ? QStringLiteral("color: #b00020; font-weight: bold;")
                                                        : QString());
  trip_->setText(s.last_trip ? describeTrip(*s.last_trip) : tr("none"));
  const CycleStatsSnapshot c = engine_.cycleStats();
  // The overrun policy of this rig (docs/engine.md): counted only, or a trip beyond the drives' deadline.
  const double max_stall_s = engine_.acceptedConfig().supervisor.max_stall_s;
  const QString policy = max_stall_s > 0.0 ? tr("trips on a stall over %1 ms").arg(max_stall_s * 1e3, 0, 'f', 0)
                                           : tr("counted, never tripped on: the plant steps with the cycle");
  loop_->setText(tr("%1 Hz, latency p99 %2 us, compute p99 %3 us, overruns %4 (%5)")
                     .arg(1.0 / engine_.periodS(), 0, 'f', 0)
                     .arg(static_cast<double>(c.latency.p99_ns) / 1000.0, 0, 'f', 1)
                     .arg(static_cast<double>(c.compute.p99_ns) / 1000.0, 0, 'f', 1)
                     .arg(c.overruns)
                     .arg(policy));
  // Missed deadlines lately: said in words with what to do, whether this rig trips on them or not.
  const qint64 now_ms = clock_.elapsed();
  if (overrun_history_.empty() || now_ms - overrun_history_.back().first >= 1000)
    overrun_history_.emplace_back(now_ms, c.overruns);
  while (overrun_history_.size() > 1 && now_ms - overrun_history_.front().first > 10000) overrun_history_.pop_front();
  recent_overruns_ = c.overruns - std::min(c.overruns, overrun_history_.front().second);
  overrun_warning_->setVisible(recent_overruns_ > 0);
  if (recent_overruns_ > 0)
    overrun_warning_->setText(
        tr("%1 missed control deadlines in the last %2 s (the worst wake-up so far was %3 ms late). %4 Close other "
           "programs "
           "and see the real-time setup in docs/engine.md.")
            .arg(recent_overruns_)
            .arg(std::max<qint64>(1, (now_ms - overrun_history_.front().first + 500) / 1000))
            .arg(static_cast<double>(c.latency.max_ns) * 1e-6, 0, 'f', 1)
            .arg(max_stall_s > 0.0 ? tr("The trial trips if one stall exceeds %1 ms.").arg(max_stall_s * 1e3, 0, 'f', 0)
                                   : tr("On this rig the plant steps with the cycle, so the trial goes on.")));
  // The limiter's share of the running cycles in the last ten seconds, per joint.
  const SpeedLimiterCounts lc = engine_.speedLimiterCounts();
  if (limiter_history_.empty() || now_ms - limiter_history_.back().first >= 1000)
    limiter_history_.emplace_back(now_ms, lc);
  while (limiter_history_.size() > 1 && now_ms - limiter_history_.front().first > 10000) limiter_history_.pop_front();
  const SpeedLimiterCounts& then = limiter_history_.front().second;
  const qint64 window_s = std::max<qint64>(1, (now_ms - limiter_history_.front().first + 500) / 1000);
  QStringList lines;
  for (Joint j : kAllJoints) {
    const std::size_t i = jointIndex(j);
    if (!engine_.acceptedConfig().axes[i].enabled) continue;
    const std::uint64_t run = lc.running_cycles[i] - std::min(lc.running_cycles[i], then.running_cycles[i]);
    const std::uint64_t lim = lc.limited_cycles[i] - std::min(lc.limited_cycles[i], then.limited_cycles[i]);
    const QString share =
        run == 0 ? tr("- (not running)")
                 : QStringLiteral("%1 %").arg(100.0 * static_cast<double>(lim) / static_cast<double>(run), 0, 'f', 1);
    lines << tr("%1: speed limiter active %2 of the last %3 s")
                 .arg(QString::fromUtf8(jointName(j).data(), static_cast<int>(jointName(j).size())))
                 .arg(share)
                 .arg(window_s);
  }
  limiter_->setText(lines.join(QLatin1Char('\n')));
  drops_->setText(tr("%1 samples, %2 events").arg(s.samples_dropped).arg(s.events_dropped));
  const auto& rt = engine_.realtimeReport();
  rt_->setText(rt.warning.empty() ? (rt.fifo_ok ? tr("SCHED_FIFO") : tr("not running"))
                                  : QString::fromStdString(rt.warning));
  rt_->setStyleSheet(rt.warning.empty() ? QString() : QStringLiteral("color: #a05a00;"));
}

}  // namespace rrf::gui
