#include "identify/ccm_identification.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include "twin/axis_twin.hpp"
#include "twin/ccm_axis_plant.hpp"
#include "twin/twin_params_file.hpp"

namespace rrf {
namespace {

using Clock = std::chrono::steady_clock;

// The free state of a segment, in the coordinates that keep the problem well conditioned: joint angle
// and velocity (the rigid motion), the cable stretch seen at the proximal pulley s = phi_p - n phi and
// its rate (the stiff cable mode, ~150 Hz), and Bouc-Wen eta. In (phi_p, phi) a change of one angle
// alone would ring the cable mode and dominate every derivative.
// Then, when the fit follows the CCM's drift, the segment's friction scale (as ln s) and its offset
// change dT_0: the twin's drift (docs/digital-twin.md) moves both within seconds, and a fit that cannot
// follow them bends every other parameter to make up for it. Each is pulled to 0 by a prior (one
// residual each, ln s / kDriftScaleSd and dT_0 / kDriftOffsetSdNm), so their mean stays in the
// parameters.
constexpr int kStateSize = 7;
constexpr double kDriftScaleSd = 0.1;
constexpr double kDriftOffsetSdNm = 0.02;
using SegmentState = std::array<double, kStateSize>;

struct Segment {
  std::size_t record = 0;
  std::size_t begin = 0, end = 0;  // samples [begin, end)
};

// Outputs of a simulated segment, one per sample.
struct SegmentOutputs {
  double* joint_angle_rad = nullptr;
  double* proximal_angle_rad = nullptr;
  double* actuator_torque_Nm = nullptr;
  double* friction_torque_Nm = nullptr;  // optional
};

// Simulates samples [seg.begin, seg.end) of rec from the state x0 at seg.begin, open loop from the
// recorded commands (delayed as the drive is), and writes what the sensors would read at each sample
// (the state before that sample's command acts). The samples before the segment supply the delayed
// commands at its start.
void simulateSegment(const CcmAxisPlant& plant, const AxisRecord& rec, const Segment& seg, const PlantState& x0,
                     const TwinStepping& st, const SegmentOutputs& out, double friction_scale = 1.0,
                     double offset_change_Nm = 0.0) {
  PlantState x = x0;
  PlantInput u;
  u.offset_T0_Nm = plant.params().ccm.offset_T0_Nm + offset_change_Nm;
  u.friction_scale = friction_scale;
  const auto n_sub = static_cast<std::size_t>(st.substeps);
  for (std::size_t k = seg.begin; k < seg.end; ++k) {
    const std::size_t i = k - seg.begin;
    out.joint_angle_rad[i] = x.joint_angle_rad;
    out.proximal_angle_rad[i] = x.proximal_angle_rad;
    if (out.actuator_torque_Nm) out.actuator_torque_Nm[i] = x.actuator_torque_Nm;
    if (out.friction_torque_Nm) out.friction_torque_Nm[i] = plant.frictionTorqueNm(x, u);
    if (k + 1 == seg.end) break;
    for (std::size_t j = 0; j < n_sub; ++j) {
      const std::size_t now = k * n_sub + j;
      if (now >= st.delay_substeps) {
        const std::size_t src = (now - st.delay_substeps) / n_sub;
        u.torque_cmd_Nm = rec.torque_cmd_Nm[src];
        u.speed_limit_motor_rad_s = rec.speed_limit_motor_rad_s[src];
      } else {
        u.torque_cmd_Nm = 0.0;
        u.speed_limit_motor_rad_s = 0.0;
      }
      plant.step(x, u, st.step_s);
    }
  }
}

PlantState plantStateOf(const SegmentState& s, double n, double actuator_torque_Nm) {
  PlantState x;
  x.joint_angle_rad = s[0];
  x.joint_velocity_rad_s = s[1];
  x.proximal_angle_rad = n * s[0] + s[2];
  x.proximal_velocity_rad_s = n * s[1] + s[3];
  x.bw_eta = s[4];
  x.actuator_torque_Nm = actuator_torque_Nm;
  return x;
}

double meanOf(const std::vector<double>& v, std::size_t b, std::size_t e) {
  double s = 0.0;
  for (std::size_t i = b; i < e; ++i) s += v[i];
  return e > b ? s / static_cast<double>(e - b) : 0.0;
}

// White-noise level of a smooth signal plus noise: the second difference of white noise of SD s has
// variance 6 s^2, and a signal below the sampling rate adds little to it.
double noiseSd(const std::vector<double>& v) {
  if (v.size() < 3) return 0.0;
  double ss = 0.0;
  for (std::size_t i = 1; i + 1 < v.size(); ++i) {
    const double d2 = v[i + 1] - 2.0 * v[i] + v[i - 1];
    ss += d2 * d2;
  }
  return std::sqrt(ss / static_cast<double>(v.size() - 2) / 6.0);
}

double rmsAboutMean(const std::vector<double>& v) {
  const double m = meanOf(v, 0, v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - m) * (x - m);
  return v.empty() ? 0.0 : std::sqrt(ss / static_cast<double>(v.size()));
}

// Least-squares slope of v over [k - w, k + w] (clipped to the record), per sample.
double slopeAt(const std::vector<double>& v, std::size_t k, std::size_t w, double period_s) {
  const std::size_t b = k >= w ? k - w : 0;
  const std::size_t e = std::min(v.size(), k + w + 1);
  const double n = static_cast<double>(e - b);
  if (n < 2) return 0.0;
  double st = 0, sv = 0, stt = 0, stv = 0;
  for (std::size_t i = b; i < e; ++i) {
    const double t = static_cast<double>(i) * period_s;
    st += t;
    sv += v[i];
    stt += t * t;
    stv += t * v[i];
  }
  const double den = n * stt - st * st;
  return den > 0 ? (n * stv - st * sv) / den : 0.0;
}

void checkRecord(const AxisRecord& r, double segment_s) {
  const std::size_t n = r.size();
  auto same = [&](const std::vector<double>& v, const char* what) {
    if (v.size() != n)
      throw IdentificationError(r.label + ": " + what + " has " + std::to_string(v.size()) +
                                " samples, the torque command " + std::to_string(n));
  };
  same(r.speed_limit_motor_rad_s, "the speed limit");
  same(r.joint_angle_rad, "the joint angle");
  same(r.proximal_angle_rad, "the proximal angle");
  if (!r.actuator_torque_Nm.empty()) same(r.actuator_torque_Nm, "the actuator torque");
  if (!(r.period_s > 0.0 && r.period_s <= 0.02))
    throw IdentificationError(r.label + ": control period " + std::to_string(r.period_s) +
                              " s is not within (0, 0.02] s");
  const auto seg_n = static_cast<std::size_t>(std::llround(segment_s / r.period_s));
  if (n < 2 * seg_n)
    throw IdentificationError(r.label + ": " + std::to_string(n) + " samples, fewer than two segments of " +
                              std::to_string(segment_s) + " s: record a longer trial or shorten the segments");
  for (std::size_t k = 0; k < n; ++k) {
    const bool finite = std::isfinite(r.torque_cmd_Nm[k]) && std::isfinite(r.speed_limit_motor_rad_s[k]) &&
                        std::isfinite(r.joint_angle_rad[k]) && std::isfinite(r.proximal_angle_rad[k]) &&
                        (r.actuator_torque_Nm.empty() || std::isfinite(r.actuator_torque_Nm[k]));
    if (!finite) throw IdentificationError(r.label + ": sample " + std::to_string(k) + " has a non-finite value");
  }
}

// The global parameters as the solver sees them (theta) and as the plant does.
struct FreeParam {
  std::size_t candidate = 0;  // index into fitCandidates()
  std::string key;
  FitScale scale = FitScale::Log;
  double prior = 0.0;
  double step = 1.0;  // Linear: value per unit of theta
};

AxisTwinParams applyTheta(const AxisTwinParams& prior, const std::vector<FreeParam>& free, const double* theta) {
  AxisTwinParams p = prior;
  for (std::size_t i = 0; i < free.size(); ++i) {
    double* field = twinParamField(p, free[i].key);
    *field =
        free[i].scale == FitScale::Log ? free[i].prior * std::exp(theta[i]) : free[i].prior + free[i].step * theta[i];
  }
  return p;
}

// The whole multiple-shooting problem over some records: segments, their states, the channel weights.
struct Channels {
  double joint_sd = 1.0, proximal_sd = 1.0, torque_sd = 1.0;
  bool torque = false;
};

class Shooting {
 public:
  Shooting(const std::vector<AxisRecord>& records, const AxisTwinParams& prior, std::vector<FreeParam> free,
           const FitOptions& o, bool follow_drift)
      : records_(records), prior_(prior), free_(std::move(free)), theta_(free_.size(), 0.0), drift_(follow_drift) {
    for (std::size_t r = 0; r < records.size(); ++r) {
      const AxisRecord& rec = records[r];
      checkRecord(rec, o.segment_s);
      appendSegments(r, o.segment_s);
      Channels c;
      const double q_joint = 2.0 * M_PI / prior.encoder.joint_counts_per_rev / std::sqrt(12.0);
      const double q_prox = 2.0 * M_PI / prior.encoder.proximal_counts_per_rev / std::sqrt(12.0);
      c.joint_sd = std::max(noiseSd(rec.joint_angle_rad), q_joint);
      c.proximal_sd = std::max(noiseSd(rec.proximal_angle_rad), q_prox);
      c.torque = !rec.actuator_torque_Nm.empty();
      if (c.torque)
        c.torque_sd = std::max({noiseSd(rec.actuator_torque_Nm), 0.01 * rmsAboutMean(rec.actuator_torque_Nm), 1e-4});
      channels_.push_back(c);
    }
    states_.resize(segments_.size());
    for (std::size_t i = 0; i < segments_.size(); ++i) states_[i] = initialGuess(segments_[i]);
  }

