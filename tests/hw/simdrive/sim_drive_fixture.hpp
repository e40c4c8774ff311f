#pragma once
// A simulated drive on a virtual bus with a scripted master on the other endpoint, for the simdrive
// tests. Time is explicit: every step() advances the fixture's clock and services the drive once.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "can/virtual_can_bus.hpp"
#include "canopen/nmt.hpp"
#include "canopen/rig_pdo_layout.hpp"
#include "canopen/sdo_codec.hpp"
#include "simdrive/sim_cia402_drive.hpp"
#include "twin/twin_params.hpp"

namespace rrf::hw::simdrive::test {

inline CanFrame rawFrame(std::uint32_t id, std::initializer_list<std::uint8_t> data) {
  CanFrame f;
  f.id = id;
  for (std::uint8_t b : data) f.data[f.len++] = b;
  return f;
}

// The twin without vibration noise or drift, so physics assertions see the plant only.
inline AxisTwinParams quietAnkle() {
  AxisTwinParams p = defaultAnkleTwin();
  p.encoder.joint_noise_rad = 0.0;
  p.encoder.proximal_noise_rad = 0.0;
  p.drift.friction_scale_sd = 0.0;
  p.drift.offset_sd_Nm = 0.0;
  p.drift.initial_scale_sd = 0.0;
  p.ccm.offset_T0_Nm = 0.0;  // a constant friction torque: it would move a free pulley by a fraction of a mrad
  return p;
}

class SimDriveFixture {
 public:
  static constexpr NodeId kNode = 5;
  static constexpr std::int64_t kPeriodNs = 1'000'000;

  explicit SimDriveFixture(SimDriveConfig cfg = {}, const AxisTwinParams& twin_params = quietAnkle(),
                           std::uint64_t seed = 7)
      : hub(VirtualCanHubConfig{2, 1024}) {
    if (cfg.node_id == 1) cfg.node_id = kNode;
    twin = std::make_unique<AxisTwin>(twin_params, seed);
    drive = std::make_unique<SimCia402Drive>(hub.endpoint(1), cfg, *twin);
  }

  CanBus& master() { return hub.endpoint(0); }

  // Services the drive at the current time and returns what it sent.
  std::vector<CanFrame> service() {
    drive->service(now_ns);
    return received();
  }
  std::vector<CanFrame> received() {
    std::vector<CanFrame> out;
    std::array<CanFrame, 64> buf;
    for (;;) {
      const std::size_t n = master().receive(buf);
      out.insert(out.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
      if (n < buf.size()) break;
    }
    return out;
  }
  void send(const CanFrame& f) { ASSERT_EQ(master().send(f), TxResult::Ok); }
  // Sends a frame, services the drive, returns the drive's answers.
  std::vector<CanFrame> exchange(const CanFrame& f) {
    send(f);
    return service();
  }
  void advance(std::int64_t ns) { now_ns += ns; }

  // SDO helpers: the single response frame (test fails if not exactly one).
  CanFrame sdo(const CanFrame& request) {
    auto out = exchange(request);
    std::vector<CanFrame> sdo_frames;
    for (auto& f : out)
      if (f.id == 0x580u + kNode) sdo_frames.push_back(f);
    EXPECT_EQ(sdo_frames.size(), 1u);
    return sdo_frames.empty() ? CanFrame{} : sdo_frames.front();
  }
  std::uint32_t write(canopen::ObjectAddress a, std::uint32_t v, std::uint8_t size) {
    const CanFrame r = sdo(canopen::encodeSdoDownload(kNode, a, {v, size}));
    const auto d = canopen::decodeSdoResponse(r, kNode);
    if (!d) return 0xFFFFFFFFu;
    if (d->kind == canopen::SdoResponse::Kind::Abort) return d->abort_code;
    return d->kind == canopen::SdoResponse::Kind::DownloadDone ? 0u : 0xFFFFFFFEu;
  }
  std::optional<std::uint32_t> read(canopen::ObjectAddress a) {
    const CanFrame r = sdo(canopen::encodeSdoUpload(kNode, a));
    const auto d = canopen::decodeSdoResponse(r, kNode);
    if (!d || d->kind != canopen::SdoResponse::Kind::UploadData) return std::nullopt;
    return d->value.raw;
  }

  // Boots the drive (first service) and discards the boot-up message.
  void boot() { service(); }
  // The rig's PDO layout B, configured like the master does (remap procedure), then NMT start.
  void configureRigPdos(std::uint8_t rpdo_type = 1) {
    for (const auto& m : canopen::kRigPdos) {
      const bool rpdo = m.function == canopen::FunctionCode::Rpdo1;
      const auto comm = static_cast<std::uint16_t>((rpdo ? 0x1400 : 0x1800) + m.number);
      const auto map = static_cast<std::uint16_t>(comm + 0x200);
      const std::uint32_t cob = static_cast<std::uint32_t>(m.function) + kNode;
      ASSERT_EQ(write({comm, 1}, cob | 0x80000000u, 4), 0u);
      ASSERT_EQ(write({map, 0}, 0, 1), 0u);
      for (std::uint8_t i = 0; i < m.count; ++i)
        ASSERT_EQ(write({map, static_cast<std::uint8_t>(i + 1)}, m.entries[i], 4), 0u);
      ASSERT_EQ(write({map, 0}, m.count, 1), 0u);
      ASSERT_EQ(write({comm, 2}, rpdo ? rpdo_type : m.transmission_type, 1), 0u);
      ASSERT_EQ(write({comm, 1}, cob, 4), 0u);
    }
  }
  void start() { exchange(canopen::encodeNmt(canopen::NmtCommand::Start, kNode)); }

  // One master cycle: RPDO1 (if given), SYNC, service; returns the drive's frames.
  std::vector<CanFrame> cycle(std::optional<canopen::DriveCommandPdo> cmd) {
    if (cmd) send(canopen::encodeRpdo1(kNode, *cmd));
    send(canopen::encodeSync());
    auto out = service();
    advance(kPeriodNs);
    return out;
  }
  // Walks the drive to Operation enabled in mode (CST by default) with the rig PDOs; returns the
  // number of cycles it took.
  int enable(std::int8_t mode = 10, std::uint32_t vmax_rpm = 3000) {
    EXPECT_EQ(write(canopen::od::kModesOfOperation, static_cast<std::uint8_t>(mode), 1), 0u);
    int n = 0;
    canopen::DriveCommandPdo cmd{0x0006, 0, vmax_rpm};
    for (; n < 10 && drive->state() != DriveState::OperationEnabled; ++n) {
      if (drive->state() == DriveState::ReadyToSwitchOn) cmd.controlword = 0x0007;
      if (drive->state() == DriveState::SwitchedOn) cmd.controlword = 0x000F;
      cycle(cmd);
    }
    cycle(canopen::DriveCommandPdo{0x000F, 0, vmax_rpm});  // one more so 0x6061 follows
    return n;
  }

  static std::vector<CanFrame> withId(const std::vector<CanFrame>& v, std::uint32_t id) {
    std::vector<CanFrame> out;
    for (const auto& f : v)
      if (f.id == id) out.push_back(f);
    return out;
  }

  VirtualCanHub hub;
  std::unique_ptr<AxisTwin> twin;  // referenced by the drive, so a test can copy it to predict a reading
  std::unique_ptr<SimCia402Drive> drive;
  std::int64_t now_ns = 0;
};

inline std::vector<std::uint8_t> bytes(const CanFrame& f) { return {f.data.begin(), f.data.begin() + f.len}; }

}  // namespace rrf::hw::simdrive::test
