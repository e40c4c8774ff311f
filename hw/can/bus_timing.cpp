#include "can/bus_timing.hpp"

namespace rrf::hw {
namespace {

BusLoad fromBits(std::uint64_t nominal_bits, std::uint64_t worst_bits, double bitrate_bps,
                 double cycle_rate_hz) noexcept {
  BusLoad load;
  load.nominal_bits = nominal_bits;
  load.worst_bits = worst_bits;
  if (bitrate_bps > 0.0) {
    load.nominal_s = static_cast<double>(nominal_bits) / bitrate_bps;
    load.worst_s = static_cast<double>(worst_bits) / bitrate_bps;
  }
  load.nominal_fraction = load.nominal_s * cycle_rate_hz;
  load.worst_fraction = load.worst_s * cycle_rate_hz;
  return load;
}

}  // namespace

BusLoad busLoad(std::span<const std::uint8_t> frame_lengths, double bitrate_bps, double cycle_rate_hz) noexcept {
  std::uint64_t nominal = 0;
  std::uint64_t worst = 0;
  for (const std::uint8_t len : frame_lengths) {
    const FrameBits b = frameBits(len);
    nominal += b.nominal;
    worst += b.worst;
  }
  return fromBits(nominal, worst, bitrate_bps, cycle_rate_hz);
}

BusLoad busLoad(std::span<const CanFrame> frames, double bitrate_bps, double cycle_rate_hz) noexcept {
  std::uint64_t nominal = 0;
  std::uint64_t worst = 0;
  for (const CanFrame& f : frames) {
    const FrameBits b = frameBits(f);
    nominal += b.nominal;
    worst += b.worst;
  }
  return fromBits(nominal, worst, bitrate_bps, cycle_rate_hz);
}

}  // namespace rrf::hw
