// The workbench on the digital twin over a virtual CAN bus (two simulated CiA 402 drives): the drives
// are brought up before the window opens (the rig's configure), the Rig panel shows their states and
// the bus load; Arm refuses a rig that did not come up, with the reason; a trial runs through the CAN
// path; a drive fault is shown decoded and reconnecting brings the drives back; the rig is switched in
// the running window, without a restart.
#include <gtest/gtest.h>

#include <QAction>
#include <QDir>
#include <QFile>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QTableWidget>
#include <QTest>

#include "canopen/comm_deadlines.hpp"
#include "engine/io_fault.hpp"
#include "panels/control_panel.hpp"
#include "panels/rig_status_panel.hpp"
#include "panels/status_panel.hpp"
#include "simdrive/sim_cia402_drive.hpp"
#include "simdrive/virtual_can_rig.hpp"
#include "window/main_window.hpp"

namespace rrf::gui {
namespace {

struct CanBench {
  explicit CanBench(bool with_drives = true)
      : session(options(with_drives)), window(session, QStringLiteral(RRF_RESOURCES_DIR)) {
    window.resize(1400, 900);
    window.show();
  }
  static SessionOptions options(bool with_drives) {
    SessionOptions o;
    o.realtime_thread = false;
    o.rig = hw::RigKind::VirtualCan;
    o.virtual_rig.with_drives = with_drives;
    return o;
  }
  void run(int cycles) {
    for (int done = 0; done < cycles; done += 33) {
      session.engine().runCycles(33);
      window.frame();
    }
  }
  QString cell(int row, int col) const {
    auto* item = window.rigStatusPanel()->drivesTable()->item(row, col);
    return item ? item->text() : QString();
  }
  WorkbenchSession session;
  MainWindow window;
};

TEST(WorkbenchCanRig, ARigThatDidNotComeUpIsKeptAndArmSaysWhy) {
  CanBench b(false);  // nobody answers on the bus
  ASSERT_NE(b.session.canRig(), nullptr);
  EXPECT_FALSE(b.session.canRig()->ready());
  EXPECT_NE(b.session.engine().io().lifecycleState(), RigLifecycle::Active);
  EXPECT_NE(b.session.bringUpFailure().find("did not come up"), std::string::npos) << b.session.bringUpFailure();
  bool logged = false;
  for (int i = 0; i < b.window.eventLog()->count(); ++i)
    logged = logged || b.window.eventLog()->item(i)->text().contains(QStringLiteral("did not come up"));
  EXPECT_TRUE(logged);
  QTest::mouseClick(b.window.controlPanel()->armButton(), Qt::LeftButton);
  b.run(33);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Idle);
  EXPECT_FALSE(b.window.controlPanel()->lastError().isEmpty());
  // Without the window's guard, the engine itself refuses, naming the rig's state.
  const auto refused = b.session.engine().arm();
  ASSERT_TRUE(refused.has_value());
  EXPECT_NE(refused->find("not active"), std::string::npos) << *refused;
}

TEST(WorkbenchCanRig, RigPanelShowsTheDrivesUpAndTheBusLoad) {
  CanBench b;
  ASSERT_NE(b.session.canRig(), nullptr);
  // The bring-up ran before the window opened: the drives are up at once.
  ASSERT_TRUE(b.session.canRig()->ready()) << b.session.bringUpFailure();
  EXPECT_EQ(b.session.engine().io().lifecycleState(), RigLifecycle::Active);
  b.run(33);
  QTableWidget* t = b.window.rigStatusPanel()->drivesTable();
  ASSERT_EQ(t->rowCount(), 2);
  EXPECT_EQ(b.cell(0, 0), QStringLiteral("2"));
  EXPECT_EQ(b.cell(1, 0), QStringLiteral("3"));
  EXPECT_EQ(b.cell(0, 2), QStringLiteral("operational"));
  EXPECT_NE(b.cell(0, 4).indexOf(QStringLiteral("CST (10)")), -1) << b.cell(0, 4).toStdString();
  // The bus load of the PDO layout: 649 us nominal / 785 us worst case of a 1 ms cycle at 1 Mbit/s.
  const QString bus = b.window.rigStatusPanel()->busText();
  EXPECT_NE(bus.indexOf(QStringLiteral("64.9 % nominal")), -1) << bus.toStdString();
  EXPECT_NE(bus.indexOf(QStringLiteral("78.5 % worst")), -1) << bus.toStdString();
  // The deadlines in ms, as the rig derived them from the 1 ms cycle.
  const QString deadlines = b.window.rigStatusPanel()->deadlinesText();
  const auto d = hw::canopen::commDeadlinesFor(1e-3);
  EXPECT_NE(deadlines.indexOf(QStringLiteral("no command for %1 ms").arg(d.rpdo_deadline_ms)), -1)
      << deadlines.toStdString();
  EXPECT_NE(deadlines.indexOf(QStringLiteral("stale feedback trips after %1 ms").arg(d.stale_feedback_ms)), -1)
      << deadlines.toStdString();
}

TEST(WorkbenchCanRig, ATrialRunsThroughTheDrivesAndAFaultIsShownDecoded) {
  CanBench b;
  ASSERT_TRUE(b.session.canRig()->ready());
  QTest::mouseClick(b.window.controlPanel()->armButton(), Qt::LeftButton);
  b.run(66);
  ASSERT_EQ(b.session.engine().status().state, EngineState::Armed)
      << b.window.controlPanel()->lastError().toStdString();
  QTest::mouseClick(b.window.controlPanel()->startButton(), Qt::LeftButton);
  b.run(1500);
  ASSERT_EQ(b.session.engine().status().state, EngineState::Running);
  EXPECT_NE(b.cell(0, 3).indexOf(QStringLiteral("operation enabled")), -1) << b.cell(0, 3).toStdString();
  EXPECT_NE(b.cell(0, 5).indexOf(QStringLiteral("per mille")), -1) << b.cell(0, 5).toStdString();
  EXPECT_GE(b.session.data().buffer(Joint::Ankle, PlotChannel::Angle).size(), 1500u);

  // The ankle drive reports an over-current: the trial trips with the decoded emergency.
  hw::cia402::CanRigIo* can = b.session.canRig();
  ASSERT_NE(can, nullptr);
  ASSERT_NE(b.session.virtualCanRig(), nullptr);
  b.session.virtualCanRig()->drive(Joint::Ankle).injectOverCurrent();
  b.run(99);
  const EngineStatus st = b.session.engine().status();
  ASSERT_EQ(st.state, EngineState::Faulted);
  ASSERT_TRUE(st.last_trip.has_value());
  EXPECT_EQ(st.last_trip->cause, TripCause::IoFault);
  const std::string why = describeIoFault(st.last_trip->detail);
  EXPECT_NE(why.find("0x2310"), std::string::npos) << why;
  // The Status panel's last trip and the Rig panel name it too.
  EXPECT_NE(b.window.statusPanel()->tripText().indexOf(QStringLiteral("0x2310")), -1)
      << b.window.statusPanel()->tripText().toStdString();
  bool shown = false;
  for (int col = 0; col < b.window.rigStatusPanel()->drivesTable()->columnCount(); ++col)
    shown = shown || b.cell(0, col).indexOf(QStringLiteral("2310")) != -1;
  EXPECT_TRUE(shown);

  // Reset, reconnect the drives (fault reset, reconfiguration), and they come back ready.
  QTest::mouseClick(b.window.controlPanel()->resetButton(), Qt::LeftButton);
  b.run(66);
  ASSERT_EQ(b.session.engine().status().state, EngineState::Idle);
  QAction* reconnect = b.window.findChild<QAction*>(QStringLiteral("action-reconnect-drives"));
  ASSERT_NE(reconnect, nullptr);
  reconnect->trigger();
  b.run(660);
  EXPECT_TRUE(b.session.canRig()->ready()) << b.window.rigStatusPanel()->busText().toStdString();
}

TEST(WorkbenchCanRig, RecordCanTrafficFromTheRigMenuWritesACandumpLog) {
  CanBench b;
  QAction* record = b.window.findChild<QAction*>(QStringLiteral("action-record-can-traffic"));
  ASSERT_NE(record, nullptr);
  ASSERT_TRUE(record->isEnabled());
  const QString file = QDir::temp().filePath(QStringLiteral("rrf-gui-can-traffic.log"));
  QFile::remove(file);
  b.window.setCanLogPathForTests(file);
  record->setChecked(true);
  // A bring-up while recording: the log has the SDO configuration as well as the cyclic traffic.
  QAction* reconnect = b.window.findChild<QAction*>(QStringLiteral("action-reconnect-drives"));
  ASSERT_NE(reconnect, nullptr);
  reconnect->trigger();
  b.run(330);
  record->setChecked(false);
  QFile f(file);
  ASSERT_TRUE(f.open(QIODevice::ReadOnly)) << file.toStdString();
  const QByteArray text = f.readAll();
  EXPECT_TRUE(text.startsWith("(")) << text.left(80).toStdString();
  EXPECT_TRUE(text.contains(" vcan0 080#"));  // SYNC
  EXPECT_TRUE(text.contains(" vcan0 602#"));  // SDO to the ankle drive during bring-up
  bool logged = false;
  for (int i = 0; i < b.window.eventLog()->count(); ++i)
    logged = logged || b.window.eventLog()->item(i)->text().contains(QStringLiteral("frames written to"));
  EXPECT_TRUE(logged);
}

TEST(WorkbenchCanRig, TheRigIsSwitchedInTheRunningWindowWithoutARestart) {
  CanBench b;
  MainWindow& w = b.window;
  ASSERT_NE(b.session.canRig(), nullptr);
  // To the in-process twin: no CAN rig behind the panels any more, and a trial runs on it.
  ASSERT_TRUE(w.switchRigTo(0));
  EXPECT_EQ(b.session.options().rig, hw::RigKind::Twin);
  EXPECT_EQ(b.session.canRig(), nullptr);
  EXPECT_EQ(b.session.trafficTap(), nullptr);
  EXPECT_TRUE(w.windowTitle().contains(QStringLiteral("in-process"))) << w.windowTitle().toStdString();
  QAction* record = w.findChild<QAction*>(QStringLiteral("action-record-can-traffic"));
  QAction* reconnect = w.findChild<QAction*>(QStringLiteral("action-reconnect-drives"));
  ASSERT_NE(record, nullptr);
  ASSERT_NE(reconnect, nullptr);
  EXPECT_FALSE(record->isEnabled());
  EXPECT_FALSE(reconnect->isEnabled());
  QTest::mouseClick(w.controlPanel()->armButton(), Qt::LeftButton);
  b.run(33);
  QTest::mouseClick(w.controlPanel()->startButton(), Qt::LeftButton);
  b.run(330);
  ASSERT_EQ(b.session.engine().status().state, EngineState::Running) << w.controlPanel()->lastError().toStdString();
  // Not during a trial: the running trial keeps its rig.
  EXPECT_FALSE(w.switchRigTo(1));
  EXPECT_EQ(b.session.options().rig, hw::RigKind::Twin);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Running);
  QTest::mouseClick(w.controlPanel()->stopButton(), Qt::LeftButton);
  for (int k = 0; k < 100 && b.session.engine().status().state != EngineState::Idle; ++k) b.run(33);
  ASSERT_EQ(b.session.engine().status().state, EngineState::Idle);

