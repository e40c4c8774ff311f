#pragma once
// Builds the rig an executable runs on from what the operator chose: the in-process digital twin
// (TwinRigIo), the digital twin over CAN (the CANopen master on a virtual bus with two simulated
// CiA 402 drives in process), or real drives on a SocketCAN interface. Optionally records the CAN
// traffic to a candump -L file. rrf-trial (--bus), the workbench (its rig selector) and the tests all
// use it: it is the one way to build a rig.
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "can/virtual_can_bus.hpp"
#include "cia402/can_rig_io.hpp"
#include "engine/rig_io.hpp"
#include "rig/can_rig.hpp"
#include "rig/traffic_tap.hpp"
#include "simdrive/sim_cia402_drive.hpp"
#include "twin/twin_params.hpp"

namespace rrf::hw {

namespace simdrive {
class VirtualCanRig;
}

enum class RigKind : std::uint8_t {
  Twin,        // the digital twin in process, no CAN
  VirtualCan,  // the digital twin as two CiA 402 drives on an in-process virtual bus
  SocketCan,   // drives on a SocketCAN interface (real drives, or rrf-simdrive on vcan)
};
const char* rigKindName(RigKind k) noexcept;  // "twin" | "virtual" | "socketcan"
std::optional<RigKind> parseRigKind(std::string_view s) noexcept;

// Overrides of the CANopen master's bring-up timing (canopen_master.hpp gives the defaults and why).
struct MasterTimeouts {
  std::optional<std::uint16_t> sdo_timeout_ms;
  std::optional<std::uint8_t> sdo_retries;
  std::optional<std::uint16_t> boot_timeout_ms;
  std::optional<std::uint8_t> nmt_reset_retries;
};
void applyMasterTimeouts(canopen::CanopenMasterConfig& c, const MasterTimeouts& t) noexcept;

// The lowest control rate of a CAN rig: the drives sample at SYNC, one period before the command they
// apply, and below 200 Hz that delay makes the paper's PID oscillate on the twin (docs/rig-setup.md).
inline constexpr double kMinCanRateHz = 200.0;

// The virtual CAN rig's options for tests and diagnosis (ignored by the other kinds).
struct VirtualRigOptions {
  std::size_t extra_endpoints = 0;  // hub endpoints 3, 4, ... for a sniffer, an injector, a logger
  std::size_t rx_capacity = 1024;   // frames per endpoint ring
  std::uint32_t supported_modes = canopen::kSupportsCyclicSyncTorque | canopen::kSupportsProfileTorque;  // 0x6502
  bool with_drives = true;            // false: nobody answers (the "no drive" case)
  bool factory_pdos_enabled = false;  // drives that ship with every PDO valid
  simdrive::SimDriveQuirks quirks{};  // slow SDO answers, silent power-on, fixed mapping...
};

struct RigSpec {
  RigKind kind = RigKind::Twin;
  std::string iface = "can0";  // SocketCan
  RigTwinParams twin{};        // Twin, VirtualCan (with each axis's shoe and CCM wear)
  std::uint64_t seed = 1;
  double rate_hz = 1000.0;
  std::string can_log_path;          // empty: no traffic log (CAN rigs only)
  MasterTimeouts timeouts{};         // CAN rigs
  double bring_up_timeout_s = 20.0;  // CAN rigs: configure() gives up after this long
  // CAN rigs: the per-drive configuration file (rig/drive_config_file.hpp): node ids, PDO numbers, extra
  // SDO writes, each drive's EDS (checked against the drive after its bring-up). Empty: none.
  std::string drive_config_path;
  VirtualRigOptions virtual_rig{};
};

class RigSetupError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The rig comes back Unconfigured: its bring-up is its configure() (Engine::bringUpRig), not its first
// cycle. On CAN rigs io is a CanRig that owns the bus, the tap, the simulated drives and the master;
// the plain pointers below point into it, for the panels and tests that look inside.
struct BuiltRig {
  std::unique_ptr<RigIo> io;
  CanRig* can_rig = nullptr;                       // CAN rigs: io itself
  cia402::CanRigIo* can = nullptr;                 // the CAN rig inside io, when it is one (io owns it)
  TrafficTap* tap = nullptr;                       // CAN rigs: start/stop recording the traffic (io owns it)
  simdrive::VirtualCanRig* virtual_rig = nullptr;  // VirtualCan: the hub and the simulated drives (io owns them)
  VirtualCanHub* hub = nullptr;                    // VirtualCan: endpoint 0 the master, 1-2 the drives, 3.. extra
  std::array<simdrive::SimCia402Drive*, kJointCount> drives{};  // VirtualCan with drives (io owns them)
  std::string description;  // "digital twin over a virtual CAN bus (2 simulated CiA 402 drives)"
  // The engine's overrun limit for this rig (SupervisorConfig::max_stall_s): 0 where the plant
  // advances in lockstep with the cycle (twin, virtual CAN: a stall cannot move a joint); on SocketCAN
  // the drives' RPDO deadline (canopen/comm_deadlines.hpp), beyond which they stop on their own.
  double max_stall_s = 0.0;
};

// The CAN rig configuration that matches a twin: gear ratios, encoder resolutions, peak torque
// (0x6072), transmission ratios; master node 1, drives on nodes 2 (ankle) and 3 (MTP), CST at rate_hz,
// the deadlines of canopen/comm_deadlines.hpp.
cia402::CanRigIoConfig canRigConfigFor(const RigTwinParams& twin, double rate_hz);

// Throws RigSetupError with the reason in words (no AF_CAN, unknown interface, log file not writable,
// twin parameters the rate cannot run).
BuiltRig makeRig(const RigSpec& spec);

}  // namespace rrf::hw
