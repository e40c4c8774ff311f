// The generic master with a driver that is no CiA 402 drive: a digital I/O module on node 5 with a
// three-step configuration script. The master runs the script, starts the node, and hands the node's
// own traffic to the driver; nothing in it depends on the device profile.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <string>
#include <vector>

#include "can/virtual_can_bus.hpp"
#include "canopen/bring_up_log.hpp"
#include "canopen/canopen_master.hpp"
#include "canopen/emcy.hpp"
#include "canopen/nmt.hpp"
#include "canopen/sdo_codec.hpp"
#include "canopen_test_util.hpp"

namespace rrf::hw::canopen {
namespace {

constexpr NodeId kNode = 5;
constexpr ObjectAddress kOutputs{0x6200, 1};

class IoModuleDriver final : public NodeDriver {
 public:
  NodeId nodeId() const noexcept override { return kNode; }
  const char* nodeKind() const noexcept override { return "I/O module"; }
  void buildScript(ConfigScript& s) noexcept override {
    ++scripts;
    s.read(od::kDeviceType);
    s.write(od::kProducerHeartbeat, 50, 2);
    s.write(kOutputs, 0x00, 1);  // patched from the device type
  }
  bool onScriptRead(ConfigScript& s, std::size_t step, std::uint32_t value, ScriptRefusal& why) noexcept override {
    if ((value & 0xFFFFu) != 401) {
      why.fault_detail = packIoFault(IoFaultKind::BringUpFailed, kNode);
      std::snprintf(why.reason.data(), why.reason.size(), "node 5 is no I/O module (profile %u)", value & 0xFFFFu);
      return false;
    }
    s[s.find(kOutputs, step)].value = SdoValue{0xAA, 1};
    return true;
  }
  std::span<const std::uint32_t> tpdoCobIds() const noexcept override { return ids_; }
  bool onTpdo(const CanFrame& f, std::int64_t) noexcept override {
    if (f.len != 1) return false;
    inputs = f.data[0];
    ++tpdos;
    return true;
  }
  void onEmcy(const Emergency& e, std::int64_t) noexcept override { last_emcy = e.code; }
  void onHeartbeat(NmtState s, std::int64_t) noexcept override {
    last_state = s;
    ++heartbeats;
  }
  void onBootUp(bool was_rebooted, std::int64_t) noexcept override {
    ++boot_ups;
    rebooted = rebooted || was_rebooted;
  }
  void onBringUpDone(bool ok) noexcept override { done = ok ? 1 : -1; }
  void onCycle(std::int64_t) noexcept override { ++cycles; }

  int scripts = 0, tpdos = 0, heartbeats = 0, boot_ups = 0, done = 0, cycles = 0;
  bool rebooted = false;
  std::uint8_t inputs = 0;
  std::uint16_t last_emcy = 0xFFFF;
  NmtState last_state = NmtState::BootUp;

