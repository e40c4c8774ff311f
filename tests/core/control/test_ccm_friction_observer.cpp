// The CCM friction observer (control/ccm_friction_observer.hpp): it reproduces the twin plant's
// friction torque when fed the plant's true proximal motion, keeps |eta^| <= 1, stays bounded in time,
// never allocates, and refuses unusable models with the parameter named.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "control/ccm_friction_observer.hpp"
#include "control/derivative_estimator.hpp"
#include "support/allocation_counter.hpp"
#include "trial/sim_trial.hpp"
#include "twin/ccm_axis_plant.hpp"
#include "twin/twin_params.hpp"

namespace rrf {
namespace {

struct FrictionRun {
  double rms_truth_Nm = 0.0;  // rms of the plant's friction torque
  double rms_error_Nm = 0.0;  // rms of (observer - plant)
  double max_error_Nm = 0.0;
  double max_abs_eta_hat = 0.0;  // the observer's
  double max_proximal_speed_rad_s = 0.0;
  int max_substeps = 0;
};

// The plant of one axis driven open loop by a two-tone torque (a 1.157 Hz swing with a faster
// 3.1 Hz component that makes minor hysteresis loops), integrated as the twin does (RK4, 4 sub-steps
// per 1 ms period); the observer sees the plant's true proximal angle once per period. Friction
// without drift (scale 1, T_0 the parameter's), so the plant's friction is the model's own.
FrictionRun runAgainstPlant(const AxisTwinParams& p, double amplitude_Nm, double duration_s, double cutoff_hz,
                            double skip_s = 2.0) {
  const CcmAxisPlant plant(p);
  CcmFrictionObserver obs(frictionModelFromTwin(p), cutoff_hz);
  PlantState x;
  PlantInput u;
  u.friction_scale = 1.0;
  u.offset_T0_Nm = p.ccm.offset_T0_Nm;
  const double dt = 1e-3;
  const int sub = 4;
  FrictionRun r;
  double sum_t2 = 0.0, sum_e2 = 0.0;
  std::size_t n = 0;
  const auto steps = static_cast<int>(duration_s / dt);
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    u.torque_cmd_Nm = amplitude_Nm * (std::sin(2.0 * std::numbers::pi * 1.157 * t) +
                                      0.25 * std::sin(2.0 * std::numbers::pi * 3.1 * t + 0.7));
    for (int i = 0; i < sub; ++i) plant.step(x, u, dt / sub);
    const double est = obs.update(x.proximal_angle_rad, dt);
    const double truth = plant.frictionTorqueNm(x, u);
    r.max_abs_eta_hat = std::max(r.max_abs_eta_hat, std::abs(obs.eta()));
    r.max_substeps = std::max(r.max_substeps, obs.lastSubsteps());
    if (t < skip_s) continue;  // the plant's start from rest and eta^'s from 0
    r.max_proximal_speed_rad_s = std::max(r.max_proximal_speed_rad_s, std::abs(x.proximal_velocity_rad_s));
    sum_t2 += truth * truth;
    sum_e2 += (est - truth) * (est - truth);
    r.max_error_Nm = std::max(r.max_error_Nm, std::abs(est - truth));
    ++n;
  }
  r.rms_truth_Nm = std::sqrt(sum_t2 / static_cast<double>(n));
  r.rms_error_Nm = std::sqrt(sum_e2 / static_cast<double>(n));
  return r;
}

// Physical invariant: fed the true proximal motion, the observer integrates the same Bouc-Wen law as
// the plant, so it must give the plant's friction torque up to what its velocity filter changes. With
// the filter at the rate's highest cutoff (250 Hz: 1.3 ms group delay) that is within 5 % rms of the
// friction itself; with the 50 Hz the engine uses (6.4 ms) within 15 %: the lag shows at each motion
// reversal, where eta moves fastest (rho = 50 1/rad).
TEST(CcmFrictionObserver, ReproducesTheTwinPlantsFrictionOnItsTrueProximalMotion) {
  for (const AxisTwinParams& p : {defaultAnkleTwin(), defaultMtpTwin()}) {
    const FrictionRun fast = runAgainstPlant(p, 1.2, 12.0, 250.0);
    const FrictionRun engine = runAgainstPlant(p, 1.2, 12.0, 50.0);
    SCOPED_TRACE("friction rms " + std::to_string(fast.rms_truth_Nm) + " N m, error rms (250 Hz) " +
                 std::to_string(fast.rms_error_Nm) + ", (50 Hz) " + std::to_string(engine.rms_error_Nm) +
                 ", proximal speed up to " + std::to_string(fast.max_proximal_speed_rad_s) + " rad/s");
    // The trajectory slides (eta near its bounds) and reverses: the hysteresis is exercised.
    ASSERT_GT(fast.rms_truth_Nm, 0.8 * p.ccm.kappa_eta_Nm);
    ASSERT_GT(fast.max_proximal_speed_rad_s, 2.0);
    EXPECT_LT(fast.rms_error_Nm, 0.05 * fast.rms_truth_Nm);
    EXPECT_LT(engine.rms_error_Nm, 0.15 * engine.rms_truth_Nm);
    EXPECT_LE(fast.max_abs_eta_hat, 1.0);
  }
}

// At the stiff end (rho = 200 1/rad) and a fast swing (tens of rad/s at the pulley) the sub-steps keep
// the integration accurate and bounded in time: never more than kMaxSubsteps. Reference: the same law
// from the same filtered velocity by explicit Euler at 1 us (1000 steps per period, rho |w| h < 0.02),
// computed here independently. (Against the plant itself the error at this rho is the velocity filter's
// lag at each reversal, where eta^ crosses its range within a few ms: docs/friction-compensation.md.)
TEST(CcmFrictionObserver, StiffBoucWenAtHighSpeedMatchesAFineIntegrationWithBoundedSubsteps) {
  AxisTwinParams p = defaultAnkleTwin();
  p.ccm.bw_rho_per_rad = 200.0;
  const FrictionModel m = frictionModelFromTwin(p);
  const CcmAxisPlant plant(p);
  CcmFrictionObserver obs(m, 250.0);
  DerivativeEstimator filter(250.0);
  PlantState x;
  PlantInput u;
  u.offset_T0_Nm = p.ccm.offset_T0_Nm;
  const double dt = 1e-3;
  double eta_ref = 0.0, max_diff = 0.0, max_speed = 0.0, w_prev = 0.0;
  int max_sub = 0;
  bool first = true;
  for (int k = 0; k < 6000; ++k) {
    const double t = k * dt;
    u.torque_cmd_Nm =
        12.0 * (std::sin(2.0 * std::numbers::pi * 1.157 * t) + 0.25 * std::sin(2.0 * std::numbers::pi * 3.1 * t + 0.7));
    for (int i = 0; i < 4; ++i) plant.step(x, u, dt / 4);
    obs.update(x.proximal_angle_rad, dt);
    max_sub = std::max(max_sub, obs.lastSubsteps());
    max_speed = std::max(max_speed, std::abs(x.proximal_velocity_rad_s));
    if (first) {
      filter.reset(x.proximal_angle_rad);
      first = false;
    } else {
      filter.update(x.proximal_angle_rad, dt);
      const int n = 1000;
      for (int i = 0; i < n; ++i) {
        const double w = w_prev + (filter.velocity() - w_prev) * (i + 0.5) / n;
        const double ae = std::abs(eta_ref);
        const double deta = m.bw_rho_per_rad * (w - m.bw_sigma * std::abs(w) * eta_ref + (m.bw_sigma - 1.0) * w * ae);
        eta_ref = std::clamp(eta_ref + deta * dt / n, -1.0, 1.0);
      }
    }
    w_prev = filter.velocity();
    max_diff = std::max(max_diff, std::abs(obs.eta() - eta_ref));
    ASSERT_LE(std::abs(obs.eta()), 1.0);
  }
  SCOPED_TRACE("proximal speed up to " + std::to_string(max_speed) + " rad/s, sub-steps up to " +
               std::to_string(max_sub) + ", max |eta^ - fine| " + std::to_string(max_diff));
  ASSERT_GT(max_speed, 50.0);
  EXPECT_GT(max_sub, 50);                                 // the speed did call for sub-steps ...
  EXPECT_LE(max_sub, CcmFrictionObserver::kMaxSubsteps);  // ... and their number is bounded
  EXPECT_LT(max_diff, 0.02);
}

// |eta^| <= 1 whatever the input: encoder-like noise, steps of a full turn, Bouc-Wen shapes at the
// edges of what validate() accepts.
TEST(CcmFrictionObserver, EtaStaysWithinItsBoundOnAnyInput) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (const double sigma : {0.5, 0.75, 1.0})
    for (const double n : {1.0, 2.0, 10.0})
      for (const double rho : {1.0, 50.0, 1000.0}) {
        FrictionModel m;
        m.kappa_eta_Nm = 1.0;
        m.bw_rho_per_rad = rho;
        m.bw_sigma = sigma;
        m.bw_n = n;
        ASSERT_FALSE(validate(m));
        CcmFrictionObserver obs(m, 250.0);
        double angle = 0.0, max_eta = 0.0;
        for (int k = 0; k < 5000; ++k) {
          angle += noise(rng);
          if (k % 997 == 0) angle += (k % 2 ? 1.0 : -1.0) * 2.0 * std::numbers::pi;
          const double t = obs.update(angle, 1e-3);
          ASSERT_TRUE(std::isfinite(t));
          max_eta = std::max(max_eta, std::abs(obs.eta()));
          ASSERT_LE(obs.lastSubsteps(), CcmFrictionObserver::kMaxSubsteps);
        }
        EXPECT_LE(max_eta, 1.0) << "sigma " << sigma << " n " << n << " rho " << rho;
        EXPECT_GT(max_eta, 0.5) << "the input did drive eta^";
      }
}

