// The twin's shoe (core/twin/shoe_model.hpp) and the CCM wear law (AxisTwin::wearScale): physical
// invariants, the softening and wear laws exactly, resuming a run, and their keys in the twin file.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "engine/twin_rig_io.hpp"
#include "support/allocation_counter.hpp"
#include "twin/axis_twin.hpp"
#include "twin/shoe_model.hpp"
#include "twin/twin_params_file.hpp"

namespace rrf {
namespace {

// The ground contact the twin had before the shoe model, verbatim: the reference the defaults must
// reproduce bit for bit.
class FormerGroundContact {
 public:
  double loadTorqueNm(bool in_contact, double joint_angle_rad, double joint_velocity_rad_s) noexcept {
    if (in_contact && !was_in_contact_) touchdown_rad_ = joint_angle_rad;
    was_in_contact_ = in_contact;
    if (!in_contact) return 0.0;
    return 150.0 * (joint_angle_rad - touchdown_rad_) + 1.5 * joint_velocity_rad_s;
  }

 private:
  bool was_in_contact_ = false;
  double touchdown_rad_ = 0.0;
};

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

// `times` touchdowns, each a contact call followed by a swing call.
void touchDown(ShoeModel& s, int times) {
  for (int i = 0; i < times; ++i) {
    s.loadTorqueNm(true, 0.0, 0.0);
    s.loadTorqueNm(false, 0.0, 0.0);
  }
}

TEST(ShoeModel, DefaultsAreTheFormerGroundContactBitForBit) {
  ShoeModel shoe;  // ShoeParams{}: the defaults every existing figure was made with
  FormerGroundContact old;
  TwinRng rng(11);
  bool contact = false;
  for (int k = 0; k < 200000; ++k) {
    if (k % 347 == 0) contact = !contact;  // many touchdowns, at varying angles
    const double phi = 0.4 * rng.normal();
    const double w = 3.0 * rng.normal();
    const double a = shoe.loadTorqueNm(contact, phi, w);
    const double b = old.loadTorqueNm(contact, phi, w);
    ASSERT_EQ(bits(a), bits(b)) << "call " << k;
  }
  EXPECT_EQ(shoe.stiffnessFactor(), 1.0);
  EXPECT_EQ(shoe.stiffnessNmPerRad(), 150.0);
}

TEST(ShoeModel, DefaultParametersAreTheFormerContactAndTheTwinDefaults) {
  const ShoeParams s;
  EXPECT_EQ(s.stiffness_Nm_per_rad, 150.0);
  EXPECT_EQ(s.damping_Nm_s_per_rad, 1.5);
  EXPECT_EQ(s.cubic_stiffness_Nm_per_rad3, 0.0);
  EXPECT_EQ(s.softening_loss_fraction, 0.0);
  EXPECT_EQ(s.initial_cycles, 0u);
  const RigTwinParams rig;
  for (Joint j : kAllJoints) {
    const AxisTwinParams& p = rig.axis(j);
    EXPECT_EQ(p.shoe.stiffness_Nm_per_rad, 150.0) << jointName(j);
    EXPECT_EQ(p.shoe.softening_loss_fraction, 0.0) << jointName(j);
    EXPECT_EQ(p.wear.friction_rise_per_krad, 0.0) << jointName(j);
  }
}

// At rest (phi' = 0) the torque is s (k d + k3 d^3) around the touchdown angle; relative tolerance 1e-12
// (a few roundings of a cubic).
TEST(ShoeModel, StaticTorqueDeflectionCurveIsTheFormula) {
  ShoeParams p;
  p.stiffness_Nm_per_rad = 220.0;
  p.cubic_stiffness_Nm_per_rad3 = 4000.0;
  p.damping_Nm_s_per_rad = 2.0;
  p.softening_loss_fraction = 0.25;
  p.softening_cycles = 40.0;
  p.initial_cycles = 17;
  ShoeModel shoe(p);
  const double touchdown = 0.13;
  shoe.loadTorqueNm(true, touchdown, 0.0);
  const double s = 1.0 - 0.25 * (1.0 - std::exp(-18.0 / 40.0));  // 17 before + this touchdown
  ASSERT_EQ(shoe.cycles(), 18u);
  ASSERT_EQ(shoe.stiffnessFactor(), s);
  for (double d = -0.3; d <= 0.3; d += 0.01) {
    const double expected = s * (220.0 * d + 4000.0 * d * d * d);
    EXPECT_NEAR(shoe.loadTorqueNm(true, touchdown + d, 0.0), expected, 1e-12 * (1.0 + std::abs(expected))) << d;
  }
  // Stiffening: the secant stiffness grows with the deflection, and the curve is odd in d.
  const double t1 = shoe.loadTorqueNm(true, touchdown + 0.05, 0.0) / 0.05;
  const double t2 = shoe.loadTorqueNm(true, touchdown + 0.2, 0.0) / 0.2;
  EXPECT_GT(t2, t1);
  EXPECT_NEAR(shoe.loadTorqueNm(true, touchdown - 0.2, 0.0), -0.2 * t2, 1e-12);
  // The damping adds s c phi' at any deflection.
  EXPECT_NEAR(shoe.loadTorqueNm(true, touchdown + 0.1, 0.7) - shoe.loadTorqueNm(true, touchdown + 0.1, 0.0),
              s * 2.0 * 0.7, 1e-12);
}

// Energy dissipated over a sinusoidal deflection d = A sin(w t): the area of the torque-deflection loop,
// integral of tau dd over one period, is pi c w A^2 for the linear damper, whatever the (conservative)
// elastic part. Trapezoidal rule with 20000 samples per period: relative error < 1e-6 expected, 1e-5
// allowed.
double loopAreaJ(ShoeModel& shoe, double amplitude_rad, double omega_rad_s, double touchdown_rad) {
  const int n = 20000;
  const double period = 2.0 * std::numbers::pi / omega_rad_s;
  double area = 0.0, prev_d = 0.0, prev_tau = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double t = period * i / n;
    const double d = amplitude_rad * std::sin(omega_rad_s * t);
    const double tau =
        shoe.loadTorqueNm(true, touchdown_rad + d, amplitude_rad * omega_rad_s * std::cos(omega_rad_s * t));
    if (i > 0) area += 0.5 * (tau + prev_tau) * (d - prev_d);
    prev_d = d;
    prev_tau = tau;
  }
  return area;
}

TEST(ShoeModel, LoopAreaOfASinusoidalDeflectionIsPiCOmegaASquared) {
  const double A = 0.08, w = 2.0 * std::numbers::pi * 1.7;
  for (double k3 : {0.0, 5000.0}) {
    ShoeParams p;
    p.cubic_stiffness_Nm_per_rad3 = k3;
    ShoeModel shoe(p);
    const double expected = std::numbers::pi * 1.5 * w * A * A;
    EXPECT_NEAR(loopAreaJ(shoe, A, w, -0.2), expected, 1e-5 * expected) << "k3 = " << k3;
  }
  // A softened shoe dissipates s times as much (its damping softens with it).
  ShoeParams p;
  p.softening_loss_fraction = 0.4;
  p.softening_cycles = 10.0;
  p.initial_cycles = 29;
  ShoeModel shoe(p);
  const double s = shoeSofteningFactor(p, 30.0);
  const double expected = s * std::numbers::pi * 1.5 * w * A * A;
  EXPECT_NEAR(loopAreaJ(shoe, A, w, 0.0), expected, 1e-5 * expected);
}

TEST(ShoeModel, SofteningFactorAfterNTouchdownsIsTheLaw) {
  ShoeParams p;
  p.softening_loss_fraction = 0.2;
  p.softening_cycles = 3000.0;
  ShoeModel shoe(p);
  EXPECT_EQ(shoe.stiffnessFactor(), 1.0);  // s(0): a fresh shoe
  std::uint64_t n = 0;
  for (std::uint64_t target : {1u, 2u, 10u, 999u, 2079u, 2080u, 6000u}) {
    touchDown(shoe, static_cast<int>(target - n));
    n = target;
    ASSERT_EQ(shoe.cycles(), n);
    ASSERT_EQ(shoe.touchdownsThisRun(), n);
    // The same operations as the documented law, so equal to the last bit.
    const double law = 1.0 - 0.2 * (1.0 - std::exp(-static_cast<double>(n) / 3000.0));
    EXPECT_EQ(shoe.stiffnessFactor(), law) << n;
    EXPECT_EQ(shoe.stiffnessNmPerRad(), law * 150.0) << n;
    // Within a contact nothing softens; the torque at a deflection is s k d.
    shoe.loadTorqueNm(true, 1.0, 0.0);
    EXPECT_EQ(shoe.cycles(), n + 1);
    EXPECT_NEAR(shoe.loadTorqueNm(true, 1.1, 0.0), shoeSofteningFactor(p, static_cast<double>(n + 1)) * 150.0 * 0.1,
                1e-12);
    shoe.loadTorqueNm(false, 0.0, 0.0);
    ++n;
  }
  // 3000 ln 2 = 2079.4: touchdown 2080 is the first with the stiffness 10 % below the fresh shoe's.
  EXPECT_GT(shoeSofteningFactor(p, 2079.0), 0.9);
  EXPECT_LE(shoeSofteningFactor(p, 2080.0), 0.9);
  // Asymptote: 1 - loss.
  EXPECT_NEAR(shoeSofteningFactor(p, 1e9), 0.8, 1e-15);
}

TEST(ShoeModel, InitialCyclesContinuesTheSofteningExactly) {
  ShoeParams p;
  p.stiffness_Nm_per_rad = 90.0;
  p.cubic_stiffness_Nm_per_rad3 = 300.0;
  p.softening_loss_fraction = 0.3;
  p.softening_cycles = 250.0;
  ShoeModel whole(p);
  touchDown(whole, 700);
  ShoeParams resumed_p = p;
  resumed_p.initial_cycles = whole.cycles();
  ShoeModel resumed(resumed_p);
  EXPECT_EQ(resumed.cycles(), 700u);
  EXPECT_EQ(resumed.touchdownsThisRun(), 0u);
  EXPECT_EQ(resumed.stiffnessFactor(), whole.stiffnessFactor());
  TwinRng rng(5);
  for (int c = 0; c < 300; ++c) {
    for (int k = 0; k < 20; ++k) {
      const double phi = 0.2 * rng.normal(), w = rng.normal();
      ASSERT_EQ(bits(resumed.loadTorqueNm(true, phi, w)), bits(whole.loadTorqueNm(true, phi, w))) << c;
    }
    resumed.loadTorqueNm(false, 0.0, 0.0);
    whole.loadTorqueNm(false, 0.0, 0.0);
    ASSERT_EQ(resumed.stiffnessFactor(), whole.stiffnessFactor());
  }
  EXPECT_EQ(resumed.cycles(), 1000u);
  EXPECT_EQ(resumed.touchdownsThisRun(), 300u);
}

TEST(ShoeModel, LoadTorqueNeverAllocates) {
  ShoeParams p;
  p.softening_loss_fraction = 0.2;
  p.cubic_stiffness_Nm_per_rad3 = 100.0;
  ShoeModel shoe(p);
  test::CountAllocations allocs;
  double sum = 0.0;
  for (int i = 0; i < 10000; ++i) sum += shoe.loadTorqueNm(i % 50 < 30, 0.001 * i, 0.1);
  EXPECT_EQ(allocs.count(), 0u);
  EXPECT_TRUE(std::isfinite(sum));
}

// ---------------------------------------------------------------------------------------------------
// CCM wear

AxisTwinParams quietAnkle() {
  AxisTwinParams p = defaultAnkleTwin();
  p.encoder.joint_noise_rad = p.encoder.proximal_noise_rad = 0.0;
  p.drift.friction_scale_sd = p.drift.initial_scale_sd = p.drift.offset_sd_Nm = 0.0;
  return p;
}

TEST(CcmWear, ScaleAfterAKnownTravelIsTheLaw) {
  AxisTwinParams p = quietAnkle();
  p.wear.friction_rise_per_krad = 0.1;
  p.wear.initial_travel_rad = 2000.0;
  AxisTwin twin(p, 1);
  EXPECT_EQ(twin.proximalTravelRad(), 2000.0);
  EXPECT_DOUBLE_EQ(twin.wearScale(), 1.2);  // 10 % per 1000 rad, 2000 rad
  // Drive the pulley one way: the travel grows by the distance moved. Allowed: 1e-6 relative, for the
  // cable mode's ringing after the torque step, which reverses the pulley by ~1e-7 rad within a few
  // substeps (the period-by-period check below sees no reversal), and the rounding of 2000 sums.
  const double start = twin.truth().proximal_angle_rad;
  double prev = start, down = 0.0;
  for (int k = 0; k < 500; ++k) {
    twin.advance(AxisCommand{2.0, 600.0, 0.0}, 1e-3);
    down += std::max(0.0, prev - twin.truth().proximal_angle_rad);
    prev = twin.truth().proximal_angle_rad;
  }
  const double moved = twin.truth().proximal_angle_rad - start;
  ASSERT_GT(moved, 2.0);
  ASSERT_EQ(down, 0.0) << "the pulley must move one way for this check";
  EXPECT_GE(twin.proximalTravelRad() - 2000.0, moved * (1.0 - 1e-12));
  EXPECT_NEAR(twin.proximalTravelRad() - 2000.0, moved, 1e-6 * moved);
  EXPECT_EQ(twin.wearScale(), 1.0 + 0.1 * twin.proximalTravelRad() / 1000.0);
  // Back and forth: travel counts both ways (it is |phi_p'| integrated, not the net displacement).
  const double travel_before = twin.proximalTravelRad();
  for (int k = 0; k < 1500; ++k) twin.advance(AxisCommand{-2.0, 600.0, 0.0}, 1e-3);
  EXPECT_GT(twin.proximalTravelRad() - travel_before, std::abs(twin.truth().proximal_angle_rad - prev));
}

TEST(CcmWear, OffByDefaultButTravelIsCounted) {
  AxisTwin twin(quietAnkle(), 1);
  for (int k = 0; k < 300; ++k) twin.advance(AxisCommand{1.0, 300.0, 0.0}, 1e-3);
  EXPECT_GT(twin.proximalTravelRad(), 0.1);
  EXPECT_EQ(twin.wearScale(), 1.0);
}

// The wear multiplies the same friction terms the drift does: a worn twin over one period is the fresh
// twin with kappa_phi, kappa_eta and nu_c scaled by its wear factor (the offset T_0 is not scaled).
// Tolerance 1e-12: s (a + b + c) against s a + s b + s c differ by rounding only.
TEST(CcmWear, ActsAsAFrictionScale) {
  AxisTwinParams worn = quietAnkle();
  worn.wear.friction_rise_per_krad = 0.05;
  worn.wear.initial_travel_rad = 10000.0;  // scale 1.5
  AxisTwinParams scaled = quietAnkle();
  scaled.ccm.kappa_phi_Nm_per_rad *= 1.5;
  scaled.ccm.kappa_eta_Nm *= 1.5;
  scaled.ccm.nu_c_Nm_s_per_rad *= 1.5;
  AxisTwin a(worn, 3), b(scaled, 3);
  ASSERT_DOUBLE_EQ(a.wearScale(), 1.5);
  a.advance(AxisCommand{3.0, 300.0, 0.0}, 1e-3);
  b.advance(AxisCommand{3.0, 300.0, 0.0}, 1e-3);
  EXPECT_NEAR(a.truth().proximal_velocity_rad_s, b.truth().proximal_velocity_rad_s, 1e-12);
  EXPECT_NEAR(a.truth().bw_eta, b.truth().bw_eta, 1e-12);
  EXPECT_NEAR(a.truth().joint_angle_rad, b.truth().joint_angle_rad, 1e-12);
  // And it does something: the fresh twin under the same torque moves faster.
  AxisTwin fresh(quietAnkle(), 3);
  fresh.advance(AxisCommand{3.0, 300.0, 0.0}, 1e-3);
  EXPECT_GT(fresh.truth().proximal_velocity_rad_s, a.truth().proximal_velocity_rad_s);
}

TEST(CcmWear, WornTwinNeverAllocates) {
  AxisTwinParams p = quietAnkle();
  p.wear.friction_rise_per_krad = 0.01;
  AxisTwin twin(p, 3);
  test::CountAllocations allocs;
  for (int i = 0; i < 1000; ++i) {
    twin.read();
    twin.advance(AxisCommand{0.5, 300.0, 0.0}, 1e-3);
  }
  EXPECT_EQ(allocs.count(), 0u);
}

// ---------------------------------------------------------------------------------------------------
// The twin file

TEST(ShoeTwinFile, NewKeysRoundTrip) {
  RigTwinParams p;
  p.ankle.shoe.stiffness_Nm_per_rad = 180.5;
  p.ankle.shoe.cubic_stiffness_Nm_per_rad3 = 1234.0;
  p.ankle.shoe.damping_Nm_s_per_rad = 2.25;
  p.ankle.shoe.softening_loss_fraction = 0.125;
  p.ankle.shoe.softening_cycles = 777.0;
  p.ankle.shoe.initial_cycles = 123456789012ull;
  p.mtp.wear.friction_rise_per_krad = 0.0042;
  p.mtp.wear.initial_travel_rad = 98765.5;
  const std::string text = twinParamsToJson(p);
  for (const char* key : {"\"stiffness_Nm_per_rad\"", "\"cubic_stiffness_Nm_per_rad3\"", "\"damping_Nm_s_per_rad\"",
                          "\"softening_loss_fraction\"", "\"softening_cycles\"", "\"initial_cycles\"",
                          "\"friction_rise_per_krad\"", "\"initial_travel_rad\""})
    EXPECT_NE(text.find(key), std::string::npos) << key;
  const RigTwinParams q = parseTwinParams(text, "mem");
  EXPECT_EQ(twinParamsToJson(q), text);
  EXPECT_EQ(q.ankle.shoe.stiffness_Nm_per_rad, 180.5);
  EXPECT_EQ(q.ankle.shoe.cubic_stiffness_Nm_per_rad3, 1234.0);
  EXPECT_EQ(q.ankle.shoe.damping_Nm_s_per_rad, 2.25);
  EXPECT_EQ(q.ankle.shoe.softening_loss_fraction, 0.125);
  EXPECT_EQ(q.ankle.shoe.softening_cycles, 777.0);
  EXPECT_EQ(q.ankle.shoe.initial_cycles, 123456789012ull);
  EXPECT_EQ(q.mtp.wear.friction_rise_per_krad, 0.0042);
  EXPECT_EQ(q.mtp.wear.initial_travel_rad, 98765.5);
  EXPECT_EQ(q.mtp.shoe.stiffness_Nm_per_rad, 150.0);  // untouched: the default
  // The fields are reachable by key, as every other parameter.
  AxisTwinParams a;
  ASSERT_NE(twinParamField(a, "shoe.softening_cycles"), nullptr);
  ASSERT_NE(twinParamField(a, "wear.friction_rise_per_krad"), nullptr);
  // A partial file sets only what it names.
  const RigTwinParams part = parseTwinParams(
      R"({"format":"rrf-twin-params","version":1,"mtp":{"shoe":{"initial_cycles":42,"softening_loss_fraction":0.2}}})",
      "part.json");
  EXPECT_EQ(part.mtp.shoe.initial_cycles, 42u);
  EXPECT_EQ(part.mtp.shoe.softening_loss_fraction, 0.2);
  EXPECT_EQ(part.ankle.shoe.initial_cycles, 0u);
}

void expectRefused(const std::string& axis_json, const std::string& needle) {
  const std::string json = R"({"format":"rrf-twin-params","version":1,)" + axis_json + "}";
  try {
    parseTwinParams(json, "bad.json");
    FAIL() << "accepted: " << json;
  } catch (const TwinParamsError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(ShoeTwinFile, BadShoeAndWearValuesAreRefusedNamingTheKey) {
  expectRefused(R"("mtp":{"shoe":{"softening_loss_fraction":1.0}})", "mtp: shoe.softening_loss_fraction");
  expectRefused(R"("mtp":{"shoe":{"softening_loss_fraction":-0.1}})", "mtp: shoe.softening_loss_fraction");
  expectRefused(R"("ankle":{"shoe":{"softening_cycles":0}})", "ankle: shoe.softening_cycles");
  expectRefused(R"("ankle":{"shoe":{"stiffness_Nm_per_rad":-5}})", "ankle: shoe.stiffness_Nm_per_rad");
  expectRefused(R"("ankle":{"shoe":{"cubic_stiffness_Nm_per_rad3":-1}})", "ankle: shoe.cubic_stiffness_Nm_per_rad3");
  expectRefused(R"("ankle":{"shoe":{"damping_Nm_s_per_rad":-1}})", "ankle: shoe.damping_Nm_s_per_rad");
  expectRefused(R"("ankle":{"shoe":{"initial_cycles":-3}})", "ankle.shoe.initial_cycles: expected a whole number");
  expectRefused(R"("ankle":{"shoe":{"initial_cycles":2.5}})", "ankle.shoe.initial_cycles: expected a whole number");
  expectRefused(R"("ankle":{"shoe":{"initial_cycles":"many"}})", "ankle.shoe.initial_cycles: expected a number");
  expectRefused(R"("ankle":{"shoe":{"stiffness":150}})", "ankle.shoe.stiffness: unknown parameter");
  expectRefused(R"("mtp":{"wear":{"friction_rise_per_krad":-0.001}})", "mtp: wear.friction_rise_per_krad");
  expectRefused(R"("mtp":{"wear":{"initial_travel_rad":-1}})", "mtp: wear.initial_travel_rad");
}

// resources/twin/durability-twin.json: the default twin but for its shoes and CCM wear.
TEST(ShoeTwinFile, DurabilityTwinIsTheDefaultButForShoeAndWear) {
  const RigTwinParams d = loadTwinParamsFile(RRF_RESOURCES_DIR "/twin/durability-twin.json");
  RigTwinParams expected;
  expected.mtp.shoe.softening_loss_fraction = 0.2;
  expected.mtp.shoe.softening_cycles = 3000.0;
  expected.ankle.shoe.softening_loss_fraction = 0.1;
  expected.ankle.shoe.softening_cycles = 5000.0;
  expected.ankle.wear.friction_rise_per_krad = 0.0015;
  expected.mtp.wear.friction_rise_per_krad = 0.0048;
  EXPECT_EQ(twinParamsToJson(d), twinParamsToJson(expected));
  // The MTP shoe is 10 % below its fresh stiffness from touchdown 2080 on (3000 ln 2 = 2079.4).
  EXPECT_GT(shoeSofteningFactor(d.mtp.shoe, 2079.0), 0.9);
  EXPECT_LE(shoeSofteningFactor(d.mtp.shoe, 2080.0), 0.9);
  // The ankle's is milder: 5 % from touchdown 3466 on (5000 ln 2 = 3465.7), never 10 %.
  EXPECT_GT(shoeSofteningFactor(d.ankle.shoe, 3465.0), 0.95);
  EXPECT_LE(shoeSofteningFactor(d.ankle.shoe, 3466.0), 0.95);
  EXPECT_GT(shoeSofteningFactor(d.ankle.shoe, 100000.0), 0.9);  // 3 x an 8 h run; the asymptote is 0.9
  // The wear over the estimated 8 h of running (docs/digital-twin.md): 206 krad (ankle), 62.3 krad (MTP).
  EXPECT_NEAR(AxisTwin::wearScaleFor(d.ankle.wear, 206002.0), 1.309, 0.001);
  EXPECT_NEAR(AxisTwin::wearScaleFor(d.mtp.wear, 62291.0), 1.299, 0.001);
}

// ---------------------------------------------------------------------------------------------------
// The shoe in the running twin

// In contact under a slow sinusoidal torque, the least-squares slope of the joint torque the shoe
// exerts against the joint angle is the shoe's current stiffness s k: the damping term is in
// quadrature with the deflection and drops out over whole periods. 1 % allowed for the start-up
// transient left in the window.
TEST(ShoeInTheTwin, MeasuredSlopeIsTheCurrentStiffness) {
  RigTwinParams p;
  for (Joint j : kAllJoints) {
    AxisTwinParams& a = p.axis(j);
    a.encoder.joint_noise_rad = a.encoder.proximal_noise_rad = 0.0;
    a.drift.friction_scale_sd = a.drift.initial_scale_sd = a.drift.offset_sd_Nm = 0.0;
    a.shoe.softening_loss_fraction = 0.3;
    a.shoe.softening_cycles = 5.0;
    a.shoe.initial_cycles = 10;
  }
  TwinRigIo rig(p, 1, 1e-3);
  for (Joint j : kAllJoints) EXPECT_EQ(rig.shoe(j).cycles(), 10u);
  RigReading r;
  RigCommand c;
  c.ground_contact = true;
  const double f_hz = 1.0;
  std::vector<double> phi, tau;
  for (int k = 0; k < 5000; ++k) {
    const double t = k * 1e-3;
    for (auto& a : c.axes) {
      a.power_enabled = true;
      a.speed_limit_motor_rad_s = 300.0;
      a.torque_cmd_Nm = 1.5 * std::sin(2.0 * std::numbers::pi * f_hz * t);
    }
    rig.read(r);
    const double angle = rig.axis(Joint::Mtp).truth().joint_angle_rad;
    rig.write(c);
    if (t >= 2.0) {  // whole periods after the transient
      phi.push_back(angle);
      tau.push_back(rig.lastLoadTorqueNm(Joint::Mtp));
    }
  }
  const ShoeModel& shoe = rig.shoe(Joint::Mtp);
  EXPECT_EQ(shoe.cycles(), 11u);  // one touchdown this run
  EXPECT_EQ(shoe.stiffnessFactor(), shoeSofteningFactor(p.mtp.shoe, 11.0));
  double mp = 0.0, mt = 0.0;
  for (std::size_t i = 0; i < phi.size(); ++i) mp += phi[i], mt += tau[i];
  mp /= static_cast<double>(phi.size());
  mt /= static_cast<double>(tau.size());
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < phi.size(); ++i) {
    sxy += (phi[i] - mp) * (tau[i] - mt);
    sxx += (phi[i] - mp) * (phi[i] - mp);
  }
  const double slope = sxy / sxx;
  ASSERT_GT(std::sqrt(sxx / static_cast<double>(phi.size())), 0.005) << "the shoe must be bent";
  EXPECT_NEAR(slope, shoe.stiffnessNmPerRad(), 0.01 * shoe.stiffnessNmPerRad());
  EXPECT_LT(shoe.stiffnessNmPerRad(), 0.8 * 150.0);  // softened: the check is not of the fresh shoe
}

}  // namespace
}  // namespace rrf
