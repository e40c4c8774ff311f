#include "rig/rig_factory.hpp"

#include <ctime>

#include "can/socket_can_bus.hpp"
#include "can/virtual_can_bus.hpp"
#include "canopen/interpolation_period.hpp"
#include "engine/cycle_clock.hpp"
#include "engine/twin_rig_io.hpp"
#include "rig/virtual_can_attach.hpp"
#include "simdrive/virtual_can_rig.hpp"

namespace rrf::hw {

const char* rigKindName(RigKind k) noexcept {
  switch (k) {
    case RigKind::Twin:
      return "twin";
    case RigKind::VirtualCan:
      return "virtual";
    case RigKind::SocketCan:
      return "socketcan";
  }
  return "?";
}

std::optional<RigKind> parseRigKind(std::string_view s) noexcept {
  if (s == "twin") return RigKind::Twin;
  if (s == "virtual") return RigKind::VirtualCan;
  if (s == "socketcan") return RigKind::SocketCan;
  return std::nullopt;
}

namespace {

// The virtual hub's time (the master's cycle clock) for the traffic log, so that frames sent by the
// master and frames received from the simulated drives carry time stamps of one clock: trial time,
// however fast the simulation runs.
class HubTimeClock final : public CycleClock {
 public:
  explicit HubTimeClock(const VirtualCanHub& hub) noexcept : hub_(hub) {}
  std::int64_t nowNs() noexcept override { return hub_.nowNs(); }
  std::int64_t sleepUntilNs(std::int64_t deadline_ns) noexcept override { return deadline_ns; }  // never paces
  bool isSimulated() const noexcept override { return true; }