TEST(CcmFrictionObserver, SlidingSettlesOnTheModelsCoulombLevel) {
  // Sliding one way long enough: eta^ -> 1 and T^ = kappa_phi phi + kappa_eta + nu_c w + T_0.
  FrictionModel m;
  m.kappa_phi_Nm_per_rad = 0.05;
  m.kappa_eta_Nm = 0.6;
  m.nu_c_Nm_s_per_rad = 0.02;
  m.offset_T0_Nm = 0.02;
  CcmFrictionObserver obs(m, 50.0);
  const double w = 2.0;
  double angle = 0.0, t = 0.0;
  for (int k = 0; k < 2000; ++k) {
    angle = w * k * 1e-3;
    t = obs.update(angle, 1e-3);
  }
  EXPECT_NEAR(obs.eta(), 1.0, 1e-6);
  EXPECT_NEAR(obs.proximalVelocityRadS(), w, 1e-6);
  EXPECT_NEAR(t, 0.05 * angle + 0.6 + 0.02 * w + 0.02, 1e-6);
  obs.reset();
  EXPECT_EQ(obs.eta(), 0.0);
  EXPECT_NEAR(obs.update(0.3, 1e-3), 0.05 * 0.3 + 0.02, 1e-12);  // at rest on the new sample
}

TEST(CcmFrictionObserver, UpdateNeverAllocates) {
  CcmFrictionObserver obs(frictionModelFromTwin(defaultAnkleTwin()));
  obs.update(0.0, 1e-3);
  test::CountAllocations allocs;
  double angle = 0.0;
  for (int k = 0; k < 20000; ++k) {
    angle = 3.0 * std::sin(0.02 * k);
    obs.update(angle, 1e-3);
  }
  obs.setModel(frictionModelFromTwin(defaultMtpTwin()));
  obs.reset();
  EXPECT_EQ(allocs.count(), 0u);
}

