#pragma once
// The CAN path for the integration tests: a virtual hub with the master (endpoint 0), the two simulated
// CiA 402 drives over the digital twin (endpoints 1 and 2: ankle on node 2, MTP on node 3) and a test
// endpoint (3) that sniffs every frame and can inject frames, wired into a CanRigIo; and engines on it.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "../../core/support/engine_fixture.hpp"
#include "can/virtual_can_bus.hpp"
#include "cia402/can_rig_io.hpp"
#include "engine/engine.hpp"
#include "simdrive/sim_cia402_drive.hpp"
#include "twin/axis_twin.hpp"
#include "twin/twin_params.hpp"

namespace rrf::hw::test {

constexpr std::size_t kMasterEp = 0;
constexpr std::size_t kTestEp = 3;

inline cia402::CanRigIoConfig rigConfigFor(const RigTwinParams& p, double rate_hz) {
  cia402::CanRigIoConfig c = cia402::defaultCanRigConfig(rate_hz);
  for (Joint j : kAllJoints) {
    const std::size_t i = jointIndex(j);
    const AxisTwinParams& a = p.axis(j);
    c.master.drives[i].gear_ratio = a.drive.gear_ratio;
    c.master.drives[i].max_proximal_torque_Nm = a.drive.peak_torque_Nm;
    c.drives[i].scaling.gear_ratio = a.drive.gear_ratio;
    c.drives[i].scaling.position_counts_per_rev = a.encoder.proximal_counts_per_rev;
    c.drives[i].scaling.joint_counts_per_rev = a.encoder.joint_counts_per_rev;
    c.transmission_ratio[i] = rrf::transmissionRatio(a);
  }
  return c;
}

struct VirtualRig {
  std::shared_ptr<VirtualCanHub> hub;
  std::array<simdrive::SimCia402Drive*, kJointCount> drives{};  // null without drives
  cia402::CanRigIo* rig = nullptr;
  std::unique_ptr<cia402::CanRigIo> owned;  // until handed to an engine
};

struct VirtualRigOptions {
  bool with_drives = true;
  std::uint32_t supported_modes = canopen::kSupportsCyclicSyncTorque | canopen::kSupportsProfileTorque;
};

inline VirtualRig makeVirtualRig(const RigTwinParams& p, std::uint64_t seed, double rate_hz,
                                 const VirtualRigOptions& o = {}) {
  VirtualRig v;
  VirtualCanHubConfig hc;
  hc.endpoints = 4;
  hc.rx_capacity = 1024;
  hc.tick_period_ns = static_cast<std::int64_t>(1e9 / rate_hz);
  v.hub = std::make_shared<VirtualCanHub>(hc);
  cia402::CanRigIoConfig rc = rigConfigFor(p, rate_hz);
  v.owned = std::make_unique<cia402::CanRigIo>(v.hub->endpoint(kMasterEp), rc);
  v.rig = v.owned.get();
  v.owned->keepAlive(v.hub);
  if (o.with_drives) {
    for (Joint j : kAllJoints) {
      const std::size_t i = jointIndex(j);
      simdrive::SimDriveConfig dc;
      dc.node_id = rc.master.drives[i].node;
      dc.identity.supported_modes = o.supported_modes;
      dc.identity.serial = static_cast<std::uint32_t>(100 + i);
      auto d = std::make_shared<simdrive::SimCia402Drive>(v.hub->endpoint(1 + i), dc,
                                                          std::make_unique<AxisTwin>(p.axis(j), axisSeed(seed, j)));
      v.drives[i] = d.get();
      v.owned->addPeer(*d);
      v.owned->keepAlive(d);
    }
    // The context must live as long as the rig (v itself is moved around).
    auto sinks = std::make_shared<std::array<simdrive::SimCia402Drive*, kJointCount>>(v.drives);
    v.owned->addGroundContactSink(
        [](void* ctx, bool on) noexcept {
          auto* ds = static_cast<std::array<simdrive::SimCia402Drive*, kJointCount>*>(ctx);
          for (auto* d : *ds) d->setGroundContact(on);
        },
        sinks.get());
    v.owned->keepAlive(sinks);
  }
  auto clock = std::make_shared<cia402::VirtualHubClock>(*v.hub);
  v.owned->addPeer(*clock);
  v.owned->keepAlive(clock);
  return v;
}

struct CanEngine {
  VirtualRig rig;
  std::unique_ptr<Engine> engine;
};

// An engine on the CAN path; runs idle cycles until the rig is ready (fails the test if it is not after 1 s).
inline CanEngine makeCanEngine(const EngineConfig& c, std::uint64_t seed = 1, const RigTwinParams& p = RigTwinParams{},
                               const VirtualRigOptions& o = {}, bool wait_ready = true) {
  CanEngine e;
  e.rig = makeVirtualRig(p, seed, c.rate_hz, o);
  e.engine = std::make_unique<Engine>(c, std::move(e.rig.owned), std::make_unique<SimulatedClock>());
  if (wait_ready) {
    for (int k = 0; k < 1000 && !e.rig.rig->ready(); ++k) e.engine->runCycles(1);
    EXPECT_TRUE(e.rig.rig->ready()) << e.rig.rig->status().drives[0].reason.data();
  }
  return e;
}

// Every frame the test endpoint saw since the last call.
inline std::vector<CanFrame> sniff(VirtualCanHub& hub) {
  std::vector<CanFrame> out;
  std::array<CanFrame, 64> buf{};
  for (;;) {
    const std::size_t n = hub.endpoint(kTestEp).receive(buf);
    out.insert(out.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
    if (n < buf.size()) break;
  }
  return out;
}

}  // namespace rrf::hw::test
