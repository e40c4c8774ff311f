// rrf-simdrive: one simulated CiA 402 drive on a SocketCAN interface, so the workbench (or any CANopen
// master, or can-utils) can be tested against a drive in another process. The drive is serviced with
// CLOCK_MONOTONIC time whenever a frame arrives and at least every millisecond (poll() on the socket,
// no busy spinning); its physics advance one communication period per SYNC, so the master's SYNC is
// the drive's clock, as on a real drive synchronised to the bus.
#include <poll.h>
#include <signal.h>
#include <time.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <string>

#include "can/socket_can_bus.hpp"
#include "canopen/nmt.hpp"
#include "engine/io_fault.hpp"
#include "simdrive/sim_cia402_drive.hpp"
#include "simdrive_options.hpp"
#include "twin/twin_params.hpp"
#include "twin/twin_params_file.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void onSignal(int) { g_stop = 1; }

std::int64_t monotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

const char* bootReason(std::uint32_t r) {
  switch (r) {
    case 0:
      return "power-on";
    case 1:
      return "reset node";
    case 2:
      return "reset communication";
    case 3:
      return "injected reboot";
    default:
      return "?";
  }
}

void printEvent(unsigned node, const rrf::hw::simdrive::DriveEvent& e, std::int64_t t0_ns) {
  using K = rrf::hw::simdrive::DriveEvent::Kind;
  const double t_s = static_cast<double>(e.t_ns - t0_ns) * 1e-9;
  std::fprintf(stderr, "[%10.3f s] node %u: ", t_s, node);
  switch (e.kind) {
    case K::BootUp:
      std::fprintf(stderr, "boot-up (%s)\n", bootReason(e.a));
      break;
    case K::NmtState:
      std::fprintf(stderr, "NMT %s -> %s\n",
                   rrf::hw::canopen::nmtStateName(static_cast<rrf::hw::canopen::NmtState>(e.b)),
                   rrf::hw::canopen::nmtStateName(static_cast<rrf::hw::canopen::NmtState>(e.a)));
      break;
    case K::Cia402State:
      std::fprintf(stderr, "CiA 402 %s -> %s\n",
                   rrf::hw::simdrive::driveStateName(static_cast<rrf::hw::simdrive::DriveState>(e.b)),
                   rrf::hw::simdrive::driveStateName(static_cast<rrf::hw::simdrive::DriveState>(e.a)));
      break;
    case K::Emergency:
      std::fprintf(stderr, "EMCY 0x%04X (%s), error register 0x%02X\n", e.a,
                   e.a == 0 ? "error reset" : rrf::emergencyCodeText(static_cast<std::uint16_t>(e.a)), e.b);
      break;
    case K::ModeDisplay:
      std::fprintf(stderr, "mode display 0x6061 = %d (0x6060 = %d)\n", static_cast<int>(static_cast<std::int8_t>(e.a)),
                   static_cast<int>(static_cast<std::int8_t>(e.b)));
      break;
    case K::HeartbeatLost:
      std::fprintf(stderr, "heartbeat of node %u lost\n", e.a);
      break;
    case K::RpdoTimeout:
      std::fprintf(stderr, "RPDO%u timed out\n", e.a);
      break;
    case K::PoweredOff:
      std::fprintf(stderr, "powered off\n");
      break;
    case K::PoweredOn:
      std::fprintf(stderr, "powered on\n");
      break;
  }
}

