#include "panels/rig_status_panel.hpp"

#include <QHeaderView>
#include <QLabel>
#include <QTableWidget>
#include <QVBoxLayout>

#include "engine/io_fault.hpp"

namespace rrf::gui {

namespace {

using hw::cia402::DriveStatus;
using hw::cia402::RigStatus;

QString modeName(std::int8_t m) {
  switch (m) {
    case 10:
      return QStringLiteral("CST (10)");
    case 4:
      return QStringLiteral("PT (4)");
    case 0:
      return QStringLiteral("none");
    default:
      return QString::number(m);
  }
}

QString hex(std::uint32_t v, int width) {
  return QStringLiteral("0x") + QString::number(v, 16).toUpper().rightJustified(width, QLatin1Char('0'));
}

enum Column { kNode, kPhase, kNmt, kState, kMode, kTorque, kEmcy, kIdentity, kReason, kColumnCount };

}  // namespace

QString describeDrive(const DriveStatus& d) {
  QString s =
      QStringLiteral("node %1: %2, %3, %4")
          .arg(d.node)
          .arg(QString::fromUtf8(hw::canopen::bringUpPhaseName(d.phase)),
               d.nmt_known ? QString::fromUtf8(hw::canopen::nmtStateName(d.nmt)) : QStringLiteral("NMT unknown"),
               QString::fromUtf8(hw::cia402::stateName(d.state)));
  if (d.fault_detail != 0) s += QStringLiteral(" - ") + QString::fromStdString(describeIoFault(d.fault_detail));
  return s;
}

QString describeBus(const RigStatus& s) {
  return QStringLiteral(
             "bus %1 | load of what the drives send each cycle %2 % nominal, %3 % worst case | frames last cycle tx %4 "
             "rx %5 | "
             "tx %6 (busy %7, failed %8), rx %9, error frames %10, bus-off %11 | malformed/unexpected %12")
      .arg(QString::fromUtf8(hw::busStateName(s.bus_state)))
      .arg(100.0 * s.layout_load.nominal_fraction, 0, 'f', 1)
      .arg(100.0 * s.layout_load.worst_fraction, 0, 'f', 1)
      .arg(s.tx_frames_last_cycle)
      .arg(s.rx_frames_last_cycle)
      .arg(s.bus.tx_frames)
      .arg(s.bus.tx_busy)
      .arg(s.bus.tx_failed)
      .arg(s.bus.rx_frames)
      .arg(s.bus.error_frames)
      .arg(s.bus.bus_off_events)
      .arg(s.master.unknown_cob_id + s.master.malformed_pdo + s.master.unexpected_pdo + s.master.malformed_sdo +
           s.master.unexpected_sdo + s.master.malformed_other);
}

QString describeDeadlines(const RigStatus& s) {
  const auto& d = s.deadlines;
  return QStringLiteral(
             "deadlines (in time, from the %1 ms cycle): drives stop on no command for %2 ms (RPDO deadline); "
             "stale feedback trips after %3 ms; heartbeats every %4 ms, lost after %5 ms (master watching the "
             "drives) / %6 ms (drives watching the master); a real-time cycle may stall %7 ms")
      .arg(d.period_s * 1e3, 0, 'g', 4)
      .arg(d.rpdo_deadline_ms)
      .arg(d.stale_feedback_ms)
      .arg(d.master_heartbeat_ms)
      .arg(d.heartbeat_timeout_ms)
      .arg(d.drive_consumer_timeout_ms)
      .arg(d.max_stall_s * 1e3, 0, 'f', 0);
}

RigStatusPanel::RigStatusPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  rig_ = new QLabel(this);
  rig_->setObjectName(QStringLiteral("rigDescription"));
  rig_->setWordWrap(true);  // the side panel is narrower than a CAN rig's description
  bus_ = new QLabel(this);
  bus_->setObjectName(QStringLiteral("busStatus"));
  bus_->setWordWrap(true);
  bus_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  deadlines_ = new QLabel(this);
  deadlines_->setObjectName(QStringLiteral("deadlines"));
  deadlines_->setWordWrap(true);
  deadlines_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  drives_ = new QTableWidget(0, kColumnCount, this);
  drives_->setObjectName(QStringLiteral("driveTable"));
  drives_->setHorizontalHeaderLabels({tr("Node"), tr("Bring-up"), tr("NMT"), tr("CiA 402 state"),
                                      tr("Mode (req / drive)"), tr("Torque"), tr("Last emergency"), tr("Identity"),
                                      tr("Problem")});
  drives_->horizontalHeader()->setStretchLastSection(true);
  drives_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  drives_->setMinimumHeight(110);  // both drives' rows visible
  drives_->verticalHeader()->hide();
  drives_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  layout->addWidget(rig_);
  layout->addWidget(drives_, 1);
  layout->addWidget(bus_);
  layout->addWidget(deadlines_);
  setSource({}, tr("digital twin (in-process)"));
}

