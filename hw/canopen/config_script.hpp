#pragma once
// A node's configuration script: the SDO reads and writes the master runs, in order, between the node's
// boot-up and its NMT start: the master executes, the driver decides (docs/canopen-cia402.md section 9),
// so the master needs no knowledge of the device. The node's driver builds it
// (NodeDriver::buildScript) and may amend the steps still to come when a read answers
// (NodeDriver::onScriptRead: e.g. the torque mode chosen from 0x6502).
// Fixed capacity so the bring-up stays a state machine over fixed arrays: every method is real-time safe.
#include <array>
#include <cstddef>
#include <cstdint>

#include "canopen/object_ids.hpp"
#include "canopen/sdo_codec.hpp"

namespace rrf::hw::canopen {

enum class ScriptStepKind : std::uint8_t {
  Read,        // SDO upload; the driver sees the value in onScriptRead()
  Write,       // SDO download; any abort fails the bring-up
  DisablePdo,  // SDO download of a PDO COB-ID with bit 31: an abort is tolerated (the PDO is counted)
};

struct ScriptStep {
  ScriptStepKind kind = ScriptStepKind::Read;
  ObjectAddress address{};
  SdoValue value{};
  // Read: an abort skips the step (the object is optional, e.g. 0x1018:2..4).
  bool optional = false;
  // Write: one the rig configuration added (extra_sdo_write.hpp); its failure reason says so and gives
  // the abort code, since the master cannot know what the vendor object means.
  bool extra = false;
};

class ConfigScript {
 public:
  // Room for the CiA 402 drive's standard script (about 45 steps) plus kMaxExtraSdoWrites.
  static constexpr std::size_t kCapacity = 80;

  // Real-time safe. Each append returns false (and records the overflow) when the script is full.
  void clear() noexcept {
    count_ = 0;
    overflowed_ = false;
  }
  bool read(ObjectAddress a, bool optional = false) noexcept {
    return append(ScriptStep{ScriptStepKind::Read, a, SdoValue{}, optional, false});
  }
  bool write(ObjectAddress a, std::uint32_t raw, std::uint8_t size, bool extra = false) noexcept {
    return append(ScriptStep{ScriptStepKind::Write, a, SdoValue{raw, size}, false, extra});
  }
  bool disablePdo(ObjectAddress comm_cob_id, std::uint32_t raw) noexcept {
    return append(ScriptStep{ScriptStepKind::DisablePdo, comm_cob_id, SdoValue{raw, 4}, false, false});
  }

  std::size_t size() const noexcept { return count_; }
  bool overflowed() const noexcept { return overflowed_; }
  ScriptStep& operator[](std::size_t k) noexcept { return steps_[k]; }
  const ScriptStep& operator[](std::size_t k) const noexcept { return steps_[k]; }
  // The first step at or after from that touches a (kCapacity if none): lets a driver patch a value
  // it only knows once a read has answered.
  std::size_t find(ObjectAddress a, std::size_t from = 0) const noexcept {
    for (std::size_t k = from; k < count_; ++k)
      if (steps_[k].address == a) return k;
    return kCapacity;
  }

 private:
  bool append(const ScriptStep& s) noexcept {
    if (count_ >= kCapacity) {
      overflowed_ = true;
      return false;
    }
    steps_[count_++] = s;
    return true;
  }

  std::array<ScriptStep, kCapacity> steps_{};
  std::size_t count_ = 0;
  bool overflowed_ = false;
};

}  // namespace rrf::hw::canopen