int run(const rrf::simdrive_app::Options& o) {
  using namespace rrf;
  using namespace rrf::hw;
  RigTwinParams params;
  if (!o.twin_file.empty()) params = loadTwinParamsFile(o.twin_file);  // throws with the key's path

  std::string why;
  if (!SocketCanBus::kernelHasSocketCan(&why)) {
    std::fprintf(stderr, "rrf-simdrive: cannot open %s: %s\n", o.iface.c_str(), why.c_str());
    return 1;
  }
  SocketCanOptions so;
  so.interface = o.iface;
  auto opened = SocketCanBus::open(so);
  if (!opened.bus) {
    std::fprintf(stderr, "rrf-simdrive: %s\n", opened.error.c_str());
    return 1;
  }
  SocketCanBus& bus = *opened.bus;

  simdrive::SimDriveConfig cfg;
  cfg.node_id = static_cast<canopen::NodeId>(o.node);
  cfg.identity.serial = o.node;
  if (o.no_torque_modes) cfg.identity.supported_modes = (1u << 7) | (1u << 8);  // CSP and CSV only
  if (o.pt_only) cfg.identity.supported_modes = canopen::kSupportsProfileTorque;
  cfg.identity.factory_pdos_enabled = o.factory_pdos;
  if (o.slow_sdo) {
    cfg.quirks.sdo_delay_min_ms = 20;
    cfg.quirks.sdo_delay_max_ms = 200;
    cfg.quirks.jitter_seed = o.node;
  }
  cfg.quirks.silent_power_on = o.silent_power_on;
  cfg.quirks.missed_nmt_resets = o.missed_nmt_reset ? 1 : 0;
  cfg.quirks.refuse_pdo_remap = o.fixed_mapping;
  simdrive::SimCia402Drive drive(bus, cfg, std::make_unique<AxisTwin>(params.axis(o.joint), axisSeed(o.seed, o.joint)));
  std::fprintf(stderr, "rrf-simdrive: node %u on %s, %s twin (seed %llu), 0x6502 = 0x%08X, rated torque %u mN m\n",
               o.node, bus.describe(), std::string(jointName(o.joint)).c_str(), static_cast<unsigned long long>(o.seed),
               static_cast<unsigned>(cfg.identity.supported_modes),
               static_cast<unsigned>(cfg.identity.rated_torque_mNm));

  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  const std::int64_t t0 = monotonicNs();
  const auto quit_ns = static_cast<std::int64_t>(o.quit_after_s * 1e9);
  BusState last_state = bus.state();
  simdrive::DriveEvent ev;
  while (g_stop == 0) {
    const std::int64_t now = monotonicNs();
    if (quit_ns > 0 && now - t0 >= quit_ns) break;
    drive.service(now);
    while (drive.popEvent(ev)) printEvent(o.node, ev, t0);
    if (bus.state() != last_state) {
      last_state = bus.state();
      std::fprintf(stderr, "[%10.3f s] node %u: bus %s\n", static_cast<double>(now - t0) * 1e-9, o.node,
                   busStateName(last_state));
    }
    // Sleep until a frame arrives or 1 ms passes (the heartbeat and deadline timers need no finer tick).
    pollfd p{bus.fd(), POLLIN, 0};
    const int r = ::poll(&p, 1, 1);
    if (r < 0 && errno != EINTR) {
      std::fprintf(stderr, "rrf-simdrive: poll on %s failed: %s\n", o.iface.c_str(), std::strerror(errno));
      return 1;
    }
  }
  const auto c = drive.counters();
  std::fprintf(stderr,
               "rrf-simdrive: node %u stopping (%s): %llu frames handled, %llu malformed, %llu unexpected, "
               "%llu SYNC, %llu SDO (%llu aborted), %llu TPDO sent, %llu EMCY, %llu sends failed\n",
               o.node, g_stop ? "signal" : "--quit-after", static_cast<unsigned long long>(c.frames_handled),
               static_cast<unsigned long long>(c.malformed), static_cast<unsigned long long>(c.unexpected),
               static_cast<unsigned long long>(c.syncs), static_cast<unsigned long long>(c.sdo_requests),
               static_cast<unsigned long long>(c.sdo_aborts), static_cast<unsigned long long>(c.tpdos_sent),
               static_cast<unsigned long long>(c.emcys_sent), static_cast<unsigned long long>(c.tx_failed));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const auto parsed =
      rrf::simdrive_app::parseOptions(std::span<const char* const>(argv, static_cast<std::size_t>(argc)));
  if (!parsed.error.empty()) {
    std::fprintf(stderr, "rrf-simdrive: %s\n%s", parsed.error.c_str(), rrf::simdrive_app::usage());
    return 2;
  }
  if (parsed.options.help) {
    std::fputs(rrf::simdrive_app::usage(), stdout);
    return 0;
  }
  try {
    return run(parsed.options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rrf-simdrive: %s\n", e.what());
    return 1;
  }
}
