#include "engine/engine_types.hpp"

namespace rrf {

const char* modeName(ControlMode m) noexcept {
  switch (m) {
    case ControlMode::Position:
      return "position";
    case ControlMode::Torque:
      return "torque";
    case ControlMode::Hybrid:
      return "hybrid";
  }
  return "?";
}

const char* lawName(PositionLaw l) noexcept { return l == PositionLaw::Pid ? "pid" : "adaptive"; }

const char* stateName(EngineState s) noexcept {
  switch (s) {
    case EngineState::Idle:
      return "idle";
    case EngineState::Armed:
      return "armed";
    case EngineState::Running:
      return "running";
    case EngineState::Stopping:
      return "stopping";
    case EngineState::Faulted:
      return "faulted";
  }
  return "?";
}

const char* tripName(TripCause c) noexcept {
  switch (c) {
    case TripCause::None:
      return "none";
    case TripCause::JointAngleLimit:
      return "joint angle limit";
    case TripCause::MotorSpeedLimit:
      return "motor speed limit";
    case TripCause::TorqueLimit:
      return "torque limit";
    case TripCause::TrackingError:
      return "tracking-error watchdog";
    case TripCause::EStop:
      return "software E-stop";
    case TripCause::IoFault:
      return "I/O fault";
    case TripCause::SensorJump:
      return "encoder jump";
    case TripCause::SensorStuck:
      return "stuck sensor";
    case TripCause::Overrun:
      return "overrun";
    case TripCause::TorqueChattering:
      return "torque chattering";
  }
  return "?";
}

}  // namespace rrf
