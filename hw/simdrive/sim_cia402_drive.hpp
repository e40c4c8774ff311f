#pragma once
// The simulated CiA 402 servo drive in torque mode, as the rest of the project uses it: a generic
// CANopen slave (canopen_slave.hpp: NMT, SDO server, PDO engine, heartbeats, EMCY, the object
// dictionary) with the CiA 402 torque profile on top (cia402_profile.hpp: state machine, modes, torque
// path, the twin), over one joint of the digital twin. It attaches to a CanBus like a real node and
// answers the master's protocol (docs/canopen-cia402.md sections 1-3, section 9 "SimCia402Drive").
//
// Per SYNC, in a real drive's order: (1) sample the sensors, (2) send the synchronous TPDOs with these
// samples, (3) apply the latched RPDOs, run the state machine, (4) advance the twin by one communication
// period (0x1006 in us when set, else 0x60C2) with the resulting torque. The master reads the TPDOs of
// SYNC k at the start of its cycle k+1 and its command goes out before SYNC k+1: the measurement the
// control law uses is one period older than with the in-process twin (TwinRigIo samples at read() and
// advances in write() of the same cycle), i.e. the CAN path adds one communication period of
// measurement-to-actuation delay (1 ms at 1 kHz), on top of the twin's own drive command delay
// (DriveParams::command_delay_s).
//
// Threads: service() and everything it touches belong to one thread (the engine's, or rrf-simdrive's
// loop). The fault hooks, setGroundContact() and the counters may be used from any thread (atomics).
#include <cstdint>
#include <memory>

#include "can/can_bus.hpp"
#include "can/in_process_peer.hpp"
#include "canopen/nmt.hpp"
#include "canopen/object_ids.hpp"
#include "simdrive/canopen_slave.hpp"
#include "simdrive/cia402_profile.hpp"
#include "simdrive/object_dictionary.hpp"
#include "twin/axis_twin.hpp"

namespace rrf::hw::simdrive {

// Ways real vendor drives differ from a prompt, cooperative node (the factory PDOs are
// DriveIdentity::factory_pdos_enabled, a drive without CST is supported_modes).
using SimDriveQuirks = SlaveQuirks;
using SimDriveCounters = SlaveCounters;

// What the drive is: the values a real drive would have from its firmware and motor data.
struct DriveIdentity {
  std::uint32_t device_type = 0x00020192u;   // profile 402 (low word), servo drive (additional info 0x0002)
  std::uint32_t vendor_id = 0x00000F52u;     // not a registered CiA vendor id: this is a simulator
  std::uint32_t product_code = 0x52524644u;  // "RRFD"
  std::uint32_t revision = 0x00010000u;
  std::uint32_t serial = 1;
  // 0x6502: cyclic synchronous torque and profile torque by default; tests clear bits to make a
  // drive that cannot do torque mode.
  std::uint32_t supported_modes = canopen::kSupportsCyclicSyncTorque | canopen::kSupportsProfileTorque;
  std::uint32_t rated_torque_mNm = 2500;            // 0x6076, motor side
  std::uint16_t max_torque_permille = 3000;         // 0x6072, 0x60E0, 0x60E1 defaults
  std::uint32_t max_motor_speed_rpm = 6000;         // 0x6080 default
  std::uint32_t torque_slope_permille_s = 1000000;  // 0x6087 default (a steep ramp: 1000 per mille per ms)
  std::uint32_t cycle_period_us = 1000;             // 0x60C2 default {period, -6}..
  // As many vendor drives ship: every PDO valid from the factory (TPDO1-4 on every SYNC with
  // statusword, position, velocity, torque; RPDO1-4 with the controlword and targets). A master must
  // disable the ones it does not use, or they load the bus on every SYNC.
  bool factory_pdos_enabled = false;
};

struct SimDriveConfig {
  NodeId node_id = 1;
  DriveIdentity identity{};  // 0x1000, 0x1018, 0x6502, 0x6076, defaults of the limits, 0x60C2
  SimDriveQuirks quirks{};
};

// The slave's and the profile's halves of a drive configuration.
SlaveConfig slaveConfigFor(const SimDriveConfig& config);
Cia402ProfileConfig profileConfigFor(const SimDriveConfig& config);

class SimCia402Drive final : public InProcessPeer {
 public:
  static constexpr std::uint32_t kMaxTpdoDelaySyncs = CanopenSlave::kMaxTpdoDelaySyncs;

