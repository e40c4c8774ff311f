#pragma once
// What the live plots draw: one SignalBuffer per (joint, channel), filled from the engine's samples and
// read by every plot without copying. Values are stored in SI (rad, N m, rad/s, ...); converting to
// display units (degrees for angles) is the plots' business (toDisplay).
//
// The time axis is the engine's cycle count over its rate, plus an offset that keeps it increasing when
// the cycle count restarts (a new engine): it advances while the engine idles too, so the plots scroll,
// and equals the trial time t_s up to a constant while a trial runs.
//
// Single-threaded: the GUI thread pumps the SampleHub, which calls onSamples; the plots read in between.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/joint.hpp"
#include "engine/sample_hub.hpp"
#include "plot/signal_buffer.hpp"

namespace rrf::gui {

enum class PlotChannel {
  RefAngle,     // rad
  Angle,        // rad
  Error,        // rad: joint - reference
  TorqueCmd,    // N m: u_c
  SpeedLimit,   // rad/s (motor): u_V
  TorqueRef,    // N m
  JointTorque,  // N m: n x actuator torque sensor
  Psi,          // N m s^2/rad
  B,            // 1/s
  H,            // rad/s^2
  Theta1,       // 1/s^2
  Theta2,       // 1/s
  Theta3,       // 1
};
inline constexpr std::size_t kPlotChannelCount = 13;
inline constexpr std::array<PlotChannel, kPlotChannelCount> kAllPlotChannels{
    PlotChannel::RefAngle,   PlotChannel::Angle,     PlotChannel::Error,       PlotChannel::TorqueCmd,
    PlotChannel::SpeedLimit, PlotChannel::TorqueRef, PlotChannel::JointTorque, PlotChannel::Psi,
    PlotChannel::B,          PlotChannel::H,         PlotChannel::Theta1,      PlotChannel::Theta2,
    PlotChannel::Theta3};

class PlotDataModel final : public rrf::SampleSink {
 public:
  // rate_hz: the engine's control rate (> 0; anything else is taken as 1 kHz). Every buffer holds
  // history_s of samples at that rate (default 60 s: 60,000 points at 1 kHz), preallocated.
  explicit PlotDataModel(double rate_hz, double history_s = 60.0);

  void onSamples(const rrf::EngineSample* samples, std::size_t count) override;
  // Drops every point; the time axis keeps increasing from where it was.
  void clear();

  const SignalBuffer& buffer(rrf::Joint joint, PlotChannel channel) const noexcept {
    return buffers_[slot(joint, channel)];
  }
  double rateHz() const noexcept { return rate_hz_; }
  std::size_t capacity() const noexcept { return capacity_; }
  // Every buffer holds the same times; 0 when empty.
  double latestT() const noexcept { return buffers_.front().latestT(); }
  double earliestT() const noexcept { return buffers_.front().earliestT(); }
  bool empty() const noexcept { return buffers_.front().empty(); }
  // Samples taken in since construction (not reset by clear()): lets a plot see that nothing arrived.
  std::uint64_t samplesReceived() const noexcept { return received_; }

  // "angle", "torque command", ...: lower case, for labels.
  static const char* channelName(PlotChannel channel) noexcept;
  // Angles (reference, angle, error) are displayed in degrees.
  static bool isAngle(PlotChannel channel) noexcept;
  // The display unit ("deg", "N m", "rad/s", "1/s", ...) and the SI -> display conversion.
  static const char* displayUnit(PlotChannel channel) noexcept;
  static double displayScale(PlotChannel channel) noexcept;
  static double toDisplay(PlotChannel channel, double si) noexcept { return si * displayScale(channel); }
  // The SI value of a channel in one axis sample.
  static double valueOf(const rrf::AxisSample& axis, PlotChannel channel) noexcept;

 private:
  static std::size_t slot(rrf::Joint joint, PlotChannel channel) noexcept {
    return rrf::jointIndex(joint) * kPlotChannelCount + static_cast<std::size_t>(channel);
  }

  double rate_hz_;
  double period_s_;
  std::size_t capacity_;
  std::vector<SignalBuffer> buffers_;  // kJointCount x kPlotChannelCount
  double offset_s_ = 0.0;              // added to cycle / rate so the time never goes back
  bool have_time_ = false;
  double last_time_s_ = 0.0;
  std::uint64_t received_ = 0;
};

}  // namespace rrf::gui
