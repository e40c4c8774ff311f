#pragma once
// The driver of one node on the master's network: what the master cannot know about a device. The
// master (canopen_master.hpp) does the CiA 301 work for every node alike (NMT, SYNC, heartbeats, EMCY
// reception, the SDO client, the bring-up state machine) and hands the node's own traffic to its
// driver (docs/canopen-cia402.md section 9); the CiA 402 drive is one such driver
// (cia402/cia402_drive.hpp).
//
// What a driver decides:
//   - its configuration script (buildScript), amended as reads answer (onScriptRead, which may refuse
//     the node with a reason);
//   - which PDO COB-IDs it consumes (tpdoCobIds); the first one's first frame after the NMT start is
//     what makes the node operational;
//   - what its PDOs, EMCYs, heartbeats, boot-ups and each cycle mean (the on... handlers).
// The master calls every handler on the cycle (from receive()), so each must be real-time safe: no
// allocation, no lock, no I/O other than queueing frames through the master. Virtual dispatch is fine.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "can/can_frame.hpp"
#include "canopen/cob_id.hpp"
#include "canopen/config_script.hpp"
#include "canopen/emcy.hpp"
#include "canopen/nmt.hpp"

namespace rrf::hw::canopen {

class CanopenMaster;

// Why a driver refused its node during the bring-up (the read showed the device cannot do the job).
struct ScriptRefusal {
  std::uint32_t fault_detail = 0;  // packIoFault(...)
  std::array<char, 160> reason{};
};

class NodeDriver {
 public:
  virtual ~NodeDriver() = default;

  virtual NodeId nodeId() const noexcept = 0;
  // The noun of the master's reasons about this node ("drive" -> "drive node 2 did not answer ...").
  virtual const char* nodeKind() const noexcept { return "node"; }

  // Bring-up. Called at each start of the script (after every boot-up during the bring-up): fill
  // script with the steps to run, in order. Real-time safe.
  virtual void buildScript(ConfigScript& script) noexcept = 0;
  // A Read step of the script answered value. The driver may amend the steps after step (patch a value,
  // which is how a read decides a later write) or refuse the node: false with why filled in fails the
  // bring-up. Real-time safe.
  virtual bool onScriptRead(ConfigScript& script, std::size_t step, std::uint32_t value, ScriptRefusal& why) noexcept {
    (void)script, (void)step, (void)value, (void)why;
    return true;
  }

  // Process data. The COB-IDs of the PDOs the node sends that this driver takes (others count as
  // unexpected); element 0 is the one that ends the start. Real-time safe.
  virtual std::span<const std::uint32_t> tpdoCobIds() const noexcept = 0;
  // One of tpdoCobIds() arrived while the node is starting or operational. false: the frame does not
  // decode (wrong length), counted as malformed. Real-time safe.
  virtual bool onTpdo(const CanFrame& f, std::int64_t now_ns) noexcept = 0;

  // Real-time safe, all of them. An EMCY from the node (already in the master's ring); a heartbeat that
  // is no boot-up; the master's heartbeat consumer tripped (the master latched HeartbeatLost already);
  // a boot-up (rebooted: it came while the node was operational, the master latched DriveRebooted).
  virtual void onEmcy(const Emergency& e, std::int64_t now_ns) noexcept { (void)e, (void)now_ns; }
  virtual void onHeartbeat(NmtState s, std::int64_t now_ns) noexcept { (void)s, (void)now_ns; }
  virtual void onHeartbeatLost(std::int64_t now_ns) noexcept { (void)now_ns; }
  virtual void onBootUp(bool rebooted, std::int64_t now_ns) noexcept { (void)rebooted, (void)now_ns; }
  // The bring-up ended: ok = the node is operational (its first start PDO arrived), else it failed (the
  // node's fault and reason are latched in the master).
  virtual void onBringUpDone(bool ok) noexcept { (void)ok; }
  // Once per cycle at the end of the master's receive(), after every node's frames and timeouts: the
  // driver's per-cycle update (freshness, state checks). Real-time safe.
  virtual void onCycle(std::int64_t now_ns) noexcept { (void)now_ns; }

 protected:
  // Set when the master takes the driver (its constructor); valid for the master's lifetime.
  CanopenMaster* master() const noexcept { return master_; }
  std::size_t index() const noexcept { return index_; }

 private:
  friend class CanopenMaster;
  CanopenMaster* master_ = nullptr;
  std::size_t index_ = 0;
};

}  // namespace rrf::hw::canopen
