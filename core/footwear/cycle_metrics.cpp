#include "footwear/cycle_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>

namespace rrf {
namespace {

// A sample at trial time k x period belongs to cycle k even when the product and the sample's time
// were rounded differently (t_s is cycle x period in double, the boundary k x period_s too).
constexpr double kCycleEpsilon = 1e-9;
// Below this many samples in a fit, or a peak deflection below this, the stiffness is noise.
constexpr std::size_t kMinFitSamples = 10;
constexpr double kMinPeakDeflectionRad = 1e-4;  // 0.006 deg, well under the encoders' noise
// Smallest LDLT pivot of the bending fit's correlation matrix (1 for independent regressors, 0 for
// dependent ones) that still separates k from the inertia: a condition number of some 1e6.
constexpr double kMinFitPivot = 1e-6;
// Savitzky-Golay differentiator of the measured angle for the bending stiffness's d' and d'': a cubic
// over 2 x 25 + 1 samples (51 ms at 1 kHz). Shorter windows pass so much of the encoder noise (0.05 deg,
// quantised) into d'' that the fit's inertia term is attenuated (errors in a regressor) and k with it:
// on the twin without CCM friction k / k_true is 0.74, 0.90, 0.97, 0.99 for half-windows 10, 15, 20, 25
// samples. The window spans under half a period of the shoe's ~7.6 Hz mode; what the cubic attenuates
// of that mode's d'' the fitted m takes up. Windows are centred and lie inside the contact phase, so no
// derivative straddles touchdown or toe-off, where the shoe's torque steps.
constexpr int kSgHalfWindow = 25;
constexpr int kSgWindow = 2 * kSgHalfWindow + 1;

struct SgCoefficients {
  std::array<double, kSgWindow> first{};   // d/dt at the window's centre, per unit sample period
  std::array<double, kSgWindow> second{};  // d^2/dt^2 at the centre, per unit sample period squared
};

// Least-squares cubic through the window, differentiated at its centre: rows 1 and 2 (x 2) of
// (V^T V)^-1 V^T, V the Vandermonde matrix of offsets -h..h. Fixed-size: no allocation.
const SgCoefficients& sgCoefficients() {
  static const SgCoefficients c = [] {
    Eigen::Matrix<double, kSgWindow, 4> v;
    for (int i = 0; i < kSgWindow; ++i) {
      const double x = static_cast<double>(i - kSgHalfWindow);
      v(i, 0) = 1.0, v(i, 1) = x, v(i, 2) = x * x, v(i, 3) = x * x * x;
    }
    const Eigen::Matrix4d vtv = v.transpose() * v;
    const Eigen::Matrix<double, 4, kSgWindow> p = vtv.inverse() * v.transpose();
    SgCoefficients out;
    for (int i = 0; i < kSgWindow; ++i) {
      out.first[static_cast<std::size_t>(i)] = p(1, i);
      out.second[static_cast<std::size_t>(i)] = 2.0 * p(2, i);
    }
    return out;
  }();
  return c;
}

// Room beyond ceil(period x rate) for a rate that is a little off or a boundary rounded the other way.
constexpr std::size_t kBufferMargin = 64;

// What the figures need of one axis in one sample (a sixth of an AxisSample: the buffer of a 1 s cycle
// is some 100 kB instead of 500 kB).
struct AxisRecord {
  double angle_rad;
  double ref_angle_rad;
  double torque_Nm;
  double torque_ref_Nm;
  double cmd_Nm;
  std::uint8_t contact;
  std::uint8_t enabled;
  std::uint8_t speed_limited;
};

struct Record {
  double t_s;
  std::uint64_t engine_cycle;
  std::array<AxisRecord, kJointCount> axes;
};

Record recordOf(const EngineSample& s) noexcept {
  Record r{};
  r.t_s = s.t_s;
  r.engine_cycle = s.cycle;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const AxisSample& a = s.axes[j];
    r.axes[j] = AxisRecord{a.joint_angle_rad, a.ref_angle_rad, a.joint_torque_est_Nm, a.torque_ref_Nm, a.torque_cmd_Nm,
                           a.in_contact,      a.enabled,       a.speed_limited};
  }
  return r;
}

void validateOptions(const CycleMetricsOptions& o) {
  if (!(o.period_s > 0.0) || !std::isfinite(o.period_s))
    throw std::invalid_argument("cycle metrics: period_s must be > 0");
  if (!(o.rate_hz > 0.0) || !std::isfinite(o.rate_hz))
    throw std::invalid_argument("cycle metrics: rate_hz must be > 0");
  if (!(o.bending_from >= 0.0 && o.bending_from < o.bending_to && o.bending_to <= 1.0))
    throw std::invalid_argument("cycle metrics: the bending window needs 0 <= from < to <= 1");
}

std::int64_t cycleNumber(double t_s, double period_s) noexcept {
  return static_cast<std::int64_t>(std::floor(t_s / period_s + kCycleEpsilon));
}

// The first cycle that starts at or after start_s.
std::int64_t firstReportedCycle(const CycleMetricsOptions& o) noexcept {
  return static_cast<std::int64_t>(std::ceil(o.start_s / o.period_s - kCycleEpsilon));
}

double rmsOf(double sum_sq, std::size_t n) noexcept {
  return n ? std::sqrt(sum_sq / static_cast<double>(n)) : JointCycleMetrics::kNaN;
}

// Least-squares slope of torque against angle over the loading branch of the first contact phase
// [i0, i1) (docs/footwear.md, "Per-cycle figures"): the dynamic stiffness of the strike. Two passes over
// the branch: centred sums, so the fit does not lose digits to the offset of the angle at touchdown.
void fitDynamicStiffness(const Record* r, std::size_t i0, std::size_t i1, std::size_t j, double touchdown_rad,
                         const CycleMetricsOptions& o, JointCycleMetrics& m) noexcept {
  std::size_t ipeak = i0;
  double peak_rad = 0.0;
  for (std::size_t i = i0; i < i1; ++i) {
    const double d = r[i].axes[j].angle_rad - touchdown_rad;
    if (std::abs(d) > std::abs(peak_rad)) {
      peak_rad = d;
      ipeak = i;
    }
  }
  // Deflection measured along the peak's direction: the same window for a shoe bent either way.
  const double sign = peak_rad > 0.0 ? 1.0 : -1.0;
  const double lo = o.bending_from * std::abs(peak_rad), hi = o.bending_to * std::abs(peak_rad);
  const auto inWindow = [&](std::size_t i) {
    const double s = sign * (r[i].axes[j].angle_rad - touchdown_rad);
    return s >= lo && s <= hi;
  };
  std::size_t count = 0;
  double sx = 0.0, sy = 0.0;
  for (std::size_t i = i0; i <= ipeak; ++i) {
    if (!inWindow(i)) continue;
    ++count;
    sx += r[i].axes[j].angle_rad - touchdown_rad;
    sy += r[i].axes[j].torque_Nm;
  }
  if (count < kMinFitSamples) return;
  const double mx = sx / static_cast<double>(count), my = sy / static_cast<double>(count);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = i0; i <= ipeak; ++i) {
    if (!inWindow(i)) continue;
    const double dx = r[i].axes[j].angle_rad - touchdown_rad - mx, dy = r[i].axes[j].torque_Nm - my;
    sxx += dx * dx;
    sxy += dx * dy;
  }
  if (!(sxx > 0.0)) return;
  m.dynamic_stiffness_Nm_per_rad = sxy / sxx;
}

