// Eq. 10's floor derived from the reference (speed_limit_law.hpp, Engine front end): the scan of the
// reference, the derivation per axis, the refusal of an infeasible reference, and the physics it is
// for: a feasible reference is tracked without the speed limiter cutting the torque.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "reference/profile_csv.hpp"
#include "support/engine_fixture.hpp"
#include "trial/trial_comparison.hpp"

namespace rrf {
namespace {

using test::armAndStart;
using test::drainSamples;
using test::makeTwinEngine;

std::shared_ptr<const Reference> fukuchiAnkle() {
  const GaitProfile p = loadGaitProfileCsv(
      RRF_RESOURCES_DIR "/profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv",
      parseColumnMapping("pct=pct_gait_cycle,stride=0.864,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms"));
  return p.joint(Joint::Ankle);
}

// The twin's ankle: gear 8 x belt 3 (distal and proximal pulleys of equal radius).
constexpr double kAnkleMotorPerJoint = 24.0;
const double kMargin = SpeedLimitGains{}.floor_margin;

TEST(SpeedLimitFloor, SinePeakVelocityIsTheAnalyticOne) {
  const SineParams p = paperSine();
  const double analytic = p.amplitude_rad * 2.0 * std::numbers::pi * p.frequency_hz;
  EXPECT_NEAR(referencePeakVelocityRadS(SineReference(p)), analytic, 1e-12 * analytic);
  const SineParams other{0.1, 3.0, 0.2};
  EXPECT_NEAR(referencePeakVelocityRadS(SineReference(other)), 0.1 * 2.0 * std::numbers::pi * 3.0, 1e-12);
}

TEST(SpeedLimitFloor, ProfilePeakVelocityMatchesADenseScanOfItsSpline) {
  const auto r = fukuchiAnkle();
  const double peak = referencePeakVelocityRadS(*r);
  double dense = 0.0;  // ten times the engine's resolution
  for (int k = 0; k <= 200000; ++k) dense = std::max(dense, std::abs(r->at(0.864 * k / 200000.0).velocity_rad_s));
  EXPECT_GT(peak, 1.0);  // a running ankle: several rad/s
  EXPECT_LE(peak, dense);
  EXPECT_NEAR(peak, dense, 1e-4 * dense);
}

TEST(SpeedLimitFloor, TheEngineDerivesEveryLawsFloorFromTheReferenceAndTheRig) {
  auto t = makeTwinEngine(test::sineAnkleConfig());
  const double peak = referencePeakVelocityRadS(SineReference(paperSine()));
  EXPECT_DOUBLE_EQ(t.twin->motorTurnsPerJointTurn(Joint::Ankle), kAnkleMotorPerJoint);
  EXPECT_DOUBLE_EQ(t.twin->motorTurnsPerJointTurn(Joint::Mtp), 12.0 * 1.5);
  const AxisConfig& a = t.engine->acceptedConfig().axes[0];
  for (const SpeedLimitGains* g : {&a.pid.speed, &a.adaptive.speed, &a.torque.speed}) {
    EXPECT_DOUBLE_EQ(g->reference_peak_velocity_rad_s, peak);
    EXPECT_DOUBLE_EQ(g->motor_turns_per_joint_turn, kAnkleMotorPerJoint);
    EXPECT_DOUBLE_EQ(g->min_motor_rad_s, kMargin * peak * kAnkleMotorPerJoint);
  }
  // An axis without a reference keeps the standstill floor.
  EXPECT_DOUBLE_EQ(t.engine->acceptedConfig().axes[1].pid.speed.min_motor_rad_s, kStandstillSpeedFloorMotorRadS);

  // New gains carry their own floor (the presets' 150): the engine puts the derived one back.
  PidGains g = pidFromPaper();
  g.speed.min_motor_rad_s = 150.0;
  g.speed.floor_margin = 1.5;
  ASSERT_FALSE(t.engine->setPidGains(Joint::Ankle, g).has_value());
  EXPECT_DOUBLE_EQ(t.engine->acceptedConfig().axes[0].pid.speed.min_motor_rad_s, 1.5 * peak * kAnkleMotorPerJoint);

  // A new reference moves the floor, and the loop sends it.
  ASSERT_FALSE(t.engine->setReference(Joint::Ankle, std::make_shared<SineReference>(SineParams{0.2, 2.0})).has_value());
  const double peak2 = 0.2 * 2.0 * std::numbers::pi * 2.0;
  EXPECT_NEAR(t.engine->acceptedConfig().axes[0].pid.speed.min_motor_rad_s, 1.5 * peak2 * kAnkleMotorPerJoint, 1e-9);
  EXPECT_NEAR(t.engine->acceptedConfig().axes[0].adaptive.speed.min_motor_rad_s, kMargin * peak2 * kAnkleMotorPerJoint,
              1e-9);
  armAndStart(*t.engine);
  t.engine->runCycles(200);
  const auto s = drainSamples(*t.engine);
  ASSERT_FALSE(s.empty());
  EXPECT_NEAR(s.back().axes[0].speed_limit_motor_rad_s, 1.5 * peak2 * kAnkleMotorPerJoint, 1e-9);
}

TEST(SpeedLimitFloor, AnInfeasibleReferenceIsRefusedSayingWhichJointAndWhatItNeeds) {
  // 25 deg at 5 Hz: 13.7 rad/s x 24 = 329 motor rad/s, above the rated 314.
  const SineParams fast{paperSine().amplitude_rad, 5.0};
  char needs[64];
  std::snprintf(needs, sizeof needs, "needs %.0f motor rad/s", 13.7078 * kAnkleMotorPerJoint);
  EngineConfig c = test::sineAnkleConfig();
  c.axes[0].reference = std::make_shared<SineReference>(fast);
  try {
    makeTwinEngine(c);
    FAIL() << "an infeasible reference was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string why = e.what();
    EXPECT_NE(why.find("ankle"), std::string::npos) << why;
    EXPECT_NE(why.find("infeasible"), std::string::npos) << why;
    EXPECT_NE(why.find("13.71 rad/s"), std::string::npos) << why;
    EXPECT_NE(why.find(needs), std::string::npos) << why;
    EXPECT_NE(why.find("314 rad/s"), std::string::npos) << why;
  }

  auto t = makeTwinEngine(test::sineAnkleConfig());
  const EngineConfig before = t.engine->acceptedConfig();
  const auto refused = t.engine->setReference(Joint::Ankle, std::make_shared<SineReference>(fast));
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(refused->rfind("ankle: ", 0), 0u) << *refused;
  EXPECT_EQ(t.engine->acceptedConfig().axes[0].reference, before.axes[0].reference);  // the old one stays
  EXPECT_EQ(t.engine->acceptedConfig().axes[0].pid.speed.min_motor_rad_s, before.axes[0].pid.speed.min_motor_rad_s);

  // Gains whose ceiling is below what the accepted reference needs are refused too.
  PidGains low = pidFromPaper();
  low.speed.min_motor_rad_s = 50.0;
  low.speed.max_motor_rad_s = 70.0;  // below the paper sine's 76 rad/s
  const auto why = t.engine->setPidGains(Joint::Ankle, low);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("infeasible"), std::string::npos) << *why;
}

struct FloorRun {
  std::vector<EngineSample> samples;
  TrialMetrics metrics;
};

// The twin with the ratio the engine derives the floor from scaled, so that the floor comes out at a
// chosen value: how the old fixed floor (150 motor rad/s, below what a profile needs) is reproduced.
// Everything else, the physics included, is the twin's.
class FloorOverrideRig final : public RigIo {
 public:
  FloorOverrideRig(std::unique_ptr<TwinRigIo> twin, double ratio_scale) : twin_(std::move(twin)), scale_(ratio_scale) {}
  void read(RigReading& out) noexcept override { twin_->read(out); }
  void write(const RigCommand& cmd) noexcept override { twin_->write(cmd); }
  double transmissionRatio(Joint j) const noexcept override { return twin_->transmissionRatio(j); }
  double motorTurnsPerJointTurn(Joint j) const noexcept override { return scale_ * twin_->motorTurnsPerJointTurn(j); }
  const char* describe() const noexcept override { return "twin with a scaled floor"; }

