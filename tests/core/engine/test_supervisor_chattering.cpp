// Chattering at the torque clamp: the detector on synthetic commands, the supervisor's trip on the twin
// with gains that make the command bang-bang (K = 1e6 cmd/deg), and no trip on the normal trials, with
// the margin they keep (printed: build/dev/tests/rrf_core_tests --gtest_filter='SupervisorChattering.*').
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "chatter_trials.hpp"

namespace rrf {
namespace {

using test::armAndStart;
using test::drainEvents;
using test::makeTwinEngine;

constexpr double kDt = 1e-3;

// Feeds a command pattern for duration_s; returns the time of the first detection (or -1).
template <class F>
double firstDetection(TorqueChatterDetector& d, const TorqueChatterLimits& l, double duration_s, F command) {
  for (int i = 0; i * kDt < duration_s; ++i)
    if (d.update(l, command(i * kDt), 20.0, kDt)) return i * kDt;
  return -1.0;
}

TEST(SupervisorChattering, BangBangAtTheClampIsDetectedWithinAFewPeriods) {
  TorqueChatterDetector d;
  const TorqueChatterLimits l;
  // +-20 N m at 10 Hz: a reversal every 50 ms.
  const double at = firstDetection(d, l, 2.0, [](double t) { return std::sin(2 * M_PI * 10 * t) >= 0 ? 20.0 : -20.0; });
  ASSERT_GE(at, 0.0);
  EXPECT_LE(at, 0.2 + kDt);  // the 4th reversal comes at 0.2 s
  EXPECT_GE(d.state().reversals, l.min_reversals);
  EXPECT_GT(d.state().clamp_share, 0.99);
}

TEST(SupervisorChattering, OneSidedSaturationSmallChatterAndRareClampHitsAreNotChattering) {
  const TorqueChatterLimits l;
  {
    TorqueChatterDetector d;  // held at +20 N m for 3 s (a joint pressed against something)
    EXPECT_LT(firstDetection(d, l, 3.0, [](double) { return 20.0; }), 0.0);
    EXPECT_EQ(d.state().reversals, 0u);
    EXPECT_GT(d.state().clamp_share, 0.99);
  }
  {
    TorqueChatterDetector d;  // the sign term's chatter, far from the clamp
    EXPECT_LT(firstDetection(d, l, 3.0, [](double t) { return std::fmod(t, 0.002) < 0.001 ? 0.2 : -0.2; }), 0.0);
    EXPECT_EQ(d.state().clamp_share, 0.0);
  }
  {
    TorqueChatterDetector d;  // alternate clamps, 20 % of the time: many reversals, low share
    EXPECT_LT(firstDetection(d, l, 3.0,
                             [](double t) {
                               const double ph = std::fmod(t, 0.1);
                               return ph < 0.01 ? 20.0 : (ph >= 0.05 && ph < 0.06 ? -20.0 : 0.0);
                             }),
              0.0);
    EXPECT_GE(d.state().reversals, l.min_reversals);
    EXPECT_NEAR(d.state().clamp_share, 0.2, 0.03);
  }
}

TEST(SupervisorChattering, TheWindowSlidesAndResetForgets) {
  TorqueChatterLimits l;
  l.min_reversals = 1000;  // never trips: watch the counts
  TorqueChatterDetector d;
  firstDetection(d, l, 1.0, [](double t) { return std::fmod(t, 0.1) < 0.05 ? 20.0 : -20.0; });
  const auto busy = d.state();
  EXPECT_NEAR(busy.reversals, 10.0, 1.0);                 // 20 per second over a 0.5 s window
  firstDetection(d, l, 1.0, [](double) { return 0.0; });  // a quiet second: the window empties
  EXPECT_EQ(d.state().reversals, 0u);
  EXPECT_EQ(d.state().clamp_share, 0.0);
  firstDetection(d, l, 0.2, [](double) { return 20.0; });
  d.reset();
  EXPECT_EQ(d.state().clamp_share, 0.0);
  EXPECT_EQ(d.state().window_filled_s, 0.0);
}

TEST(SupervisorChattering, BadLimitsAreRefusedWithTheReason) {
  TorqueChatterLimits l;
  EXPECT_FALSE(validate(l));
  l.window_s = 0.0;
  ASSERT_TRUE(validate(l));
  EXPECT_NE(validate(l)->find("window"), std::string::npos);
  l = {};
  l.min_clamp_share = 1.5;
  EXPECT_TRUE(validate(l));
  l = {};
  l.min_reversals = 0;
  EXPECT_TRUE(validate(l));
  EngineConfig c = test::sineAnkleConfig();
  c.supervisor.chatter.clamp_band = -1.0;
  EXPECT_THROW(Engine(c, std::make_unique<TwinRigIo>(RigTwinParams{}, 1, 1e-3), std::make_unique<SimulatedClock>()),
               std::invalid_argument);
}

// K = 1e6 cmd/deg (the paper: 18) set straight on the engine, as a confirmed Apply would: the torque goes
// bang-bang at +-20 N m and the supervisor stops the trial.
TEST(SupervisorChattering, AMillionCmdPerDegTripsOnTheTwinWithinHalfASecond) {
  auto te = makeTwinEngine(test::sineAnkleConfig(), 1);
  Engine& e = *te.engine;
  armAndStart(e);
  e.runCycles(2000);  // 2 s on the paper's gains: tracking
  ASSERT_EQ(e.status().state, EngineState::Running);
  drainEvents(e);
  test::drainSamples(e);
  const double t_change = 2.0;
  ASSERT_FALSE(e.setPidGains(Joint::Ankle, pidFromPaper(PaperPidTable{1e6, 3.0, 0.432})));
  const test::ChatterRun r = test::watchTrial(e, 2.0);
  ASSERT_TRUE(r.trip.has_value());
  EXPECT_EQ(r.trip->cause, TripCause::TorqueChattering) << tripName(r.trip->cause);
  EXPECT_EQ(r.trip->joint, Joint::Ankle);
  const double after_s = r.trip->t_s - t_change;
  std::printf(
      "K = 1e6 cmd/deg: torque chattering trip %.3f s after the change (at clamp %.0f %% of the window, "
      "%u reversals)\n",
      after_s, 100.0 * r.trip->value, r.trip->detail);
  EXPECT_GT(after_s, 0.0);
  EXPECT_LT(after_s, 0.5);
  EXPECT_GE(r.trip->value, e.acceptedConfig().supervisor.chatter.min_clamp_share);
  EXPECT_EQ(r.trip->limit, e.acceptedConfig().supervisor.chatter.min_clamp_share);
  EXPECT_GE(r.trip->detail, e.acceptedConfig().supervisor.chatter.min_reversals);
  // A controlled stop, reported as an event with the reversals in `a` (which the trial store keeps).
  e.runCycles(1500);
  EXPECT_EQ(e.status().state, EngineState::Faulted);
  bool event = false;
  for (const EngineEvent& ev : drainEvents(e))
    event =
        event || (ev.kind == EventKind::Trip && ev.trip.cause == TripCause::TorqueChattering && ev.a == r.trip->detail);
  EXPECT_TRUE(event);
  EXPECT_STREQ(tripName(TripCause::TorqueChattering), "torque chattering");
}

TEST(SupervisorChattering, AMillionCmdPerDegFromTheStartTripsWithinHalfASecond) {
  EngineConfig c = test::sineAnkleConfig();
  c.axes[0].pid = pidFromPaper(PaperPidTable{1e6, 3.0, 0.432});
  auto te = makeTwinEngine(c, 2);
  armAndStart(*te.engine);
  const test::ChatterRun r = test::watchTrial(*te.engine, 2.0);
  ASSERT_TRUE(r.trip.has_value());
  EXPECT_EQ(r.trip->cause, TripCause::TorqueChattering) << tripName(r.trip->cause);
  EXPECT_LT(r.trip->t_s, 0.5);
}

TEST(SupervisorChattering, TheClampIsTheDrivingLawsOutputLimit) {
  // A PID clamped at 10 N m chatters at +-10 N m: still recognised (the clamp comes from the law).
  EngineConfig c = test::sineAnkleConfig();
  c.axes[0].pid = pidFromPaper(PaperPidTable{1e6, 3.0, 0.432});
  c.axes[0].pid.output_limit_Nm = 10.0;
  auto te = makeTwinEngine(c, 1);
  armAndStart(*te.engine);
  const test::ChatterRun r = test::watchTrial(*te.engine, 2.0);
  ASSERT_TRUE(r.trip.has_value());
  EXPECT_EQ(r.trip->cause, TripCause::TorqueChattering) << tripName(r.trip->cause);
  EXPECT_LE(r.max_abs_cmd_Nm, 10.0);
}

TEST(SupervisorChattering, TheNormalTrialsNeverTripAndKeepAMargin) {
  const TorqueChatterLimits lim;
  double worst_share = 0.0;
  for (auto t : {test::NormalTrial::SinePid, test::NormalTrial::SineAdaptive, test::NormalTrial::ProfilePid,
                 test::NormalTrial::ProfileAdaptive, test::NormalTrial::TorqueMode, test::NormalTrial::HybridPid}) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      auto te = makeTwinEngine(test::normalTrialConfig(t), seed);
      armAndStart(*te.engine);
      const test::ChatterRun r = test::watchTrial(*te.engine, 10.0);
      std::printf(
          "%-40s seed %llu: at clamp at most %4.1f %% of a window (trips at %.0f %%), at most %2u reversals, "
          "max |u| %5.2f N m\n",
          test::normalTrialName(t), static_cast<unsigned long long>(seed), 100.0 * r.peak_clamp_share,
          100.0 * lim.min_clamp_share, r.peak_reversals, r.max_abs_cmd_Nm);
      EXPECT_TRUE(r.ran_to_end) << test::normalTrialName(t) << " seed " << seed << ": "
                                << (r.trip ? tripName(r.trip->cause) : "");
      EXPECT_LT(r.peak_clamp_share, lim.min_clamp_share) << test::normalTrialName(t);
      worst_share = std::max(worst_share, r.peak_clamp_share);
    }
  }
  std::printf("margin: the worst normal trial reaches %.1f %% at the clamp, the trip needs %.0f %% (x %.2f)\n",
              100.0 * worst_share, 100.0 * lim.min_clamp_share, lim.min_clamp_share / worst_share);
}

}  // namespace
}  // namespace rrf