// The shoe's stiffness: torque = k d + c d' + m d'' + b by least squares over the first contact phase's
// samples whose Savitzky-Golay window lies inside it (docs/footwear.md). The torque at the joint holds the
// joint side's inertia and damping besides the shoe's k d; fitting m and c takes them out of k. Centred
// sums (three passes: means, cross products, residual), the regressors scaled to unit norm before the
// 3 x 3 solve, since d, d' and d'' differ by orders of magnitude.
void fitBendingStiffness(const Record* r, std::size_t i0, std::size_t i1, std::size_t j, double touchdown_rad,
                         const CycleMetricsOptions& o, JointCycleMetrics& m) noexcept {
  const auto h = static_cast<std::size_t>(kSgHalfWindow);
  if (i1 - i0 < 2 * h + kMinFitSamples) return;
  const SgCoefficients& sg = sgCoefficients();
  const double rate = o.rate_hz, rate2 = o.rate_hz * o.rate_hz;
  const auto regressors = [&](std::size_t i) {
    Eigen::Vector3d x;
    double v = 0.0, a = 0.0;
    for (std::size_t q = 0; q < static_cast<std::size_t>(kSgWindow); ++q) {
      const double phi = r[i - h + q].axes[j].angle_rad - touchdown_rad;
      v += sg.first[q] * phi;
      a += sg.second[q] * phi;
    }
    x << r[i].axes[j].angle_rad - touchdown_rad, v * rate, a * rate2;
    return x;
  };
  const std::size_t first = i0 + h, last = i1 - h;  // fitted samples [first, last)
  const double count = static_cast<double>(last - first);
  Eigen::Vector3d mean_x = Eigen::Vector3d::Zero();
  double mean_y = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    mean_x += regressors(i);
    mean_y += r[i].axes[j].torque_Nm;
  }
  mean_x /= count;
  mean_y /= count;
  Eigen::Matrix3d sxx = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sxy = Eigen::Vector3d::Zero();
  double syy = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    const Eigen::Vector3d dx = regressors(i) - mean_x;
    const double dy = r[i].axes[j].torque_Nm - mean_y;
    sxx.noalias() += dx * dx.transpose();
    sxy += dx * dy;
    syy += dy * dy;
  }
  const Eigen::Vector3d norm = sxx.diagonal().cwiseSqrt();
  if (!(norm.minCoeff() > 0.0) || !(syy > 0.0)) return;
  const Eigen::Vector3d inv = norm.cwiseInverse();
  const Eigen::Matrix3d scaled = inv.asDiagonal() * sxx * inv.asDiagonal();
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(scaled);
  // The scaled matrix is the regressors' correlation matrix: a pivot near 0 is a deflection whose d,
  // d' and d'' are (nearly) dependent, as for a pure sinusoid (d'' = -w^2 d), and k is not identifiable.
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > kMinFitPivot)) return;
  const Eigen::Vector3d beta = inv.cwiseProduct(ldlt.solve(inv.cwiseProduct(sxy)));
  if (!beta.allFinite()) return;
  double ss_res = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    const double e = r[i].axes[j].torque_Nm - mean_y - beta.dot(regressors(i) - mean_x);
    ss_res += e * e;
  }
  m.bending_stiffness_Nm_per_rad = beta(0);
  m.stiffness_fit_r2 = 1.0 - ss_res / syy;
}