  // Cuts the records into segments of segment_s; a segment starting where one did keeps its state.
  void resegment(double segment_s) {
    const std::vector<Segment> old_segments = segments_;
    const std::vector<SegmentState> old_states = states_;
    segments_.clear();
    for (std::size_t r = 0; r < records_.size(); ++r) appendSegments(r, segment_s);
    states_.resize(segments_.size());
    for (std::size_t i = 0; i < segments_.size(); ++i) {
      states_[i] = initialGuess(segments_[i]);
      for (std::size_t j = 0; j < old_segments.size(); ++j)
        if (old_segments[j].record == segments_[i].record && old_segments[j].begin == segments_[i].begin)
          states_[i] = old_states[j];
    }
  }

  void followDrift(bool on) { drift_ = on; }
  const std::vector<Segment>& segments() const { return segments_; }
  std::vector<SegmentState>& states() { return states_; }
  std::vector<double>& theta() { return theta_; }
  const std::vector<FreeParam>& freeParams() const { return free_; }
  AxisTwinParams params() const { return applyTheta(prior_, free_, theta_.data()); }
  AxisTwinParams paramsAt(const double* theta) const { return applyTheta(prior_, free_, theta); }
  const Channels& channels(std::size_t record) const { return channels_[record]; }
  const AxisRecord& record(std::size_t r) const { return records_[r]; }
  std::size_t residualCount(const Segment& s) const {
    return (s.end - s.begin) * (channels_[s.record].torque ? 3u : 2u) + 2u;
  }

