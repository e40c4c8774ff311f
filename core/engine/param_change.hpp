#pragma once
// What the non-real-time side may ask of the control loop. Every change is a whole, already validated
// value (never a pointer into shared mutable state), so the loop applies it at a cycle boundary by
// copying it. References travel as raw pointers whose objects the Engine front end keeps alive for as
// long as the engine exists, so the loop never frees memory.
#include <variant>

#include "control/adaptive_controller.hpp"
#include "control/ccm_friction_observer.hpp"
#include "control/pid_controller.hpp"
#include "control/torque_controller.hpp"
#include "engine/engine_types.hpp"
#include "engine/supervisor.hpp"
#include "reference/reference.hpp"
#include "reference/torque_reference.hpp"

namespace rrf {

enum class OperatorCommand : std::uint8_t { Arm, Start, Stop, Reset };
const char* commandName(OperatorCommand c) noexcept;

struct SetPid {
  Joint joint;
  PidGains gains;
};
struct SetAdaptive {
  Joint joint;
  AdaptiveGains gains;
};
struct SetTorque {
  Joint joint;
  TorqueGains gains;
};
struct SetLaw {
  Joint joint;
  PositionLaw law;
};
struct SetMode {
  ControlMode mode;
};
struct SetReference {
  Joint joint;
  const Reference* reference;
};
struct SetTorqueReference {
  Joint joint;
  const TorqueReference* reference;
};
struct SetLimits {
  Joint joint;
  AxisSafetyLimits limits;
};
struct SetEnabled {
  Joint joint;
  bool enabled;
};
struct Command {
  OperatorCommand command;
};
struct SetFrictionCompensation {
  Joint joint;
  FrictionCompensation compensation;
};

// New alternatives are appended: their index is stored (ParamKind).
using ParamChange = std::variant<SetPid, SetAdaptive, SetTorque, SetLaw, SetMode, SetReference, SetTorqueReference,
                                 SetLimits, SetEnabled, Command, SetFrictionCompensation>;

// Index of the alternative, stored in ParamsApplied events (EngineEvent::a).
enum class ParamKind : std::uint32_t {
  Pid,
  Adaptive,
  Torque,
  Law,
  Mode,
  Reference,
  TorqueReference,
  Limits,
  Enabled,
  Command,
  FrictionCompensation
};

}  // namespace rrf
