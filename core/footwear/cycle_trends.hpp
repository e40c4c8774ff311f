#pragma once
// Trends of the per-cycle figures over a durability run, and the detection of a change against the
// run's own baseline: the shoe softening or stiffening, its energy loss drifting, the rig's tracking
// error or command effort rising. O(1) memory per watched quantity (a baseline, a fixed window and a
// running regression), so it runs online for any number of cycles. docs/footwear.md states the rule
// and its tolerances.
//
// The rule, per watched quantity x (one joint's figure):
//   baseline: mean and SD of x over the first baseline_cycles cycles that have it (NaN cycles skipped);
//   level:    mean of x over the last window_cycles cycles;
//   change:   level / baseline - 1;
//   detected: the first cycle at which |change| has exceeded limit_fraction for confirm_cycles cycles
//             in a row; the detection names that cycle (the first of the run of confirmations).
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "footwear/cycle_metrics.hpp"

namespace rrf {

enum class CycleQuantity : std::uint8_t {
  BendingStiffness,   // N m/rad
  EnergyLoop,         // J
  TorquePeak,         // N m (torque_max_Nm)
  AnglePeak,          // rad (angle_max_rad)
  ContactDuration,    // s
  SwingAngleRmse,     // rad
  ContactTorqueRmse,  // N m
  SwingCommandRms,    // N m
  ContactCommandRms,  // N m
};
inline constexpr std::size_t kCycleQuantityCount = 9;
const char* cycleQuantityName(CycleQuantity q) noexcept;  // "bending_stiffness", ... (stable: stored, exported)
const char* cycleQuantityUnit(CycleQuantity q) noexcept;  // SI unit: "N m/rad", "J", ...
double cycleQuantityValue(const JointCycleMetrics& m, CycleQuantity q) noexcept;

struct TrendRule {
  CycleQuantity quantity = CycleQuantity::BendingStiffness;
  Joint joint = Joint::Mtp;
  double limit_fraction = 0.10;  // |level / baseline - 1| that counts as a change
  std::size_t baseline_cycles = 100;
  std::size_t window_cycles = 50;
  std::size_t confirm_cycles = 20;
  // Which way counts: +1 only a rise, -1 only a fall, 0 either.
  int direction = 0;
};

struct TrendDetection {
  TrendRule rule;
  std::uint64_t cycle = 0;  // the first cycle of the confirmed run (CycleMetrics::index)
  double baseline = std::numeric_limits<double>::quiet_NaN();
  double level = std::numeric_limits<double>::quiet_NaN();
  double change_fraction = std::numeric_limits<double>::quiet_NaN();  // level / baseline - 1
  std::string describe() const;  // "MTP bending stiffness down 10.4 % from its first 100 cycles (from 150.2 to 134.6 N
                                 // m/rad) at cycle 2513"
};

struct TrendState {  // one rule's figures now, for the live plot and the report
  std::size_t baseline_n = 0;
  double baseline_mean = std::numeric_limits<double>::quiet_NaN();
  double baseline_sd = std::numeric_limits<double>::quiet_NaN();
  double level = std::numeric_limits<double>::quiet_NaN();
  double change_fraction = std::numeric_limits<double>::quiet_NaN();
  double slope_per_1000_cycles = std::numeric_limits<double>::quiet_NaN();  // least squares over all cycles
  std::optional<TrendDetection> detection;
};

class CycleTrendMonitor {
 public:
  // Throws std::invalid_argument for a rule with a zero window, baseline or confirmation count, or a
  // limit not > 0.
  explicit CycleTrendMonitor(std::vector<TrendRule> rules);
  // Feeds one cycle; returns the detections this cycle confirmed (each rule detects once). Does not
  // allocate after construction except for a detection it returns.
  std::vector<TrendDetection> add(const CycleMetrics& cycle);
  const std::vector<TrendRule>& rules() const noexcept { return rules_; }
  TrendState state(std::size_t rule) const;

 private:
  struct RuleState;
  std::vector<TrendRule> rules_;
  std::vector<RuleState> states_;  // defined in the .cpp
 public:
  ~CycleTrendMonitor();
  CycleTrendMonitor(CycleTrendMonitor&&) noexcept;
  CycleTrendMonitor& operator=(CycleTrendMonitor&&) noexcept;
};

}  // namespace rrf