  double initialTorque(const Segment& s) const {
    const AxisRecord& rec = records_[s.record];
    if (!rec.actuator_torque_Nm.empty()) return rec.actuator_torque_Nm[s.begin];
    return s.begin > 0 ? rec.torque_cmd_Nm[s.begin - 1] : 0.0;
  }

  // Residuals of one segment for global parameters p and its state; weighted by the channel noise.
  void residuals(const AxisTwinParams& p, const Segment& s, const SegmentState& state, double* r) const {
    const AxisRecord& rec = records_[s.record];
    const Channels& c = channels_[s.record];
    const std::size_t n = s.end - s.begin;
    const CcmAxisPlant plant(p);
    SegmentOutputs out{r, r + n, c.torque ? r + 2 * n : nullptr, nullptr};
    simulateSegment(plant, rec, s, plantStateOf(state, transmissionRatio(p), initialTorque(s)),
                    twinSteppingFor(p, rec.period_s), out, drift_ ? std::exp(state[5]) : 1.0, drift_ ? state[6] : 0.0);
    const std::size_t m = residualCount(s);
    r[m - 2] = state[5] / kDriftScaleSd;
    r[m - 1] = state[6] / kDriftOffsetSdNm;
    for (std::size_t i = 0; i < n; ++i) {
      r[i] = (r[i] - rec.joint_angle_rad[s.begin + i]) / c.joint_sd;
      r[n + i] = (r[n + i] - rec.proximal_angle_rad[s.begin + i]) / c.proximal_sd;
      if (c.torque) r[2 * n + i] = (r[2 * n + i] - rec.actuator_torque_Nm[s.begin + i]) / c.torque_sd;
    }
  }

  // The simulated channels of a whole record with the current parameters and segment states.
  struct Simulated {
    std::vector<double> joint, proximal, torque, friction;
  };
  Simulated simulateRecord(std::size_t r) const {
    const AxisRecord& rec = records_[r];
    const AxisTwinParams p = params();
    const CcmAxisPlant plant(p);
    const TwinStepping st = twinSteppingFor(p, rec.period_s);
    Simulated sim;
    sim.joint.assign(rec.size(), std::nan(""));
    sim.proximal = sim.joint;
    sim.torque = sim.joint;
    sim.friction = sim.joint;
    for (std::size_t i = 0; i < segments_.size(); ++i) {
      const Segment& s = segments_[i];
      if (s.record != r) continue;
      SegmentOutputs out{sim.joint.data() + s.begin, sim.proximal.data() + s.begin, sim.torque.data() + s.begin,
                         sim.friction.data() + s.begin};
      simulateSegment(plant, rec, s, plantStateOf(states_[i], transmissionRatio(p), initialTorque(s)), st, out,
                      drift_ ? std::exp(states_[i][5]) : 1.0, drift_ ? states_[i][6] : 0.0);
    }
    return sim;
  }

  RecordFit recordFit(std::size_t r) const {
    const AxisRecord& rec = records_[r];
    const Simulated sim = simulateRecord(r);
    auto channel = [](const std::vector<double>& meas, const std::vector<double>& model, double sd) {
      ChannelFit f;
      double ss = 0.0;
      for (std::size_t i = 0; i < meas.size(); ++i) ss += (model[i] - meas[i]) * (model[i] - meas[i]);
      f.rms_error = std::sqrt(ss / static_cast<double>(meas.size()));
      const double spread = rmsAboutMean(meas);
      f.nrmse = spread > 0 ? f.rms_error / spread : std::nan("");
      f.noise_sd = sd;
      return f;
    };
    RecordFit fit;
    fit.label = rec.label;
    fit.joint_angle = channel(rec.joint_angle_rad, sim.joint, channels_[r].joint_sd);
    fit.proximal_angle = channel(rec.proximal_angle_rad, sim.proximal, channels_[r].proximal_sd);
    if (channels_[r].torque) fit.actuator_torque = channel(rec.actuator_torque_Nm, sim.torque, channels_[r].torque_sd);
    return fit;
  }

