// The generic CANopen slave alone, under a trivial profile that has two objects of its own and records
// the hooks: NMT, SDO upload / download / abort, PDO remap and SYNC transmission, the heartbeat producer
// and consumer, the RPDO deadline. Nothing of CiA 402 is involved.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <vector>

#include "can/virtual_can_bus.hpp"
#include "canopen/emcy.hpp"
#include "canopen/nmt.hpp"
#include "canopen/sdo_codec.hpp"
#include "simdrive/canopen_slave.hpp"

namespace rrf::hw::simdrive {
namespace {

using canopen::NmtCommand;
using canopen::NmtState;
constexpr NodeId kNode = 9;
constexpr std::uint32_t kHb = 0x700 + kNode;
constexpr std::uint32_t kSdoRx = 0x600 + kNode;
constexpr std::uint32_t kSdoTx = 0x580 + kNode;
constexpr std::uint32_t kEmcy = 0x080 + kNode;
constexpr std::int64_t kMs = 1'000'000;
constexpr ObjectAddress kOutput{0x2000, 0};  // U16, written by the master (an RPDO)
constexpr ObjectAddress kInput{0x2001, 0};   // U32, sampled by the profile at each SYNC (a TPDO)

// A device profile with one output and one input object: the input counts the SYNCs it has sampled,
// the output is read back at each SYNC, and every hook is counted.
class CountingProfile final : public SlaveProfile {
 public:
  void bind(CanopenSlave& s) { slave = &s; }
  void addObjects(ObjectDictionary& od) const override {
    od.add(kOutput, OdType::U16, OdAccess::Rw, true, 0);
    od.add(kInput, OdType::U32, OdAccess::Ro, true, 0);
  }
  void onApplicationReset(std::int64_t) noexcept override {
    ++application_resets;
    samples = 0;
  }
  void onBooted(std::int64_t) noexcept override { ++boots; }
  void onNmtStateChange(NmtState from, NmtState to, std::int64_t) noexcept override {
    transitions.push_back({from, to});
  }
  void onSyncSample(std::int64_t) noexcept override { slave->od().setInternal(kInput, ++samples); }
  void onSync(std::int64_t) noexcept override { outputs_seen.push_back(slave->objects().raw(kOutput)); }
  void onCommunicationError(std::uint16_t code, std::int64_t) noexcept override { comm_errors.push_back(code); }

