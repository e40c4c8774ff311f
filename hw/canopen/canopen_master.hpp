#pragma once
// The CANopen master of the rig: one CanBus, up to kMaxNodes nodes, each with its driver
// (node_driver.hpp). The master knows CiA 301 only; what a node's objects and process data mean is its
// driver's business (the CiA 402 drive: cia402/cia402_drive.hpp). Per cycle it
//   receive(now): drains the bus and decodes every frame (a node's TPDOs to its driver, SDO responses to
//                 the node's SDO client, heartbeats/boot-ups, EMCYs into the ring and to the driver,
//                 error frames into the bus state), runs the SDO timeouts, the heartbeat consumers and
//                 each node's bring-up, then each driver's per-cycle update (NodeDriver::onCycle);
//   queuePdo(i, frame): a driver's RPDO for this cycle (sent only while node i is operational);
//   transmit(now): the queued RPDOs, SYNC (every cycle), the master's heartbeat when due, NMT commands
//                 and SDO requests.
// Everything is a non-blocking state machine over fixed arrays built at construction: real-time safe.
//
// Bring-up, per node:
//   NMT reset communication -> wait for the boot-up (timeout: NoDrive, after nmt_reset_retries)
//   -> the driver's configuration script (config_script.hpp): SDO reads and writes in order, each logged
//      (BringUpStep; bring_up_log.hpp writes them out), a read handed to the driver, which may amend the
//      rest of the script or refuse the node
//   -> NMT start -> Operational once the first frame of the driver's first TPDO COB-ID arrives.
// A boot-up while operational is a reboot (the node lost its configuration): DriveRebooted, latched
// until restartBringUp(). Heartbeat monitoring of a node starts with its first heartbeat after start.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "can/can_bus.hpp"
#include "canopen/config_script.hpp"
#include "canopen/emcy.hpp"
#include "canopen/nmt.hpp"
#include "canopen/node_driver.hpp"
#include "canopen/sdo_client.hpp"
#include "engine/io_fault.hpp"