void RigStatusPanel::setSource(StatusSource source, const QString& rig_description) {
  source_ = std::move(source);
  rig_->setText(tr("Rig: %1").arg(rig_description));
  refresh();
}

QString RigStatusPanel::busText() const { return bus_->text(); }
QString RigStatusPanel::deadlinesText() const { return deadlines_->text(); }

void RigStatusPanel::refresh() {
  const std::optional<RigStatus> s = source_ ? source_() : std::nullopt;
  if (!s) {
    drives_->setRowCount(0);
    bus_->setText(tr("No CAN bus: the digital twin runs in-process."));
    deadlines_->clear();
    return;
  }
  drives_->setRowCount(s->drive_count);
  for (int row = 0; row < s->drive_count; ++row) {
    const DriveStatus& d = s->drives[static_cast<std::size_t>(row)];
    auto set = [&](int col, const QString& text) {
      auto* item = drives_->item(row, col);
      if (item == nullptr) {
        item = new QTableWidgetItem;
        drives_->setItem(row, col, item);
      }
      if (item->text() != text) item->setText(text);
    };
    set(kNode, QString::number(d.node));
    set(kPhase, QString::fromUtf8(hw::canopen::bringUpPhaseName(d.phase)));
    set(kNmt, d.nmt_known ? QString::fromUtf8(hw::canopen::nmtStateName(d.nmt)) : QStringLiteral("-"));
    set(kState, QString::fromUtf8(hw::cia402::stateName(d.state)) + QStringLiteral(" (") + hex(d.statusword, 4) +
                    QStringLiteral(")"));
    set(kMode, modeName(d.mode_requested) + QStringLiteral(" / ") +
                   (d.mode_verified ? modeName(d.mode_display) : QStringLiteral("not read")));
    set(kTorque, d.torque_permitted
                     ? QStringLiteral("%1 per mille, limit %2 rpm").arg(d.torque_cmd_permille).arg(d.speed_limit_rpm)
                     : tr("held at 0"));
    set(kEmcy, d.emcy_count == 0
                   ? tr("none")
                   : QStringLiteral("%1 %2 (%3 in all)")
                         .arg(hex(d.last_emcy_code, 4), QString::fromUtf8(emergencyCodeText(d.last_emcy_code)))
                         .arg(d.emcy_count));
    set(kIdentity, d.identity.vendor == 0 && d.identity.product == 0
                       ? QStringLiteral("-")
                       : QStringLiteral("vendor %1 product %2 rev %3 serial %4, rated %5 mN m")
                             .arg(hex(d.identity.vendor, 8), hex(d.identity.product, 8), hex(d.identity.revision, 8))
                             .arg(d.identity.serial)
                             .arg(d.identity.rated_torque_mNm));
    QString reason = QString::fromUtf8(d.reason.data(),
                                       static_cast<int>(qstrnlen(d.reason.data(), static_cast<uint>(d.reason.size()))));
    if (reason.isEmpty() && d.fault_detail != 0) reason = QString::fromStdString(describeIoFault(d.fault_detail));
    set(kReason, reason);
  }
  QString bus = describeBus(*s);
  if (s->bus_fault_detail != 0)
    bus += QStringLiteral(" | ") + QString::fromStdString(describeIoFault(s->bus_fault_detail));
  bus_->setText(s->ready ? tr("Drives ready. ") + bus : tr("Drives NOT ready. ") + bus);
  const QString deadlines = describeDeadlines(*s);
  if (deadlines_->text() != deadlines) deadlines_->setText(deadlines);
}

}  // namespace rrf::gui
