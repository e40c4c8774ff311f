#include "footwear/cycle_trends.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace rrf {

const char* cycleQuantityName(CycleQuantity q) noexcept {
  switch (q) {
    case CycleQuantity::BendingStiffness:
      return "bending_stiffness";
    case CycleQuantity::EnergyLoop:
      return "energy_loop";
    case CycleQuantity::TorquePeak:
      return "torque_peak";
    case CycleQuantity::AnglePeak:
      return "angle_peak";
    case CycleQuantity::ContactDuration:
      return "contact_duration";
    case CycleQuantity::SwingAngleRmse:
      return "swing_angle_rmse";
    case CycleQuantity::ContactTorqueRmse:
      return "contact_torque_rmse";
    case CycleQuantity::SwingCommandRms:
      return "swing_command_rms";
    case CycleQuantity::ContactCommandRms:
      return "contact_command_rms";
  }
  return "unknown";
}

const char* cycleQuantityUnit(CycleQuantity q) noexcept {
  switch (q) {
    case CycleQuantity::BendingStiffness:
      return "N m/rad";
    case CycleQuantity::EnergyLoop:
      return "J";
    case CycleQuantity::TorquePeak:
      return "N m";
    case CycleQuantity::AnglePeak:
      return "rad";
    case CycleQuantity::ContactDuration:
      return "s";
    case CycleQuantity::SwingAngleRmse:
      return "rad";
    case CycleQuantity::ContactTorqueRmse:
      return "N m";
    case CycleQuantity::SwingCommandRms:
      return "N m";
    case CycleQuantity::ContactCommandRms:
      return "N m";
  }
  return "";
}

double cycleQuantityValue(const JointCycleMetrics& m, CycleQuantity q) noexcept {
  if (!m.present) return JointCycleMetrics::kNaN;
  switch (q) {
    case CycleQuantity::BendingStiffness:
      return m.bending_stiffness_Nm_per_rad;
    case CycleQuantity::EnergyLoop:
      return m.energy_loop_J;
    case CycleQuantity::TorquePeak:
      return m.torque_max_Nm;
    case CycleQuantity::AnglePeak:
      return m.angle_max_rad;
    case CycleQuantity::ContactDuration:
      return m.contact_duration_s;
    case CycleQuantity::SwingAngleRmse:
      return m.swing_angle_rmse_rad;
    case CycleQuantity::ContactTorqueRmse:
      return m.contact_torque_rmse_Nm;
    case CycleQuantity::SwingCommandRms:
      return m.swing_command_rms_Nm;
    case CycleQuantity::ContactCommandRms:
      return m.contact_command_rms_Nm;
  }
  return JointCycleMetrics::kNaN;
}

namespace {

// The words of describe(): "MTP bending stiffness", "ankle energy loop", ...
const char* quantityWords(CycleQuantity q) noexcept {
  switch (q) {
    case CycleQuantity::BendingStiffness:
      return "bending stiffness";
    case CycleQuantity::EnergyLoop:
      return "energy loop";
    case CycleQuantity::TorquePeak:
      return "peak torque";
    case CycleQuantity::AnglePeak:
      return "peak angle";
    case CycleQuantity::ContactDuration:
      return "contact duration";
    case CycleQuantity::SwingAngleRmse:
      return "swing angle RMSE";
    case CycleQuantity::ContactTorqueRmse:
      return "contact torque RMSE";
    case CycleQuantity::SwingCommandRms:
      return "swing command RMS";
    case CycleQuantity::ContactCommandRms:
      return "contact command RMS";
  }
  return "?";
}

const char* jointWords(Joint j) noexcept { return j == Joint::Mtp ? "MTP" : "Ankle"; }

void validateRule(const TrendRule& r) {
  if (r.window_cycles == 0 || r.baseline_cycles == 0 || r.confirm_cycles == 0)
    throw std::invalid_argument("trend rule: baseline, window and confirmation need at least one cycle");
  if (!(r.limit_fraction > 0.0) || !std::isfinite(r.limit_fraction))
    throw std::invalid_argument("trend rule: the limit must be > 0");
  if (r.direction < -1 || r.direction > 1) throw std::invalid_argument("trend rule: direction must be -1, 0 or +1");
  if (static_cast<std::size_t>(r.quantity) >= kCycleQuantityCount)
    throw std::invalid_argument("trend rule: unknown quantity");
}

}  // namespace

std::string TrendDetection::describe() const {
  const bool up = change_fraction > 0.0;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s %s %s %.1f %% from its first %zu cycles (from %.4g to %.4g %s) at cycle %llu",
                jointWords(rule.joint), quantityWords(rule.quantity), up ? "up" : "down",
                std::abs(change_fraction) * 100.0, rule.baseline_cycles, baseline, level,
                cycleQuantityUnit(rule.quantity), static_cast<unsigned long long>(cycle));
  return buf;
}

