#include "trial/sim_trial.hpp"

#include <cmath>
#include <stdexcept>

#include "engine/twin_rig_io.hpp"
#include "trial/trial_sequence.hpp"

namespace rrf {

std::string_view controllerName(ControllerKind k) noexcept { return k == ControllerKind::Pid ? "pid" : "adaptive"; }

std::optional<ControllerKind> parseControllerKind(std::string_view s) noexcept {
  if (s == "pid") return ControllerKind::Pid;
  if (s == "adaptive") return ControllerKind::Adaptive;
  return std::nullopt;
}

std::optional<ControlMode> parseControlMode(std::string_view s) noexcept {
  for (ControlMode m : {ControlMode::Position, ControlMode::Torque, ControlMode::Hybrid})
    if (s == modeName(m)) return m;
  return std::nullopt;
}

FrictionModel frictionModelFromTwin(const AxisTwinParams& p) noexcept {
  FrictionModel m;
  m.kappa_phi_Nm_per_rad = p.ccm.kappa_phi_Nm_per_rad;
  m.kappa_eta_Nm = p.ccm.kappa_eta_Nm;
  m.nu_c_Nm_s_per_rad = p.ccm.nu_c_Nm_s_per_rad;
  m.offset_T0_Nm = p.ccm.offset_T0_Nm;
  m.bw_rho_per_rad = p.ccm.bw_rho_per_rad;
  m.bw_sigma = p.ccm.bw_sigma;
  m.bw_n = p.ccm.bw_n;
  return m;
}

EngineConfig engineConfigFor(const SimTrialConfig& cfg) {
  if (!(cfg.duration_s > 0.0 && std::isfinite(cfg.duration_s)))
    throw std::invalid_argument("trial duration must be > 0 s");
  if (!(cfg.control_rate_hz >= 100.0 && cfg.control_rate_hz <= 5000.0))
    throw std::invalid_argument("control rate must be within 100-5000 Hz");
  if (!(cfg.ramp_in_s >= 0.0 && std::isfinite(cfg.ramp_in_s))) throw std::invalid_argument("ramp-in must be >= 0 s");
  EngineConfig c;
  c.rate_hz = cfg.control_rate_hz;
  c.mode = cfg.mode;
  c.ramp_in_s = cfg.ramp_in_s;
  c.hybrid_reentry_s = cfg.hybrid_reentry_s;
  c.lock_memory = false;  // a trial on the simulated clock has nothing to protect from paging
  for (AxisConfig& a : c.axes) {
    a.pid = withFiltersForRate(a.pid, c.rate_hz);
    a.adaptive = withFiltersForRate(a.adaptive, c.rate_hz);
  }
  bool any = false;
  for (Joint j : kAllJoints) {
    const auto& s = cfg.joints[jointIndex(j)];
    if (!s) continue;
    if (!s->reference) throw std::invalid_argument(std::string(jointName(j)) + ": no reference");
    AxisConfig& a = c.axes[jointIndex(j)];
    a.enabled = true;
    a.law = cfg.controller == ControllerKind::Pid ? PositionLaw::Pid : PositionLaw::Adaptive;
    a.pid = s->pid;
    a.adaptive = s->adaptive;
    a.torque = s->torque;
    a.friction = withFiltersForRate(s->friction, c.rate_hz);
    a.reference = s->reference;
    a.torque_reference = s->torque_reference;
    any = true;
  }
  if (!any) throw std::invalid_argument("trial has no joint with a reference to run");
  if (auto why = validate(c)) throw std::invalid_argument(*why);
  return c;
}

RigTwinParams twinFor(const SimTrialConfig& cfg) {
  RigTwinParams t = cfg.twin;
  for (Joint j : kAllJoints)
    if (const auto& s = cfg.joints[jointIndex(j)]; s && s->reference)
      t.axis(j).initial_angle_rad = s->reference->at(0.0).angle_rad;
  return t;
}

TrialMetricsSink metricsSinkFor(const SimTrialConfig& cfg) {
  std::array<std::optional<AdaptiveGains>, kJointCount> adaptive{};
  std::array<double, kJointCount> clamp{};
  for (Joint j : kAllJoints) {
    const auto& s = cfg.joints[jointIndex(j)];
    if (!s) continue;
    if (cfg.controller == ControllerKind::Adaptive) adaptive[jointIndex(j)] = s->adaptive;
    clamp[jointIndex(j)] =
        cfg.controller == ControllerKind::Adaptive ? s->adaptive.output_limit_Nm : s->pid.output_limit_Nm;
  }
  return TrialMetricsSink(cfg.steady_start_s, adaptive, clamp);
}

JointTrialResult jointResultOf(Joint j, const TrialMetrics& m, const TrialMetricsSink& figures,
                               const std::optional<TripRecord>& trip) {
  JointTrialResult r;
  r.joint = j;
  const TrialJointMetrics& jm = m.joints[jointIndex(j)];
  if (jm.present) r.metrics = jm.metrics;
  r.figures = figures.figures(j);
  r.figures.speed_limited_fraction = jm.speed_limited_fraction;
  // A joint without running samples (the trial tripped at once) has no figures (NaN prints as "-").
  if (trip || !jm.present) {
    r.unstable = true;
    r.unstable_at_s = trip ? trip->t_s : 0.0;
  }
  return r;
}

namespace {

// Keeps each run joint's channels when a trace is asked for.
class TraceSink final : public SampleSink {
 public:
  explicit TraceSink(std::array<JointTrace*, kJointCount> traces) : traces_(traces) {}
  void onSamples(const EngineSample* s, std::size_t n) override {
    for (std::size_t k = 0; k < n; ++k) {
      if (s[k].state != EngineState::Running) continue;
      for (std::size_t i = 0; i < kJointCount; ++i) {
        JointTrace* tr = traces_[i];
        if (!tr) continue;
        const AxisSample& a = s[k].axes[i];
        tr->t_s.push_back(s[k].t_s);
        tr->reference_rad.push_back(a.ref_angle_rad);
        tr->measured_rad.push_back(a.joint_angle_rad);
        tr->torque_cmd_Nm.push_back(a.torque_cmd_Nm);
        tr->speed_limit_motor_rad_s.push_back(a.speed_limit_motor_rad_s);
        tr->in_contact.push_back(a.in_contact);
        tr->estimates.push_back(a.estimates);
      }
    }
  }

