// The gain descriptors against the twin: every gain at the edges of its plausible range, and at its
// hard limit, on the trial its law runs (the paper's sine for PID and adaptive, torque mode for the
// torque loop), through the engine with the supervisor on.
//   build/dev/tests/rrf_core_tests --gtest_filter='GainLimitsOnTwin.*'
// prints one line per run (docs/user-guide.md, "Gains", quotes them).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "control/gain_limits.hpp"
#include "engine/chatter_trials.hpp"

namespace rrf {
namespace {

// The trial a gain is exercised on, with the gain set to v (in the descriptor's unit) and every other
// gain at the paper's value.
EngineConfig configWith(const GainSetLimits& set, std::string_view key, double v) {
  EngineConfig c = test::sineAnkleConfig(&set == &adaptiveGainLimits() ? PositionLaw::Adaptive : PositionLaw::Pid);
  AxisConfig& a = c.axes[0];
  if (&set == &pidGainLimits()) {
    PaperPidTable t;
    if (key == "K") t.K = v;
    if (key == "K_I") t.K_I = v;
    if (key == "K_D") t.K_D = v;
    a.pid = pidFromPaper(t);
    if (key == "derivative_cutoff_hz") a.pid.derivative_cutoff_hz = v;
    if (key == "output_limit_Nm") a.pid.output_limit_Nm = v;
  } else if (&set == &adaptiveGainLimits()) {
    PaperAdaptiveTable t;
    if (key == "k") t.k = v;
    if (key == "lambda") t.lambda = v;
    if (key == "delta") t.delta = v;
    if (key == "mu") t.mu = v;
    if (key == "rho") t.rho = v;
    if (key == "gamma_1") t.gamma[0] = v;
    if (key == "gamma_2") t.gamma[1] = v;
    if (key == "gamma_3") t.gamma[2] = v;
    if (key == "sigma") t.sigma = v;
    a.adaptive = adaptiveFromPaper(t);
    if (key == "psi_upper_factor") a.adaptive.upper.psi = v * a.adaptive.initial.psi;
    if (key == "boundary_layer_deg_s") a.adaptive.boundary_layer_rad_s = degToRad(v);
  } else {
    c.mode = ControlMode::Torque;
    a.torque_reference =
        std::make_shared<HalfSineContactTorque>(0.864, std::vector<HalfSineContactTorque::Phase>{{0.0, 0.3}}, -5.0);
    if (key == "torque_kp") a.torque.kp = v;
    if (key == "torque_ki") a.torque.ki_per_s = v;
    if (key == "torque_integral_limit_Nm") a.torque.integral_limit_Nm = v;
    if (key == "torque_output_limit_Nm") a.torque.output_limit_Nm = v;
  }
  return c;
}

test::ChatterRun runWith(const GainSetLimits& set, const GainLimit& g, double v) {
  auto te = test::makeTwinEngine(configWith(set, g.key, v), 1);
  test::armAndStart(*te.engine);
  return test::watchTrial(*te.engine, 5.0);
}

void print(const GainLimit& g, const char* edge, double v, const test::ChatterRun& r) {
  std::printf(
      "%-28s %-14s %12s %-14s: %s, steady RMSE %.3f deg, torque RMS error %.3f N m, max |u| %.2f N m, "
      "at clamp %.0f %%, %u reversals\n",
      std::string(g.label).c_str(), edge, formatGainValue(v).c_str(), std::string(g.unit).c_str(),
      r.trip
          ? (std::string("trip: ") + tripName(r.trip->cause) + " at " + formatGainValue(r.trip_after_s) + " s").c_str()
          : "runs",
      r.steady_rmse_deg, r.torque_rms_error_Nm, r.max_abs_cmd_Nm, 100.0 * r.peak_clamp_share, r.peak_reversals);
}

TEST(GainLimitsOnTwin, EveryGainAtThePlausibleEdgesRunsWithoutATrip) {
  for (const GainSetLimits* set : allGainLimits())
    for (const GainLimit& g : set->gains) {
      for (const auto& [edge, v] : {std::pair{"plausible min", g.plausible_min}, std::pair{"paper", g.reference},
                                    std::pair{"plausible max", g.plausible_max}}) {
        const auto r = runWith(*set, g, v);
        print(g, edge, v, r);
        EXPECT_TRUE(r.ran_to_end) << g.label << " = " << v << ": " << (r.trip ? tripName(r.trip->cause) : "");
      }
    }
}

TEST(GainLimitsOnTwin, WhatTheHardLimitsDo) {
  for (const GainSetLimits* set : allGainLimits())
    for (const GainLimit& g : set->gains) {
      if (!g.hard_min_excluded && g.hard_min < g.plausible_min)
        print(g, "hard min", g.hard_min, runWith(*set, g, g.hard_min));
      // The engine refuses a derivative cutoff above the control rate's Nyquist frequency itself.
      const double hard_max = g.key == "derivative_cutoff_hz" ? 500.0 : g.hard_max;
      if (hard_max > g.plausible_max) print(g, "hard max", hard_max, runWith(*set, g, hard_max));
    }
}

}  // namespace
}  // namespace rrf
