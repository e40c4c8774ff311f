#pragma once
// The trials the chattering tests run on the twin through the engine (simulated clock): the paper's
// sine with PID and adaptive, the shipped Fukuchi ankle profile with both laws on both joints (the MTP on
// the shipped synthetic profile), torque mode and hybrid mode. Each run also feeds every sample's
// command into a TorqueChatterDetector of the supervisor's limits, so that a test can state how close a
// normal trial comes to the trip (the margin).
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "engine/torque_chatter_detector.hpp"
#include "reference/profile_csv.hpp"
#include "reference/torque_reference.hpp"
#include "support/engine_fixture.hpp"

namespace rrf::test {

struct ChatterRun {
  bool ran_to_end = false;  // still running when the time was up
  std::optional<TripRecord> trip;
  double trip_after_s = 0.0;         // from the start of the trial
  double peak_clamp_share = 0.0;     // the detector's highest share at the clamp ...
  std::uint32_t peak_reversals = 0;  // ... and most reversals in a window, over the trial
  double max_abs_cmd_Nm = 0.0;
  double steady_rmse_deg = 0.0;      // ankle, after the first second
  double torque_rms_error_Nm = 0.0;  // ankle, n x torque sensor - torque reference, after the first second
};

// Runs a started engine for duration_s and watches its samples.
inline ChatterRun watchTrial(Engine& e, double duration_s) {
  ChatterRun r;
  const TorqueChatterLimits lim = e.acceptedConfig().supervisor.chatter;
  std::array<TorqueChatterDetector, kJointCount> det{};
  const double dt = e.periodS();
  const auto cycles = static_cast<std::uint64_t>(std::llround(duration_s / dt));
  double se = 0.0, te = 0.0;
  std::size_t n = 0;
  const auto finish = [&] {
    r.steady_rmse_deg = n ? std::sqrt(se / static_cast<double>(n)) : 0.0;
    r.torque_rms_error_Nm = n ? std::sqrt(te / static_cast<double>(n)) : 0.0;
  };
  for (std::uint64_t done = 0; done < cycles; done += 100) {
    e.runCycles(100);
    for (const EngineSample& s : drainSamples(e)) {
      if (s.state != EngineState::Running) continue;
      for (Joint j : kAllJoints) {
        const AxisSample& a = s.axes[jointIndex(j)];
        if (!a.enabled) continue;
        const AxisConfig& ac = e.acceptedConfig().axes[jointIndex(j)];
        const double clamp = a.active == ActiveLaw::Torque     ? ac.torque.output_limit_Nm
                             : a.active == ActiveLaw::Adaptive ? ac.adaptive.output_limit_Nm
                                                               : ac.pid.output_limit_Nm;
        det[jointIndex(j)].update(lim, a.torque_cmd_Nm, clamp, dt);
        const TorqueChatterState st = det[jointIndex(j)].state();
        r.peak_clamp_share = std::max(r.peak_clamp_share, st.clamp_share);
        r.peak_reversals = std::max(r.peak_reversals, st.reversals);
        r.max_abs_cmd_Nm = std::max(r.max_abs_cmd_Nm, std::abs(a.torque_cmd_Nm));
      }
      if (s.t_s >= 1.0 && s.axes[0].enabled) {
        se += radToDeg(s.axes[0].error_rad) * radToDeg(s.axes[0].error_rad);
        const double dtau = s.axes[0].joint_torque_est_Nm - s.axes[0].torque_ref_Nm;
        te += dtau * dtau;
        ++n;
      }
    }
    const EngineStatus st = e.status();
    if (st.state != EngineState::Running) {
      r.trip = st.last_trip;
      if (r.trip) r.trip_after_s = r.trip->t_s;
      finish();
      return r;
    }
  }
  r.ran_to_end = true;
  finish();
  return r;
}

struct ProfileRefs {
  std::shared_ptr<const Reference> ankle, mtp;
  std::shared_ptr<const TorqueReference> ankle_torque, mtp_torque;
};

// The shipped Fukuchi ankle profile and the synthetic MTP profile at the paper's 0.864 s cycle, with
// the half-sine contact moment (peak 5 N m) the engine mode tests use.
inline ProfileRefs shippedProfiles() {
  const GaitProfile ankle = loadGaitProfileCsv(
      RRF_RESOURCES_DIR "/profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv",
      parseColumnMapping("pct=pct_gait_cycle,stride=0.864,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms"));
  const GaitProfile mtp =
      loadGaitProfileCsv(RRF_RESOURCES_DIR "/profiles/synthetic_mtp_running_3p5ms.csv",
                         parseColumnMapping("pct=pct_gait_cycle,stride=0.864,mtp=mtp_deg,contact=contact"));
  ProfileRefs r;
  r.ankle = ankle.joint(Joint::Ankle);
  r.mtp = mtp.joint(Joint::Mtp);
  r.ankle_torque = std::make_shared<HalfSineContactTorque>(
      ankle.periodS(), contactPhases(ankle.samples().time_s, ankle.samples().contact, ankle.periodS()), 5.0);
  r.mtp_torque = std::make_shared<HalfSineContactTorque>(
      mtp.periodS(), contactPhases(mtp.samples().time_s, mtp.samples().contact, mtp.periodS()), 5.0);
  return r;
}

enum class NormalTrial { SinePid, SineAdaptive, ProfilePid, ProfileAdaptive, TorqueMode, HybridPid, HybridAdaptive };

inline const char* normalTrialName(NormalTrial t) {
  switch (t) {
    case NormalTrial::SinePid:
      return "sine PID";
    case NormalTrial::SineAdaptive:
      return "sine adaptive";
    case NormalTrial::ProfilePid:
      return "Fukuchi profile PID (ankle + MTP)";
    case NormalTrial::ProfileAdaptive:
      return "Fukuchi profile adaptive (ankle + MTP)";
    case NormalTrial::TorqueMode:
      return "torque mode";
    case NormalTrial::HybridPid:
      return "hybrid PID (ankle + MTP)";
    case NormalTrial::HybridAdaptive:
      return "hybrid adaptive (ankle + MTP)";
  }
  return "?";
}

inline EngineConfig normalTrialConfig(NormalTrial t) {
  const bool adaptive =
      t == NormalTrial::SineAdaptive || t == NormalTrial::ProfileAdaptive || t == NormalTrial::HybridAdaptive;
  EngineConfig c = sineAnkleConfig(adaptive ? PositionLaw::Adaptive : PositionLaw::Pid);
  if (t == NormalTrial::SinePid || t == NormalTrial::SineAdaptive) return c;
  if (t == NormalTrial::TorqueMode) {
    c.mode = ControlMode::Torque;
    c.axes[0].torque_reference = std::make_shared<ConstantTorque>(-5.0);
    return c;
  }
  const ProfileRefs p = shippedProfiles();
  c.axes[0].reference = p.ankle;
  c.axes[1].enabled = true;
  c.axes[1].law = c.axes[0].law;
  c.axes[1].reference = p.mtp;
  if (t == NormalTrial::HybridPid || t == NormalTrial::HybridAdaptive) {
    c.mode = ControlMode::Hybrid;
    c.axes[0].torque_reference = p.ankle_torque;
    c.axes[1].torque_reference = p.mtp_torque;
  }
  return c;
}

}  // namespace rrf::test
