#include "trial/sim_trial.hpp"

#include <cmath>
#include <stdexcept>

#include "twin/axis_twin.hpp"

namespace rrf {

std::string_view controllerName(ControllerKind k) noexcept { return k == ControllerKind::Pid ? "pid" : "adaptive"; }

std::optional<ControllerKind> parseControllerKind(std::string_view s) noexcept {
  if (s == "pid") return ControllerKind::Pid;
  if (s == "adaptive") return ControllerKind::Adaptive;
  return std::nullopt;
}

namespace {

struct AxisRun {
  Joint joint;
  const JointTrialSetup* setup;
  AxisTwin twin;
  std::unique_ptr<Controller> controller;
  AdaptiveController* adaptive = nullptr;
  TrackingMetricsAccumulator metrics;
  JointTrialResult result;
};

}  // namespace

SimTrialResult runSimTrial(const SimTrialConfig& cfg) {
  if (!(cfg.duration_s > 0.0 && std::isfinite(cfg.duration_s)))
    throw std::invalid_argument("trial duration must be > 0 s");
  if (!(cfg.control_rate_hz >= 100.0 && cfg.control_rate_hz <= 5000.0))
    throw std::invalid_argument("control rate must be within 100-5000 Hz");
  const double dt = 1.0 / cfg.control_rate_hz;
  const auto cycles = static_cast<std::size_t>(std::llround(cfg.duration_s * cfg.control_rate_hz));

  std::vector<AxisRun> axes;
  axes.reserve(kJointCount);
  for (Joint j : kAllJoints) {
    const auto& setup = cfg.joints[jointIndex(j)];
    if (!setup) continue;
    if (!setup->reference) throw std::invalid_argument(std::string(jointName(j)) + ": no reference");
    AxisTwinParams tp = cfg.twin.axis(j);
    if (auto why = validateForRate(tp, cfg.control_rate_hz))
      throw std::invalid_argument(std::string(jointName(j)) + ": " + *why);
    tp.initial_angle_rad = setup->reference->at(0.0).angle_rad;
    AxisRun run{j,       &*setup, AxisTwin(tp, axisSeed(cfg.seed, j)),
                nullptr, nullptr, TrackingMetricsAccumulator(cfg.steady_start_s, setup->reference->hasContactPhases()),
                {}};
    if (cfg.controller == ControllerKind::Pid) {
      if (auto why = validate(setup->pid, cfg.control_rate_hz))
        throw std::invalid_argument(std::string(jointName(j)) + ": " + *why);
      run.controller = std::make_unique<PidController>(setup->pid);
    } else {
      if (auto why = validate(setup->adaptive, cfg.control_rate_hz))
        throw std::invalid_argument(std::string(jointName(j)) + ": " + *why);
      auto a = std::make_unique<AdaptiveController>(setup->adaptive);
      run.adaptive = a.get();
      run.controller = std::move(a);
    }
    run.result.joint = j;
    if (cfg.record_trace) {
      auto& tr = run.result.trace;
      for (auto* v : {&tr.t_s, &tr.reference_rad, &tr.measured_rad, &tr.torque_cmd_Nm, &tr.speed_limit_motor_rad_s})
        v->reserve(cycles);
      tr.in_contact.reserve(cycles);
      if (run.adaptive) tr.estimates.reserve(cycles);
    }
    axes.push_back(std::move(run));
  }
  if (axes.empty()) throw std::invalid_argument("trial has no joint with a reference to run");

  for (std::size_t k = 0; k < cycles; ++k) {
    const double t = static_cast<double>(k) * dt;
    for (auto& ax : axes) {
      if (ax.result.unstable) continue;
      const AxisMeasurement m = ax.twin.read();
      ControlInput in;
      in.joint_angle_rad = m.joint_angle_rad;
      in.proximal_angle_rad = m.proximal_angle_rad;
      in.dt_s = dt;
      in.ref = ax.setup->reference->at(t);
      const ControlOutput out = ax.controller->step(in);
      ax.metrics.add(t, in.ref.angle_rad, m.joint_angle_rad, in.ref.in_contact);
      if (cfg.record_trace) {
        auto& tr = ax.result.trace;
        tr.t_s.push_back(t);
        tr.reference_rad.push_back(in.ref.angle_rad);
        tr.measured_rad.push_back(m.joint_angle_rad);
        tr.torque_cmd_Nm.push_back(out.torque_cmd_Nm);
        tr.speed_limit_motor_rad_s.push_back(out.speed_limit_motor_rad_s);
        tr.in_contact.push_back(in.ref.in_contact ? 1 : 0);
        if (ax.adaptive) tr.estimates.push_back(ax.adaptive->estimates());
      }
      const double err = m.joint_angle_rad - in.ref.angle_rad;
      if (!std::isfinite(err) || std::abs(err) > cfg.abort_error_rad || !std::isfinite(out.torque_cmd_Nm)) {
        ax.result.unstable = true;
        ax.result.unstable_at_s = t;
        continue;
      }
      ax.twin.advance(AxisCommand{out.torque_cmd_Nm, out.speed_limit_motor_rad_s, 0.0}, dt);
    }
  }

  SimTrialResult res;
  res.cycles = cycles;
  for (auto& ax : axes) {
    ax.result.metrics = ax.metrics.result();
    if (ax.adaptive) {
      ax.result.final_estimates = ax.adaptive->estimates();
      ax.result.psi_at_upper_bound_fraction = ax.adaptive->psiAtUpperBoundFraction();
    }
    res.joints.push_back(std::move(ax.result));
  }
  return res;
}

}  // namespace rrf