namespace rrf::hw::canopen {

inline constexpr std::size_t kMaxNodes = 4;

struct CanopenMasterConfig {
  NodeId master_node = 1;
  double cycle_period_s = 1e-3;
  std::uint16_t master_heartbeat_ms = 20;  // the master's producer
  // What the drivers configure in their nodes (the master only watches): 0x1017, the node's producer;
  // 0x1016:1, the node watching the master; 0x1029:1, its reaction to a communication error.
  std::uint16_t drive_heartbeat_ms = 20;
  std::uint16_t drive_consumer_timeout_ms = 100;
  std::uint8_t error_behaviour = 0;         // 0x1029:1: communication error -> pre-operational
  std::uint16_t heartbeat_timeout_ms = 60;  // the master watching each node
  // SDO: a drive busy writing its flash or sending PDOs may take 100-200 ms to answer; 300 ms per try
  // (as common CANopen masters default to hundreds of ms) with 2 retries tolerates that, and the
  // client drops the late duplicates a retry provokes (sdo_client.hpp).
  std::uint16_t sdo_timeout_ms = 300;
  std::uint8_t sdo_retries = 2;          // during bring-up only
  std::uint16_t boot_timeout_ms = 500;   // reset communication -> boot-up, per try
  std::uint8_t nmt_reset_retries = 2;    // reset communication sent again when no boot-up came
  std::uint16_t start_timeout_ms = 500;  // NMT start -> first start PDO
};

// One step of a node's bring-up as the log keeps it: what was done, when, for how long, and how it
// ended. The log is a fixed array filled on the cycle (real-time safe); formatBringUpLog() writes it
// out for people (bring_up_log.hpp).
enum class BringUpStepKind : std::uint8_t { ResetCommunication, SdoRead, SdoWrite, DisablePdo, NmtStart };
enum class BringUpStepResult : std::uint8_t { Running, Ok, Absent, Aborted, Timeout, Protocol, Refused };
struct BringUpStep {
  BringUpStepKind kind = BringUpStepKind::SdoRead;
  BringUpStepResult result = BringUpStepResult::Running;
  ObjectAddress object{};
  std::uint32_t value = 0;  // written, or read; NmtStart: the COB-ID of the PDO awaited
  std::uint32_t abort_code = 0;
  std::uint8_t tries = 1;
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;
};
inline constexpr std::size_t kBringUpLogSize = 64;

enum class BringUpPhase : std::uint8_t {
  NotStarted,
  WaitBootUp,   // reset communication sent
  ReadObjects,  // the script's reads before its first write
  Configure,    // the rest of the script
  Starting,     // NMT start sent, waiting for process data
  Operational,
  Failed,  // see the node's fault and reason
};
const char* bringUpPhaseName(BringUpPhase p) noexcept;

struct EmcyRecord {
  NodeId node = 0;
  std::uint16_t code = 0;
  std::uint8_t error_register = 0;
  std::int64_t t_ns = 0;
};

// Everything the master counts. Frames that are malformed or unexpected are counted here and dropped.
struct MasterCounters {
  std::uint64_t rx_frames = 0, tx_frames = 0, tx_busy = 0, tx_failed = 0;
  std::uint64_t error_frames = 0;
  std::uint64_t unknown_cob_id = 0;   // ids that are no object of this network (or RTR/29-bit frames)
  std::uint64_t malformed_pdo = 0;    // a PDO a driver takes but cannot decode (wrong length)
  std::uint64_t unexpected_pdo = 0;   // PDOs no driver takes, of nodes that are not ours or not operational
  std::uint64_t malformed_sdo = 0;    // SDO frames with a wrong length or specifier
  std::uint64_t unexpected_sdo = 0;   // SDO answers nobody asked for
  std::uint64_t malformed_other = 0;  // heartbeats and EMCYs that do not decode
  std::uint64_t foreign_master = 0;   // NMT, SYNC or SDO requests from another master
  std::uint64_t emergencies = 0;
  std::uint64_t boot_ups = 0;
  std::uint64_t sdo_timeouts = 0;
  std::uint64_t rx_overrun_cycles = 0;  // cycles in which the drain limit was hit
};

// One node as the master tracks it (CiA 301 only; its driver keeps what the device means).
struct NodeState {
  NodeId node = 0;
  NodeDriver* driver = nullptr;
  SdoClient sdo;
  BringUpPhase phase = BringUpPhase::NotStarted;
  std::size_t step = 0;  // index into the configuration script
  std::int64_t phase_since_ns = 0;
  ConfigScript script;
  // NMT state from the last heartbeat (nmt_known false before the first).
  bool nmt_known = false;
  NmtState nmt = NmtState::BootUp;
  bool hb_monitoring = false;
  std::int64_t last_hb_ns = 0;
  // The first fault that hit this node (latched until restartBringUp()); 0 = none.
  std::uint32_t fault = 0;
  std::array<char, 160> reason{};
  std::uint64_t tpdo_frames = 0;
  std::uint16_t last_emcy_code = 0;
  std::uint8_t last_emcy_register = 0;
  std::uint64_t emcy_count = 0;
  // RPDOs queued by queuePdo() for transmit().
  static constexpr std::size_t kPdoQueue = 4;
  std::array<CanFrame, kPdoQueue> pdo_queue{};
  std::size_t pdo_count = 0;
  // The bring-up, step by step (the last kBringUpLogSize steps of the latest bring-up).
  std::array<BringUpStep, kBringUpLogSize> log{};
  std::size_t log_count = 0;
  std::uint8_t reset_tries = 0;
  // TPDOs of the node that a DisablePdo step could not disable (the node refused): they may still
  // send on every SYNC, and count in the bus load as 8-byte frames.
  std::uint8_t undisabled_tpdos = 0;
  std::uint32_t step_timeouts_base = 0;  // the SDO client's timeouts when the logged step began
};

class CanopenMaster {
 public:
  static constexpr std::size_t kEmcyRing = 16;
  static constexpr std::size_t kRxBatch = 64;
  static constexpr std::size_t kMaxRxPerCycle = 512;
  static constexpr std::size_t kTxQueue = 16;  // NMT frames waiting for the bus

  // One node per driver, in this order (at most kMaxNodes). The drivers must outlive the master.
  CanopenMaster(CanBus& bus, const CanopenMasterConfig& config, std::span<NodeDriver* const> drivers);
  CanopenMaster(const CanopenMaster&) = delete;
  CanopenMaster& operator=(const CanopenMaster&) = delete;