  CanopenSlave* slave = nullptr;
  int application_resets = 0;
  int boots = 0;
  std::uint32_t samples = 0;
  std::vector<std::pair<NmtState, NmtState>> transitions;
  std::vector<std::uint32_t> outputs_seen;
  std::vector<std::uint16_t> comm_errors;
};

SlaveConfig slaveConfig() {
  SlaveConfig c;
  c.node_id = kNode;
  c.identity = SlaveIdentity{0x00000191u, 0x1234u, 0x5678u, 0x00020003u, 42};
  return c;  // every PDO disabled and empty
}

class SlaveFixture {
 public:
  explicit SlaveFixture(SlaveConfig cfg = slaveConfig())
      : hub(VirtualCanHubConfig{2, 1024}), slave(hub.endpoint(1), cfg, profile) {
    profile.bind(slave);
  }
  CanBus& master() { return hub.endpoint(0); }
  std::vector<CanFrame> service() {
    slave.service(now_ns);
    std::vector<CanFrame> out;
    std::array<CanFrame, 64> buf;
    for (std::size_t n = master().receive(buf); n > 0; n = master().receive(buf))
      out.insert(out.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
    return out;
  }
  std::vector<CanFrame> exchange(const CanFrame& f) {
    EXPECT_EQ(master().send(f), TxResult::Ok);
    return service();
  }
  std::optional<canopen::SdoResponse> sdo(const CanFrame& request) {
    for (const CanFrame& f : exchange(request))
      if (f.id == kSdoTx) return canopen::decodeSdoResponse(f, kNode);
    return std::nullopt;
  }
  // 0 when done, else the abort code.
  std::uint32_t write(ObjectAddress a, std::uint32_t v, std::uint8_t size) {
    const auto r = sdo(canopen::encodeSdoDownload(kNode, a, {v, size}));
    if (!r) return 0xFFFFFFFFu;
    return r->kind == canopen::SdoResponse::Kind::Abort ? r->abort_code : 0u;
  }
  std::optional<std::uint32_t> read(ObjectAddress a) {
    const auto r = sdo(canopen::encodeSdoUpload(kNode, a));
    if (!r || r->kind != canopen::SdoResponse::Kind::UploadData) return std::nullopt;
    return r->value.raw;
  }
  std::uint32_t readAbort(ObjectAddress a) {
    const auto r = sdo(canopen::encodeSdoUpload(kNode, a));
    return r && r->kind == canopen::SdoResponse::Kind::Abort ? r->abort_code : 0u;
  }
  std::vector<CanFrame> sync() {
    auto out = exchange(canopen::encodeSync());
    now_ns += kMs;
    return out;
  }
  void start() { exchange(canopen::encodeNmt(NmtCommand::Start, kNode)); }

  VirtualCanHub hub;
  CountingProfile profile;
  CanopenSlave slave;
  std::int64_t now_ns = 0;
};

std::vector<CanFrame> withId(const std::vector<CanFrame>& v, std::uint32_t id) {
  std::vector<CanFrame> out;
  for (const auto& f : v)
    if (f.id == id) out.push_back(f);
  return out;
}

std::vector<std::uint16_t> emcyCodes(const std::vector<CanFrame>& v) {
  std::vector<std::uint16_t> out;
  for (const auto& f : withId(v, kEmcy))
    if (auto e = canopen::decodeEmergency(f)) out.push_back(e->code);
  return out;
}

TEST(CanopenSlave, BootsOnceIntoPreOperationalAndTellsTheProfile) {
  SlaveFixture f;
  const auto out = f.service();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, kHb);
  EXPECT_EQ(out[0].len, 1u);
  EXPECT_EQ(out[0].data[0], 0x00);
  EXPECT_EQ(f.slave.nmtState(), NmtState::PreOperational);
  EXPECT_EQ(f.profile.application_resets, 1);
  EXPECT_EQ(f.profile.boots, 1);
  EXPECT_TRUE(f.service().empty());
  DriveEvent e;
  ASSERT_TRUE(f.slave.popEvent(e));
  EXPECT_EQ(e.kind, DriveEvent::Kind::BootUp);
  EXPECT_EQ(e.a, static_cast<std::uint32_t>(BootReason::PowerOn));
}

TEST(CanopenSlave, NmtCommandsAndResets) {
  SlaveFixture f;
  f.service();
  f.start();
  EXPECT_EQ(f.slave.nmtState(), NmtState::Operational);
  ASSERT_EQ(f.write(canopen::od::kProducerHeartbeat, 50, 2), 0u);
  ASSERT_EQ(f.write(kOutput, 7, 2), 0u);

  f.exchange(canopen::encodeNmt(NmtCommand::Stop, kNode));
  EXPECT_EQ(f.slave.nmtState(), NmtState::Stopped);
  EXPECT_FALSE(f.read(kOutput).has_value());                           // no SDO in Stopped
  f.exchange(canopen::encodeNmt(NmtCommand::EnterPreOperational, 0));  // broadcast
  EXPECT_EQ(f.slave.nmtState(), NmtState::PreOperational);
  f.exchange(canopen::encodeNmt(NmtCommand::Start, kNode + 1));  // another node's
  EXPECT_EQ(f.slave.nmtState(), NmtState::PreOperational);

  // Reset communication: the communication area only, the profile's objects and state stay.
  auto out = f.exchange(canopen::encodeNmt(NmtCommand::ResetCommunication, kNode));
  ASSERT_EQ(withId(out, kHb).size(), 1u);
  EXPECT_EQ(withId(out, kHb)[0].data[0], 0x00);
  EXPECT_EQ(f.read(canopen::od::kProducerHeartbeat), 0u);
  EXPECT_EQ(f.read(kOutput), 7u);
  EXPECT_EQ(f.profile.application_resets, 1);
  EXPECT_EQ(f.profile.boots, 2);

  // Reset node: everything.
  f.exchange(canopen::encodeNmt(NmtCommand::ResetNode, kNode));
  EXPECT_EQ(f.read(kOutput), 0u);
  EXPECT_EQ(f.profile.application_resets, 2);
  EXPECT_EQ(f.profile.boots, 3);
  EXPECT_EQ(f.slave.nmtState(), NmtState::PreOperational);
  const std::pair<NmtState, NmtState> started{NmtState::PreOperational, NmtState::Operational};
  EXPECT_EQ(f.profile.transitions[1], started);
}

TEST(CanopenSlave, SdoUploadDownloadAndAborts) {
  SlaveFixture f;
  f.service();
  EXPECT_EQ(f.read(canopen::od::kDeviceType), 0x00000191u);
  EXPECT_EQ(f.read(canopen::od::kIdentityVendor), 0x1234u);
  EXPECT_EQ(f.read(canopen::od::kIdentitySerial), 42u);
  EXPECT_EQ(f.read({0x1014, 0}), 0x80u + kNode);
  EXPECT_EQ(f.write(kOutput, 0xBEEF, 2), 0u);
  EXPECT_EQ(f.read(kOutput), 0xBEEFu);
  EXPECT_EQ(f.write(kInput, 1, 4), canopen::sdo_abort::kReadOnly);
  EXPECT_EQ(f.write(kOutput, 1, 4), canopen::sdo_abort::kLengthMismatch);
  EXPECT_EQ(f.readAbort({0x3000, 0}), canopen::sdo_abort::kNoObject);
  EXPECT_EQ(f.readAbort({0x1018, 9}), canopen::sdo_abort::kNoSubIndex);
  EXPECT_EQ(f.write({0x1029, 1}, 3, 1), canopen::sdo_abort::kValueRange);
  // A segmented upload response from a client is not a request this server knows.
  CanFrame seg;
  seg.id = kSdoRx;
  seg.len = 8;
  seg.data = {0x60, 0, 0, 0, 0, 0, 0, 0};
  const auto r = f.sdo(seg);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->kind, canopen::SdoResponse::Kind::Abort);
  EXPECT_EQ(f.slave.counters().sdo_aborts, 6u);
}

TEST(CanopenSlave, RemappedPdosFollowTheSync) {
  SlaveFixture f;
  f.service();
  // TPDO1: input (32 bits) + output (16 bits), every 2nd SYNC. RPDO1: output, synchronous.
  ASSERT_EQ(f.write({0x1A00, 1}, 0x20010020u, 4), 0u);
  ASSERT_EQ(f.write({0x1A00, 2}, 0x20000010u, 4), 0u);
  ASSERT_EQ(f.write({0x1A00, 0}, 2, 1), 0u);
  ASSERT_EQ(f.write({0x1800, 2}, 2, 1), 0u);
  ASSERT_EQ(f.write({0x1800, 1}, 0x180u + kNode, 4), 0u);
  ASSERT_EQ(f.write({0x1600, 1}, 0x20000010u, 4), 0u);
  ASSERT_EQ(f.write({0x1600, 0}, 1, 1), 0u);
  ASSERT_EQ(f.write({0x1400, 2}, 1, 1), 0u);
  ASSERT_EQ(f.write({0x1400, 1}, 0x200u + kNode, 4), 0u);
  // The remap rules: a mapping of a valid PDO cannot change; an input cannot be an RPDO's.
  EXPECT_EQ(f.write({0x1A00, 0}, 0, 1), canopen::sdo_abort::kUnsupportedAccess);
  ASSERT_EQ(f.write({0x1401, 1}, 0x80000300u + kNode, 4), 0u);
  EXPECT_EQ(f.write({0x1601, 1}, 0x20010020u, 4), canopen::sdo_abort::kNotMappable);

  EXPECT_TRUE(withId(f.sync(), 0x180u + kNode).empty());  // not operational: no PDOs
  f.start();
  CanFrame rpdo;
  rpdo.id = 0x200u + kNode;
  rpdo.len = 2;
  rpdo.data[0] = 0x34;
  rpdo.data[1] = 0x12;
  EXPECT_EQ(f.master().send(rpdo), TxResult::Ok);
  f.service();
  EXPECT_EQ(f.slave.objects().raw(kOutput), 0u);  // latched until the SYNC
  std::vector<CanFrame> tpdos;
  for (int i = 0; i < 4; ++i) {
    const auto t = withId(f.sync(), 0x180u + kNode);
    tpdos.insert(tpdos.end(), t.begin(), t.end());
  }
  ASSERT_EQ(tpdos.size(), 2u);  // SYNC 2 and 4 of the operational ones
  EXPECT_EQ(tpdos[0].len, 6u);
  EXPECT_EQ(canopen::readLe(&tpdos[0].data[0], 4), 3u);  // sampled at that SYNC, before it was sent
  EXPECT_EQ(canopen::readLe(&tpdos[0].data[4], 2), 0x1234u);
  EXPECT_EQ(canopen::readLe(&tpdos[1].data[0], 4), 5u);
  // The profile saw the RPDO's value from the first operational SYNC on.
  ASSERT_EQ(f.profile.outputs_seen.size(), 5u);
  EXPECT_EQ(f.profile.outputs_seen[0], 0u);
  EXPECT_EQ(f.profile.outputs_seen[1], 0x1234u);
  EXPECT_EQ(f.slave.counters().rpdos_applied, 1u);
}

TEST(CanopenSlave, HeartbeatProducerAndConsumer) {
  SlaveFixture f;
  f.service();
  ASSERT_EQ(f.write(canopen::od::kProducerHeartbeat, 10, 2), 0u);
  // Watch node 1 with 25 ms; the first heartbeat starts the monitoring.
  ASSERT_EQ(f.write({0x1016, 1}, (1u << 16) | 25u, 4), 0u);
  EXPECT_EQ(f.write({0x1016, 2}, (1u << 16) | 30u, 4), canopen::sdo_abort::kIncompatible);
  f.start();
  int heartbeats = 0;
  std::vector<std::uint16_t> emcys;
  for (int ms = 1; ms <= 60; ++ms) {
    f.now_ns += kMs;
    if (ms <= 10) {
      EXPECT_EQ(f.master().send(canopen::encodeHeartbeat(1, NmtState::Operational)), TxResult::Ok);
    }
    const auto out = f.service();
    for (const auto& hb : withId(out, kHb)) {
      ++heartbeats;
      if (ms < 30) {  // operational
        EXPECT_EQ(hb.data[0], 0x05);
      }
    }
    const auto codes = emcyCodes(out);
    emcys.insert(emcys.end(), codes.begin(), codes.end());
  }
  EXPECT_EQ(heartbeats, 6);
  EXPECT_EQ(emcys, (std::vector<std::uint16_t>{0x8130}));
  EXPECT_EQ(f.profile.comm_errors, (std::vector<std::uint16_t>{0x8130}));
  EXPECT_EQ(f.slave.errorRegister(), error_register::kGeneric | error_register::kCommunication);
  EXPECT_EQ(f.slave.nmtState(), NmtState::PreOperational);  // 0x1029:1 = 0
}

TEST(CanopenSlave, RpdoDeadlineRaisesOneEmcyUntilErrorsAreReset) {
  SlaveFixture f;
  f.service();
  ASSERT_EQ(f.write({0x1600, 1}, 0x20000010u, 4), 0u);
  ASSERT_EQ(f.write({0x1600, 0}, 1, 1), 0u);
  ASSERT_EQ(f.write({0x1400, 5}, 5, 2), 0u);  // event timer 5 ms
  ASSERT_EQ(f.write({0x1400, 1}, 0x200u + kNode, 4), 0u);
  f.start();
  CanFrame rpdo;
  rpdo.id = 0x200u + kNode;
  rpdo.len = 2;
  std::vector<std::uint16_t> emcys;
  for (int ms = 0; ms < 20; ++ms) {
    if (ms < 3 || ms == 15) {
      EXPECT_EQ(f.master().send(rpdo), TxResult::Ok);
    }
    const auto codes = emcyCodes(f.service());
    emcys.insert(emcys.end(), codes.begin(), codes.end());
    f.now_ns += kMs;
  }
  EXPECT_EQ(emcys, (std::vector<std::uint16_t>{0x8250}));  // once, not again after the late RPDO
  EXPECT_EQ(f.profile.comm_errors, (std::vector<std::uint16_t>{0x8250}));
  EXPECT_EQ(f.slave.nmtState(), NmtState::Operational);
  // After an error reset the deadline is armed again by the next RPDO.
  f.slave.resetErrors();
  EXPECT_EQ(f.slave.objects().raw(canopen::od::kErrorRegister), 0u);
  EXPECT_EQ(f.master().send(rpdo), TxResult::Ok);
  f.service();
  f.now_ns += 10 * kMs;
  EXPECT_EQ(emcyCodes(f.service()), (std::vector<std::uint16_t>{0x8250}));
}

TEST(CanopenSlave, RunsWithAProfileThatAddsNothing) {
  VirtualCanHub hub(VirtualCanHubConfig{2, 64});
  SlaveProfile none;
  CanopenSlave slave(hub.endpoint(1), slaveConfig(), none);
  slave.service(0);
  EXPECT_EQ(slave.nmtState(), NmtState::PreOperational);
  EXPECT_NE(slave.objects().find(canopen::od::kProducerHeartbeat), nullptr);
  EXPECT_EQ(slave.objects().find({0x6040, 0}), nullptr);
}

TEST(CanopenSlave, RefusesAProfileThatClaimsACommunicationObjectAndABadNodeId) {
  class Clashing final : public SlaveProfile {
    void addObjects(ObjectDictionary& od) const override { od.add({0x1017, 0}, OdType::U16, OdAccess::Rw, false, 0); }
  };
  VirtualCanHub hub(VirtualCanHubConfig{2, 64});
  Clashing clashing;
  EXPECT_THROW(CanopenSlave(hub.endpoint(1), slaveConfig(), clashing), std::logic_error);
  SlaveProfile none;
  SlaveConfig bad = slaveConfig();
  bad.node_id = 0;
  EXPECT_THROW(CanopenSlave(hub.endpoint(1), bad, none), std::invalid_argument);
}

}  // namespace
}  // namespace rrf::hw::simdrive
