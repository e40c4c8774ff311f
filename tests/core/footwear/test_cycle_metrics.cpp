// Per-cycle figures on synthetic sample streams whose shoe, phases and errors are known exactly: the
// energy loop of a visco-elastic shoe, the bending stiffness of a linear and a stiffening shoe bent
// either way, the tracking figures, the cutting into cycles and the marking of incomplete ones, no
// allocation while running, and the offline measureCycle agreeing with the sink.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "footwear/cycle_metrics.hpp"
#include "support/allocation_counter.hpp"

namespace rrf {
namespace {

constexpr double kDt = 0.001;  // 1 kHz, as the engine
constexpr std::size_t kMtp = jointIndex(Joint::Mtp);
constexpr double kPi = std::numbers::pi;

// A shoe under the MTP joint: deflection d(tau) over the contact phase (tau from touchdown, 0..contact_s
// inclusive, so the last contact sample closes the loop when d(contact_s) = d(0)) and the torque it
// answers with; the swing phase is unloaded and the joint returns to the touchdown angle.
struct ShoeStream {
  double period_s = 0.5;
  double contact_s = 0.3;
  double touchdown_rad = 0.2;
  std::function<double(double)> deflection_rad;         // d(tau)
  std::function<double(double)> deflection_rate_rad_s;  // d'(tau)
  std::function<double(double, double)> torque_Nm;      // (d, d')
  double swing_error_rad = 0.0;                         // joint - reference in swing
  double contact_error_rad = 0.0;                       // joint - reference in contact
  double torque_error_Nm = 0.0;                         // joint torque - torque reference in contact
  double swing_cmd_Nm = 0.0, contact_cmd_Nm = 0.0;
};

std::vector<EngineSample> makeStream(const ShoeStream& spec, std::size_t samples, std::uint64_t first_cycle = 5000) {
  std::vector<EngineSample> out(samples);
  const auto contact_samples = static_cast<std::size_t>(std::llround(spec.contact_s / kDt)) + 1;
  for (std::size_t i = 0; i < samples; ++i) {
    EngineSample& s = out[i];
    s.cycle = first_cycle + i;
    s.t_s = static_cast<double>(i) * kDt;  // as the engine stamps it: cycle x period
    s.state = EngineState::Running;
    s.mode = ControlMode::Hybrid;
    AxisSample& a = s.axes[kMtp];
    a.enabled = 1;
    const double t_in = s.t_s - std::floor(s.t_s / spec.period_s + 1e-9) * spec.period_s;
    const auto local = static_cast<std::size_t>(std::llround(t_in / kDt));
    a.in_contact = local < contact_samples ? 1 : 0;
    if (a.in_contact) {
      const double tau = static_cast<double>(local) * kDt;
      const double d = spec.deflection_rad(tau), v = spec.deflection_rate_rad_s(tau);
      a.joint_angle_rad = spec.touchdown_rad + d;
      a.joint_torque_est_Nm = spec.torque_Nm(d, v);
      a.ref_angle_rad = a.joint_angle_rad - spec.contact_error_rad;
      a.torque_ref_Nm = a.joint_torque_est_Nm - spec.torque_error_Nm;
      a.torque_cmd_Nm = spec.contact_cmd_Nm;
    } else {
      // Swing: the toe lifts off and swings 0.3 rad up and back, unloaded.
      const double swing_s = spec.period_s - static_cast<double>(contact_samples) * kDt;
      const double u = (t_in - static_cast<double>(contact_samples) * kDt) / swing_s;
      a.joint_angle_rad = spec.touchdown_rad + 0.3 * std::sin(kPi * u);
      a.joint_torque_est_Nm = 0.0;
      a.ref_angle_rad = a.joint_angle_rad - spec.swing_error_rad;
      a.torque_cmd_Nm = spec.swing_cmd_Nm;
    }
    s.axes[kMtp].error_rad = a.joint_angle_rad - a.ref_angle_rad;
  }
  return out;
}

// The linear visco-elastic shoe of the twin's ground contact, tau = k d + c d', bent by one full period
// of a sinusoid over the contact phase: d = A sin(w tau), w = 2 pi / contact_s.
ShoeStream sinusoidalShoe(double k, double c, double amplitude_rad) {
  ShoeStream s;
  const double w = 2.0 * kPi / s.contact_s;
  s.deflection_rad = [=](double t) { return amplitude_rad * std::sin(w * t); };
  s.deflection_rate_rad_s = [=](double t) { return amplitude_rad * w * std::cos(w * t); };
  s.torque_Nm = [=](double d, double v) { return k * d + c * v; };
  return s;
}

std::vector<CycleMetrics> runSink(const std::vector<EngineSample>& samples, const CycleMetricsOptions& o,
                                  std::size_t batch = 97, bool finish = true) {
  std::vector<CycleMetrics> out;
  CycleMetricsSink sink(o, [&](const CycleMetrics& c) { out.push_back(c); });
  for (std::size_t i = 0; i < samples.size(); i += batch)
    sink.onSamples(samples.data() + i, std::min(batch, samples.size() - i));
  if (finish) sink.finish();
  EXPECT_EQ(sink.cyclesReported(), out.size());
  return out;
}

CycleMetricsOptions options(double period_s = 0.5) {
  CycleMetricsOptions o;
  o.period_s = period_s;
  return o;
}

TEST(CycleMetrics, EnergyLoopOfAViscoElasticShoeIsPiCOmegaASquared) {
  // Over a closed loop the elastic part of tau d(phi) integrates to 0 and the viscous part to
  // c w^2 A^2 (pi / w) = pi c w A^2, the work the joint does on the shoe and the shoe dissipates.
  // The trapezoid telescopes the elastic part exactly; its error on the viscous part is relative
  // (w dt)^2 / 6 = 7e-5 at w = 20.9 rad/s, dt = 1 ms: tolerance 2e-4 relative.
  const double k = 150.0, c = 1.5, w = 2.0 * kPi / 0.3;
  for (double amplitude : {0.05, -0.05, 0.02}) {
    SCOPED_TRACE("A = " + std::to_string(amplitude));
    const auto cycles = runSink(makeStream(sinusoidalShoe(k, c, amplitude), 1500), options());
    ASSERT_EQ(cycles.size(), 3u);
    const double expected_J = kPi * c * w * amplitude * amplitude;
    for (const CycleMetrics& m : cycles) {
      const JointCycleMetrics& j = m.joints[kMtp];
      ASSERT_TRUE(j.present);
      EXPECT_GT(j.energy_loop_J, 0.0);  // dissipated by the shoe, whichever way it is bent
      EXPECT_NEAR(j.energy_loop_J, expected_J, 2e-4 * expected_J);
      EXPECT_NEAR(j.contact_duration_s, 0.301, 1e-12);  // 301 samples with the flag set, 1 ms each
    }
    // A purely elastic shoe returns all of it.
    const auto elastic = runSink(makeStream(sinusoidalShoe(k, 0.0, amplitude), 500), options());
    ASSERT_EQ(elastic.size(), 1u);
    EXPECT_NEAR(elastic[0].joints[kMtp].energy_loop_J, 0.0, 1e-12);
  }
}

TEST(CycleMetrics, LinearShoeStiffnessIsRecoveredBentEitherWay) {
  for (double amplitude : {0.05, -0.05}) {
    SCOPED_TRACE("A = " + std::to_string(amplitude));
    const auto cycles = runSink(makeStream(sinusoidalShoe(150.0, 0.0, amplitude), 1000), options());
    ASSERT_EQ(cycles.size(), 2u);
    for (const CycleMetrics& m : cycles) {
      const JointCycleMetrics& j = m.joints[kMtp];
      // Exact up to rounding: every sample of the branch lies on tau = 150 d.
      EXPECT_NEAR(j.dynamic_stiffness_Nm_per_rad, 150.0, 1e-9);
      // A pure sinusoid has d'' = -w^2 d (and so has its Savitzky-Golay d''): k and the inertia cannot be
      // told apart, and the shoe's stiffness is not reported (ShoeWithInertia... below identifies it).
      EXPECT_TRUE(std::isnan(j.bending_stiffness_Nm_per_rad));
      EXPECT_TRUE(std::isnan(j.stiffness_fit_r2));
      // Peaks: the toe swings 0.3 rad above the touchdown angle 0.2 rad; the shoe is bent by +-0.05 rad.
      EXPECT_NEAR(j.angle_max_rad, 0.5, 1e-4);  // the swing's top falls between samples
      EXPECT_NEAR(j.angle_min_rad, 0.2 - 0.05, 1e-5);
      EXPECT_NEAR(j.torque_max_Nm, 150.0 * 0.05, 1e-3);
      EXPECT_NEAR(j.torque_min_Nm, -150.0 * 0.05, 1e-3);
    }
  }
}

TEST(CycleMetrics, DampingLowersTheLoadingSlopeByTheViscousTorque) {
  // On the loading branch of d = A sin(w t) the viscous torque c d' = c w sqrt(A^2 - d^2) falls as d
  // grows, so the line through torque vs angle is flatter than k: the fit reports k + c w s, s the
  // least-squares slope of sqrt(A^2 - d^2) over d (computed here from the same samples' d only), and
  // r^2 < 1. It is a property of the definition, stated in docs/footwear.md.
  const double k = 150.0, c = 1.5, a = 0.05, w = 2.0 * kPi / 0.3;
  const auto cycles = runSink(makeStream(sinusoidalShoe(k, c, a), 500), options());
  ASSERT_EQ(cycles.size(), 1u);
  const JointCycleMetrics& j = cycles[0].joints[kMtp];
  // The branch: t from 0 to T/4 (the peak at 75 ms), deflections 0.2 A..0.8 A.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (int i = 0; i <= 75; ++i) {
    const double d = a * std::sin(w * i * kDt);
    if (d < 0.2 * a || d > 0.8 * a) continue;
    const double y = std::sqrt(std::max(0.0, a * a - d * d));
    ++n, sx += d, sy += y, sxx += d * d, sxy += d * y;
  }
  const double s = (sxy - sx * sy / n) / (sxx - sx * sx / n);
  EXPECT_LT(s, 0.0);
  EXPECT_NEAR(j.dynamic_stiffness_Nm_per_rad, k + c * w * s, 1e-3);
}

TEST(CycleMetrics, StiffeningShoeSlopeIsTheMeanTangentStiffnessOverTheWindow) {
  // tau = k1 d + k3 d^3, bent at a constant rate to A = 0.1 rad and back (deflections uniform in time).
  // For d uniform on [a, b] (mean m, half-width h) the least-squares slope is
  // Cov(d, tau) / Var(d) = k1 + k3 (3 m^2 + 3 h^2 / 5); the window 0.2..0.8 A gives m = 0.05, h = 0.03:
  // 100 + 5000 (0.0075 + 0.00054) = 140.2 N m/rad, between the tangent stiffnesses at 0.2 A (106) and
  // 0.8 A (196). The discrete samples (91 on the branch) move it by < 0.1 %: tolerance 0.2 %.
  const double k1 = 100.0, k3 = 5000.0;
  for (double sign : {1.0, -1.0}) {
    SCOPED_TRACE("sign " + std::to_string(sign));
    ShoeStream s;
    s.contact_s = 0.3;
    const double amp = 0.1 * sign, half = 0.15;
    s.deflection_rad = [=](double t) { return amp * (t <= half ? t / half : (0.3 - t) / half); };
    s.deflection_rate_rad_s = [=](double t) { return t <= half ? amp / half : -amp / half; };
    s.torque_Nm = [=](double d, double) { return k1 * d + k3 * d * d * d; };
    const auto cycles = runSink(makeStream(s, 500), options());
    ASSERT_EQ(cycles.size(), 1u);
    const JointCycleMetrics& j = cycles[0].joints[kMtp];
    const double m = 0.05, h = 0.03;
    const double expected = k1 + k3 * (3.0 * m * m + 0.6 * h * h);
    EXPECT_NEAR(j.dynamic_stiffness_Nm_per_rad, expected, 2e-3 * expected);
    EXPECT_GT(j.dynamic_stiffness_Nm_per_rad, k1 + 3.0 * k3 * 0.02 * 0.02);
    EXPECT_LT(j.dynamic_stiffness_Nm_per_rad, k1 + 3.0 * k3 * 0.08 * 0.08);
    // The fit over the whole contact phase: a linear k for a cubic shoe, between the tangent
    // stiffnesses at 0 and at the peak (100 and 250 N m/rad).
    EXPECT_GT(j.bending_stiffness_Nm_per_rad, k1);
    EXPECT_LT(j.bending_stiffness_Nm_per_rad, k1 + 3.0 * k3 * 0.1 * 0.1);
    EXPECT_GT(j.stiffness_fit_r2, 0.95);
    EXPECT_LT(j.stiffness_fit_r2, 1.0);
    // A stiffening shoe returns what it took along the same path: no loop.
    EXPECT_NEAR(j.energy_loop_J, 0.0, 1e-12);
  }
}

// A strike as the rig's joint makes it: a slow loading and unloading (a cosine bump over the contact
// phase) with the joint side ringing on the shoe at 7.6 Hz and decaying; the torque at the joint is the
// shoe's k d + c d' plus the joint side's m d'' (m = 0.083 kg m^2, the MTP's J + n^2 J_p on the twin).
std::vector<EngineSample> ringingStrike(double k, double c, double m, double amplitude_rad, std::size_t samples) {
  const double wl = 2.0 * kPi / 0.3, wr = 2.0 * kPi * 7.6, decay = 1.0 / 0.08, ring = 0.3 * amplitude_rad;
  const auto d = [=](double t) {
    return 0.5 * amplitude_rad * (1.0 - std::cos(wl * t)) + ring * std::exp(-decay * t) * std::sin(wr * t);
  };
  const auto v = [=](double t) {
    return 0.5 * amplitude_rad * wl * std::sin(wl * t) +
           ring * std::exp(-decay * t) * (wr * std::cos(wr * t) - decay * std::sin(wr * t));
  };
  const auto a = [=](double t) {
    return 0.5 * amplitude_rad * wl * wl * std::cos(wl * t) +
           ring * std::exp(-decay * t) *
               ((decay * decay - wr * wr) * std::sin(wr * t) - 2.0 * decay * wr * std::cos(wr * t));
  };
  ShoeStream s;
  s.deflection_rad = d;
  s.deflection_rate_rad_s = v;
  s.torque_Nm = [](double, double) { return 0.0; };  // set below from the time, with d''
  auto out = makeStream(s, samples);
  for (EngineSample& x : out) {
    AxisSample& ax = x.axes[kMtp];
    if (!ax.in_contact) continue;
    const double t = x.t_s - std::floor(x.t_s / s.period_s + 1e-9) * s.period_s;
    ax.joint_torque_est_Nm = k * d(t) + c * v(t) + m * a(t);
  }
  return out;
}

TEST(CycleMetrics, ShoeWithInertiaStiffnessIsTheShoesNotTheStrikes) {
  // Noise-free: what is left is the cubic Savitzky-Golay's error on the 7.6 Hz ringing's d' and d''
  // (it attenuates them, and the fitted m and c take most of that up): measured 152.5 N m/rad (+1.7 %)
  // for either sign; tolerance 3 %. The dynamic stiffness of the same strike is far from k (the ringing's m d'' on the
  // loading branch).
  const double k = 150.0, c = 1.5, m = 0.083;
  for (double amplitude : {-0.04, 0.04}) {
    SCOPED_TRACE("A = " + std::to_string(amplitude));
    const auto cycles = runSink(ringingStrike(k, c, m, amplitude, 1000), options());
    ASSERT_EQ(cycles.size(), 2u);
    for (const CycleMetrics& cm : cycles) {
      const JointCycleMetrics& j = cm.joints[kMtp];
      std::printf("noise-free: k %.3f r2 %.6f dynamic %.2f N m/rad\n", j.bending_stiffness_Nm_per_rad,
                  j.stiffness_fit_r2, j.dynamic_stiffness_Nm_per_rad);
      EXPECT_NEAR(j.bending_stiffness_Nm_per_rad, k, 0.03 * k);
      EXPECT_GT(j.stiffness_fit_r2, 0.999);
      EXPECT_GT(std::abs(j.dynamic_stiffness_Nm_per_rad - k), 0.1 * k);
    }
  }
  // The twin's encoder: 0.05 deg of white noise, then whole counts of a 20000-count encoder. The
  // noise on d (SD 8.7e-4 rad against a 0.04 rad bend) and on the filtered d'' lowers k a little
  // (errors in the regressors): over 20 cycles measured a mean of 148.9 N m/rad (-0.7 %); bounds 3 % on
  // the mean, 8 % on each cycle.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 8.7266e-4);
  const double count_rad = 2.0 * kPi / 20000.0;
  auto noisy = ringingStrike(k, c, m, -0.04, 10000);
  for (EngineSample& x : noisy) {
    double& phi = x.axes[kMtp].joint_angle_rad;
    phi = std::floor((phi + noise(rng)) / count_rad) * count_rad;
  }
  const auto cycles = runSink(noisy, options());
  ASSERT_EQ(cycles.size(), 20u);
  double sum = 0.0;
  for (const CycleMetrics& cm : cycles) {
    const double kf = cm.joints[kMtp].bending_stiffness_Nm_per_rad;
    EXPECT_NEAR(kf, k, 0.08 * k) << "cycle " << cm.index;
    sum += kf;
  }
  std::printf("noisy encoder: mean k %.2f N m/rad over %zu cycles\n", sum / 20.0, cycles.size());
  EXPECT_NEAR(sum / 20.0, k, 0.03 * k);
}

TEST(CycleMetrics, TooLittleDeflectionOrTooFewSamplesGiveNoStiffness) {
  // A peak deflection of 5e-5 rad is under the 1e-4 rad floor.
  auto cycles = runSink(makeStream(sinusoidalShoe(150.0, 0.0, 5e-5), 500), options());
  ASSERT_EQ(cycles.size(), 1u);
  EXPECT_TRUE(std::isnan(cycles[0].joints[kMtp].bending_stiffness_Nm_per_rad));
  EXPECT_TRUE(std::isnan(cycles[0].joints[kMtp].stiffness_fit_r2));
  EXPECT_TRUE(std::isnan(cycles[0].joints[kMtp].dynamic_stiffness_Nm_per_rad));
  EXPECT_FALSE(std::isnan(cycles[0].joints[kMtp].energy_loop_J));
  // A 20 ms contact phase bends for 5 ms: 2 samples on the branch (0.2..0.8 of the peak), fewer than 10.
  ShoeStream s = sinusoidalShoe(150.0, 0.0, 0.05);
  s.contact_s = 0.02;
  const double w = 2.0 * kPi / 0.02;
  s.deflection_rad = [=](double t) { return 0.05 * std::sin(w * t); };
  cycles = runSink(makeStream(s, 500), options());
  ASSERT_EQ(cycles.size(), 1u);
  EXPECT_TRUE(std::isnan(cycles[0].joints[kMtp].dynamic_stiffness_Nm_per_rad));
  // 21 contact samples hold no 51-sample window with 10 fitted samples.
  EXPECT_TRUE(std::isnan(cycles[0].joints[kMtp].bending_stiffness_Nm_per_rad));
}

TEST(CycleMetrics, TrackingFiguresPerPhase) {
  ShoeStream s = sinusoidalShoe(150.0, 1.5, 0.05);
  s.swing_error_rad = 0.01;
  s.contact_error_rad = -0.03;
  s.torque_error_Nm = 0.4;
  s.swing_cmd_Nm = -2.0;
  s.contact_cmd_Nm = 3.0;
  auto samples = makeStream(s, 1000);
  for (std::size_t i = 600; i < 610; ++i) samples[i].axes[kMtp].speed_limited = 1;
  const auto cycles = runSink(samples, options());
  ASSERT_EQ(cycles.size(), 2u);
  const JointCycleMetrics& j = cycles[1].joints[kMtp];
  EXPECT_NEAR(j.swing_angle_rmse_rad, 0.01, 1e-12);
  EXPECT_NEAR(j.contact_angle_rmse_rad, 0.03, 1e-12);
  EXPECT_NEAR(j.contact_torque_rmse_Nm, 0.4, 1e-12);
  EXPECT_NEAR(j.swing_command_rms_Nm, 2.0, 1e-12);
  EXPECT_NEAR(j.contact_command_rms_Nm, 3.0, 1e-12);
  EXPECT_EQ(j.speed_limited_samples, 10u);
  EXPECT_EQ(cycles[0].joints[kMtp].speed_limited_samples, 0u);
  // The ankle was never enabled: absent, its figures unset.
  const JointCycleMetrics& ankle = cycles[1].joints[jointIndex(Joint::Ankle)];
  EXPECT_FALSE(ankle.present);
  EXPECT_TRUE(std::isnan(ankle.bending_stiffness_Nm_per_rad));
  EXPECT_TRUE(std::isnan(ankle.swing_angle_rmse_rad));
  EXPECT_EQ(ankle.contact_duration_s, 0.0);
}

TEST(CycleMetrics, JointEnabledForPartOfTheCycleIsNotPresent) {
  auto samples = makeStream(sinusoidalShoe(150.0, 1.5, 0.05), 1000);
  samples[700].axes[kMtp].enabled = 0;
  const auto cycles = runSink(samples, options());
  ASSERT_EQ(cycles.size(), 2u);
  EXPECT_TRUE(cycles[0].joints[kMtp].present);
  EXPECT_FALSE(cycles[1].joints[kMtp].present);
  EXPECT_TRUE(std::isnan(cycles[1].joints[kMtp].energy_loop_J));
}

TEST(CycleMetrics, CyclesAreCutAtPeriodBoundaries) {
  const auto samples = makeStream(sinusoidalShoe(150.0, 1.5, 0.05), 3000);  // 3 s: six 0.5 s cycles
  const auto cycles = runSink(samples, options());
  ASSERT_EQ(cycles.size(), 6u);  // the last one through finish(): the run ends at a boundary
  for (std::size_t k = 0; k < cycles.size(); ++k) {
    EXPECT_EQ(cycles[k].index, k);
    EXPECT_EQ(cycles[k].samples, 500u);
    EXPECT_TRUE(cycles[k].complete);
    EXPECT_NEAR(cycles[k].start_s, 0.5 * static_cast<double>(k), 1e-12);
    EXPECT_NEAR(cycles[k].end_s, 0.5 * static_cast<double>(k + 1), 1e-12);
  }
  // Without finish() the last cycle waits for a sample of the next one.
  EXPECT_EQ(runSink(samples, options(), 97, false).size(), 5u);
  // Stopped half-way through the sixth cycle: finish() reports nothing of it.
  const std::vector<EngineSample> partial(samples.begin(), samples.begin() + 2750);
  EXPECT_EQ(runSink(partial, options()).size(), 5u);
  // Batches of one sample or all at once make no difference.
  EXPECT_EQ(runSink(samples, options(), 1).size(), 6u);
  EXPECT_EQ(runSink(samples, options(), samples.size()).size(), 6u);
}

TEST(CycleMetrics, PeriodThatIsNoMultipleOfTheSamplePeriod) {
  // 0.8645 s at 1 ms: cycles of 865 or 864 samples, each starting at the first sample at or after k P.
  ShoeStream s = sinusoidalShoe(150.0, 1.5, 0.05);
  s.period_s = 0.8645;
  const auto samples = makeStream(s, 8645);  // exactly 10 cycles
  const auto cycles = runSink(samples, options(0.8645));
  ASSERT_EQ(cycles.size(), 10u);
  std::size_t total = 0;
  for (std::size_t k = 0; k < cycles.size(); ++k) {
    EXPECT_TRUE(cycles[k].complete) << k;
    EXPECT_GE(cycles[k].start_s, 0.8645 * static_cast<double>(k) - 1e-12);
    EXPECT_LT(cycles[k].start_s, 0.8645 * static_cast<double>(k) + kDt);
    EXPECT_TRUE(cycles[k].samples == 864u || cycles[k].samples == 865u) << cycles[k].samples;
    total += cycles[k].samples;
  }
  EXPECT_EQ(total, samples.size());
}

TEST(CycleMetrics, StartTimeAndFirstIndex) {
  const auto samples = makeStream(sinusoidalShoe(150.0, 1.5, 0.05), 3000);
  CycleMetricsOptions o = options();
  o.start_s = 0.7;  // the cycles starting at 0 and 0.5 s are ramp-in: the first reported starts at 1.0 s
  o.first_index = 1200;
  auto cycles = runSink(samples, o);
  ASSERT_EQ(cycles.size(), 4u);
  EXPECT_EQ(cycles.front().index, 1200u);
  EXPECT_NEAR(cycles.front().start_s, 1.0, 1e-12);
  EXPECT_EQ(cycles.back().index, 1203u);
  // A start exactly on a boundary keeps the cycle that starts there.
  o.start_s = 1.0;
  cycles = runSink(samples, o);
  ASSERT_EQ(cycles.size(), 4u);
  EXPECT_NEAR(cycles.front().start_s, 1.0, 1e-12);
}

TEST(CycleMetrics, GapsAndStopsMarkACycleIncomplete) {
  auto samples = makeStream(sinusoidalShoe(150.0, 1.5, 0.05), 2500);
  // Cycle 1 loses ten samples (the hub's queue overflowed: the engine's counter and time jump).
  samples.erase(samples.begin() + 600, samples.begin() + 610);
  // Cycle 3 (samples 1490.. after the erase) has a sample that is not running (a stop request's ramp).
  samples[1700].state = EngineState::Stopping;
  const auto cycles = runSink(samples, options());
  ASSERT_EQ(cycles.size(), 5u);
  EXPECT_TRUE(cycles[0].complete);
  EXPECT_FALSE(cycles[1].complete);
  EXPECT_EQ(cycles[1].samples, 490u);
  EXPECT_TRUE(cycles[1].joints[kMtp].present);  // still measured, with what it has
  EXPECT_FALSE(std::isnan(cycles[1].joints[kMtp].dynamic_stiffness_Nm_per_rad));
  EXPECT_TRUE(cycles[2].complete);
  EXPECT_FALSE(cycles[3].complete);
  EXPECT_EQ(cycles[3].samples, 499u);
  EXPECT_TRUE(cycles[4].complete);
  // A cycle that lost its first samples (the boundary fell in a gap) is incomplete as well.
  auto late = makeStream(sinusoidalShoe(150.0, 1.5, 0.05), 1500);
  late.erase(late.begin() + 495, late.begin() + 505);
  const auto c2 = runSink(late, options());
  ASSERT_EQ(c2.size(), 3u);
  EXPECT_FALSE(c2[0].complete);  // its last five samples are missing
  EXPECT_FALSE(c2[1].complete);  // its first five
  EXPECT_TRUE(c2[2].complete);
}

TEST(CycleMetrics, SinkDoesNotAllocateAfterConstruction) {
  const auto samples = makeStream(sinusoidalShoe(150.0, 1.5, 0.05), 5000);
  std::array<CycleMetrics, 16> got{};
  std::size_t n = 0;
  CycleMetricsSink sink(options(), [&](const CycleMetrics& c) { got[n++ % got.size()] = c; });
  test::CountAllocations count;
  for (std::size_t i = 0; i < samples.size(); i += 37)
    sink.onSamples(samples.data() + i, std::min<std::size_t>(37, samples.size() - i));
  sink.finish();
  EXPECT_EQ(count.count(), 0u);
  EXPECT_EQ(n, 10u);
  EXPECT_NEAR(got[9].joints[kMtp].dynamic_stiffness_Nm_per_rad, got[0].joints[kMtp].dynamic_stiffness_Nm_per_rad, 1e-9);
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

void expectSameMetrics(const CycleMetrics& a, const CycleMetrics& b) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.start_s, b.start_s);
  EXPECT_EQ(a.end_s, b.end_s);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.complete, b.complete);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const JointCycleMetrics &x = a.joints[j], &y = b.joints[j];
    EXPECT_EQ(x.present, y.present);
    EXPECT_EQ(x.speed_limited_samples, y.speed_limited_samples);
    for (auto f : {&JointCycleMetrics::angle_max_rad, &JointCycleMetrics::angle_min_rad,
                   &JointCycleMetrics::torque_max_Nm, &JointCycleMetrics::torque_min_Nm,
                   &JointCycleMetrics::contact_duration_s, &JointCycleMetrics::swing_angle_rmse_rad,
                   &JointCycleMetrics::contact_angle_rmse_rad, &JointCycleMetrics::contact_torque_rmse_Nm,
                   &JointCycleMetrics::swing_command_rms_Nm, &JointCycleMetrics::contact_command_rms_Nm,
                   &JointCycleMetrics::energy_loop_J, &JointCycleMetrics::bending_stiffness_Nm_per_rad,
                   &JointCycleMetrics::stiffness_fit_r2, &JointCycleMetrics::dynamic_stiffness_Nm_per_rad})
      EXPECT_TRUE(same(x.*f, y.*f)) << x.*f << " vs " << y.*f;
  }
}

