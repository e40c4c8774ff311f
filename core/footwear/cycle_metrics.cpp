#include "footwear/cycle_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rrf {
namespace {

// A sample at trial time k x period belongs to cycle k even when the product and the sample's time
// were rounded differently (t_s is cycle x period in double, the boundary k x period_s too).
constexpr double kCycleEpsilon = 1e-9;
// Below this many samples on the bending branch, or a peak deflection below this, the slope is noise.
constexpr std::size_t kMinFitSamples = 10;
constexpr double kMinPeakDeflectionRad = 1e-4;  // 0.006 deg, well under the encoders' noise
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
// (docs/footwear.md, "Per-cycle figures"). Two passes over the branch: centred sums, so the fit does
// not lose digits to the offset of the angle at touchdown.
void fitBendingStiffness(const Record* r, std::size_t n, std::size_t j, const CycleMetricsOptions& o,
                         JointCycleMetrics& m) noexcept {
  std::size_t i0 = 0;
  while (i0 < n && !r[i0].axes[j].contact) ++i0;
  if (i0 == n) return;
  std::size_t i1 = i0;
  while (i1 < n && r[i1].axes[j].contact) ++i1;
  const double touchdown_rad = r[i0].axes[j].angle_rad;
  std::size_t ipeak = i0;
  double peak_rad = 0.0;
  for (std::size_t i = i0; i < i1; ++i) {
    const double d = r[i].axes[j].angle_rad - touchdown_rad;
    if (std::abs(d) > std::abs(peak_rad)) {
      peak_rad = d;
      ipeak = i;
    }
  }
  if (std::abs(peak_rad) < kMinPeakDeflectionRad) return;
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
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (std::size_t i = i0; i <= ipeak; ++i) {
    if (!inWindow(i)) continue;
    const double dx = r[i].axes[j].angle_rad - touchdown_rad - mx, dy = r[i].axes[j].torque_Nm - my;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  if (!(sxx > 0.0)) return;
  m.bending_stiffness_Nm_per_rad = sxy / sxx;
  m.stiffness_fit_r2 = syy > 0.0 ? sxy * sxy / (sxx * syy) : JointCycleMetrics::kNaN;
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
  fitBendingStiffness(r, n, j, o, m);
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