 private:
  void appendSegments(std::size_t r, double segment_s) {
    const AxisRecord& rec = records_[r];
    const auto seg_n = std::max<std::size_t>(2, static_cast<std::size_t>(std::llround(segment_s / rec.period_s)));
    const std::size_t count = std::max<std::size_t>(1, rec.size() / seg_n);
    for (std::size_t s = 0; s < count; ++s)
      segments_.push_back(Segment{r, s * seg_n, s + 1 == count ? rec.size() : (s + 1) * seg_n});
  }

  SegmentState initialGuess(const Segment& s) const {
    const AxisRecord& rec = records_[s.record];
    constexpr std::size_t kHalfWindow = 10;
    SegmentState st{};
    st[0] = rec.joint_angle_rad[s.begin];
    st[1] = slopeAt(rec.joint_angle_rad, s.begin, kHalfWindow, rec.period_s);
    // Quasi-static stretch: the cables carry about the actuator torque, 2 k r_p^2 s of it.
    const double r_p = prior_.ccm.proximal_radius_m;
    st[2] = initialTorque(s) / (2.0 * prior_.ccm.cable_stiffness_N_per_m * r_p * r_p);
    st[3] = 0.0;
    st[4] = std::abs(st[1]) > 0.02 ? std::copysign(0.9, st[1]) : 0.0;
    st[5] = 0.0;
    st[6] = 0.0;
    return st;
  }

  const std::vector<AxisRecord>& records_;
  AxisTwinParams prior_;
  std::vector<FreeParam> free_;
  std::vector<double> theta_;
  std::vector<Segment> segments_;
  std::vector<SegmentState> states_;
  std::vector<Channels> channels_;
  bool drift_ = true;
};

// One segment's residuals for Ceres. With globals: blocks are (theta, state); without: (state), the
// parameters held at the values given.
class SegmentCost {
 public:
  SegmentCost(const Shooting& sh, std::size_t segment, std::optional<AxisTwinParams> held)
      : sh_(sh), seg_(sh.segments()[segment]), held_(std::move(held)) {}
  bool operator()(double const* const* blocks, double* residuals) const {
    const double* state = blocks[held_ ? 0 : 1];
    SegmentState s;
    std::copy(state, state + kStateSize, s.begin());
    sh_.residuals(held_ ? *held_ : sh_.paramsAt(blocks[0]), seg_, s, residuals);
    for (std::size_t i = 0, n = sh_.residualCount(seg_); i < n; ++i)
      if (!std::isfinite(residuals[i])) return false;
    return true;
  }

 private:
  const Shooting& sh_;
  Segment seg_;
  std::optional<AxisTwinParams> held_;
};

class ProgressCallback final : public ceres::IterationCallback {
 public:
  ProgressCallback(Joint j, const FitOptions& o, Clock::time_point start, int first_iteration)
      : joint_(j), o_(o), start_(start), first_(first_iteration) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (o_.on_progress) {
      FitProgress p;
      p.joint = joint_;
      p.iteration = first_ + s.iteration;
      p.max_iterations = o_.max_iterations;
      p.cost = s.cost;
      p.elapsed_s = std::chrono::duration<double>(Clock::now() - start_).count();
      o_.on_progress(p);
    }
    if (o_.cancel && o_.cancel->load()) {
      cancelled_ = true;
      return ceres::SOLVER_ABORT;
    }
    return ceres::SOLVER_CONTINUE;
  }
  bool cancelled() const { return cancelled_; }