// Both stiffnesses over the cycle's first contact phase; none when it bends less than the floor.
void fitStiffnesses(const Record* r, std::size_t n, std::size_t j, const CycleMetricsOptions& o,
                    JointCycleMetrics& m) noexcept {
  std::size_t i0 = 0;
  while (i0 < n && !r[i0].axes[j].contact) ++i0;
  if (i0 == n) return;
  std::size_t i1 = i0;
  while (i1 < n && r[i1].axes[j].contact) ++i1;
  const double touchdown_rad = r[i0].axes[j].angle_rad;
  double peak_rad = 0.0;
  for (std::size_t i = i0; i < i1; ++i) peak_rad = std::max(peak_rad, std::abs(r[i].axes[j].angle_rad - touchdown_rad));
  if (peak_rad < kMinPeakDeflectionRad) return;
  fitDynamicStiffness(r, i0, i1, j, touchdown_rad, o, m);
  fitBendingStiffness(r, i0, i1, j, touchdown_rad, o, m);
}

JointCycleMetrics measureJoint(const Record* r, std::size_t n, std::size_t j, const CycleMetricsOptions& o) noexcept {
  JointCycleMetrics m;
  if (n == 0) return m;
  for (std::size_t i = 0; i < n; ++i)
    if (!r[i].axes[j].enabled) return m;
  m.present = 1;
  std::size_t n_contact = 0, n_swing = 0;
  double swing_err_sq = 0.0, contact_err_sq = 0.0, torque_err_sq = 0.0, swing_cmd_sq = 0.0, contact_cmd_sq = 0.0;
  double energy_J = 0.0;
  bool have_energy = false;
  m.angle_max_rad = m.angle_min_rad = r[0].axes[j].angle_rad;
  m.torque_max_Nm = m.torque_min_Nm = r[0].axes[j].torque_Nm;
  for (std::size_t i = 0; i < n; ++i) {
    const AxisRecord& a = r[i].axes[j];
    m.angle_max_rad = std::max(m.angle_max_rad, a.angle_rad);
    m.angle_min_rad = std::min(m.angle_min_rad, a.angle_rad);
    m.torque_max_Nm = std::max(m.torque_max_Nm, a.torque_Nm);
    m.torque_min_Nm = std::min(m.torque_min_Nm, a.torque_Nm);
    m.speed_limited_samples += a.speed_limited ? 1u : 0u;
    const double e = a.angle_rad - a.ref_angle_rad;
    if (a.contact) {
      ++n_contact;
      contact_err_sq += e * e;
      const double te = a.torque_Nm - a.torque_ref_Nm;
      torque_err_sq += te * te;
      contact_cmd_sq += a.cmd_Nm * a.cmd_Nm;
      if (i > 0 && r[i - 1].axes[j].contact) {
        // Trapezoid on the torque-angle path: the elastic part telescopes to k (d_end^2 - d_start^2) / 2,
        // exactly 0 on a closed loop, so what is left is the dissipated work.
        const AxisRecord& p = r[i - 1].axes[j];
        energy_J += 0.5 * (a.torque_Nm + p.torque_Nm) * (a.angle_rad - p.angle_rad);
        have_energy = true;
      }
    } else {
      ++n_swing;
      swing_err_sq += e * e;
      swing_cmd_sq += a.cmd_Nm * a.cmd_Nm;
    }
  }
  m.contact_duration_s = static_cast<double>(n_contact) / o.rate_hz;
  m.swing_angle_rmse_rad = rmsOf(swing_err_sq, n_swing);
  m.contact_angle_rmse_rad = rmsOf(contact_err_sq, n_contact);
  m.contact_torque_rmse_Nm = rmsOf(torque_err_sq, n_contact);
  m.swing_command_rms_Nm = rmsOf(swing_cmd_sq, n_swing);
  m.contact_command_rms_Nm = rmsOf(contact_cmd_sq, n_contact);
  if (have_energy) m.energy_loop_J = energy_J;
  fitStiffnesses(r, n, j, o, m);
  return m;
}