  // Real-time safe. Starts (or restarts) every node's bring-up at now_ns; clears latched faults.
  void restartBringUp(std::int64_t now_ns) noexcept;
  // Real-time safe. Drain, decode, timeouts, bring-up steps, the drivers' per-cycle update.
  void receive(std::int64_t now_ns) noexcept;
  // Real-time safe. Queues a PDO of node i for this cycle's transmit() (dropped unless operational).
  void queuePdo(std::size_t i, const CanFrame& f) noexcept;
  // Real-time safe. RPDOs, SYNC, heartbeat when due, NMT and SDO frames.
  void transmit(std::int64_t now_ns) noexcept;

  std::size_t nodeCount() const noexcept { return node_count_; }
  NodeState& node(std::size_t i) noexcept { return nodes_[i]; }
  const NodeState& node(std::size_t i) const noexcept { return nodes_[i]; }
  // The same under the names the rig's code uses (every node of the rig is a drive).
  std::size_t driveCount() const noexcept { return node_count_; }
  const NodeState& drive(std::size_t i) const noexcept { return nodes_[i]; }
  // Latches fault on node i unless one is latched already (the first reason wins). Real-time safe.
  void latchFault(std::size_t i, std::uint32_t detail, const char* reason) noexcept;
  // The bus-level fault (bus-off, bus down), 0 if none; latched like the nodes' faults.
  std::uint32_t busFault() const noexcept { return bus_fault_; }
  BusState busState() const noexcept { return bus_state_; }
  const MasterCounters& counters() const noexcept { return counters_; }
  const CanopenMasterConfig& config() const noexcept { return config_; }
  // The EMCY ring, oldest first: emcy(0) .. emcyCount() - 1.
  std::size_t emcyCount() const noexcept { return emcy_count_ < kEmcyRing ? emcy_count_ : kEmcyRing; }
  const EmcyRecord& emcy(std::size_t k) const noexcept;
  std::uint32_t txFramesLastCycle() const noexcept { return tx_last_cycle_; }
  std::uint32_t rxFramesLastCycle() const noexcept { return rx_last_cycle_; }
  CanBus& bus() noexcept { return bus_; }
  const CanBus& bus() const noexcept { return bus_; }

 private:
  void dispatch(const CanFrame& f, std::int64_t now_ns) noexcept;
  void dispatchPdo(const CanFrame& f, int ni, std::int64_t now_ns) noexcept;
  int nodeIndex(NodeId n) const noexcept;
  void onBootUp(std::size_t i, std::int64_t now_ns) noexcept;
  void startScript(std::size_t i, std::int64_t now_ns) noexcept;
  void stepBringUp(std::size_t i, std::int64_t now_ns) noexcept;
  bool stepResult(std::size_t i, std::int64_t now_ns) noexcept;  // false: the bring-up failed
  void fail(std::size_t i, std::uint32_t detail, const char* fmt, ...) noexcept __attribute__((format(printf, 4, 5)));
  void enterPhase(std::size_t i, BringUpPhase p, std::int64_t now_ns) noexcept;
  void queueNmt(NmtCommand c, NodeId n) noexcept;
  bool send(const CanFrame& f) noexcept;
  void logBegin(std::size_t i, BringUpStepKind k, ObjectAddress a, std::uint32_t value, std::int64_t now_ns) noexcept;
  void logEnd(std::size_t i, BringUpStepResult r, std::int64_t now_ns, std::uint32_t value = 0,
              std::uint32_t abort_code = 0) noexcept;

  CanBus& bus_;
  CanopenMasterConfig config_;
  std::array<NodeState, kMaxNodes> nodes_{};
  std::size_t node_count_ = 0;
  std::array<CanFrame, kTxQueue> nmt_queue_{};
  std::size_t nmt_count_ = 0;
  std::array<CanFrame, kRxBatch> rx_{};
  std::array<EmcyRecord, kEmcyRing> emcy_{};
  std::size_t emcy_count_ = 0;
  MasterCounters counters_;
  BusState bus_state_ = BusState::Active;
  std::uint32_t bus_fault_ = 0;
  std::int64_t next_heartbeat_ns_ = 0;
  std::uint32_t tx_this_cycle_ = 0, tx_last_cycle_ = 0, rx_last_cycle_ = 0;
};

}  // namespace rrf::hw::canopen
