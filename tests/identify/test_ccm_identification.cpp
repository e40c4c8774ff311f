#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>

#include "identify/ccm_identification.hpp"
#include "twin/twin_params_file.hpp"
#include "twin_records.hpp"

namespace rrf {
namespace {

double field(AxisTwinParams p, const std::string& key) { return *twinParamField(p, key); }

// A rig whose CCM friction differs from the calibrated twin by a stated factor: the Bouc-Wen amplitude
// kappa_eta and the viscous term nu_c both scaled, the rest as calibrated; no drift, so the truth is
// one number per parameter.
AxisTwinParams changedRig(double factor) {
  AxisTwinParams p = test::withoutDrift(defaultAnkleTwin());
  p.ccm.kappa_eta_Nm *= factor;
  p.ccm.nu_c_Nm_s_per_rad *= factor;
  return p;
}

// Identification recovers the changed rig from a 20 s chirp, starting from the calibrated twin:
// every estimated parameter within 3 of its reported standard errors of the truth (the reported
// uncertainty at 99.7 %), kappa_eta and nu_c within 10 %; and the identified twin predicts a held-out
// multisine (another excitation, another seed) with joint-angle NRMSE < 5 %, where the calibrated
// twin's prediction of the changed rig is at least twice as bad.
void expectRecovery(double factor) {
  const AxisTwinParams truth = changedRig(factor);
  const AxisTwinParams prior = test::withoutDrift(defaultAnkleTwin());
  const AxisRecord fit_on = test::chirpOnTwin(truth, 20.0, 11);
  const AxisRecord held_out = test::multisineOnTwin(truth, 20.0, 12);
  FitOptions o;
  o.max_iterations = 30;
  const JointFit f = fitJoint(Joint::Ankle, {fit_on}, prior, o);
  ASSERT_FALSE(f.cancelled);
  int estimated = 0;
  for (const IdentifiedParameter& p : f.params) {
    const double t = field(truth, p.key);
    if (p.status == ParameterStatus::Fixed) {
      EXPECT_EQ(p.value, p.prior) << p.key;
      continue;
    }
    ++estimated;
    ASSERT_TRUE(std::isfinite(p.std_error)) << p.key;
    EXPECT_EQ(p.status, ParameterStatus::Identified) << p.key << " " << p.note;
    EXPECT_LE(std::abs(p.value - t), 3.0 * p.std_error)
        << p.key << ": estimate " << p.value << " +- " << p.std_error << ", truth " << t;
  }
  EXPECT_EQ(estimated, 7);  // the default free set (fitCandidates)
  for (const char* key : {"ccm.kappa_eta_Nm", "ccm.nu_c_Nm_s_per_rad"})
    EXPECT_NEAR(field(f.identified, key), field(truth, key), 0.10 * field(truth, key)) << key;

  const RecordFit identified = predictRecord(held_out, f.identified);
  const RecordFit calibrated = predictRecord(held_out, prior);
  std::printf(
      "factor %.2f: held-out joint-angle NRMSE identified %.4f, calibrated %.4f; fit NRMSE %.4f, %d iterations, "
      "%.1f s\n",
      factor, identified.joint_angle.nrmse, calibrated.joint_angle.nrmse, f.records[0].joint_angle.nrmse, f.iterations,
      f.seconds);
  EXPECT_LT(identified.joint_angle.nrmse, 0.05);
  EXPECT_GT(calibrated.joint_angle.nrmse, 2.0 * identified.joint_angle.nrmse);
}

TEST(CcmIdentification, RecoversARigWith30PercentMoreFriction) { expectRecovery(1.3); }
TEST(CcmIdentification, RecoversARigWith30PercentLessFriction) { expectRecovery(0.7); }

// On the calibrated twin with its drift (friction scale and offset wandering by 5 % and 5 mN m within
// seconds, and a scale drawn per trial), the fit follows the drift per segment and still finds the
// mean friction: kappa_eta and nu_c within 10 % of the twin's.
TEST(CcmIdentification, FindsTheMeanFrictionOfADriftingCcm) {
  const AxisTwinParams truth = defaultAnkleTwin();
  const AxisRecord rec = test::chirpOnTwin(truth, 20.0, 5);
  FitOptions o;
  o.max_iterations = 30;
  const JointFit f = fitJoint(Joint::Ankle, {rec}, test::withoutDrift(truth), o);
  for (const char* key : {"ccm.kappa_eta_Nm", "ccm.nu_c_Nm_s_per_rad"})
    EXPECT_NEAR(field(f.identified, key), field(truth, key), 0.10 * field(truth, key)) << key;
  EXPECT_LT(f.records[0].joint_angle.nrmse, 0.02);
}

// Parameters that only act together are not reported as noise: freed, the pair (J, J_p) comes out
// perfectly correlated and at least one of them is flagged, not "identified".
TEST(CcmIdentification, FlagsAnUnidentifiablePair) {
  const AxisTwinParams truth = test::withoutDrift(defaultAnkleTwin());
  const AxisRecord rec = test::chirpOnTwin(truth, 8.0, 2);
  FitOptions o;
  o.segment_s = 0.5;
  o.max_iterations = 6;
  o.also_free = {"joint.viscous_Nm_s_per_rad"};
  const JointFit f = fitJoint(Joint::Ankle, {rec}, truth, o);
  const auto find = [&](const std::string& key) {
    for (const auto& p : f.params)
      if (p.key == key) return p;
    ADD_FAILURE() << key;
    return IdentifiedParameter{};
  };
  const IdentifiedParameter nu = find("joint.viscous_Nm_s_per_rad");
  const IdentifiedParameter nu_c = find("ccm.nu_c_Nm_s_per_rad");
  EXPECT_NE(nu.status, ParameterStatus::Fixed);
  EXPECT_NE(nu.note.find("correlation"), std::string::npos) << nu.note;
  EXPECT_NE(nu_c.note.find("joint.viscous_Nm_s_per_rad"), std::string::npos) << nu_c.note;
}

TEST(CcmIdentification, CancelStopsTheFitAtTheNextIteration) {
  const AxisRecord rec = test::chirpOnTwin(changedRig(1.3), 10.0, 3);
  std::atomic<bool> cancel{false};
  int calls = 0;
  FitOptions o;
  o.cancel = &cancel;
  o.on_progress = [&](const FitProgress& p) {
    ++calls;
    EXPECT_EQ(p.joint, Joint::Ankle);
    EXPECT_EQ(p.max_iterations, o.max_iterations);
    if (p.iteration >= 2) cancel.store(true);
  };
  const JointFit f = fitJoint(Joint::Ankle, {rec}, defaultAnkleTwin(), o);
  EXPECT_TRUE(f.cancelled);
  EXPECT_LE(f.iterations, 4);
  EXPECT_EQ(calls, 3);
  for (const auto& p : f.params) {
    if (p.status != ParameterStatus::Fixed) {
      EXPECT_EQ(p.status, ParameterStatus::PoorlyDetermined) << p.key;
    }
  }
}

TEST(CcmIdentification, RefusesRecordsItCannotFitNamingTheRecordAndSample) {
  AxisRecord r = test::chirpOnTwin(defaultAnkleTwin(), 3.0, 1);
  const AxisTwinParams p = defaultAnkleTwin();
  auto message = [&](const AxisRecord& rec) {
    try {
      (void)fitJoint(Joint::Ankle, {rec}, p);
    } catch (const IdentificationError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  AxisRecord nan = r;
  nan.joint_angle_rad[1234] = std::nan("");
  EXPECT_EQ(message(nan), "chirp seed 1: sample 1234 has a non-finite value");
  AxisRecord short_one = r;
  short_one.torque_cmd_Nm.resize(1500);
  EXPECT_NE(message(short_one).find("the speed limit has 3000 samples, the torque command 1500"), std::string::npos);
  AxisRecord brief = test::chirpOnTwin(defaultAnkleTwin(), 1.5, 1);
  EXPECT_NE(message(brief).find("fewer than two segments"), std::string::npos) << message(brief);
  FitOptions o;
  o.also_free = {"ccm.no_such_key"};
  EXPECT_THROW((void)fitJoint(Joint::Ankle, {r}, p, o), IdentificationError);
}

TEST(CcmIdentification, HysteresisOfARecordShowsALoopInMeasuredAndModel) {
  const AxisTwinParams p = test::withoutDrift(defaultAnkleTwin());
  const AxisRecord rec = test::chirpOnTwin(p, 6.0, 4);
  const HysteresisSeries h = hysteresisOf(rec, p);
  ASSERT_EQ(h.t_s.size(), rec.size());
  // The transmission error model follows the measured one to within the proximal encoder's noise
  // (referred to the joint), and the friction torque changes sign with the motion.
  double ss = 0.0, fmin = 1e9, fmax = -1e9;
  for (std::size_t k = 0; k < rec.size(); ++k) {
    const double d = h.transmission_error_model_rad[k] - h.transmission_error_measured_rad[k];
    ss += d * d;
    fmin = std::min(fmin, h.friction_torque_model_Nm[k]);
    fmax = std::max(fmax, h.friction_torque_model_Nm[k]);
  }
  const double rms = std::sqrt(ss / static_cast<double>(rec.size()));
  EXPECT_LT(rms, 1.5 * p.encoder.proximal_noise_rad / transmissionRatio(p));
  EXPECT_LT(fmin, -0.3);
  EXPECT_GT(fmax, 0.3);
}

}  // namespace
}  // namespace rrf
