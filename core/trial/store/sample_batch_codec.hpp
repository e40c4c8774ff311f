#pragma once
// The BLOB that holds one batch of engine samples in a workspace (sample_batches.data). Fixed-size
// records of 64-bit little-endian words, whatever the machine's byte order, so a workspace moves
// between machines unchanged and every value reads back bit for bit (NaN payloads and -0.0 included).
//
// Format version 1:
//
//   offset  bytes  field
//   0       4      magic "RRFB"
//   4       2      format version (u16) = 1
//   6       2      joint count J (u16) = 2 (ankle, mtp)
//   8       2      words per sample header (u16) = 5
//   10      2      words per axis (u16) = 18
//   12      4      sample count N (u32)
//   16      N x (5 + 18 J) x 8   the samples in append order, each:
//
//   word  sample header                      word  per axis (axis j at 5 + 18 j)
//   0     cycle (u64)                        0     ref_angle_rad            9   speed_limit_motor_rad_s
//   1     t_s (binary64)                     1     ref_velocity_rad_s       10  error_rad
//   2     wake_latency_ns (i64)              2     ref_accel_rad_s2         11  estimates.psi
//   3     compute_ns (i64)                   3     torque_ref_Nm            12  estimates.b
//   4     byte 0 state, byte 1 mode          4     joint_angle_rad          13  estimates.H
//         (EngineState, ControlMode codes),  5     proximal_angle_rad       14  estimates.theta[0]
//         bytes 2-7 zero                     6     motor_velocity_rad_s     15  estimates.theta[1]
//                                            7     joint_torque_est_Nm      16  estimates.theta[2]
//                                            8     torque_cmd_Nm            17  byte 0 in_contact, byte 1
//                                                                               active (ActiveLaw), byte 2
//                                                                               enabled, byte 3 io_ok,
//                                                                               byte 4 speed_limited (0/1),
//                                                                               bytes 5-7 zero
//
// speed_limited was added within version 1: byte 4 was written as zero before, so an older batch reads
// as "speed limiter never active", which is what its drives could not report. A build older than the
// field refuses a batch with the byte set (its decoder wanted bytes 4-7 zero).
// Doubles are stored as their IEEE 754 binary64 bit patterns, integers as two's complement. At 2
// joints a sample takes 328 bytes: a 1000-sample batch (1 s at 1 kHz) is 328 016 bytes.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/engine_types.hpp"

namespace rrf {

inline constexpr std::uint16_t kSampleBatchFormatVersion = 1;
inline constexpr std::size_t kSampleBatchHeaderBytes = 16;
inline constexpr std::size_t kSampleHeaderWords = 5;
inline constexpr std::size_t kSampleAxisWords = 18;
inline constexpr std::size_t kSampleRecordBytes = (kSampleHeaderWords + kSampleAxisWords * kJointCount) * 8;

constexpr std::size_t sampleBatchBytes(std::size_t samples) noexcept {
  return kSampleBatchHeaderBytes + samples * kSampleRecordBytes;
}

// Replaces out with the encoding of samples. n must fit in a u32.
void encodeSampleBatch(std::span<const EngineSample> samples, std::vector<std::uint8_t>& out);

// Appends the batch's samples to out. Returns what is wrong when the bytes are not a valid batch of
// this format (out is then left as it was).
std::optional<std::string> decodeSampleBatch(std::span<const std::uint8_t> bytes, std::vector<EngineSample>& out);

// The sample count a valid batch header announces, or nullopt.
std::optional<std::uint32_t> sampleBatchCount(std::span<const std::uint8_t> bytes) noexcept;

}  // namespace rrf