 private:
  std::array<JointTrace*, kJointCount> traces_;
};

}  // namespace

SimTrialResult runSimTrial(const SimTrialConfig& cfg) {
  const EngineConfig c = engineConfigFor(cfg);
  const RigTwinParams twin = twinFor(cfg);
  for (Joint j : kAllJoints)
    if (auto why = validateForRate(twin.axis(j), c.rate_hz))
      throw std::invalid_argument(std::string(jointName(j)) + ": " + *why);
  Engine engine(c, std::make_unique<TwinRigIo>(twin, cfg.seed, 1.0 / c.rate_hz), std::make_unique<SimulatedClock>());
  SampleHub hub(engine);
  TrialMetricsSink metrics = metricsSinkFor(cfg);
  hub.addSink(&metrics);
  const auto running_cycles = static_cast<std::uint64_t>(std::llround(cfg.duration_s * cfg.control_rate_hz));
  std::array<JointTrialResult, kJointCount> traced{};
  std::array<JointTrace*, kJointCount> traces{};
  if (cfg.record_trace)
    for (Joint j : kAllJoints)
      if (cfg.joints[jointIndex(j)]) {
        JointTrace& tr = traced[jointIndex(j)].trace;
        for (auto* v : {&tr.t_s, &tr.reference_rad, &tr.measured_rad, &tr.torque_cmd_Nm, &tr.speed_limit_motor_rad_s})
          v->reserve(running_cycles + 1);
        traces[jointIndex(j)] = &tr;
      }
  TraceSink trace_sink(traces);
  if (cfg.record_trace) hub.addSink(&trace_sink);

  TrialSequenceHooks hooks;
  hooks.advance = [&](std::uint64_t n) { engine.runCycles(n); };
  hooks.pump = [&] { hub.pump(); };
  const TrialSequenceResult seq = runTrialSequence(engine, running_cycles, hooks);
  hub.removeSink(&metrics);
  if (cfg.record_trace) hub.removeSink(&trace_sink);

  SimTrialResult res;
  res.metrics = metrics.metrics();
  res.trip = seq.trip;
  res.cycles = metrics.runningSamples();
  for (Joint j : kAllJoints) {
    if (!cfg.joints[jointIndex(j)]) continue;
    JointTrialResult r = jointResultOf(j, res.metrics, metrics, seq.trip);
    r.trace = std::move(traced[jointIndex(j)].trace);
    res.joints.push_back(std::move(r));
  }
  return res;
}

}  // namespace rrf