TEST(CycleMetrics, MeasureCycleEqualsWhatTheSinkReported) {
  auto samples = makeStream(sinusoidalShoe(150.0, 1.5, 0.05), 3000);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1e-3);
  for (EngineSample& s : samples) {
    s.axes[kMtp].joint_angle_rad += noise(rng);
    s.axes[kMtp].joint_torque_est_Nm += 100.0 * noise(rng);
    s.axes[kMtp].torque_cmd_Nm = 1000.0 * noise(rng);
  }
  samples.erase(samples.begin() + 1200, samples.begin() + 1203);  // one incomplete cycle among them
  CycleMetricsOptions o = options();
  o.first_index = 40;
  const auto cycles = runSink(samples, o);
  ASSERT_EQ(cycles.size(), 6u);
  for (const CycleMetrics& c : cycles) {
    std::vector<EngineSample> mine;
    for (const EngineSample& s : samples)
      if (s.t_s >= c.end_s - 0.5 - 1e-9 && s.t_s < c.end_s - 1e-9) mine.push_back(s);
    SCOPED_TRACE("cycle " + std::to_string(c.index));
    expectSameMetrics(measureCycle(mine.data(), mine.size(), o, c.index), c);
  }
  EXPECT_FALSE(cycles[2].complete);
}

TEST(CycleMetrics, RejectsBadOptions) {
  const auto none = [](const CycleMetrics&) {};
  CycleMetricsOptions o = options();
  o.period_s = 0.0;
  EXPECT_THROW(CycleMetricsSink(o, none), std::invalid_argument);
  o = options();
  o.rate_hz = -1.0;
  EXPECT_THROW(CycleMetricsSink(o, none), std::invalid_argument);
  o = options();
  o.bending_from = 0.8;
  o.bending_to = 0.8;
  EXPECT_THROW(CycleMetricsSink(o, none), std::invalid_argument);
  o = options();
  o.bending_to = 1.2;
  EXPECT_THROW(CycleMetricsSink(o, none), std::invalid_argument);
  EXPECT_THROW(measureCycle(nullptr, 0, CycleMetricsOptions{}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace rrf
