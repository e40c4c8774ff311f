// The same position trial through the engine on the in-process twin and on the CAN path (CanRigIo + two
// simulated drives on the virtual bus), same seed: both RMSEs, their difference against a tolerance
// derived from what the CAN path changes, and the added latency in cycles.
#include <gtest/gtest.h>

#include <cmath>

#include "virtual_rig_fixture.hpp"

namespace rrf::hw::test {
namespace {

struct TrialResult {
  double rmse_rad = 0.0;
  double ref_speed_rms_rad_s = 0.0;
};

// RMSE of the ankle's tracking error from `from_s` (after the ramp-in and, for the adaptive law, its
// adaptation's first seconds) to the end of `seconds` of running.
TrialResult runTrial(Engine& e, double seconds, double from_s) {
  rrf::test::armAndStart(e);
  const auto cycles = static_cast<std::uint64_t>(seconds * 1000.0);
  double se = 0.0, sv = 0.0;
  std::uint64_t n = 0;
  for (std::uint64_t done = 0; done < cycles; done += 1000) {
    e.runCycles(1000);
    for (const EngineSample& s : rrf::test::drainSamples(e)) {
      if (s.state != EngineState::Running || s.t_s < from_s) continue;
      se += s.axes[0].error_rad * s.axes[0].error_rad;
      sv += s.axes[0].ref_velocity_rad_s * s.axes[0].ref_velocity_rad_s;
      ++n;
    }
  }
  EXPECT_EQ(e.status().state, EngineState::Running) << "the trial must run to the end";
  EXPECT_GT(n, 0u);
  return TrialResult{std::sqrt(se / static_cast<double>(n)), std::sqrt(sv / static_cast<double>(n))};
}

void compare(PositionLaw law, const char* name) {
  EngineConfig c = rrf::test::sineAnkleConfig(law);
  // The adaptive case runs the former law (projection, no dead zone), whose command is a smooth function
  // of its inputs. The default law's dead zone switches adaptation on and off at a threshold of |z2|, so
  // the CAN path's 0.02 N m torque quantum changes its adaptation history by more than this test's
  // quantisation allowance, and its RMSE is sensitive to the loop delay itself (one more millisecond of
  // drive delay takes its sine RMSE from 0.379 to 0.309 deg: docs/digital-twin.md, "command delay").
  // This test is about the CAN path, so it uses the law whose response to a small change is small.
  if (law == PositionLaw::Adaptive)
    for (AxisConfig& a : c.axes) a.adaptive = withFiltersForRate(legacyAdaptiveFromPaper(), c.rate_hz);
  // The CAN rig idles through its drives' bring-up before the trial; its twins draw their seeded noise
  // every cycle meanwhile. The in-process twins idle the same number of cycles, so that all three
  // trials see the same noise realisation and differ only by what the CAN path changes.
  CanEngine can = makeCanEngine(c, 7);
  const std::uint64_t bring_up_cycles = can.engine->status().cycle;
  const TrialResult k = runTrial(*can.engine, 10.0, 1.0);
  auto twin = rrf::test::makeTwinEngine(c, 7);
  twin.engine->runCycles(bring_up_cycles);
  const TrialResult t = runTrial(*twin.engine, 10.0, 1.0);
  // The twin with the CAN path's extra period of delay added to its drive command delay: what is left
  // between this and the CAN path is quantisation alone.
  RigTwinParams delayed;
  for (Joint j : kAllJoints) delayed.axis(j).drive.command_delay_s += 1e-3;
  auto twin_d = rrf::test::makeTwinEngine(c, 7, std::make_unique<SimulatedClock>(), delayed);
  twin_d.engine->runCycles(bring_up_cycles);
  const TrialResult td = runTrial(*twin_d.engine, 10.0, 1.0);
  std::printf("%s: RMSE twin + 1 ms delay %.4f deg\n", name, td.rmse_rad * 180.0 / M_PI);
  // What the CAN path changes, and the tracking error each change may add:
  //  - one more period T of measurement-to-actuation delay (the drive samples at SYNC before it applies
  //    the command). Its effect is a property of the law, not of the CAN code, so it is measured on the
  //    twin itself with T added to its drive command delay: delay_effect = |RMSE(twin + T) - RMSE(twin)|.
  //  - torque quantised to 1 per mille = 0.02 N m at the proximal pulley (error <= 0.01 N m) and the
  //    speed limit rounded up to whole rpm (never tighter than asked): allowed 10 % of the lag that one
  //    period means at the reference's speed, 0.1 x RMS(ref velocity) x T.
  const double T = 1e-3;
  const double quantisation = 0.1 * t.ref_speed_rms_rad_s * T;
  const double delay_effect = std::fabs(td.rmse_rad - t.rmse_rad);
  const double tolerance = delay_effect + quantisation;
  const double diff = std::fabs(k.rmse_rad - t.rmse_rad);
  const double residue = std::fabs(k.rmse_rad - td.rmse_rad);
  const double deg = 180.0 / M_PI;
  std::printf(
      "%s: RMSE twin %.4f deg, CAN %.4f deg, difference %.4f deg, tolerance %.4f deg (delay effect %.4f + "
      "quantisation %.4f); CAN vs twin + 1 ms: %.4f deg\n",
      name, t.rmse_rad * deg, k.rmse_rad * deg, diff * deg, tolerance * deg, delay_effect * deg, quantisation * deg,
      residue * deg);
  EXPECT_LE(diff, tolerance);
  EXPECT_LE(residue, quantisation) << "beyond the delay, the CAN path must add no more than quantisation";
  EXPECT_EQ(can.rig.rig->status().master.malformed_pdo, 0u);
  EXPECT_EQ(can.rig.rig->status().drives[0].stale_cycles, 0u);
}

TEST(CanRigEquivalence, PidSineTenSeconds) { compare(PositionLaw::Pid, "PID"); }
TEST(CanRigEquivalence, AdaptiveSineTenSeconds) { compare(PositionLaw::Adaptive, "adaptive"); }

// Cycles from a torque step written to the rig to the first change in the feedback, per path.
template <class Rig>
int stepLatency(Rig& rig, bool wait_enabled) {
  RigReading r;
  RigCommand c;
  c.axes[0].power_enabled = true;
  c.axes[0].speed_limit_motor_rad_s = 300.0;
  for (int k = 0; k < 300; ++k) {
    rig.read(r);
    rig.write(c);
  }
  (void)wait_enabled;
  rig.read(r);
  const double before = r.axes[0].actuator_torque_Nm;
  c.axes[0].torque_cmd_Nm = 5.0;
  rig.write(c);
  for (int k = 1; k < 20; ++k) {
    rig.read(r);
    if (std::fabs(r.axes[0].actuator_torque_Nm - before) > 0.5) return k;
    rig.write(c);
  }
  return -1;
}

TEST(CanRigEquivalence, AddedLatencyIsOneCycle) {
  RigTwinParams p = rrf::test::quietTwin();
  TwinRigIo twin(p, 3, 1e-3);
  VirtualRig v = makeVirtualRig(p, 3, 1000.0);
  const int twin_cycles = stepLatency(twin, false);
  const int can_cycles = stepLatency(*v.rig, true);
  ASSERT_TRUE(v.rig->drive(Joint::Ankle).torquePermitted());
  std::printf("torque step -> first feedback change: twin %d cycle(s), CAN %d cycle(s)\n", twin_cycles, can_cycles);
  EXPECT_EQ(twin_cycles, 1);
  EXPECT_EQ(can_cycles, twin_cycles + 1);
}

}  // namespace
}  // namespace rrf::hw::test