 private:
  Joint joint_;
  const FitOptions& o_;
  Clock::time_point start_;
  int first_ = 0;
  bool cancelled_ = false;
};

struct SolveOutcome {
  ceres::Solver::Summary summary;
  bool cancelled = false;
  std::unique_ptr<ceres::Problem> problem;  // kept for the Jacobian at the optimum
  std::vector<ceres::ResidualBlockId> blocks;
};

void setStateBounds(ceres::Problem& problem, double* state) {
  problem.SetParameterLowerBound(state, 4, -1.0);
  problem.SetParameterUpperBound(state, 4, 1.0);
  problem.SetParameterLowerBound(state, 5, -0.7);
  problem.SetParameterUpperBound(state, 5, 0.7);
  problem.SetParameterLowerBound(state, 6, -1.0);
  problem.SetParameterUpperBound(state, 6, 1.0);
}

// With the parameters held, the segments are independent: each its own five-unknown problem.
void solveStatesOnly(Shooting& sh, const AxisTwinParams& held, int max_iterations) {
  for (std::size_t i = 0; i < sh.segments().size(); ++i) {
    ceres::Problem problem;
    double* state = sh.states()[i].data();
    auto* cost = new ceres::DynamicNumericDiffCostFunction<SegmentCost, ceres::FORWARD>(new SegmentCost(sh, i, held));
    cost->AddParameterBlock(kStateSize);
    cost->SetNumResiduals(static_cast<int>(sh.residualCount(sh.segments()[i])));
    problem.AddResidualBlock(cost, nullptr, state);
    setStateBounds(problem, state);
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = max_iterations;
    so.logging_type = ceres::SILENT;
    so.function_tolerance = 1e-9;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
  }
}

// Solves the multiple-shooting problem: the segment states and the global parameters.
SolveOutcome solveShooting(Shooting& sh, std::optional<AxisTwinParams> held, Joint joint, const FitOptions& o,
                           int max_iterations, Clock::time_point start, int first_iteration = 0) {
  SolveOutcome out;
  ceres::Problem::Options po;
  out.problem = std::make_unique<ceres::Problem>(po);
  ceres::Problem& problem = *out.problem;
  double* theta = sh.theta().data();
  const bool globals = !held && !sh.theta().empty();
  if (globals) {
    problem.AddParameterBlock(theta, static_cast<int>(sh.theta().size()));
    for (std::size_t i = 0; i < sh.freeParams().size(); ++i) {
      const FreeParam& f = sh.freeParams()[i];
      const FitParameterSpec& spec = fitCandidates()[f.candidate].spec;
      const double lo = f.scale == FitScale::Log ? std::log(spec.lower) : (spec.lower - f.prior) / f.step;
      const double hi = f.scale == FitScale::Log ? std::log(spec.upper) : (spec.upper - f.prior) / f.step;
      problem.SetParameterLowerBound(theta, static_cast<int>(i), lo);
      problem.SetParameterUpperBound(theta, static_cast<int>(i), hi);
    }
  }
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (std::size_t i = 0; i < sh.segments().size(); ++i) {
    double* state = sh.states()[i].data();
    auto* cost = new ceres::DynamicNumericDiffCostFunction<SegmentCost, ceres::FORWARD>(
        new SegmentCost(sh, i, globals ? std::nullopt : std::optional<AxisTwinParams>(held ? *held : sh.params())));
    if (globals) cost->AddParameterBlock(static_cast<int>(sh.theta().size()));
    cost->AddParameterBlock(kStateSize);
    cost->SetNumResiduals(static_cast<int>(sh.residualCount(sh.segments()[i])));
    std::vector<double*> blocks;
    if (globals) blocks.push_back(theta);
    blocks.push_back(state);
    out.blocks.push_back(problem.AddResidualBlock(cost, nullptr, blocks));
    setStateBounds(problem, state);
    ordering->AddElementToGroup(state, 0);
  }
  if (globals) ordering->AddElementToGroup(theta, 1);

  ceres::Solver::Options so;
  so.linear_solver_type = globals ? ceres::DENSE_SCHUR : ceres::DENSE_QR;
  if (globals) so.linear_solver_ordering = ordering;
  so.max_num_iterations = max_iterations;
  so.num_threads = std::max(1, o.threads);
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.function_tolerance = 1e-7;
  so.parameter_tolerance = 1e-8;
  ProgressCallback progress(joint, o, start, first_iteration);
  if (globals) so.callbacks.push_back(&progress);
  ceres::Solve(so, &problem, &out.summary);
  out.cancelled = progress.cancelled();
  return out;
}

// The marginal covariance of theta: the segment states eliminated from J^T J by the Schur complement,
// then inverted on the subspace the data determine (eigenvalues below 1e-10 of the largest are
// directions the data say nothing about: their variance is reported infinite).
Eigen::MatrixXd thetaCovariance(SolveOutcome& out, Shooting& sh) {
  const auto p = static_cast<Eigen::Index>(sh.theta().size());
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks.push_back(sh.theta().data());
  for (auto& s : sh.states()) eo.parameter_blocks.push_back(s.data());
  eo.residual_blocks = out.blocks;
  eo.apply_loss_function = false;
  double cost = 0.0;
  ceres::CRSMatrix J;
  out.problem->Evaluate(eo, &cost, nullptr, nullptr, &J);
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(p, p);
  std::size_t row = 0;
  std::size_t m_total = 0;
  for (std::size_t i = 0; i < sh.segments().size(); ++i) {
    const std::size_t m = sh.residualCount(sh.segments()[i]);
    m_total += m;
    Eigen::MatrixXd Jg = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(m), p);
    Eigen::MatrixXd Js = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(m), kStateSize);
    const int state_col0 = static_cast<int>(p) + static_cast<int>(i) * kStateSize;
    for (std::size_t r = 0; r < m; ++r, ++row) {
      for (auto k = static_cast<std::size_t>(J.rows[row]); k < static_cast<std::size_t>(J.rows[row + 1]); ++k) {
        const int c = J.cols[k];
        if (c < p)
          Jg(static_cast<Eigen::Index>(r), c) = J.values[k];
        else if (c >= state_col0 && c < state_col0 + kStateSize)
          Js(static_cast<Eigen::Index>(r), c - state_col0) = J.values[k];
      }
    }
    const Eigen::MatrixXd JsJs = Js.transpose() * Js;
    const Eigen::MatrixXd JsJg = Js.transpose() * Jg;
    const Eigen::MatrixXd X = JsJs.completeOrthogonalDecomposition().solve(JsJg);
    S += Jg.transpose() * Jg - JsJg.transpose() * X;
  }
  const double dof =
      static_cast<double>(m_total) - static_cast<double>(p) - static_cast<double>(sh.segments().size() * kStateSize);
  const double chi2 = dof > 0 ? 2.0 * cost / dof : 1.0;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(S);
  const Eigen::VectorXd& ev = eig.eigenvalues();
  const double top = ev.size() > 0 ? ev.maxCoeff() : 0.0;
  Eigen::VectorXd inv(ev.size());
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    inv(i) = ev(i) > 1e-10 * top ? 1.0 / ev(i) : std::numeric_limits<double>::infinity();
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(p, p);
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    const Eigen::VectorXd v = eig.eigenvectors().col(i);
    if (std::isinf(inv(i))) {
      for (Eigen::Index a = 0; a < p; ++a)
        if (std::abs(v(a)) > 1e-3) C(a, a) = std::numeric_limits<double>::infinity();
    } else {
      C += inv(i) * v * v.transpose();
    }
  }
  return chi2 * C;
}