// The figures of cycle k from its running samples r[0, n). `interrupted`: a sample of the cycle was not
// running or could not be kept.
CycleMetrics measureRecords(const Record* r, std::size_t n, std::int64_t k, bool interrupted,
                            const CycleMetricsOptions& o, std::uint64_t index) noexcept {
  CycleMetrics c;
  c.index = index;
  c.samples = static_cast<std::uint32_t>(n);
  c.end_s = static_cast<double>(k + 1) * o.period_s;
  if (n == 0) {
    c.start_s = static_cast<double>(k) * o.period_s;
    c.complete = 0;
    return c;
  }
  c.start_s = r[0].t_s;
  const double dt = 1.0 / o.rate_hz;
  const double tol = 0.01 * dt;
  bool complete = !interrupted;
  // The first sample is the one at or just after the boundary, the last one is within a period of the
  // next boundary, and the engine's cycle counter has no jump in between.
  complete = complete && r[0].t_s < static_cast<double>(k) * o.period_s + dt - tol;
  complete = complete && r[n - 1].t_s + dt >= c.end_s - tol;
  for (std::size_t i = 1; complete && i < n; ++i) complete = r[i].engine_cycle == r[i - 1].engine_cycle + 1;
  c.complete = complete ? 1 : 0;
  for (std::size_t j = 0; j < kJointCount; ++j) c.joints[j] = measureJoint(r, n, j, o);
  return c;
}

}  // namespace

