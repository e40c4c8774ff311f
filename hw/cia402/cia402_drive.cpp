#include "cia402/cia402_drive.hpp"

#include <cmath>
#include <cstdio>

#include "canopen/sdo_codec.hpp"

namespace rrf::hw::cia402 {

using canopen::BringUpPhase;
using canopen::SdoStatus;

Cia402Drive::Cia402Drive(const DriveNodeConfig& node, const Cia402DriveConfig& config, double period_s) noexcept
    : node_(node),
      config_(config),
      period_s_(period_s),
      // Missing for k cycles = k periods without fresh data; trip once that exceeds the limit.
      stale_after_cycles_(static_cast<std::uint32_t>(std::floor(config.stale_feedback_s / period_s + 1e-9)) + 1) {
  const std::array<canopen::PdoMapping, 3> pdos = drivePdos(node);
  command_cob_id_ = canopen::cobId(pdos[0].function, node.node);
  tpdo_cob_ids_ = {canopen::cobId(pdos[1].function, node.node), canopen::cobId(pdos[2].function, node.node)};
}

void Cia402Drive::reset(bool fault_reset) noexcept {
  rt_ = Runtime{};
  rt_.fault_reset_requested = fault_reset;
  bring_up_ = DriveBringUp{};
}

void Cia402Drive::buildScript(canopen::ConfigScript& script) noexcept {
  buildDriveScript(script, node_, master()->config());
}

bool Cia402Drive::onScriptRead(canopen::ConfigScript& script, std::size_t step, std::uint32_t value,
                               canopen::ScriptRefusal& why) noexcept {
  return applyDriveRead(script, step, value, node_, bring_up_, why);
}

bool Cia402Drive::onTpdo(const CanFrame& f, std::int64_t) noexcept {
  if (f.id == tpdo_cob_ids_[0]) {
    const auto p = canopen::decodeFeedbackPdo1(f, tpdo_cob_ids_[0]);
    if (!p) return false;
    rt_.feedback = *p;
    rt_.feedback_new = true;
    return true;
  }
  const auto p = canopen::decodeFeedbackPdo2(f, tpdo_cob_ids_[1]);
  if (!p) return false;
  rt_.joint = *p;
  rt_.joint_new = true;
  return true;
}

void Cia402Drive::onEmcy(const canopen::Emergency& e, std::int64_t) noexcept {
  const canopen::NodeState& node = master()->node(index());
  if (e.code == 0 || (node.phase != BringUpPhase::Operational && node.phase != BringUpPhase::Starting)) return;
  char why[160];
  std::snprintf(why, sizeof why, "drive node %u sent emergency 0x%04X (%s), error register 0x%02X", e.node, e.code,
                emergencyCodeText(e.code), e.error_register);
  master()->latchFault(index(), packIoFault(IoFaultKind::Emergency, e.code), why);
}

void Cia402Drive::onCycle(std::int64_t) noexcept {
  canopen::CanopenMaster& master = *this->master();
  const std::size_t i = index();
  const canopen::NodeState& node = master.node(i);
  Runtime& r = rt_;
  if (bring_up_.identity.rated_torque_mNm > 0)
    config_.scaling.rated_torque_mNm = static_cast<double>(bring_up_.identity.rated_torque_mNm);
  const bool feedback_new = r.feedback_new, joint_new = r.joint_new;
  r.feedback_new = r.joint_new = false;  // consumed: the next cycle's come with the next receive()
  ++r.cycles_since_tpdo1;
  if (feedback_new) {
    const double prev_rad = config_.scaling.proximalAngleRad(r.position_counts);
    const double now_rad = config_.scaling.proximalAngleRad(r.feedback.position_counts);
    if (r.have_feedback) {
      const double dt = static_cast<double>(r.cycles_since_tpdo1) * period_s_;
      const double raw = (now_rad - prev_rad) / dt * config_.scaling.gear_ratio;
      r.velocity_rad_s += dt / (config_.velocity_filter_tau_s + dt) * (raw - r.velocity_rad_s);
    }
    r.statusword = r.feedback.statusword;
    r.state = decodeState(r.statusword);
    r.position_counts = r.feedback.position_counts;
    r.torque_permille = r.feedback.torque_actual_permille;
    r.have_feedback = true;
    r.cycles_since_tpdo1 = 0;
    r.missing1 = 0;
  } else if (r.have_feedback) {
    ++r.missing1;
  }
  ++r.cycles_since_tpdo2;
  if (joint_new) {
    r.joint_interval_s = r.have_joint ? static_cast<double>(r.cycles_since_tpdo2) * period_s_ : 0.0;
    r.cycles_since_tpdo2 = 0;
    r.joint_counts = r.joint.joint_position_counts;
    r.have_joint = true;
    r.missing2 = 0;
  } else if (r.have_feedback) {
    ++r.missing2;
  }
  if (node.phase != BringUpPhase::Operational || node.fault != 0) return;
  const auto n = static_cast<std::uint16_t>(node_.node);
  if (r.missing1 >= stale_after_cycles_ || r.missing2 >= stale_after_cycles_) {
    ++r.stale_total;
    const bool feedback = r.missing1 >= r.missing2;
    const std::uint32_t missing = feedback ? r.missing1 : r.missing2;
    const auto info = canopen::classifyCobId(tpdo_cob_ids_[feedback ? 0 : 1]);
    char why[160];
    std::snprintf(why, sizeof why, "no fresh TPDO%u from drive node %u for %.0f ms (%u cycles; limit %.0f ms)",
                  info ? canopen::pdoNumber(info->function) : 0u, n, static_cast<double>(missing) * period_s_ * 1e3,
                  missing, config_.stale_feedback_s * 1e3);
    master.latchFault(i, packIoFault(IoFaultKind::StaleFeedback, n), why);
    return;
  }
  if (r.state == State::Fault || r.state == State::FaultReactionActive) {
    if (r.fault_reset_requested && r.fault_reset_age < config_.fault_reset_cycles) return;  // being reset
    char why[160];
    std::snprintf(why, sizeof why, "drive node %u is in %s (statusword 0x%04X), last emergency 0x%04X: %s", n,
                  stateName(r.state), r.statusword, node.last_emcy_code, emergencyCodeText(node.last_emcy_code));
    master.latchFault(i, packIoFault(IoFaultKind::DriveFault, node.last_emcy_code), why);
  }
}

void Cia402Drive::fill(AxisReading& out) const noexcept {
  const Runtime& r = rt_;
  out.joint_angle_rad = r.have_joint ? config_.scaling.jointAngleRad(r.joint_counts) : 0.0;
  out.proximal_angle_rad = r.have_feedback ? config_.scaling.proximalAngleRad(r.position_counts) : 0.0;
  out.motor_velocity_rad_s = r.velocity_rad_s;
  out.actuator_torque_Nm = config_.scaling.torqueNmFromPermille(r.torque_permille);
  out.joint_sample_interval_s = r.joint_interval_s;
  // Bit 11 "internal limit active" while operation is enabled: on this rig's drives in torque mode the
  // speed limit 0x6080 (the torque limits sit above what the laws command).
  out.speed_limited =
      r.have_feedback && r.state == State::OperationEnabled && (r.statusword & statusword::kInternalLimit) != 0;
}

void Cia402Drive::command(const AxisDrive& cmd, bool allowed) noexcept {
  canopen::CanopenMaster& master = *this->master();
  const std::size_t i = index();
  canopen::NodeState& node = master.node(i);
  Runtime& r = rt_;
  const bool operational = node.phase == BringUpPhase::Operational;
  const bool want = allowed && operational && cmd.power_enabled && r.have_feedback;
  if (r.fault_reset_requested) {
    if (r.state == State::Fault || r.state == State::FaultReactionActive) {
      if (operational) ++r.fault_reset_age;
    } else if (r.have_feedback) {
      r.fault_reset_requested = false;  // the drive has left Fault
    }
  }
  const std::uint16_t cw = nextControlword(r.state, want, r.fault_reset_requested, r.reset_phase);

  if (r.state != State::OperationEnabled || !want) {
    r.mode_verified = false;
    r.mode_read_wait = 0;
  }
  // The mode display check, one SDO read per enable (again every mode_recheck_cycles while it differs).
  canopen::SdoClient& sdo = node.sdo;
  if (operational && sdo.address() == canopen::od::kModesOfOperationDisplay && sdo.isUpload()) {
    if (sdo.status() == SdoStatus::Done) {
      sdo.take();
      r.mode_display = static_cast<std::int8_t>(canopen::signExtend(sdo.value().raw, 1));
      r.mode_verified =
          want && r.state == State::OperationEnabled && r.mode_display == static_cast<std::int8_t>(bring_up_.mode);
      if (!r.mode_verified) r.mode_read_wait = config_.mode_recheck_cycles;
    } else if (sdo.status() == SdoStatus::Failed) {
      const canopen::SdoFailure why = sdo.failure();
      const std::uint32_t code = sdo.abortCode();
      sdo.take();
      char text[160];
      if (why == canopen::SdoFailure::Timeout) {
        std::snprintf(text, sizeof text,
                      "drive node %u did not answer the SDO read of 0x6061 (modes of operation display) within %u ms",
                      node_.node, static_cast<unsigned>(master.config().sdo_timeout_ms));
        master.latchFault(i, packIoFault(IoFaultKind::SdoTimeout, node_.node), text);
      } else {
        std::snprintf(text, sizeof text, "drive node %u refused the SDO read of 0x6061: %s", node_.node,
                      why == canopen::SdoFailure::Aborted ? canopen::sdoAbortText(code) : "protocol error");
        master.latchFault(i, packIoFault(IoFaultKind::BringUpFailed, node_.node), text);
      }
    }
  }
  if (want && r.state == State::OperationEnabled && !r.mode_verified && sdo.status() == SdoStatus::Idle) {
    if (r.mode_read_wait > 0)
      --r.mode_read_wait;
    else
      sdo.startUpload(canopen::od::kModesOfOperationDisplay);
  }

  r.torque_permitted = want && r.state == State::OperationEnabled && r.mode_verified;
  canopen::DriveCommandPdo p;
  p.controlword = cw;
  if (r.torque_permitted) {
    p.target_torque_permille = config_.scaling.permilleFromTorqueNm(cmd.torque_cmd_Nm);
    p.max_motor_speed_rpm = DriveScaling::rpmLimitFromRadS(cmd.speed_limit_motor_rad_s);
  }
  r.last_cmd = p;
  master.queuePdo(i, canopen::encodeCommandPdo(command_cob_id_, p));
}

}  // namespace rrf::hw::cia402
