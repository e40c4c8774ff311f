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
#include "rig/rig_factory.hpp"
#include "simdrive/sim_cia402_drive.hpp"
#include "twin/axis_twin.hpp"
#include "twin/twin_params.hpp"

namespace rrf::hw::test {

constexpr std::size_t kMasterEp = 0;
constexpr std::size_t kTestEp = 3;

struct VirtualRig {
  std::shared_ptr<VirtualCanHub> hub;                           // aliases the rig's (kept alive by the rig and by this)
  std::array<simdrive::SimCia402Drive*, kJointCount> drives{};  // null without drives
  cia402::CanRigIo* rig = nullptr;
  CanRig* can_rig = nullptr;     // the RigIo with the lifecycle, around rig
  std::unique_ptr<RigIo> owned;  // until handed to an engine
};

using hw::VirtualRigOptions;

// The production wiring (hw::makeRig, RigKind::VirtualCan) with one extra endpoint for the test (kTestEp).
inline VirtualRig makeVirtualRig(const RigTwinParams& p, std::uint64_t seed, double rate_hz, VirtualRigOptions o = {},
                                 const MasterTimeouts& timeouts = {}) {
  o.extra_endpoints = 1;
  RigSpec spec;
  spec.kind = RigKind::VirtualCan;
  spec.twin = p;
  spec.seed = seed;
  spec.rate_hz = rate_hz;
  spec.virtual_rig = o;
  spec.timeouts = timeouts;
  BuiltRig made = makeRig(spec);
  VirtualRig v;
  v.hub = std::shared_ptr<VirtualCanHub>(std::shared_ptr<void>(), made.hub);  // non-owning
  v.drives = made.drives;
  v.rig = made.can;
  v.can_rig = made.can_rig;
  v.owned = std::move(made.io);
  return v;
}

struct CanEngine {
  VirtualRig rig;
  std::unique_ptr<Engine> engine;
};

// An engine on the CAN path. wait_ready: brings the rig up (Engine::bringUpRig: the rig's configure
// runs the bring-up) and fails the test if it does not come up; otherwise the rig is left unconfigured.
inline CanEngine makeCanEngine(const EngineConfig& c, std::uint64_t seed = 1, const RigTwinParams& p = RigTwinParams{},
                               const VirtualRigOptions& o = {}, bool wait_ready = true) {
  CanEngine e;
  e.rig = makeVirtualRig(p, seed, c.rate_hz, o);
  e.engine = std::make_unique<Engine>(c, std::move(e.rig.owned), std::make_unique<SimulatedClock>());
  if (wait_ready) {
    const auto why = e.engine->bringUpRig();
    EXPECT_FALSE(why.has_value()) << why.value_or("");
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