 private:
  std::unique_ptr<TwinRigIo> twin_;
  double scale_;
};

// A trial like rrf-trial's (seed 1, steady window from 5 s); floor_motor_rad_s > 0 forces that floor.
FloorRun runTrial(const EngineConfig& c, double duration_s, double floor_motor_rad_s = 0.0) {
  auto twin = std::make_unique<TwinRigIo>(RigTwinParams{}, 1, 1.0 / c.rate_hz);
  std::unique_ptr<RigIo> io = std::move(twin);
  if (floor_motor_rad_s > 0.0) {
    const double need = referencePeakVelocityRadS(*c.axes[0].reference) * kAnkleMotorPerJoint;
    io = std::make_unique<FloorOverrideRig>(std::make_unique<TwinRigIo>(RigTwinParams{}, 1, 1.0 / c.rate_hz),
                                            floor_motor_rad_s / (kMargin * need));
  }
  Engine e(c, std::move(io), std::make_unique<SimulatedClock>());
  EXPECT_FALSE(e.bringUpRig());
  FloorRun r;
  armAndStart(e);
  const auto cycles = static_cast<std::uint64_t>(std::llround(duration_s * c.rate_hz));
  for (std::uint64_t done = 0; done < cycles; done += 1000) {
    e.runCycles(std::min<std::uint64_t>(1000, cycles - done));
    for (const EngineSample& s : drainSamples(e))
      if (s.state == EngineState::Running) r.samples.push_back(s);
  }
  r.metrics = computeTrialMetrics(r.samples, 5.0);
  return r;
}

// The physics the floor is for: on the shipped real profile (rrf-trial's profile run: 1 s ramp-in,
// steady window from 5 s) the limiter stays out of the tracking. The old fixed floor, 150 motor rad/s,
// sat below the 211 rad/s this profile needs, and the limiter cut the torque in several per cent of
// the steady window.
TEST(SpeedLimitFloor, OnTheRealAnkleProfileTheLimiterStaysOutOfTheSteadyWindow) {
  for (PositionLaw law : {PositionLaw::Pid, PositionLaw::Adaptive}) {
    EngineConfig c = test::sineAnkleConfig(law);
    c.axes[0].reference = fukuchiAnkle();
    c.ramp_in_s = 1.0;
    const FloorRun r = runTrial(c, 30.0);
    const double share = r.metrics.joints[0].speed_limited_fraction;
    EXPECT_LT(share, 0.005) << lawName(law);
    EXPECT_EQ(r.metrics.speed_limited_fraction, share) << lawName(law);  // one joint: the trial's share is its
    const FloorRun before = runTrial(c, 30.0, 150.0);
    EXPECT_NEAR(before.samples.back().axes[0].speed_limit_motor_rad_s, 150.0, 1e-9);
    EXPECT_GT(before.metrics.joints[0].speed_limited_fraction, 0.02) << lawName(law);  // the measure sees it
    std::printf(
        "[ measured ] %s on the Fukuchi ankle, 30 s, seed 1 (peak %.3f rad/s): floor %.1f rad/s: RMSE %.4f "
        "deg, speed limiter %.3f %% of the steady window; old floor 150 rad/s: %.4f deg, %.3f %%\n",
        lawName(law), referencePeakVelocityRadS(*c.axes[0].reference), r.samples.back().axes[0].speed_limit_motor_rad_s,
        radToDeg(r.metrics.joints[0].metrics.steady_rmse_rad), 100.0 * share,
        radToDeg(before.metrics.joints[0].metrics.steady_rmse_rad),
        100.0 * before.metrics.joints[0].speed_limited_fraction);
  }
}

// And on the paper's sine nothing changes. After the start (the sine starts at its peak velocity from
// rest: a transient that is the same with either floor) neither law meets the limiter, with the derived
// floor (2 x 76 = 152 rad/s) or the old fixed one (150 rad/s): the PID's joint angles are bit-identical,
// and the adaptive law's RMSE may move by at most 0.5 % (measured: equal to 4 digits).
TEST(SpeedLimitFloor, OnThePaperSineTheDerivedFloorChangesNothing) {
  for (PositionLaw law : {PositionLaw::Pid, PositionLaw::Adaptive}) {
    EngineConfig c = test::sineAnkleConfig(law);
    c.ramp_in_s = 0.0;  // rrf-trial's sine run
    const FloorRun a = runTrial(c, 30.0);
    const FloorRun b = runTrial(c, 30.0, 150.0);
    ASSERT_EQ(a.samples.size(), b.samples.size());
    EXPECT_NEAR(b.samples.back().axes[0].speed_limit_motor_rad_s, 150.0, 1e-9);
    std::size_t limited_old = 0, differ = 0;
    for (std::size_t k = 0; k < a.samples.size(); ++k) {
      if (b.samples[k].t_s >= 0.1) limited_old += b.samples[k].axes[0].speed_limited != 0 ? 1u : 0u;
      differ += a.samples[k].axes[0].joint_angle_rad != b.samples[k].axes[0].joint_angle_rad ? 1u : 0u;
    }
    EXPECT_EQ(limited_old, 0u) << lawName(law);
    const double rmse = a.metrics.joints[0].metrics.steady_rmse_rad;
    const double rmse_old = b.metrics.joints[0].metrics.steady_rmse_rad;
    if (law == PositionLaw::Pid) {
      EXPECT_EQ(a.metrics.joints[0].speed_limited_fraction, 0.0);
      EXPECT_EQ(differ, 0u);
      EXPECT_EQ(rmse, rmse_old);
    } else {
      EXPECT_LT(a.metrics.joints[0].speed_limited_fraction, 0.005);
      EXPECT_NEAR(rmse, rmse_old, 0.005 * rmse_old);
    }
    std::printf(
        "[ measured ] %s on the paper sine, 30 s, seed 1: floor %.1f rad/s: RMSE %.4f deg, limiter %.3f %%; "
        "floor 150 rad/s: %.4f deg, %.3f %%\n",
        lawName(law), a.samples.back().axes[0].speed_limit_motor_rad_s, radToDeg(rmse),
        100.0 * a.metrics.joints[0].speed_limited_fraction, radToDeg(rmse_old),
        100.0 * b.metrics.joints[0].speed_limited_fraction);
  }
}

}  // namespace
}  // namespace rrf