std::vector<FreeParam> freeParamsFor(const AxisTwinParams& prior, const FitOptions& o) {
  const auto& cands = fitCandidates();
  auto listed = [](const std::vector<std::string>& v, const char* key) {
    return std::find(v.begin(), v.end(), key) != v.end();
  };
  for (const auto& k : o.also_free)
    if (std::none_of(cands.begin(), cands.end(), [&](const FitCandidate& c) { return k == c.spec.key; }))
      throw IdentificationError("'" + k + "' is not a parameter the fit can estimate");
  for (const auto& k : o.also_fixed)
    if (std::none_of(cands.begin(), cands.end(), [&](const FitCandidate& c) { return k == c.spec.key; }))
      throw IdentificationError("'" + k + "' is not a parameter the fit can hold (not among its parameters)");
  std::vector<FreeParam> free;
  for (std::size_t i = 0; i < cands.size(); ++i) {
    const FitCandidate& c = cands[i];
    const bool on = (c.default_free || listed(o.also_free, c.spec.key)) && !listed(o.also_fixed, c.spec.key);
    if (!on) continue;
    AxisTwinParams copy = prior;
    FreeParam f;
    f.candidate = i;
    f.key = c.spec.key;
    f.scale = c.spec.scale;
    f.prior = *twinParamField(copy, c.spec.key);
    f.step = (c.spec.upper - c.spec.lower) / 10.0;
    if (f.scale == FitScale::Log && !(f.prior > 0.0))
      throw IdentificationError(std::string(c.spec.key) + ": the prior must be > 0 to be estimated (it is " +
                                std::to_string(f.prior) + ")");
    if (f.scale == FitScale::Linear && !(f.prior >= c.spec.lower && f.prior <= c.spec.upper))
      throw IdentificationError(std::string(c.spec.key) + ": the prior " + std::to_string(f.prior) +
                                " is outside the fit's bounds");
    free.push_back(f);
  }
  return free;
}

}  // namespace

const std::vector<FitCandidate>& fitCandidates() {
  static const std::vector<FitCandidate> c = {
      {{"drive.torque_lag_s", "s", FitScale::Log, 0.1, 20.0}, true, nullptr},
      {{"actuator.inertia_kgm2", "kg m^2", FitScale::Log, 0.2, 5.0}, true, nullptr},
      {{"actuator.viscous_Nm_s_per_rad", "N m s/rad", FitScale::Log, 0.05, 20.0},
       false,
       "acts on the proximal velocity exactly as ccm.nu_c does: only their sum is identifiable, estimated as "
       "ccm.nu_c"},
      {{"ccm.cable_stiffness_N_per_m", "N/m", FitScale::Log, 0.1, 10.0},
       false,
       "sets only the static stretch, a few proximal encoder counts: the cost is flat along it (freed on a 20 s "
       "chirp it moved 7 % off the truth while its standard error claimed 0.6 %)"},
      {{"ccm.cable_damping_N_s_per_m", "N s/m", FitScale::Log, 0.01, 100.0},
       false,
       "damps the cable mode (~150 Hz), which an excitation below 20 Hz does not reach"},
      {{"ccm.kappa_phi_Nm_per_rad", "N m/rad", FitScale::Log, 0.01, 100.0}, true, nullptr},
      {{"ccm.kappa_eta_Nm", "N m", FitScale::Log, 0.1, 10.0}, true, nullptr},
      {{"ccm.nu_c_Nm_s_per_rad", "N m s/rad", FitScale::Log, 0.01, 100.0}, true, nullptr},
      {{"ccm.offset_T0_Nm", "N m", FitScale::Linear, -2.0, 2.0}, true, nullptr},
      {{"ccm.bw_rho_per_rad", "1/rad", FitScale::Log, 0.1, 10.0}, true, nullptr},
      {{"ccm.bw_sigma", "-", FitScale::Linear, 0.5, 1.0},
       false,
       "correlated -0.9 with bw_rho along a shallow valley: freed, a fit of a rig with 30 % less friction stopped "
       "at 0.714 (truth 0.75) with a standard error of 0.005; held, rho carries the loop's shape"},
      {{"ccm.bw_n", "-", FitScale::Linear, 1.0, 4.0},
       false,
       "shapes only the knee of the pre-sliding curve; with rho and sigma free it is not separable"},
      {{"joint.inertia_kgm2", "kg m^2", FitScale::Log, 0.2, 5.0},
       false,
       "with the cables nearly rigid J and n^2 J_p are one inertia (correlation -1 when both are free): held, "
       "actuator.inertia_kgm2 carries the sum"},
      {{"joint.viscous_Nm_s_per_rad", "N m s/rad", FitScale::Log, 0.05, 20.0},
       false,
       "with the cables nearly rigid nu and n^2 nu_c are one damping (correlation -1 when both are free): held, "
       "ccm.nu_c carries the sum"},
  };
  return c;
}