struct CycleMetricsSink::Impl {
  CycleMetricsOptions options;
  std::function<void(const CycleMetrics&)> on_cycle;
  std::int64_t first_cycle = 0;  // the cycle number reported as options.first_index
  std::vector<Record> buffer;    // capacity fixed at construction
  std::size_t n = 0;
  bool active = false;  // a cycle is in progress
  std::int64_t k = 0;   // its number
  bool interrupted = false;
  std::uint64_t reported = 0;

  bool reportable() const noexcept { return k >= first_cycle; }
  void report() {
    const auto index = options.first_index + static_cast<std::uint64_t>(k - first_cycle);
    const CycleMetrics c = measureRecords(buffer.data(), n, k, interrupted, options, index);
    ++reported;
    if (on_cycle) on_cycle(c);
  }
  void begin(std::int64_t cycle) noexcept {
    active = true;
    k = cycle;
    n = 0;
    interrupted = false;
  }
};

CycleMetricsSink::CycleMetricsSink(const CycleMetricsOptions& options,
                                   std::function<void(const CycleMetrics&)> on_cycle)
    : impl_(std::make_unique<Impl>()) {
  validateOptions(options);
  sgCoefficients();  // built here, not on the hub's thread
  impl_->options = options;
  impl_->on_cycle = std::move(on_cycle);
  impl_->first_cycle = firstReportedCycle(options);
  impl_->buffer.resize(static_cast<std::size_t>(std::ceil(options.period_s * options.rate_hz)) + kBufferMargin);
}

CycleMetricsSink::~CycleMetricsSink() = default;

void CycleMetricsSink::onSamples(const EngineSample* samples, std::size_t count) {
  Impl& m = *impl_;
  for (std::size_t i = 0; i < count; ++i) {
    const EngineSample& s = samples[i];
    if (s.state != EngineState::Running) {
      // Stopping, a trip or idle: the cycle in progress did not run to its end as a cycle of the trial.
      if (m.active) m.interrupted = true;
      continue;
    }
    const std::int64_t k = cycleNumber(s.t_s, m.options.period_s);
    if (!m.active) {
      m.begin(k);
    } else if (k != m.k) {
      // Normally k = m.k + 1; a jump skips cycles that had no running sample (not reported), and a step
      // back is a new trial on the same sink (its cycles are cut afresh).
      if (m.reportable()) m.report();
      m.begin(k);
    }
    if (!m.reportable()) continue;
    if (m.n == m.buffer.size()) {
      m.interrupted = true;  // more samples than a period holds at rate_hz: the rate is not what was said
      continue;
    }
    m.buffer[m.n++] = recordOf(s);
  }
}

void CycleMetricsSink::finish() {
  Impl& m = *impl_;
  if (!m.active || m.n == 0 || !m.reportable()) return;
  const double dt = 1.0 / m.options.rate_hz;
  const double end_s = static_cast<double>(m.k + 1) * m.options.period_s;
  if (m.buffer[m.n - 1].t_s + dt < end_s - 0.01 * dt) return;  // stopped within the cycle
  m.report();
  m.active = false;
  m.n = 0;
}

std::uint64_t CycleMetricsSink::cyclesReported() const noexcept { return impl_->reported; }

CycleMetrics measureCycle(const EngineSample* samples, std::size_t count, const CycleMetricsOptions& options,
                          std::uint64_t index) {
  validateOptions(options);
  std::vector<Record> records;
  records.reserve(count);
  bool interrupted = false;
  bool have_k = false;
  std::int64_t k = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const EngineSample& s = samples[i];
    if (s.state != EngineState::Running) {
      interrupted = interrupted || have_k;
      continue;
    }
    const std::int64_t ks = cycleNumber(s.t_s, options.period_s);
    if (!have_k) {
      k = ks;
      have_k = true;
    }
    interrupted = interrupted || ks != k;  // samples of another cycle are measured, the cycle is not whole
    records.push_back(recordOf(s));
  }
  if (!have_k) {
    CycleMetrics c;
    c.index = index;
    c.complete = 0;
    return c;
  }
  return measureRecords(records.data(), records.size(), k, interrupted, options, index);
}

}  // namespace rrf
