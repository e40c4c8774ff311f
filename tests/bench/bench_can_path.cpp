// Per-cycle cost of the rig I/O: read + write of the in-process twin against the CAN path (CanRigIo,
// the master and two simulated CiA 402 drives serviced in-process on the virtual bus, running and
// streaming torque). The CAN figure includes the simulated drives' own work (their twins and protocol).
#include <benchmark/benchmark.h>

#include <memory>

#include "can/virtual_can_bus.hpp"
#include "cia402/can_rig_io.hpp"
#include "engine/twin_rig_io.hpp"
#include "simdrive/sim_cia402_drive.hpp"
#include "twin/axis_twin.hpp"

namespace {

using namespace rrf;
using namespace rrf::hw;

RigCommand streaming() {
  RigCommand c;
  for (auto& a : c.axes) {
    a.power_enabled = true;
    a.torque_cmd_Nm = 0.5;
    a.speed_limit_motor_rad_s = 50.0;
  }
  return c;
}

void BM_TwinPath(benchmark::State& state) {
  TwinRigIo twin(RigTwinParams{}, 1, 1e-3);
  RigReading r;
  const RigCommand c = streaming();
  for (auto _ : state) {
    twin.read(r);
    twin.write(c);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_TwinPath);

void BM_CanPath(benchmark::State& state) {
  const RigTwinParams p;
  VirtualCanHub hub(VirtualCanHubConfig{3, 1024});
  cia402::CanRigIoConfig cfg = cia402::defaultCanRigConfig(1000.0);
  cia402::CanRigIo rig(hub.endpoint(0), cfg);
  std::vector<std::unique_ptr<simdrive::SimCia402Drive>> drives;
  for (Joint j : kAllJoints) {
    simdrive::SimDriveConfig dc;
    dc.node_id = cfg.master.drives[jointIndex(j)].node;
    drives.push_back(std::make_unique<simdrive::SimCia402Drive>(hub.endpoint(1 + jointIndex(j)), dc,
                                                                std::make_unique<AxisTwin>(p.axis(j), axisSeed(1, j))));
    rig.addPeer(*drives.back());
  }
  cia402::VirtualHubClock clock(hub);
  rig.addPeer(clock);
  RigReading r;
  RigCommand idle;
  for (int k = 0; k < 300 && !rig.ready(); ++k) {
    rig.read(r);
    rig.write(idle);
  }
  const RigCommand c = streaming();
  for (int k = 0; k < 20; ++k) {
    rig.read(r);
    rig.write(c);
  }
  if (!rig.ready() || !rig.drive(Joint::Ankle).torquePermitted()) state.SkipWithError("CAN rig did not come up");
  for (auto _ : state) {
    rig.read(r);
    rig.write(c);
    benchmark::DoNotOptimize(r);
  }
  const cia402::RigStatus s = rig.status();
  state.counters["frames_per_cycle"] = static_cast<double>(s.tx_frames_last_cycle + s.rx_frames_last_cycle);
  state.counters["bus_load_nominal_us"] = s.layout_load.nominal_s * 1e6;
  state.counters["bus_load_worst_us"] = s.layout_load.worst_s * 1e6;
}
BENCHMARK(BM_CanPath);

// The status snapshot a GUI thread takes (seqlock copy).
void BM_CanRigStatusSnapshot(benchmark::State& state) {
  VirtualCanHub hub(VirtualCanHubConfig{2, 64});
  cia402::CanRigIo rig(hub.endpoint(0), cia402::defaultCanRigConfig(1000.0));
  for (auto _ : state) benchmark::DoNotOptimize(rig.status());
}
BENCHMARK(BM_CanRigStatusSnapshot);

}  // namespace

BENCHMARK_MAIN();
