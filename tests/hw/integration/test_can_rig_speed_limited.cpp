// The speed limiter's activity through the CAN path: the simulated drive's twin cuts the torque, the
// drive sets statusword bit 11 ("internal limit active"), its TPDO1 carries it, the master's
// Cia402Drive reads it into AxisReading::speed_limited and the engine's samples carry it.
#include <gtest/gtest.h>

#include <cmath>

#include "virtual_rig_fixture.hpp"

namespace rrf::hw::test {
namespace {

struct Recorded {
  std::vector<EngineSample> samples;
  std::vector<bool> drive_bit;  // the ankle drive's statusword bit 11 after each cycle
};

Recorded runOnCan(const EngineConfig& c, double seconds) {
  CanEngine e = makeCanEngine(c);
  Recorded r;
  rrf::test::armAndStart(*e.engine);
  rrf::test::drainSamples(*e.engine);
  const auto cycles = static_cast<std::uint64_t>(seconds * c.rate_hz);
  for (std::uint64_t k = 0; k < cycles; ++k) {
    e.engine->runCycles(1);
    r.drive_bit.push_back((e.rig.drives[0]->statusword() & cia402::statusword::kInternalLimit) != 0);
    for (const EngineSample& s : rrf::test::drainSamples(*e.engine)) r.samples.push_back(s);
  }
  EXPECT_EQ(e.engine->status().state, EngineState::Running);
  EXPECT_DOUBLE_EQ(e.rig.rig->motorTurnsPerJointTurn(Joint::Ankle), 24.0);  // gear 8 x transmission 3
  EXPECT_DOUBLE_EQ(e.rig.rig->motorTurnsPerJointTurn(Joint::Mtp), 18.0);    // gear 12 x transmission 1.5
  return r;
}

TEST(CanRigSpeedLimited, TheDrivesInternalLimitBitReachesTheEnginesSamples) {
  // Floor exactly at the sine's need (margin 1): the regulator, which cuts a little below its limit,
  // bites around the velocity peaks.
  EngineConfig c = rrf::test::sineAnkleConfig();
  c.axes[0].pid.speed.floor_margin = 1.0;
  const Recorded r = runOnCan(c, 4.0);
  ASSERT_EQ(r.samples.size(), r.drive_bit.size());
  const double peak = referencePeakVelocityRadS(SineReference(paperSine()));
  std::size_t limited = 0, mismatched = 0;
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    const AxisSample& a = r.samples[k].axes[0];
    // Not at the start: the sine starts at its peak velocity from rest, a transient of its own.
    if (a.speed_limited == 0 || r.samples[k].state != EngineState::Running || r.samples[k].t_s < 0.1) continue;
    ++limited;
    EXPECT_GT(std::abs(a.ref_velocity_rad_s), 0.5 * peak) << k;  // only where the reference is fast
  }
  // Exactly the drive's bit, two cycles late: the drive sets it when its twin advances at the SYNC of
  // cycle k - 2, its TPDO1 leaves (sampled before that period's physics) at the SYNC of cycle k - 1, and
  // the master reads it at the start of cycle k.
  for (std::size_t k = 2; k < r.samples.size(); ++k)
    mismatched += (r.samples[k].axes[0].speed_limited != 0) != r.drive_bit[k - 2] ? 1u : 0u;
  EXPECT_GT(limited, r.samples.size() / 50) << "the limiter never showed";
  EXPECT_EQ(mismatched, 0u);
}

TEST(CanRigSpeedLimited, WithTheDerivedFloorTheSineRunsWithoutTheLimiter) {
  const Recorded r = runOnCan(rrf::test::sineAnkleConfig(), 4.0);
  std::size_t limited = 0;
  for (const EngineSample& s : r.samples)
    if (s.state == EngineState::Running && s.t_s >= 0.1) limited += s.axes[0].speed_limited != 0 ? 1u : 0u;
  EXPECT_EQ(limited, 0u);
}

}  // namespace
}  // namespace rrf::hw::test
