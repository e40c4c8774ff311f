#include "cia402/cia402_drive.hpp"

#include <cmath>
#include <cstdio>

#include "canopen/sdo_codec.hpp"

namespace rrf::hw::cia402 {

using canopen::BringUpPhase;
using canopen::SdoStatus;

Cia402Drive::Cia402Drive(const Cia402DriveConfig& config, double period_s) noexcept
    : config_(config),
      period_s_(period_s),
      // Missing for k cycles = k periods without fresh data; trip once that exceeds the limit.
      stale_after_cycles_(static_cast<std::uint32_t>(std::floor(config.stale_feedback_s / period_s + 1e-9)) + 1) {}

void Cia402Drive::reset(bool fault_reset) noexcept {
  const Cia402DriveConfig c = config_;
  const double p = period_s_;
  *this = Cia402Drive(c, p);
  fault_reset_requested_ = fault_reset;
}

void Cia402Drive::update(canopen::CanopenMaster& master, std::size_t i) noexcept {
  canopen::DriveNode& node = master.drive(i);
  if (node.identity.rated_torque_mNm > 0)
    config_.scaling.rated_torque_mNm = static_cast<double>(node.identity.rated_torque_mNm);
  ++cycles_since_tpdo1_;
  if (node.tpdo1_new) {
    const double prev_rad = config_.scaling.proximalAngleRad(position_counts_);
    const double now_rad = config_.scaling.proximalAngleRad(node.tpdo1.position_counts);
    if (have_feedback_) {
      const double dt = static_cast<double>(cycles_since_tpdo1_) * period_s_;
      const double raw = (now_rad - prev_rad) / dt * config_.scaling.gear_ratio;
      velocity_rad_s_ += dt / (config_.velocity_filter_tau_s + dt) * (raw - velocity_rad_s_);
    }
    statusword_ = node.tpdo1.statusword;
    state_ = decodeState(statusword_);
    position_counts_ = node.tpdo1.position_counts;
    torque_permille_ = node.tpdo1.torque_actual_permille;
    have_feedback_ = true;
    cycles_since_tpdo1_ = 0;
    missing1_ = 0;
  } else if (have_feedback_) {
    ++missing1_;
  }
  ++cycles_since_tpdo2_;
  if (node.tpdo2_new) {
    joint_interval_s_ = have_joint_ ? static_cast<double>(cycles_since_tpdo2_) * period_s_ : 0.0;
    cycles_since_tpdo2_ = 0;
    joint_counts_ = node.tpdo2.joint_position_counts;
    have_joint_ = true;
    missing2_ = 0;
  } else if (have_feedback_) {
    ++missing2_;
  }
  if (node.phase != BringUpPhase::Operational || node.fault != 0) return;
  const auto n = static_cast<std::uint16_t>(node.config.node);
  if (missing1_ >= stale_after_cycles_ || missing2_ >= stale_after_cycles_) {
    ++stale_total_;
    const std::uint32_t missing = missing1_ >= missing2_ ? missing1_ : missing2_;
    char why[160];
    std::snprintf(why, sizeof why, "no fresh %s from drive node %u for %.0f ms (%u cycles; limit %.0f ms)",
                  missing1_ >= missing2_ ? "TPDO1" : "TPDO2", n, static_cast<double>(missing) * period_s_ * 1e3,
                  missing, config_.stale_feedback_s * 1e3);
    master.latchFault(i, packIoFault(IoFaultKind::StaleFeedback, n), why);
    return;
  }
  if (state_ == State::Fault || state_ == State::FaultReactionActive) {
    if (fault_reset_requested_ && fault_reset_age_ < config_.fault_reset_cycles) return;  // being reset
    char why[160];
    std::snprintf(why, sizeof why, "drive node %u is in %s (statusword 0x%04X), last emergency 0x%04X: %s", n,
                  stateName(state_), statusword_, node.last_emcy_code, emergencyCodeText(node.last_emcy_code));
    master.latchFault(i, packIoFault(IoFaultKind::DriveFault, node.last_emcy_code), why);
  }
}

void Cia402Drive::fill(AxisReading& r) const noexcept {
  r.joint_angle_rad = have_joint_ ? config_.scaling.jointAngleRad(joint_counts_) : 0.0;
  r.proximal_angle_rad = have_feedback_ ? config_.scaling.proximalAngleRad(position_counts_) : 0.0;
  r.motor_velocity_rad_s = velocity_rad_s_;
  r.actuator_torque_Nm = config_.scaling.torqueNmFromPermille(torque_permille_);
  r.joint_sample_interval_s = joint_interval_s_;
  // Bit 11 "internal limit active" while operation is enabled: on this rig's drives in torque mode the
  // speed limit 0x6080 (the torque limits sit above what the laws command).
  r.speed_limited =
      have_feedback_ && state_ == State::OperationEnabled && (statusword_ & statusword::kInternalLimit) != 0;
}

canopen::DriveCommandPdo Cia402Drive::command(const AxisDrive& cmd, canopen::CanopenMaster& master, std::size_t i,
                                              bool allowed) noexcept {
  canopen::DriveNode& node = master.drive(i);
  const bool operational = node.phase == BringUpPhase::Operational;
  const bool want = allowed && operational && cmd.power_enabled && have_feedback_;
  if (fault_reset_requested_) {
    if (state_ == State::Fault || state_ == State::FaultReactionActive) {
      if (operational) ++fault_reset_age_;
    } else if (have_feedback_) {
      fault_reset_requested_ = false;  // the drive has left Fault
    }
  }
  const std::uint16_t cw = nextControlword(state_, want, fault_reset_requested_, reset_phase_);

  if (state_ != State::OperationEnabled || !want) {
    mode_verified_ = false;
    mode_read_wait_ = 0;
  }
  // The mode display check, one SDO read per enable (again every mode_recheck_cycles while it differs).
  canopen::SdoClient& sdo = node.sdo;
  if (operational && sdo.address() == canopen::od::kModesOfOperationDisplay && sdo.isUpload()) {
    if (sdo.status() == SdoStatus::Done) {
      sdo.take();
      mode_display_ = static_cast<std::int8_t>(canopen::signExtend(sdo.value().raw, 1));
      mode_verified_ =
          want && state_ == State::OperationEnabled && mode_display_ == static_cast<std::int8_t>(node.mode);
      if (!mode_verified_) mode_read_wait_ = config_.mode_recheck_cycles;
    } else if (sdo.status() == SdoStatus::Failed) {
      const canopen::SdoFailure why = sdo.failure();
      const std::uint32_t code = sdo.abortCode();
      sdo.take();
      char text[160];
      if (why == canopen::SdoFailure::Timeout) {
        std::snprintf(text, sizeof text,
                      "drive node %u did not answer the SDO read of 0x6061 (modes of operation display) within %u ms",
                      node.config.node, static_cast<unsigned>(master.config().sdo_timeout_ms));
        master.latchFault(i, packIoFault(IoFaultKind::SdoTimeout, node.config.node), text);
      } else {
        std::snprintf(text, sizeof text, "drive node %u refused the SDO read of 0x6061: %s", node.config.node,
                      why == canopen::SdoFailure::Aborted ? canopen::sdoAbortText(code) : "protocol error");
        master.latchFault(i, packIoFault(IoFaultKind::BringUpFailed, node.config.node), text);
      }
    }
  }
  if (want && state_ == State::OperationEnabled && !mode_verified_ && sdo.status() == SdoStatus::Idle) {
    if (mode_read_wait_ > 0)
      --mode_read_wait_;
    else
      sdo.startUpload(canopen::od::kModesOfOperationDisplay);
  }

  torque_permitted_ = want && state_ == State::OperationEnabled && mode_verified_;
  canopen::DriveCommandPdo p;
  p.controlword = cw;
  if (torque_permitted_) {
    p.target_torque_permille = config_.scaling.permilleFromTorqueNm(cmd.torque_cmd_Nm);
    p.max_motor_speed_rpm = DriveScaling::rpmLimitFromRadS(cmd.speed_limit_motor_rad_s);
  }
  last_cmd_ = p;
  return p;
}

}  // namespace rrf::hw::cia402
