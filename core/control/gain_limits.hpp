#pragma once
// What each gain may be, one descriptor per gain set (PID, robust adaptive, torque loop): the unit the
// operator types it in, the paper's value, a plausible range and a hard limit.
// - inside the plausible range a gain is applied as it is;
// - outside it but within the hard limit it is applied only after the operator confirms the risk;
// - beyond the hard limit it is refused.
// Every message names the gain, its value and its range in the gain's own unit (the unit the operator
// typed: cmd/deg for the PID's K, never the engine's N m/rad).
//
// Units are the Gains panel's (the paper's, gain_set_file.hpp): output-side angles in degrees, the
// proximal signals xi in radians, 1 cmd = 0.1 N m of drive command (PaperUnitConvention's default).
// The torque loop has no paper table: its units are SI (N m) and its reference values the project's
// defaults (TorqueGains).
//
// How each range was chosen, with the runs on the twin that back it, is in docs/user-guide.md (Gains)
// and tests/core/control/test_gain_limits_on_twin.cpp: the plausible range is a factor around the
// paper's value within which the paper's trials still track on the twin without a trip; the hard limit
// is a larger factor or a physical bound (the supervisor's 20 N m torque limit, the unit psi bound).
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace rrf {

struct GainLimit {
  std::string_view key;    // the field's name in the Gains panel ("K", "k", ...), torque loop: "torque_kp"...
  std::string_view label;  // how messages name it ("PID K"), UTF-8
  std::string_view unit;   // the unit the operator types it in and the panel shows ("cmd/deg"; "" for a
                           // pure number), UTF-8
  double reference = 0.0;  // the paper's value (Tables 1-2) or the project's default, in `unit`
  double plausible_min = 0.0;
  double plausible_max = 0.0;
  double hard_min = 0.0;
  double hard_max = 0.0;
  bool hard_min_excluded = false;  // the hard minimum itself is refused (k > 0, not k >= 0)
  std::string_view risk;           // what may happen outside the plausible range
};

struct GainSetLimits {
  std::string_view name;  // "PID", "robust adaptive", "torque loop"
  std::span<const GainLimit> gains;
};

const GainSetLimits& pidGainLimits();
const GainSetLimits& adaptiveGainLimits();
const GainSetLimits& torqueGainLimits();
// The three sets, in that order.
std::span<const GainSetLimits* const> allGainLimits();
// The descriptor of a gain by key in any set, or nullptr.
const GainLimit* findGainLimit(std::string_view key);

enum class GainVerdict { Plausible, NeedsConfirmation, Refused };

struct GainCheck {
  GainVerdict verdict = GainVerdict::Plausible;
  std::string message;  // empty when plausible; otherwise what is wrong, in the gain's unit
};

GainCheck checkGain(const GainLimit& g, double value);
// "18", "0.0001", "1e+06": the value as a message shows it (6 significant digits).
std::string formatGainValue(double v);
// "6-54 cmd/deg" (with the unit, when there is one).
std::string formatGainRange(const GainLimit& g, double lo, double hi);

}  // namespace rrf