  // A rig that cannot be built leaves the one that runs.
  EXPECT_FALSE(w.switchRigTo(2, QStringLiteral("rrfnosuchcan0")));
  EXPECT_EQ(b.session.options().rig, hw::RigKind::Twin);
  EXPECT_NE(w.lastWorkspaceMessage().indexOf(QStringLiteral("rrfnosuchcan0")), -1)
      << w.lastWorkspaceMessage().toStdString();

  // Back to the drives on the virtual bus: brought up, the Rig panel follows, and they run a trial.
  ASSERT_TRUE(w.switchRigTo(1)) << w.lastWorkspaceMessage().toStdString();
  ASSERT_NE(b.session.canRig(), nullptr);
  EXPECT_TRUE(b.session.canRig()->ready());
  EXPECT_TRUE(w.windowTitle().contains(QStringLiteral("virtual CAN"))) << w.windowTitle().toStdString();
  EXPECT_TRUE(record->isEnabled());
  EXPECT_TRUE(reconnect->isEnabled());
  b.run(33);
  EXPECT_EQ(b.cell(0, 2), QStringLiteral("operational"));
  QTest::mouseClick(w.controlPanel()->armButton(), Qt::LeftButton);
  b.run(66);
  QTest::mouseClick(w.controlPanel()->startButton(), Qt::LeftButton);
  b.run(660);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Running) << w.controlPanel()->lastError().toStdString();
  EXPECT_NE(b.cell(0, 3).indexOf(QStringLiteral("operation enabled")), -1) << b.cell(0, 3).toStdString();
}

}  // namespace
}  // namespace rrf::gui
