// Every fault the CAN rig must detect (hw/cia402/README.md, "Faults"), end to end through rrf::Engine on
// the CAN path with the simulated drives: the trip cause is IoFault, its detail decodes to the right
// text, the torque commands are 0 afterwards (in the engine's samples and in the RPDOs on the wire),
// and the trip comes at most 3 cycles after the fault became detectable (a deadline that is in time,
// such as the heartbeat timeout or the stale-feedback limit, has expired).
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "../canopen/canopen_test_util.hpp"
#include "canopen/emcy.hpp"
#include "virtual_rig_fixture.hpp"

namespace rrf::hw::test {
namespace {

constexpr int kMaxCyclesToTrip = 3;

EngineConfig bothAxes() {
  EngineConfig c = rrf::test::sineAnkleConfig(PositionLaw::Pid);
  c.axes[1].enabled = true;
  c.axes[1].reference = std::make_shared<SineReference>(paperSine());
  return c;
}

struct Running {
  CanEngine e;
};

// A running trial on the CAN path, 300 cycles in, the sniffer drained.
CanEngine runningTrial(const VirtualRigOptions& o = {}) {
  CanEngine e = makeCanEngine(bothAxes(), 1, RigTwinParams{}, o);
  rrf::test::armAndStart(*e.engine);
  e.engine->runCycles(300);
  EXPECT_EQ(e.engine->status().state, EngineState::Running);
  EXPECT_TRUE(e.rig.rig->drive(Joint::Ankle).torquePermitted());
  sniff(*e.rig.hub);
  rrf::test::drainSamples(*e.engine);
  return e;
}

struct TripResult {
  std::uint64_t trip_cycle = 0;
  std::uint32_t detail = 0;
  std::string text;
};

// Runs until the engine trips (at most max cycles); then 20 more cycles, checking that every torque
// command after the trip is 0 in the samples and on the wire.
TripResult runToTrip(CanEngine& e, int max = 400) {
  TripResult out;
  for (int k = 0; k < max && !e.engine->status().last_trip; ++k) e.engine->runCycles(1);
  const auto trip = e.engine->status().last_trip;
  EXPECT_TRUE(trip.has_value()) << "no trip";
  if (!trip) return out;
  EXPECT_EQ(trip->cause, TripCause::IoFault);
  out.trip_cycle = trip->cycle;
  // Engine::status().last_trip does not carry the detail (yet); the trip event does.
  for (const EngineEvent& ev : rrf::test::drainEvents(*e.engine))
    if (ev.kind == EventKind::Trip) out.detail = ev.trip.detail;
  out.text = describeIoFault(out.detail);
  rrf::test::drainSamples(*e.engine);
  sniff(*e.rig.hub);
  e.engine->runCycles(20);
  for (const EngineSample& s : rrf::test::drainSamples(*e.engine))
    for (const AxisSample& a : s.axes) EXPECT_EQ(a.torque_cmd_Nm, 0.0) << "cycle " << s.cycle;
  int rpdos = 0;
  for (const CanFrame& f : sniff(*e.rig.hub)) {
    if (f.id != 0x202 && f.id != 0x203) continue;
    ++rpdos;
    EXPECT_EQ(f.data[2] | f.data[3], 0) << "torque on the wire after the trip: " << str(f);
    EXPECT_EQ(f.data[0] & 0x0Fu, 0u) << "drive not disabled after the trip: " << str(f);
  }
  EXPECT_GT(e.engine->status().state == EngineState::Faulted ? 1 : 0, 0);
  std::printf("trip at cycle %llu: %s\n", static_cast<unsigned long long>(out.trip_cycle), out.text.c_str());
  (void)rpdos;
  return out;
}

std::uint64_t engineCycle(const CanEngine& e) { return e.engine->status().cycle; }

TEST(CanRigFaults, HeartbeatLoss) {
  CanEngine e = runningTrial();
  e.rig.drives[0]->setHeartbeatSilent(true);
  // The consumer times out heartbeat_timeout_ms after the last heartbeat the master received: 3 drive
  // heartbeats (20 ms) + the jitter allowance at 1 kHz (comm_deadlines.hpp).
  const std::int64_t last_hb_ns = e.rig.rig->master().node(0).last_hb_ns;
  const std::uint16_t timeout_ms = e.rig.rig->config().master.heartbeat_timeout_ms;
  EXPECT_EQ(timeout_ms, canopen::commDeadlinesFor(1e-3).heartbeat_timeout_ms);
  EXPECT_GE(timeout_ms, 60u);
  // The master's clock ran the bring-up before the engine's first cycle: its cycles lead the engine's.
  const std::uint64_t master_lead = e.rig.rig->cycle() - engineCycle(e);
  const TripResult t = runToTrip(e);
  const auto expiry_cycle =
      static_cast<std::uint64_t>((last_hb_ns + std::int64_t{timeout_ms} * 1'000'000) / 1'000'000) - master_lead;
  EXPECT_EQ(t.detail, packIoFault(IoFaultKind::HeartbeatLost, 2));
  EXPECT_EQ(t.text, "heartbeat of drive node 2 lost (drive powered off, cable, or node crashed)");
  EXPECT_GT(t.trip_cycle, expiry_cycle);
  EXPECT_LE(t.trip_cycle - expiry_cycle, static_cast<std::uint64_t>(kMaxCyclesToTrip));
  std::printf("heartbeat: %llu cycle(s) from the consumer timeout expiring to the trip\n",
              static_cast<unsigned long long>(t.trip_cycle - expiry_cycle));
}

TEST(CanRigFaults, EmergencyFromTheDrive) {
  CanEngine e = runningTrial();
  const std::uint64_t injected = engineCycle(e);
  e.rig.drives[1]->injectOverCurrent();  // acted on in the drive's next service
  const TripResult t = runToTrip(e);
  EXPECT_EQ(t.detail, packIoFault(IoFaultKind::Emergency, 0x2310));
  EXPECT_EQ(t.text, "drive emergency 0x2310: continuous over-current");
  EXPECT_LE(t.trip_cycle - injected, static_cast<std::uint64_t>(kMaxCyclesToTrip));
  std::printf("EMCY: %llu cycle(s) from injection to the trip\n",
              static_cast<unsigned long long>(t.trip_cycle - injected));
  const cia402::RigStatus s = e.rig.rig->status();
  EXPECT_EQ(s.drives[1].last_emcy_code, 0x2310);
  ASSERT_GE(s.recent_emcy_count, 1);
  EXPECT_EQ(s.recent_emcy[0].node, 3);
  EXPECT_EQ(s.recent_emcy[0].code, 0x2310);
}

TEST(CanRigFaults, BusOff) {
  CanEngine e = runningTrial();
  const std::uint64_t injected = engineCycle(e);
  e.rig.hub->setBusState(BusState::BusOff);
  const TripResult t = runToTrip(e);
  EXPECT_EQ(t.detail, packIoFault(IoFaultKind::BusOff));
  EXPECT_EQ(t.text, "CAN bus-off (wiring, termination or bitrate mismatch)");
  EXPECT_LE(t.trip_cycle - injected, static_cast<std::uint64_t>(kMaxCyclesToTrip));
  std::printf("bus-off: %llu cycle(s)\n", static_cast<unsigned long long>(t.trip_cycle - injected));
  EXPECT_EQ(e.rig.rig->status().bus_state, BusState::BusOff);
}

TEST(CanRigFaults, SdoTimeoutOfTheModeDisplayRead) {
  CanEngine e = makeCanEngine(bothAxes());
  // The ankle's SDO answers are lost from now on: the 0x6061 read after enabling times out, while the
  // engine is armed (it cannot start before the drive takes torque), and trips it.
  e.rig.hub->dropFrames(FrameMatch::exact(0x582));
  sniff(*e.rig.hub);
  ASSERT_FALSE(e.engine->arm().has_value());
  std::uint64_t sent_cycle = 0;
  for (int k = 0; k < 50 && sent_cycle == 0; ++k) {
    const std::uint64_t c = engineCycle(e);
    e.engine->runCycles(1);
    for (const CanFrame& f : sniff(*e.rig.hub))
      if (f.id == 0x602 && f.data[0] == 0x40 && f.data[1] == 0x61 && f.data[2] == 0x60) sent_cycle = c;
  }
  ASSERT_GT(sent_cycle, 0u);
  const TripResult t = runToTrip(e, 1000);
  const std::uint64_t expiry_cycle = sent_cycle + e.rig.rig->config().master.sdo_timeout_ms;  // 1 cycle = 1 ms
  EXPECT_EQ(t.detail, packIoFault(IoFaultKind::SdoTimeout, 2));
  EXPECT_EQ(t.text, "SDO request to drive node 2 timed out");
  EXPECT_GE(t.trip_cycle, expiry_cycle);
  EXPECT_LE(t.trip_cycle - expiry_cycle, static_cast<std::uint64_t>(kMaxCyclesToTrip));
  std::printf("SDO timeout: %llu cycle(s) from the timeout expiring\n",
              static_cast<unsigned long long>(t.trip_cycle - expiry_cycle));
}

TEST(CanRigFaults, DriveRebootMidRun) {
  CanEngine e = runningTrial();
  const std::uint64_t injected = engineCycle(e);
  e.rig.drives[0]->injectReboot();
  const TripResult t = runToTrip(e);
  EXPECT_EQ(t.detail, packIoFault(IoFaultKind::DriveRebooted, 2));
  EXPECT_EQ(t.text, "drive node 2 rebooted mid-run and lost its configuration");
  EXPECT_LE(t.trip_cycle - injected, static_cast<std::uint64_t>(kMaxCyclesToTrip));
  std::printf("reboot: %llu cycle(s)\n", static_cast<unsigned long long>(t.trip_cycle - injected));
  // After the stop, a re-bring-up restores the rig.
  e.rig.rig->requestBringUp();
  e.engine->runCycles(200);
  EXPECT_TRUE(e.rig.rig->ready()) << e.rig.rig->status().drives[0].reason.data();
}

TEST(CanRigFaults, NoDriveAtAll) {
  VirtualRigOptions o;
  o.with_drives = false;
  CanEngine e = makeCanEngine(bothAxes(), 1, RigTwinParams{}, o, false);
  const auto& mc = e.rig.rig->config().master;
  const auto failed = e.engine->bringUpRig();  // every reset try times out
  ASSERT_TRUE(failed.has_value());
  EXPECT_NE(failed->find("did not come up"), std::string::npos) << *failed;
  EXPECT_LE(e.rig.can_rig->bringUpS(), ((mc.nmt_reset_retries + 1u) * mc.boot_timeout_ms + 20u) * 1e-3);
  EXPECT_EQ(e.rig.rig->status().drives[0].fault_detail, packIoFault(IoFaultKind::NoDrive, 2));
  // Arming a rig whose drives are not up is refused with the rig's reason (it used to arm and trip).
  const auto refused = e.engine->arm();
  ASSERT_TRUE(refused.has_value());
  EXPECT_NE(refused->find("the rig is unconfigured, not active"), std::string::npos) << *refused;
  EXPECT_NE(refused->find("drive node 2 failed: no boot-up from drive node 2"), std::string::npos) << *refused;
  e.engine->runCycles(20);
  EXPECT_EQ(e.engine->status().state, EngineState::Idle);
  EXPECT_FALSE(e.engine->status().last_trip.has_value());
}

TEST(CanRigFaults, StartWaitsUntilTheDrivesTakeTorque) {
  CanEngine e = makeCanEngine(bothAxes());
  ASSERT_FALSE(e.engine->arm().has_value());
  e.engine->runCycles(1);
  ASSERT_EQ(e.engine->status().state, EngineState::Armed);
  // Enabling (0x0006, 0x0007, 0x000F) and the mode read take a few cycles: start is refused meanwhile.
  const auto early = e.engine->start();
  ASSERT_TRUE(early.has_value());
  EXPECT_NE(early->find("do not take torque yet"), std::string::npos) << *early;
  int cycles = 0;
  while (!e.rig.rig->torqueApplied() && cycles < 500) {
    e.engine->runCycles(1);
    ++cycles;
  }
  ASSERT_TRUE(e.rig.rig->torqueApplied());
  EXPECT_FALSE(e.engine->start().has_value());
}

TEST(CanRigFaults, StaleFeedback) {
  CanEngine e = runningTrial();
  const std::uint64_t injected = engineCycle(e);
  e.rig.hub->dropFrames(FrameMatch::exact(0x183));  // the MTP's TPDO1 stops
  // The limit is in time (stale_feedback_ms), not in cycles: no trip before it, a trip just after it.
  const std::uint16_t limit_ms = e.rig.rig->config().deadlines.stale_feedback_ms;
  EXPECT_EQ(limit_ms, canopen::commDeadlinesFor(1e-3).stale_feedback_ms);
  const TripResult t = runToTrip(e);
  EXPECT_EQ(t.detail, packIoFault(IoFaultKind::StaleFeedback, 3));
  EXPECT_EQ(t.text, "no fresh feedback (TPDO) from drive node 3 within the stale-feedback limit");
  EXPECT_GT(t.trip_cycle - injected, std::uint64_t{limit_ms});
  EXPECT_LE(t.trip_cycle - injected, std::uint64_t{limit_ms} + static_cast<std::uint64_t>(kMaxCyclesToTrip));
  EXPECT_NE(std::string(e.rig.rig->status().drives[1].reason.data()).find("limit " + std::to_string(limit_ms) + " ms"),
            std::string::npos)
      << e.rig.rig->status().drives[1].reason.data();
  std::printf("stale feedback: %llu cycle(s)\n", static_cast<unsigned long long>(t.trip_cycle - injected));
}

TEST(CanRigFaults, DriveFaultStateWithoutItsEmergency) {
  CanEngine e = runningTrial();
  e.rig.hub->dropFrames(FrameMatch::exact(0x082));  // the EMCY is lost: only the statusword tells
  const std::uint64_t injected = engineCycle(e);
  e.rig.drives[0]->injectOverCurrent();
  const TripResult t = runToTrip(e);
  EXPECT_EQ(t.detail, packIoFault(IoFaultKind::DriveFault, 0));
  EXPECT_EQ(t.text, "drive in Fault state (it sent no emergency code)");
  EXPECT_LE(t.trip_cycle - injected, static_cast<std::uint64_t>(kMaxCyclesToTrip));
  std::printf("drive Fault state: %llu cycle(s)\n", static_cast<unsigned long long>(t.trip_cycle - injected));
  EXPECT_EQ(e.rig.rig->status().drives[0].state, cia402::State::Fault);
}

TEST(CanRigFaults, ForeignEmergencyFrameOnTheBus) {
  // An EMCY that some other tool puts on the bus in the name of node 2 is acted on like the drive's own.
  CanEngine e = runningTrial();
  const std::uint64_t injected = engineCycle(e);
  canopen::Emergency em;
  em.node = 2;
  em.code = 0x4310;
  ASSERT_EQ(e.rig.hub->endpoint(kTestEp).send(canopen::encodeEmergency(em)), TxResult::Ok);
  const TripResult t = runToTrip(e);
  EXPECT_EQ(t.text, "drive emergency 0x4310: drive over-temperature");
  EXPECT_LE(t.trip_cycle - injected, static_cast<std::uint64_t>(kMaxCyclesToTrip));
}

}  // namespace
}  // namespace rrf::hw::test