std::string_view parameterStatusName(ParameterStatus s) noexcept {
  switch (s) {
    case ParameterStatus::Identified:
      return "identified";
    case ParameterStatus::PoorlyDetermined:
      return "poorly determined";
    case ParameterStatus::Fixed:
      return "fixed";
  }
  return "?";
}

JointFit fitJoint(Joint joint, const std::vector<AxisRecord>& records, const AxisTwinParams& prior,
                  const FitOptions& o) {
  const auto start = Clock::now();
  if (records.empty()) throw IdentificationError(std::string(jointName(joint)) + ": no trial to fit");
  Shooting sh(records, prior, freeParamsFor(prior, o), o, o.follow_drift);
  JointFit fit;
  fit.joint = joint;
  // Continuation: segments a fifth as long first, where a wrong parameter has little time to move the
  // simulation away from the data, so the cost is close to convex around the prior; then the segments
  // asked for, starting from there. Each stage starts with the segment states alone, the parameters held.
  const double short_s = std::max(0.1, o.segment_s / 5.0);
  const int first_stage_iterations = std::max(1, o.max_iterations / 2);
  // The drift is followed in the second stage only: in short segments it matters little, and estimated
  // from the start, the segments' friction scales and the parameters trade a common factor along a
  // valley the solver crosses only slowly (the data see kappa_eta x s alone; the prior on s decides).
  sh.resegment(short_s);
  sh.followDrift(false);
  solveStatesOnly(sh, sh.params(), 10);
  SolveOutcome first = solveShooting(sh, std::nullopt, joint, o, first_stage_iterations, start);
  const int first_done = static_cast<int>(first.summary.iterations.size());
  double initial_cost = first.summary.initial_cost;
  int iterations = first_done;
  SolveOutcome out = std::move(first);
  if (!out.cancelled && o.segment_s > short_s) {
    sh.resegment(o.segment_s);
    sh.followDrift(o.follow_drift);
    solveStatesOnly(sh, sh.params(), 4);
    out = solveShooting(sh, std::nullopt, joint, o, std::max(1, o.max_iterations - first_done), start, first_done);
    iterations += static_cast<int>(out.summary.iterations.size());
    initial_cost = out.summary.initial_cost;  // costs of different segmentations do not compare
  }
  fit.cancelled = out.cancelled;
  fit.iterations = iterations;
  fit.initial_cost = initial_cost;
  fit.final_cost = out.summary.final_cost;
  fit.solver_report = out.summary.BriefReport();
  fit.identified = sh.params();

  Eigen::MatrixXd cov;
  if (!fit.cancelled && !sh.theta().empty()) cov = thetaCovariance(out, sh);
  const auto& cands = fitCandidates();
  std::vector<int> col(cands.size(), -1);
  for (std::size_t i = 0; i < sh.freeParams().size(); ++i) col[sh.freeParams()[i].candidate] = static_cast<int>(i);
  for (std::size_t i = 0; i < cands.size(); ++i) {
    IdentifiedParameter ip;
    ip.key = cands[i].spec.key;
    ip.unit = cands[i].spec.unit;
    AxisTwinParams pr = prior, id = fit.identified;
    ip.prior = *twinParamField(pr, ip.key);
    ip.value = *twinParamField(id, ip.key);
    if (col[i] < 0) {
      ip.status = ParameterStatus::Fixed;
      ip.note = cands[i].default_free ? "held at the prior (asked)" : cands[i].why_fixed;
    } else if (cov.size() == 0) {
      ip.status = ParameterStatus::PoorlyDetermined;
      ip.note = "fit cancelled: no uncertainty";
      ip.std_error = std::nan("");
    } else {
      const FreeParam& f = sh.freeParams()[static_cast<std::size_t>(col[i])];
      const double sd_theta = std::sqrt(cov(col[i], col[i]));
      ip.std_error = f.scale == FitScale::Log ? ip.value * sd_theta : f.step * sd_theta;
      // Relative to the value, as the report prints it (a linear one near 0 is then poorly determined,
      // which is what its standard error says).
      const double rel = f.scale == FitScale::Log ? sd_theta : ip.std_error / std::max(std::abs(ip.value), 1e-9);
      ip.status = rel <= o.poorly_determined_rel_sd ? ParameterStatus::Identified : ParameterStatus::PoorlyDetermined;
      // What it is most correlated with.
      double best = 0.0;
      int with = -1;
      for (Eigen::Index j = 0; j < cov.cols(); ++j) {
        if (j == col[i]) continue;
        const double r = cov(col[i], j) / std::sqrt(cov(col[i], col[i]) * cov(j, j));
        if (std::isfinite(r) && std::abs(r) > std::abs(best)) {
          best = r;
          with = static_cast<int>(j);
        }
      }
      if (with >= 0 && std::abs(best) >= 0.9) {
        std::ostringstream ss;
        ss.precision(2);
        ss << "correlation " << best << " with " << sh.freeParams()[static_cast<std::size_t>(with)].key;
        ip.note = ss.str();
      }
    }
    fit.params.push_back(ip);
  }
  if (cov.size() != 0) {
    const auto p = cov.rows();
    fit.correlation.assign(static_cast<std::size_t>(p), std::vector<double>(static_cast<std::size_t>(p), 0.0));
    for (Eigen::Index a = 0; a < p; ++a)
      for (Eigen::Index b = 0; b < p; ++b)
        fit.correlation[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] =
            cov(a, b) / std::sqrt(cov(a, a) * cov(b, b));
  }
  for (std::size_t r = 0; r < records.size(); ++r) fit.records.push_back(sh.recordFit(r));
  fit.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return fit;
}

