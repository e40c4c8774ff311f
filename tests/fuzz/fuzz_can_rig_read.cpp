// libFuzzer: CanRigIo::read fed with arbitrary frames (and bus-state changes) on a virtual bus, with the
// master in every phase: it must count, never crash, and keep its readings finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "can/can_error_frame.hpp"
#include "can/virtual_can_bus.hpp"
#include "cia402/can_rig_io.hpp"

using namespace rrf;
using namespace rrf::hw;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  VirtualCanHub hub(2, 512);
  cia402::CanRigIo rig(hub.endpoint(0), cia402::defaultCanRigConfig());
  RigReading r;
  RigCommand c;
  for (std::size_t off = 0; off + 12 <= size; off += 12) {
    CanFrame f;
    f.id = static_cast<std::uint32_t>(data[off] | (data[off + 1] << 8)) & 0x7FFu;
    f.flags = data[off + 2] & 0x03u;  // the hub refuses error frames from a node; those come below
    f.len = data[off + 3] % 9;
    std::memcpy(f.data.data(), data + off + 4, 8);
    (void)hub.endpoint(1).send(f);
    if ((data[off + 2] & 0xF0u) == 0xF0u) hub.injectErrorFrame(makeErrorFrame(data[off + 4], data[off + 5]));
    if ((data[off + 2] & 0xF0u) == 0xE0u) hub.restart();
    for (auto& a : c.axes) a.power_enabled = (data[off + 2] & 0x08u) != 0;
    c.axes[0].torque_cmd_Nm = static_cast<double>(static_cast<std::int8_t>(data[off + 5]));
    rig.read(r);
    for (const AxisReading& a : r.axes)
      if (!std::isfinite(a.joint_angle_rad) || !std::isfinite(a.motor_velocity_rad_s)) std::abort();
    rig.write(c);
    std::array<CanFrame, 64> sink{};
    while (hub.endpoint(1).receive(sink) == sink.size()) {
    }
  }
  (void)rig.status();
  return 0;
}