 private:
  std::array<std::uint32_t, 1> ids_{cobId(FunctionCode::Tpdo1, kNode)};
};

// The I/O module's side, played by the test: boot-up on reset, SDO answers, a TPDO1 per SYNC.
struct IoModule {
  explicit IoModule(CanBus& b) : bus(b) {}
  CanBus& bus;
  std::uint32_t device_type = 0x00000191;  // profile 401
  bool operational = false;
  std::vector<std::string> sdo_requests;
  void service() {
    std::array<CanFrame, 64> in{};
    const std::size_t n = bus.receive(in);
    for (std::size_t k = 0; k < n; ++k) {
      const CanFrame& f = in[k];
      if (const auto nmt = decodeNmt(f); nmt && nmt->node == kNode) {
        if (nmt->command == NmtCommand::ResetCommunication) {
          operational = false;
          bus.send(encodeHeartbeat(kNode, NmtState::BootUp));
        }
        if (nmt->command == NmtCommand::Start) operational = true;
      } else if (const auto r = decodeSdoRequest(f, kNode)) {
        sdo_requests.push_back(test::str(f));
        if (r->kind == SdoRequest::Kind::Upload) bus.send(encodeSdoUploadResponse(kNode, r->address, {device_type, 4}));
        if (r->kind == SdoRequest::Kind::Download) bus.send(encodeSdoDownloadResponse(kNode, r->address));
      } else if (isSync(f) && operational) {
        bus.send(test::cf("185#5A"));
      }
    }
  }
};

struct Network {
  VirtualCanHub hub{2, 256};
  IoModuleDriver driver;
  std::array<NodeDriver*, 1> drivers{&driver};
  CanopenMaster master{hub.endpoint(0), CanopenMasterConfig{}, drivers};
  IoModule node{hub.endpoint(1)};
  std::int64_t now = 0;
  void cycles(int n) {
    for (int k = 0; k < n; ++k) {
      master.receive(now);
      master.transmit(now);
      node.service();
      now += 1'000'000;
    }
  }
};

TEST(CanopenMaster, RunsTheDriversScriptAndHandsTheNodesTrafficToIt) {
  Network net;
  net.master.restartBringUp(0);
  net.cycles(20);
  const NodeState& n = net.master.node(0);
  ASSERT_EQ(n.phase, BringUpPhase::Operational) << n.reason.data();
  EXPECT_EQ(net.driver.scripts, 1);
  EXPECT_EQ(net.driver.done, 1);
  EXPECT_EQ(net.driver.boot_ups, 1);
  EXPECT_EQ(net.driver.cycles, 20);
  EXPECT_GT(net.driver.tpdos, 0);
  EXPECT_EQ(net.driver.inputs, 0x5A);
  // The script in order, with the value the read decided.
  const std::vector<std::string> expected{"605#4000100000000000", "605#2B17100032000000", "605#2F006201AA000000"};
  EXPECT_EQ(net.node.sdo_requests, expected);
  const std::string log = formatBringUpLog(n);
  EXPECT_NE(log.find("read  0x1000:00"), std::string::npos) << log;
  EXPECT_NE(log.find("write 0x6200:01 = 0xAA"), std::string::npos) << log;
  EXPECT_NE(log.find("NMT start -> first TPDO1"), std::string::npos) << log;

  // A PDO the driver does not take, an EMCY and a heartbeat.
  const MasterCounters before = net.master.counters();
  net.hub.endpoint(1).send(test::cf("285#01"));
  Emergency e;
  e.node = kNode;
  e.code = 0x5000;
  net.hub.endpoint(1).send(encodeEmergency(e));
  net.hub.endpoint(1).send(encodeHeartbeat(kNode, NmtState::Operational));
  net.cycles(1);
  EXPECT_EQ(net.master.counters().unexpected_pdo - before.unexpected_pdo, 1u);
  EXPECT_EQ(net.driver.last_emcy, 0x5000);
  EXPECT_EQ(net.master.emcyCount(), 1u);
  EXPECT_EQ(net.driver.heartbeats, 1);
  EXPECT_EQ(net.driver.last_state, NmtState::Operational);
  EXPECT_EQ(n.fault, 0u) << "what an EMCY means is the driver's call";

  // A boot-up while operational: the master latches the reboot and tells the driver.
  net.hub.endpoint(1).send(encodeHeartbeat(kNode, NmtState::BootUp));
  net.cycles(1);
  EXPECT_TRUE(net.driver.rebooted);
  EXPECT_EQ(n.phase, BringUpPhase::Failed);
  EXPECT_EQ(n.fault, packIoFault(IoFaultKind::DriveRebooted, kNode));
  EXPECT_NE(std::string(n.reason.data()).find("I/O module node 5 sent a boot-up message while operational"),
            std::string::npos)
      << n.reason.data();
}

TEST(CanopenMaster, ADriverRefusesItsNodeFromARead) {
  Network net;
  net.node.device_type = 0x00020192;  // a CiA 402 drive where the I/O module should be
  net.master.restartBringUp(0);
  net.cycles(20);
  const NodeState& n = net.master.node(0);
  EXPECT_EQ(n.phase, BringUpPhase::Failed);
  EXPECT_EQ(net.driver.done, -1);
  EXPECT_STREQ(n.reason.data(), "node 5 is no I/O module (profile 402)");
  EXPECT_EQ(net.node.sdo_requests.size(), 1u) << "nothing written to a refused node";
  EXPECT_NE(formatBringUpLog(n).find("refused"), std::string::npos);
}

TEST(CanopenMaster, RefusesDriversItCannotRun) {
  VirtualCanHub hub(1, 16);
  IoModuleDriver a, b;
  std::array<NodeDriver*, 2> twice{&a, &b};
  EXPECT_THROW(CanopenMaster(hub.endpoint(0), CanopenMasterConfig{}, twice), std::invalid_argument);
  std::array<NodeDriver*, 1> none{nullptr};
  EXPECT_THROW(CanopenMaster(hub.endpoint(0), CanopenMasterConfig{}, none), std::invalid_argument);
}

}  // namespace
}  // namespace rrf::hw::canopen