namespace {
// The segmented simulation of one record with the parameters held and only the segment states
// estimated.
// Iterations: 30 converge the states of a model far from the data (a score must not flatter or
// punish a model by stopping early); a view can take fewer.
Shooting predictionOf(const std::vector<AxisRecord>& one, const AxisTwinParams& params, const FitOptions& o,
                      int iterations, bool follow_drift) {
  FitOptions held = o;
  // The model as it stands: no drift followed, or a wrong model would be mended segment by segment.
  Shooting sh(one, params, {}, held, follow_drift);
  solveStatesOnly(sh, params, iterations);
  return sh;
}
}  // namespace

RecordFit predictRecord(const AxisRecord& record, const AxisTwinParams& params, const FitOptions& o) {
  const std::vector<AxisRecord> one{record};
  const Shooting sh = predictionOf(one, params, o, 30, false);
  return sh.recordFit(0);
}

SimulatedChannels simulateOpenLoop(const AxisRecord& record, const AxisTwinParams& params, std::size_t begin,
                                   std::size_t end, const PlantState& x0) {
  if (begin >= end || end > record.size()) throw IdentificationError(record.label + ": no such samples to simulate");
  SimulatedChannels c;
  const std::size_t n = end - begin;
  c.joint_angle_rad.resize(n);
  c.proximal_angle_rad.resize(n);
  c.actuator_torque_Nm.resize(n);
  c.friction_torque_Nm.resize(n);
  const CcmAxisPlant plant(params);
  simulateSegment(plant, record, Segment{0, begin, end}, x0, twinSteppingFor(params, record.period_s),
                  SegmentOutputs{c.joint_angle_rad.data(), c.proximal_angle_rad.data(), c.actuator_torque_Nm.data(),
                                 c.friction_torque_Nm.data()});
  return c;
}

HysteresisSeries hysteresisOf(const AxisRecord& record, const AxisTwinParams& params, const FitOptions& o) {
  const std::vector<AxisRecord> one{record};
  // The loop's shape under the drift the record had: without following it, a drifting CCM's segments
  // start from whatever stretch makes up for the drift, and the model rings the cable mode there.
  const Shooting sh = predictionOf(one, params, o, 20, o.follow_drift);
  const auto sim = sh.simulateRecord(0);
  const double n = transmissionRatio(params);
  HysteresisSeries h;
  const std::size_t N = record.size();
  h.t_s.resize(N);
  h.joint_angle_rad = record.joint_angle_rad;
  h.joint_velocity_rad_s.resize(N);
  h.transmission_error_measured_rad.resize(N);
  h.transmission_error_model_rad.resize(N);
  h.friction_torque_model_Nm = sim.friction;
  for (std::size_t k = 0; k < N; ++k) {
    h.t_s[k] = static_cast<double>(k) * record.period_s;
    h.joint_velocity_rad_s[k] = slopeAt(record.joint_angle_rad, k, 5, record.period_s);
    h.transmission_error_measured_rad[k] = record.proximal_angle_rad[k] / n - record.joint_angle_rad[k];
    h.transmission_error_model_rad[k] = sim.proximal[k] / n - sim.joint[k];
  }
  return h;
}

}  // namespace rrf
