#include "trial/store/sample_batch_codec.hpp"

#include <bit>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace rrf {
namespace {

constexpr std::uint8_t kMagic[4] = {'R', 'R', 'F', 'B'};

inline void putU64(std::uint8_t* p, std::uint64_t v) noexcept {
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(p, &v, 8);
  } else {
    for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
}

inline std::uint64_t getU64(const std::uint8_t* p) noexcept {
  std::uint64_t v = 0;
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(&v, p, 8);
  } else {
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  }
  return v;
}

inline void putU16(std::uint8_t* p, std::uint16_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline std::uint16_t getU16(const std::uint8_t* p) noexcept { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
inline void putU32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint32_t getU32(const std::uint8_t* p) noexcept {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}

inline void putF64(std::uint8_t* p, double v) noexcept { putU64(p, std::bit_cast<std::uint64_t>(v)); }
inline double getF64(const std::uint8_t* p) noexcept { return std::bit_cast<double>(getU64(p)); }

inline std::uint8_t byteOf(std::uint64_t w, int i) noexcept { return static_cast<std::uint8_t>(w >> (8 * i)); }

// The doubles of one axis, in word order.
constexpr std::size_t kAxisDoubles = 17;

void axisDoubles(const AxisSample& a, double (&d)[kAxisDoubles]) noexcept {
  d[0] = a.ref_angle_rad;
  d[1] = a.ref_velocity_rad_s;
  d[2] = a.ref_accel_rad_s2;
  d[3] = a.torque_ref_Nm;
  d[4] = a.joint_angle_rad;
  d[5] = a.proximal_angle_rad;
  d[6] = a.motor_velocity_rad_s;
  d[7] = a.joint_torque_est_Nm;
  d[8] = a.torque_cmd_Nm;
  d[9] = a.speed_limit_motor_rad_s;
  d[10] = a.error_rad;
  d[11] = a.estimates.psi;
  d[12] = a.estimates.b;
  d[13] = a.estimates.H;
  d[14] = a.estimates.theta[0];
  d[15] = a.estimates.theta[1];
  d[16] = a.estimates.theta[2];
}

void setAxisDoubles(AxisSample& a, const double (&d)[kAxisDoubles]) noexcept {
  a.ref_angle_rad = d[0];
  a.ref_velocity_rad_s = d[1];
  a.ref_accel_rad_s2 = d[2];
  a.torque_ref_Nm = d[3];
  a.joint_angle_rad = d[4];
  a.proximal_angle_rad = d[5];
  a.motor_velocity_rad_s = d[6];
  a.joint_torque_est_Nm = d[7];
  a.torque_cmd_Nm = d[8];
  a.speed_limit_motor_rad_s = d[9];
  a.error_rad = d[10];
  a.estimates.psi = d[11];
  a.estimates.b = d[12];
  a.estimates.H = d[13];
  a.estimates.theta[0] = d[14];
  a.estimates.theta[1] = d[15];
  a.estimates.theta[2] = d[16];
}

static_assert(kAxisDoubles + 1 == kSampleAxisWords);

}  // namespace

void encodeSampleBatch(std::span<const EngineSample> samples, std::vector<std::uint8_t>& out) {
  if (samples.size() > std::numeric_limits<std::uint32_t>::max())
    throw std::length_error("encodeSampleBatch: more samples than a batch can hold");
  out.resize(sampleBatchBytes(samples.size()));
  std::uint8_t* p = out.data();
  std::memcpy(p, kMagic, 4);
  putU16(p + 4, kSampleBatchFormatVersion);
  putU16(p + 6, static_cast<std::uint16_t>(kJointCount));
  putU16(p + 8, static_cast<std::uint16_t>(kSampleHeaderWords));
  putU16(p + 10, static_cast<std::uint16_t>(kSampleAxisWords));
  putU32(p + 12, static_cast<std::uint32_t>(samples.size()));
  p += kSampleBatchHeaderBytes;
  for (const EngineSample& s : samples) {
    putU64(p, s.cycle);
    putF64(p + 8, s.t_s);
    putU64(p + 16, static_cast<std::uint64_t>(s.wake_latency_ns));
    putU64(p + 24, static_cast<std::uint64_t>(s.compute_ns));
    putU64(p + 32, static_cast<std::uint64_t>(static_cast<std::uint8_t>(s.state)) |
                       (static_cast<std::uint64_t>(static_cast<std::uint8_t>(s.mode)) << 8));
    p += kSampleHeaderWords * 8;
    for (const AxisSample& a : s.axes) {
      double d[kAxisDoubles];
      axisDoubles(a, d);
      for (std::size_t i = 0; i < kAxisDoubles; ++i) putF64(p + 8 * i, d[i]);
      putU64(p + 8 * kAxisDoubles, static_cast<std::uint64_t>(a.in_contact) |
                                       (static_cast<std::uint64_t>(static_cast<std::uint8_t>(a.active)) << 8) |
                                       (static_cast<std::uint64_t>(a.enabled) << 16) |
                                       (static_cast<std::uint64_t>(a.io_ok) << 24) |
                                       (static_cast<std::uint64_t>(a.speed_limited ? 1 : 0) << 32));
      p += kSampleAxisWords * 8;
    }
  }
}

std::optional<std::uint32_t> sampleBatchCount(std::span<const std::uint8_t> bytes) noexcept {
  if (bytes.size() < kSampleBatchHeaderBytes || std::memcmp(bytes.data(), kMagic, 4) != 0) return std::nullopt;
  return getU32(bytes.data() + 12);
}

std::optional<std::string> decodeSampleBatch(std::span<const std::uint8_t> bytes, std::vector<EngineSample>& out) {
  if (bytes.size() < kSampleBatchHeaderBytes) return "sample batch shorter than its header";
  const std::uint8_t* p = bytes.data();
  if (std::memcmp(p, kMagic, 4) != 0) return "sample batch without the RRFB magic";
  const std::uint16_t version = getU16(p + 4);
  if (version != kSampleBatchFormatVersion)
    return "sample batch format version " + std::to_string(version) + " (this build reads version " +
           std::to_string(kSampleBatchFormatVersion) + ")";
  const std::uint16_t joints = getU16(p + 6);
  if (joints != kJointCount)
    return "sample batch with " + std::to_string(joints) + " joints (this build has " + std::to_string(kJointCount) +
           ")";
  if (getU16(p + 8) != kSampleHeaderWords || getU16(p + 10) != kSampleAxisWords)
    return "sample batch with an unknown record layout";
  const std::uint32_t n = getU32(p + 12);
  if (bytes.size() != sampleBatchBytes(n))
    return "sample batch of " + std::to_string(bytes.size()) + " bytes announces " + std::to_string(n) + " samples";

  const std::size_t first = out.size();
  out.resize(first + n);
  p += kSampleBatchHeaderBytes;
  for (std::size_t k = 0; k < n; ++k) {
    EngineSample& s = out[first + k];
    s.cycle = getU64(p);
    s.t_s = getF64(p + 8);
    s.wake_latency_ns = static_cast<std::int64_t>(getU64(p + 16));
    s.compute_ns = static_cast<std::int64_t>(getU64(p + 24));
    const std::uint64_t flags = getU64(p + 32);
    if (byteOf(flags, 0) > static_cast<std::uint8_t>(EngineState::Faulted) ||
        byteOf(flags, 1) > static_cast<std::uint8_t>(ControlMode::Hybrid) || (flags >> 16) != 0) {
      out.resize(first);
      return "sample " + std::to_string(k) + " of a batch has an unknown state or mode code";
    }
    s.state = static_cast<EngineState>(byteOf(flags, 0));
    s.mode = static_cast<ControlMode>(byteOf(flags, 1));
    p += kSampleHeaderWords * 8;
    for (AxisSample& a : s.axes) {
      double d[kAxisDoubles];
      for (std::size_t i = 0; i < kAxisDoubles; ++i) d[i] = getF64(p + 8 * i);
      setAxisDoubles(a, d);
      const std::uint64_t af = getU64(p + 8 * kAxisDoubles);
      if (byteOf(af, 1) > static_cast<std::uint8_t>(ActiveLaw::Torque)) {
        out.resize(first);
        return "sample " + std::to_string(k) + " of a batch has an unknown active-law code";
      }
      // Byte 4 is 0 or 1 (batches written before it existed hold 0: not limited); bytes 5-7 are unused.
      if (byteOf(af, 4) > 1 || (af >> 40) != 0) {
        out.resize(first);
        return "sample " + std::to_string(k) + " of a batch has unknown axis flags";
      }
      a.in_contact = byteOf(af, 0);
      a.active = static_cast<ActiveLaw>(byteOf(af, 1));
      a.enabled = byteOf(af, 2);
      a.io_ok = byteOf(af, 3);
      a.speed_limited = byteOf(af, 4);
      p += kSampleAxisWords * 8;
    }
  }
  return std::nullopt;
}

}  // namespace rrf