 private:
  const VirtualCanHub& hub_;
};

std::int64_t wallMinusMonotonicNs() {
  timespec wall{}, mono{};
  clock_gettime(CLOCK_REALTIME, &wall);
  clock_gettime(CLOCK_MONOTONIC, &mono);
  return (static_cast<std::int64_t>(wall.tv_sec) - static_cast<std::int64_t>(mono.tv_sec)) * 1'000'000'000 +
         (wall.tv_nsec - mono.tv_nsec);
}

// Every CAN rig gets a traffic tap between the master and its bus, so recording can be switched on
// and off at any time; with a log path it records from the first frame.
std::unique_ptr<TrafficTap> makeTap(CanBus& bus, std::shared_ptr<CycleClock> clock, std::int64_t offset_ns,
                                    const std::string& iface) {
  return std::make_unique<TrafficTap>(bus, std::move(clock), offset_ns, iface);
}

CanRigLifecycleOptions lifecycleOptions(const RigSpec& spec, bool paced) {
  CanRigLifecycleOptions o;
  o.bring_up_timeout_s = spec.bring_up_timeout_s;
  o.paced = paced;
  return o;
}

std::optional<DriveConfigFile> loadDriveConfigIfAsked(const RigSpec& spec) {
  if (spec.drive_config_path.empty()) return std::nullopt;
  try {
    return loadDriveConfigFile(spec.drive_config_path);
  } catch (const DriveConfigError& e) {
    throw RigSetupError(std::string("drive configuration: ") + e.what());
  }
}

// The per-drive file onto the rig configuration: each joint's node id, PDO numbers and extra writes.
void applyDriveConfig(cia402::CanRigIoConfig& c, const std::optional<DriveConfigFile>& f) {
  if (!f) return;
  for (Joint j : kAllJoints) {
    const DriveFileEntry* e = f->forJoint(j);
    if (e == nullptr) continue;
    cia402::DriveNodeConfig& d = c.master.drives[jointIndex(j)];
    d.node = e->node;
    d.command_rpdo = e->pdos.command_rpdo;
    d.feedback_tpdo = e->pdos.feedback_tpdo;
    d.joint_tpdo = e->pdos.joint_tpdo;
    d.extra_writes = e->extra_writes;
  }
}

void startLogIfAsked(const RigSpec& spec, TrafficTap& tap) {
  if (spec.can_log_path.empty()) return;
  if (auto err = tap.startLog(spec.can_log_path)) throw RigSetupError("CAN traffic log: " + *err);
}

// The master over a bus, with the operator's timeouts; a configuration it refuses is a RigSetupError.
std::unique_ptr<cia402::CanRigIo> makeMaster(CanBus& bus, cia402::CanRigIoConfig config, const MasterTimeouts& t,
                                             const char* what) {
  applyMasterTimeouts(config.master, t);
  try {
    return std::make_unique<cia402::CanRigIo>(bus, config);
  } catch (const std::exception& e) {
    throw RigSetupError(std::string(what) + ": " + e.what());
  }
}

}  // namespace

cia402::CanRigIoConfig canRigConfigFor(const RigTwinParams& twin, double rate_hz) {
  simdrive::VirtualCanRigConfig vc;
  vc.twin = twin;
  vc.period_s = 1.0 / rate_hz;
  return canRigIoConfigFor(vc);
}

void applyMasterTimeouts(canopen::CanopenMasterConfig& c, const MasterTimeouts& t) noexcept {
  if (t.sdo_timeout_ms) c.sdo_timeout_ms = *t.sdo_timeout_ms;
  if (t.sdo_retries) c.sdo_retries = *t.sdo_retries;
  if (t.boot_timeout_ms) c.boot_timeout_ms = *t.boot_timeout_ms;
  if (t.nmt_reset_retries) c.nmt_reset_retries = *t.nmt_reset_retries;
}

BuiltRig makeRig(const RigSpec& spec) {
  if (!(spec.rate_hz >= 100.0 && spec.rate_hz <= 5000.0))
    throw RigSetupError("control rate " + std::to_string(spec.rate_hz) + " Hz is outside 100-5000 Hz");
  const double period_s = 1.0 / spec.rate_hz;
  if (spec.kind != RigKind::Twin && spec.rate_hz < kMinCanRateHz)
    throw RigSetupError("control rate " + std::to_string(spec.rate_hz) +
                        " Hz is below what a CAN rig runs with the paper's gains (" + std::to_string(kMinCanRateHz) +
                        " Hz): the drives sample at SYNC, which adds one period of loop delay (10 ms at 100 Hz), and "
                        "the PID oscillates (docs/rig-setup.md, \"Control rate\")");
  if (!(spec.bring_up_timeout_s > 0.0 && spec.bring_up_timeout_s <= 600.0))
    throw RigSetupError("bring-up timeout " + std::to_string(spec.bring_up_timeout_s) + " s is outside (0, 600] s");
  if (spec.kind != RigKind::Twin && !canopen::interpolationPeriodFor(period_s))
    throw RigSetupError("control rate " + std::to_string(spec.rate_hz) +
                        " Hz: the drives' interpolation period (0x60C2 = value x 10^exponent s, value 1..255) "
                        "cannot hold its period exactly; on a CAN rig choose 200, 250, 400, 500, 1000, 2000, "
                        "2500, 4000 or 5000 Hz");
  BuiltRig out;
  switch (spec.kind) {
    case RigKind::Twin: {
      if (!spec.can_log_path.empty()) throw RigSetupError("a CAN traffic log needs a CAN rig (virtual or socketcan)");
      if (!spec.drive_config_path.empty())
        throw RigSetupError("a drive configuration file needs a CAN rig (virtual or socketcan)");
      try {
        out.io = std::make_unique<TwinRigIo>(spec.twin, spec.seed, period_s);
      } catch (const std::exception& e) {
        throw RigSetupError(std::string("digital twin: ") + e.what());
      }
      out.description = "digital twin (in-process, no CAN)";
      return out;
    }
    case RigKind::VirtualCan: {
      simdrive::VirtualCanRigConfig cfg;
      cfg.twin = spec.twin;
      cfg.seed = spec.seed;
      cfg.period_s = period_s;
      const VirtualRigOptions& vo = spec.virtual_rig;
      cfg.extra_endpoints = vo.extra_endpoints;
      cfg.rx_capacity = vo.rx_capacity;
      cfg.supported_modes = vo.supported_modes;
      cfg.with_drives = vo.with_drives;
      cfg.factory_pdos_enabled = vo.factory_pdos_enabled;
      cfg.quirks = vo.quirks;
      std::optional<DriveConfigFile> drive_config = loadDriveConfigIfAsked(spec);
      // The simulated drives sit on the nodes the file gives, as real drives would be set to.
      if (drive_config)
        for (Joint j : kAllJoints)
          if (const DriveFileEntry* e = drive_config->forJoint(j)) cfg.nodes[jointIndex(j)] = e->node;
      std::shared_ptr<simdrive::VirtualCanRig> vr;
      try {
        vr = std::make_shared<simdrive::VirtualCanRig>(cfg);
      } catch (const std::exception& e) {
        throw RigSetupError(std::string("digital twin over CAN: ") + e.what());
      }
      auto tap = makeTap(vr->masterBus(), std::make_shared<HubTimeClock>(vr->hub()), 0, "vcan0");
      startLogIfAsked(spec, *tap);
      cia402::CanRigIoConfig rig_config = canRigIoConfigFor(cfg);
      applyDriveConfig(rig_config, drive_config);
      auto io = makeMaster(*tap, rig_config, spec.timeouts, "digital twin over CAN");
      attachVirtualCanRig(vr, *io);
      out.can = io.get();
      out.tap = tap.get();
      out.virtual_rig = vr.get();
      out.hub = &vr->hub();
      for (Joint j : kAllJoints) out.drives[jointIndex(j)] = vr->drivePtr(j);
      out.description = "digital twin over a virtual CAN bus (2 simulated CiA 402 drives)";
      // The simulated drives run in lockstep with the master: its bring-up cycles need no pacing.
      auto rig = std::make_unique<CanRig>(nullptr, std::move(vr), std::move(tap), std::move(io), out.description,
                                          lifecycleOptions(spec, false), std::move(drive_config));
      out.can_rig = rig.get();
      out.io = std::move(rig);
      return out;
    }
    case RigKind::SocketCan: {
      // The drives' scaling (gear ratios, encoder resolutions) is the rig's, which the twin parameters
      // describe; rrf-simdrive builds its drive from the same parameters.
      std::optional<DriveConfigFile> drive_config = loadDriveConfigIfAsked(spec);
      auto opened = SocketCanBus::open(SocketCanOptions(spec.iface));
      if (!opened.bus) throw RigSetupError(opened.error);
      std::unique_ptr<SocketCanBus> socket_bus = std::move(opened.bus);
      // Real buses: monotonic stamps shifted to wall-clock time, as candump writes them.
      auto tap = makeTap(*socket_bus, nullptr, wallMinusMonotonicNs(), spec.iface);
      startLogIfAsked(spec, *tap);
      cia402::CanRigIoConfig rig_config = canRigConfigFor(spec.twin, spec.rate_hz);
      applyDriveConfig(rig_config, drive_config);
      auto io = makeMaster(*tap, rig_config, spec.timeouts, "CAN rig");
      out.max_stall_s = io->config().deadlines.max_stall_s;
      out.can = io.get();
      out.tap = tap.get();
      out.description = "CiA 402 drives on SocketCAN interface " + spec.iface;
      // Drives in real time (other processes, real ones): the bring-up keeps the control period.
      auto rig = std::make_unique<CanRig>(std::move(socket_bus), nullptr, std::move(tap), std::move(io),
                                          out.description, lifecycleOptions(spec, true), std::move(drive_config));
      out.can_rig = rig.get();
      out.io = std::move(rig);
      return out;
    }
  }
  throw RigSetupError("unknown rig kind");
}

}  // namespace rrf::hw