struct CycleTrendMonitor::RuleState {
  // Baseline: Welford's running mean and sum of squared deviations over the first baseline_cycles values.
  std::size_t baseline_n = 0;
  double baseline_mean = 0.0;
  double baseline_m2 = 0.0;
  // Window: the last window_cycles values in a ring, with their sum (recomputed from the ring once per
  // lap, so rounding cannot creep over a run of any length).
  std::vector<double> ring;
  std::size_t ring_next = 0;
  std::size_t ring_n = 0;
  double ring_sum = 0.0;
  std::size_t since_resum = 0;
  // Confirmation: the run of consecutive (valued) cycles beyond the limit, and where it started.
  std::size_t run = 0;
  std::uint64_t run_start = 0;
  // Slope: running least squares of x on the cycle index (centred co-moments, as Welford's).
  std::size_t fit_n = 0;
  double fit_mean_i = 0.0, fit_mean_x = 0.0, fit_m2_i = 0.0, fit_c_ix = 0.0;
  double level = std::numeric_limits<double>::quiet_NaN();
  double change = std::numeric_limits<double>::quiet_NaN();
  std::optional<TrendDetection> detection;
};

CycleTrendMonitor::CycleTrendMonitor(std::vector<TrendRule> rules) : rules_(std::move(rules)) {
  for (const TrendRule& r : rules_) validateRule(r);
  states_.resize(rules_.size());
  for (std::size_t i = 0; i < rules_.size(); ++i) states_[i].ring.assign(rules_[i].window_cycles, 0.0);
}

CycleTrendMonitor::~CycleTrendMonitor() = default;
CycleTrendMonitor::CycleTrendMonitor(CycleTrendMonitor&&) noexcept = default;
CycleTrendMonitor& CycleTrendMonitor::operator=(CycleTrendMonitor&&) noexcept = default;

std::vector<TrendDetection> CycleTrendMonitor::add(const CycleMetrics& cycle) {
  std::vector<TrendDetection> found;
  // An incomplete cycle (a gap, a stop within it) measured only part of itself: its figures are not
  // comparable with whole cycles.
  if (!cycle.complete) return found;
  for (std::size_t r = 0; r < rules_.size(); ++r) {
    const TrendRule& rule = rules_[r];
    RuleState& s = states_[r];
    const double x = cycleQuantityValue(cycle.joints[jointIndex(rule.joint)], rule.quantity);
    if (!std::isfinite(x)) continue;  // no figure this cycle: neither counts nor breaks a run

    // Slope over every valued cycle.
    const auto i = static_cast<double>(cycle.index);
    ++s.fit_n;
    const double di = i - s.fit_mean_i;
    s.fit_mean_i += di / static_cast<double>(s.fit_n);
    s.fit_mean_x += (x - s.fit_mean_x) / static_cast<double>(s.fit_n);
    s.fit_m2_i += di * (i - s.fit_mean_i);
    s.fit_c_ix += di * (x - s.fit_mean_x);

    if (s.baseline_n < rule.baseline_cycles) {
      ++s.baseline_n;
      const double d = x - s.baseline_mean;
      s.baseline_mean += d / static_cast<double>(s.baseline_n);
      s.baseline_m2 += d * (x - s.baseline_mean);
    }

    const std::size_t w = s.ring.size();
    if (s.ring_n == w) s.ring_sum -= s.ring[s.ring_next];
    s.ring[s.ring_next] = x;
    s.ring_sum += x;
    s.ring_next = (s.ring_next + 1) % w;
    s.ring_n = std::min(s.ring_n + 1, w);
    if (++s.since_resum >= w) {
      s.ring_sum = 0.0;
      for (std::size_t k = 0; k < s.ring_n; ++k) s.ring_sum += s.ring[k];
      s.since_resum = 0;
    }
    s.level = s.ring_sum / static_cast<double>(s.ring_n);

    // A change is judged once the baseline and a whole window are in.
    if (s.baseline_n < rule.baseline_cycles || s.ring_n < w || s.baseline_mean == 0.0) {
      s.change = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    s.change = s.level / s.baseline_mean - 1.0;
    if (s.detection) continue;
    const bool beyond = rule.direction > 0   ? s.change > rule.limit_fraction
                        : rule.direction < 0 ? s.change < -rule.limit_fraction
                                             : std::abs(s.change) > rule.limit_fraction;
    if (!beyond) {
      s.run = 0;
      continue;
    }
    if (s.run++ == 0) s.run_start = cycle.index;
    if (s.run < rule.confirm_cycles) continue;
    TrendDetection d;
    d.rule = rule;
    d.cycle = s.run_start;
    d.baseline = s.baseline_mean;
    d.level = s.level;
    d.change_fraction = s.change;
    s.detection = d;
    found.push_back(d);
  }
  return found;
}

TrendState CycleTrendMonitor::state(std::size_t rule) const {
  const RuleState& s = states_.at(rule);
  TrendState t;
  t.baseline_n = s.baseline_n;
  if (s.baseline_n > 0) t.baseline_mean = s.baseline_mean;
  if (s.baseline_n > 1) t.baseline_sd = std::sqrt(s.baseline_m2 / static_cast<double>(s.baseline_n - 1));
  t.level = s.level;
  t.change_fraction = s.change;
  if (s.fit_n >= 2 && s.fit_m2_i > 0.0) t.slope_per_1000_cycles = 1000.0 * s.fit_c_ix / s.fit_m2_i;
  t.detection = s.detection;
  return t;
}

}  // namespace rrf