TEST(CcmFrictionObserver, ValidationNamesTheParameterItsValueAndItsRange) {
  EXPECT_FALSE(validate(frictionModelFromTwin(defaultAnkleTwin())));
  EXPECT_FALSE(validate(frictionModelFromTwin(defaultMtpTwin())));
  const auto message = [](auto change) {
    FrictionModel m = frictionModelFromTwin(defaultAnkleTwin());
    change(m);
    const auto why = validate(m);
    return why ? *why : std::string();
  };
  EXPECT_EQ(message([](FrictionModel& m) { m.kappa_eta_Nm = 30.0; }),
            "friction model: ccm.kappa_eta_Nm = 30 is outside [0, 10] N m");
  EXPECT_EQ(message([](FrictionModel& m) { m.bw_sigma = 0.2; }),
            "friction model: ccm.bw_sigma = 0.2 is outside [0.5, 1]");
  EXPECT_EQ(message([](FrictionModel& m) { m.bw_rho_per_rad = -1.0; }),
            "friction model: ccm.bw_rho_per_rad = -1 is outside [0, 1000] 1/rad");
  EXPECT_EQ(message([](FrictionModel& m) { m.bw_n = 0.5; }), "friction model: ccm.bw_n = 0.5 is outside [1, 10]");
  EXPECT_EQ(message([](FrictionModel& m) { m.nu_c_Nm_s_per_rad = std::nan(""); }),
            "friction model: ccm.nu_c_Nm_s_per_rad = nan is outside [0, 1] N m s/rad");

  FrictionCompensation c;
  c.model = frictionModelFromTwin(defaultAnkleTwin());
  EXPECT_FALSE(validate(c, 1000.0));
  c.gain = 1.5;
  EXPECT_EQ(validate(c, 1000.0).value_or(""), "friction compensation: gain = 1.5 is outside [0, 1]");
  c.gain = 1.0;
  c.blend_s = -0.1;
  EXPECT_EQ(validate(c, 1000.0).value_or(""), "friction compensation: blend_s = -0.1 is outside [0, 5] s");
  c.blend_s = 0.2;
  c.proximal_cutoff_hz = 600.0;
  EXPECT_NE(validate(c, 1000.0).value_or("").find("friction compensation: proximal velocity cutoff must be in (0, 500"),
            std::string::npos);
  c.proximal_cutoff_hz = 50.0;
  c.model.offset_T0_Nm = 9.0;
  EXPECT_EQ(validate(c, 1000.0).value_or(""), "friction model: ccm.offset_T0_Nm = 9 is outside [-5, 5] N m");
}

}  // namespace
}  // namespace rrf
