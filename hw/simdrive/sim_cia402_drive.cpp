#include "simdrive/sim_cia402_drive.hpp"

#include <stdexcept>
#include <string>

namespace rrf::hw::simdrive {

namespace {

// Checked before either half is built, so the messages name the drive.
AxisTwin& checked(const SimDriveConfig& config, AxisTwin* twin) {
  if (twin == nullptr) throw std::invalid_argument("SimCia402Drive: no twin");
  if (!canopen::validNodeId(config.node_id))
    throw std::invalid_argument("SimCia402Drive: node id " + std::to_string(config.node_id) + " is not in 1..127");
  if (config.identity.rated_torque_mNm == 0) throw std::invalid_argument("SimCia402Drive: rated torque 0x6076 is 0");
  return *twin;
}

}  // namespace

SlaveConfig slaveConfigFor(const SimDriveConfig& config) {
  SlaveConfig s;
  s.node_id = config.node_id;
  const DriveIdentity& id = config.identity;
  s.identity = SlaveIdentity{id.device_type, id.vendor_id, id.product_code, id.revision, id.serial};
  s.pdos = cia402PdoDefaults(id.factory_pdos_enabled);
  s.quirks = config.quirks;
  return s;
}

Cia402ProfileConfig profileConfigFor(const SimDriveConfig& config) {
  const DriveIdentity& id = config.identity;
  Cia402ProfileConfig p;
  p.supported_modes = id.supported_modes;
  p.rated_torque_mNm = id.rated_torque_mNm;
  p.max_torque_permille = id.max_torque_permille;
  p.max_motor_speed_rpm = id.max_motor_speed_rpm;
  p.torque_slope_permille_s = id.torque_slope_permille_s;
  p.cycle_period_us = id.cycle_period_us;
  return p;
}

SimCia402Drive::SimCia402Drive(CanBus& bus, const SimDriveConfig& config, std::unique_ptr<AxisTwin> owned,
                               AxisTwin* twin)
    : owned_twin_(std::move(owned)),
      profile_(profileConfigFor(config), checked(config, twin != nullptr ? twin : owned_twin_.get())),
      slave_(bus, slaveConfigFor(config), profile_) {
  profile_.bind(slave_);
  if (auto why = validateForRate(profile_.twin().plant().params(), 1.0 / periodS()))
    throw std::invalid_argument("SimCia402Drive node " + std::to_string(config.node_id) + ": " + *why);
}

SimCia402Drive::SimCia402Drive(CanBus& bus, const SimDriveConfig& config, std::unique_ptr<AxisTwin> twin)
    : SimCia402Drive(bus, config, std::move(twin), nullptr) {}

SimCia402Drive::SimCia402Drive(CanBus& bus, const SimDriveConfig& config, AxisTwin& twin)
    : SimCia402Drive(bus, config, nullptr, &twin) {}

SimCia402Drive::~SimCia402Drive() = default;

}  // namespace rrf::hw::simdrive
