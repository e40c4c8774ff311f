#include "rig/rig_factory.hpp"

#include "can/socket_can_bus.hpp"
#include "cia402/can_rig_factory.hpp"
#include "engine/twin_rig_io.hpp"
#include "simdrive/virtual_can_rig.hpp"

namespace rrf::hw {

const char* rigKindName(RigKind k) noexcept {
  switch (k) {
    case RigKind::Twin: return "twin";
    case RigKind::VirtualCan: return "virtual";
    case RigKind::SocketCan: return "socketcan";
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

std::shared_ptr<CanTrafficLogger> openLogger(const RigSpec& spec, const std::string& iface) {
  if (spec.can_log_path.empty()) return nullptr;
  CanTrafficLogger::Options o(spec.can_log_path, iface);
  auto opened = CanTrafficLogger::open(o);
  if (!opened.logger) throw RigSetupError("CAN traffic log: " + opened.error);
  return std::shared_ptr<CanTrafficLogger>(std::move(opened.logger));
}

// Puts a LoggingCanBus between the master and `bus` when a logger is given; returns the bus the master
// must use. The decorator is kept alive by the rig through `holder`.
CanBus& maybeLogged(CanBus& bus, const std::shared_ptr<CanTrafficLogger>& logger, std::shared_ptr<void>& holder) {
  if (!logger) return bus;
  auto logged = std::make_shared<LoggingCanBus>(bus, *logger);
  holder = logged;
  return *logged;
}

}  // namespace

BuiltRig makeRig(const RigSpec& spec) {
  if (!(spec.rate_hz >= 100.0 && spec.rate_hz <= 5000.0))
    throw RigSetupError("control rate " + std::to_string(spec.rate_hz) + " Hz is outside 100-5000 Hz");
  const double period_s = 1.0 / spec.rate_hz;
  BuiltRig out;
  switch (spec.kind) {
    case RigKind::Twin: {
      if (!spec.can_log_path.empty()) throw RigSetupError("a CAN traffic log needs a CAN rig (virtual or socketcan)");
      try {
        out.io = std::make_unique<TwinRigIo>(spec.twin, spec.seed, period_s, spec.ground);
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
      cfg.ground = spec.ground;
      std::shared_ptr<simdrive::VirtualCanRig> vr;
      try {
        vr = std::make_shared<simdrive::VirtualCanRig>(cfg);
      } catch (const std::exception& e) {
        throw RigSetupError(std::string("digital twin over CAN: ") + e.what());
      }
      auto logger = openLogger(spec, "vcan0");
      std::shared_ptr<void> logged_holder;
      CanBus& bus = maybeLogged(vr->masterBus(), logger, logged_holder);
      auto io = std::make_unique<cia402::CanRigIo>(bus, simdrive::canRigIoConfigFor(cfg));
      simdrive::VirtualCanRig::attach(vr, *io);
      if (logged_holder) io->keepAlive(logged_holder);
      if (logger) io->keepAlive(logger);
      out.can = io.get();
      out.logger = logger;
      out.io = std::move(io);
      out.description = "digital twin over a virtual CAN bus (2 simulated CiA 402 drives)";
      return out;
    }
    case RigKind::SocketCan: {
      // The drives' scaling (gear ratios, encoder resolutions) is the rig's, which the twin parameters
      // describe; rrf-simdrive builds its drive from the same parameters.
      auto opened = SocketCanBus::open(SocketCanOptions(spec.iface));
      if (!opened.bus) throw RigSetupError(opened.error);
      std::shared_ptr<SocketCanBus> socket_bus(std::move(opened.bus));
      auto logger = openLogger(spec, spec.iface);
      std::shared_ptr<void> logged_holder;
      CanBus& bus = maybeLogged(*socket_bus, logger, logged_holder);
      auto io = std::make_unique<cia402::CanRigIo>(bus, cia402::canRigConfigFor(spec.twin, spec.rate_hz));
      io->keepAlive(socket_bus);
      if (logged_holder) io->keepAlive(logged_holder);
      if (logger) io->keepAlive(logger);
      out.can = io.get();
      out.logger = logger;
      out.io = std::move(io);
      out.description = "CiA 402 drives on SocketCAN interface " + spec.iface;
      return out;
    }
  }
  throw RigSetupError("unknown rig kind");
}

}  // namespace rrf::hw
