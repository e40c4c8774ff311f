#include "control/gain_limits.hpp"

#include <array>
#include <cmath>
#include <cstdio>

namespace rrf {
namespace {

// The rule: plausible = the paper's value / 3 to x 3 (from 0 where 0 is a sound setting: no integral, no
// adaptation, no leakage), hard = 0 to x 10; narrowed where the twin limit-cycles earlier (adaptive k
// above about 1.1 x, the psi^ bound above 1.3, the torque loop's K_P above 2) and capped at physical
// bounds (the supervisor's 20 N m torque limit, the unit psi^ bound, Nyquist at the top control rate).
// The runs behind each number: tests/core/control/test_gain_limits_on_twin.cpp, docs/user-guide.md.
constexpr std::array<GainLimit, 5> kPid{{
    {"K", "PID K", "cmd/deg", 18.0, 6.0, 54.0, 0.0, 180.0, false,
     "a stiffer loop amplifies encoder noise through the CCMs' delay until the command swings between its "
     "clamps (a limit cycle the supervisor trips on); a softer one lets the joint lag the reference"},
    {"K_I", "PID K_I", "cmd/(deg s)", 3.0, 0.0, 9.0, 0.0, 30.0, false,
     "a large integral gain winds up and overshoots: slow oscillation around the reference"},
    {"K_D", "PID K_D", "cmd s/deg", 0.432, 0.144, 1.3, 0.0, 4.32, false,
     "the derivative term amplifies encoder noise: a high K_D makes the command chatter at its clamps; a low "
     "one lets the joint ring"},
    {"derivative_cutoff_hz", "PID derivative cutoff", "Hz", 100.0, 20.0, 250.0, 0.0, 2500.0, true,
     "a high cutoff passes encoder noise into the command; a low one delays the damping and the loop rings"},
    {"output_limit_Nm", "PID output limit", "N m", 20.0, 5.0, 20.0, 0.0, 20.0, true,
     "a low limit saturates the command during the fast parts of a profile and the joint falls behind"},
}};

constexpr std::array<GainLimit, 24> kAdaptive{{
    {"k", "adaptive k", "1/s", 300.0, 100.0, 330.0, 0.0, 3000.0, true,
     "a high feedback gain amplifies encoder noise until the command chatters at its clamps; a low one tracks "
     "loosely"},
    {"lambda", "adaptive λ", "1/s", 3.5, 1.0, 10.0, 0.0, 50.0, true,
     "λ weighs the angle error in z2: a high value makes the inner loop stiff and chatter, a low one "
     "leaves a slow angle error"},
    {"delta", "adaptive δ", "cmd s⁴/deg³", 1e-4, 0.0, 3e-4, 0.0, 1e-3, false,
     "faster adaptation of ψ^ drives it to its upper bound, where the inner loop limit-cycles at the clamp"},
    {"mu", "adaptive μ", "1/s²", 0.4, 0.0, 1.2, 0.0, 4.0, false,
     "a fast-growing H^ makes the sign term large: the command chatters"},
    {"rho", "adaptive ρ", "1/deg²", 0.05, 0.0, 0.15, 0.0, 0.5, false,
     "fast adaptation of the viscous estimate b^ follows noise and can drive the loop unstable"},
    {"gamma_1", "adaptive γ₁", "1/(rad² s²)", 0.1, 0.0, 0.3, 0.0, 1.0, false,
     "fast adaptation of θ^ follows noise and can drive the loop unstable"},
    {"gamma_2", "adaptive γ₂", "1/rad²", 0.05, 0.0, 0.15, 0.0, 0.5, false,
     "fast adaptation of θ^ follows noise and can drive the loop unstable"},
    {"gamma_3", "adaptive γ₃", "s²/rad²", 0.01, 0.0, 0.03, 0.0, 0.1, false,
     "fast adaptation of θ^ follows noise and can drive the loop unstable"},
    {"sigma", "adaptive leakage σ", "1/s", 0.01, 0.0, 0.03, 0.0, 0.1, false,
     "a strong leakage pulls every estimate back to zero faster than it adapts: the law stops adapting"},
    {"psi_upper_factor", "adaptive ψ^ upper bound", "× ψ₀", 1.2, 1.0, 1.3, 1.0, 2.0, false,
     "above about 1.3 ψ₀ the inner loop (k + λ) ψ^ α limit-cycles at the torque clamp"},
    {"boundary_layer_deg_s", "adaptive boundary layer", "deg/s", 0.0, 0.0, 30.0, 0.0, 360.0, false,
     "a wide boundary layer weakens the robust term: the joint tracks loosely against friction"},
    {"sigma_theta", "adaptive θ^ leakage σ_θ", "1/s", 0.01, 0.0, 3.0, 0.0, 10.0, false,
     "a weak θ^ leakage lets θ^ wander and amplify the noisy proximal acceleration ξ₃ into the command; a strong one "
     "stops θ^ adapting"},
    {"dead_zone_deg_s", "adaptive dead zone", "deg/s", 0.0, 0.0, 40.0, 0.0, 360.0, false,
     "below about three times the velocity noise (9.5 deg/s rms on the twin) noise drives ψ^ onto its bounds; a "
     "wide dead zone stops the adaptation"},
    {"psi_lower_factor", "adaptive ψ^ lower bound", "× ψ₀", 0.5, 0.3, 1.0, 0.0, 1.0, true,
     "a low ψ^ softens the whole law: the joint lags the reference"},
    {"b_lower_per_s", "adaptive b^ lower bound", "1/s", 0.0, 0.0, 5.0, -50.0, 50.0, false,
     "a negative viscous estimate feeds velocity noise forward with the wrong sign"},
    {"b_upper_per_s", "adaptive b^ upper bound", "1/s", 50.0, 10.0, 150.0, 0.0, 500.0, false,
     "a high viscous estimate amplifies the velocity noise into the command"},
    {"H_lower_deg_s2", "adaptive H^ lower bound", "deg/s²", 0.0, 0.0, 200.0, 0.0, 1000.0, false,
     "a high floor keeps a large sign term: the command chatters"},
    {"H_upper_deg_s2", "adaptive H^ upper bound", "deg/s²", 1000.0, 200.0, 3000.0, 0.0, 10000.0, false,
     "a high ceiling lets the sign term grow until the command chatters"},
    {"theta_1_lower", "adaptive θ^₁ lower bound", "deg/(s² rad)", 0.0, -8594.37, 0.0, -28647.9, 0.0, false,
     "a wide bound lets θ^ follow the proximal encoder's noise into the command"},
    {"theta_2_lower", "adaptive θ^₂ lower bound", "deg/(s rad)", 0.0, -3437.75, 0.0, -11459.2, 0.0, false,
     "a wide bound lets θ^ follow the proximal encoder's noise into the command"},
    {"theta_3_lower", "adaptive θ^₃ lower bound", "deg/rad", 0.0, -343.775, 0.0, -1145.92, 0.0, false,
     "a wide bound lets θ^ follow the proximal encoder's noise into the command"},
    {"theta_1_upper", "adaptive θ^₁ upper bound", "deg/(s² rad)", 2864.79, 0.0, 8594.37, 0.0, 28647.9, false,
     "a wide bound lets θ^ follow the proximal encoder's noise into the command"},
    {"theta_2_upper", "adaptive θ^₂ upper bound", "deg/(s rad)", 1145.92, 0.0, 3437.75, 0.0, 11459.2, false,
     "a wide bound lets θ^ follow the proximal encoder's noise into the command"},
    {"theta_3_upper", "adaptive θ^₃ upper bound", "deg/rad", 114.592, 0.0, 343.775, 0.0, 1145.92, false,
     "a wide bound lets θ^ follow the proximal encoder's noise into the command"},
}};

constexpr std::array<GainLimit, 4> kTorque{{
    {"torque_kp", "torque loop K_P", "", 0.5, 0.0, 1.5, 0.0, 2.0, false,
     "a high proportional gain on the torque sensor's estimate makes the contact torque oscillate"},
    {"torque_ki", "torque loop K_I", "1/s", 20.0, 0.0, 60.0, 0.0, 200.0, false,
     "a high integral gain overshoots the contact torque and oscillates"},
    {"torque_integral_limit_Nm", "torque loop integral limit", "N m", 2.0, 0.0, 5.0, 0.0, 20.0, false,
     "a large integral term can hold a large torque after the foot leaves the ground"},
    {"torque_output_limit_Nm", "torque loop output limit", "N m", 20.0, 5.0, 20.0, 0.0, 20.0, true,
     "a low limit cuts the contact torque short of its reference"},
}};

const GainSetLimits kPidSet{"PID", kPid};
const GainSetLimits kAdaptiveSet{"robust adaptive", kAdaptive};
const GainSetLimits kTorqueSet{"torque loop", kTorque};
const std::array<const GainSetLimits*, 3> kAll{&kPidSet, &kAdaptiveSet, &kTorqueSet};

std::string withUnit(const std::string& v, std::string_view unit) {
  return unit.empty() ? v : v + " " + std::string(unit);
}

}  // namespace

const GainSetLimits& pidGainLimits() { return kPidSet; }
const GainSetLimits& adaptiveGainLimits() { return kAdaptiveSet; }
const GainSetLimits& torqueGainLimits() { return kTorqueSet; }
std::span<const GainSetLimits* const> allGainLimits() { return kAll; }

const GainLimit* findGainLimit(std::string_view key) {
  for (const GainSetLimits* set : kAll)
    for (const GainLimit& g : set->gains)
      if (g.key == key) return &g;
  return nullptr;
}

std::string formatGainValue(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string formatGainRange(const GainLimit& g, double lo, double hi) {
  return withUnit(formatGainValue(lo) + "-" + formatGainValue(hi), g.unit);
}

GainCheck checkGain(const GainLimit& g, double value) {
  const std::string what = std::string(g.label) + " = " + withUnit(formatGainValue(value), g.unit);
  if (!std::isfinite(value)) return {GainVerdict::Refused, std::string(g.label) + " must be a finite number"};
  const bool below = g.hard_min_excluded ? value <= g.hard_min : value < g.hard_min;
  if (below || value > g.hard_max) {
    std::string bound = g.hard_min_excluded ? "above " + withUnit(formatGainValue(g.hard_min), g.unit) +
                                                  " and at most " + withUnit(formatGainValue(g.hard_max), g.unit)
                                            : "within " + formatGainRange(g, g.hard_min, g.hard_max);
    return {GainVerdict::Refused, what + " is refused: it must be " + bound + " (hard limit)"};
  }
  if (value < g.plausible_min || value > g.plausible_max)
    return {GainVerdict::NeedsConfirmation,
            what + " is outside its plausible range " + formatGainRange(g, g.plausible_min, g.plausible_max) +
                " (paper: " + withUnit(formatGainValue(g.reference), g.unit) + "): " + std::string(g.risk)};
  return {};
}

}  // namespace rrf