  // The drive owns its twin.
  SimCia402Drive(CanBus& bus, const SimDriveConfig& config, std::unique_ptr<AxisTwin> twin);
  // The drive drives a twin owned elsewhere (it must outlive the drive).
  SimCia402Drive(CanBus& bus, const SimDriveConfig& config, AxisTwin& twin);
  ~SimCia402Drive() override;

  // Real-time safe. Handles every frame received since the last call, runs the timers (heartbeat
  // producer/consumer, RPDO deadline) at now_ns, sends the answers.
  void service(std::int64_t now_ns) noexcept override { slave_.service(now_ns); }

  // --- the two halves ---
  CanopenSlave& slave() noexcept { return slave_; }
  const CanopenSlave& slave() const noexcept { return slave_; }
  const Cia402TorqueProfile& profile() const noexcept { return profile_; }

  // --- state (service thread) ---
  NodeId nodeId() const noexcept { return slave_.nodeId(); }
  canopen::NmtState nmtState() const noexcept { return slave_.nmtState(); }
  DriveState state() const noexcept { return profile_.state(); }
  std::uint16_t statusword() const noexcept { return profile_.statusword(); }
  const ObjectDictionary& objects() const noexcept { return slave_.objects(); }
  const AxisTwin& twin() const noexcept { return profile_.twin(); }
  const SimDriveScaling& scaling() const noexcept { return profile_.scaling(); }
  // The torque the drive applied over the last period, per mille of 0x6076 and N m at the pulley.
  std::int16_t torqueDemandPermille() const noexcept {
    return static_cast<std::int16_t>(profile_.torqueDemandPermille());
  }
  double torqueCommandNm() const noexcept { return profile_.lastCommand().torque_cmd_Nm; }
  double speedLimitMotorRadS() const noexcept { return profile_.lastCommand().speed_limit_motor_rad_s; }
  double lastLoadTorqueNm() const noexcept { return profile_.lastCommand().load_torque_Nm; }
  double periodS() const noexcept { return profile_.periodS(); }
  // Oldest event first; false when none. Service thread only.
  bool popEvent(DriveEvent& out) noexcept { return slave_.popEvent(out); }

  // --- the ground/shoe under the foot (any thread; applied at the next physics step) ---
  void setGroundContact(bool in_contact) noexcept { profile_.setGroundContact(in_contact); }
  // The shoe's state (service thread): its parameters are the twin's AxisTwinParams::shoe.
  const ShoeModel& shoe() const noexcept { return profile_.shoe(); }

  // --- fault injection (any thread; acted on in service) ---
  // Over-current: EMCY 0x2310, error register bits 0+1, fault reaction -> Fault (one event).
  void injectOverCurrent() noexcept { profile_.injectOverCurrent(); }
  // Encoder fault while on: EMCY 0x7305, Fault; position values freeze; a fault reset fails until off.
  void setEncoderFault(bool on) noexcept { profile_.setEncoderFault(on); }
  // No heartbeats while on (PDOs, SDOs, EMCYs continue).
  void setHeartbeatSilent(bool on) noexcept { slave_.setHeartbeatSilent(on); }
  // Powered off: nothing is sent, received frames are discarded, the joint coasts (zero torque). On
  // power-on the drive boots as new: defaults, boot-up message, pre-operational.
  void setPoweredOff(bool off) noexcept { slave_.setPoweredOff(off); }
  // Reboot now (as a watchdog reset): boot-up message, OD back to defaults, pre-operational.
  void injectReboot() noexcept { slave_.injectReboot(); }
  // Synchronous TPDOs leave this many SYNCs late (0: on time). At most kMaxTpdoDelaySyncs.
  void setTpdoDelaySyncs(std::uint32_t syncs) noexcept { slave_.setTpdoDelaySyncs(syncs); }

  SimDriveCounters counters() const noexcept { return slave_.counters(); }

 private:
  SimCia402Drive(CanBus& bus, const SimDriveConfig& config, std::unique_ptr<AxisTwin> owned, AxisTwin* twin);

  std::unique_ptr<AxisTwin> owned_twin_;
  Cia402TorqueProfile profile_;
  CanopenSlave slave_;
};

}  // namespace rrf::hw::simdrive
