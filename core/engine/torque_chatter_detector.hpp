#pragma once
// Recognises a limit cycle or chattering at the torque clamp: gains too high for the rig make a law's
// command swing from one clamp to the other (bang-bang) instead of tracking. Neither the torque limit
// (the laws clamp below it) nor the tracking-error watchdog (the joint oscillates by a few degrees around
// the reference) sees it.
//
// Over a sliding window of window_s the detector counts the cycles whose command is at the clamp
// (|u| >= (1 - clamp_band) x the driving law's output limit) and the reversals at the clamp (the
// command reaches the clamp on the side opposite to the last clamp it reached). Chattering is both at
// once: at the clamp for at least min_clamp_share of the window AND at least min_reversals reversals in
// it. A long one-sided saturation (a joint held against a stop) has no reversals and a law's sign term
// at small amplitude never reaches the clamp, so neither counts.
//
// The window is kept as kBuckets slices of window_s / kBuckets with running totals: fixed size, no
// allocation, O(1) per cycle whatever the control rate.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace rrf {

struct TorqueChatterLimits {
  bool enabled = true;
  double window_s = 0.5;
  double clamp_band = 0.02;         // within 2 % of the output limit counts as at the clamp
  double min_clamp_share = 0.6;     // of the window's cycles
  std::uint32_t min_reversals = 4;  // clamp-to-opposite-clamp swings in the window (2 periods of a limit cycle)
};

std::optional<std::string> validate(const TorqueChatterLimits& l);

struct TorqueChatterState {
  double clamp_share = 0.0;     // of the cycles in the window
  std::uint32_t reversals = 0;  // in the window
  double window_filled_s = 0.0;
};

class TorqueChatterDetector {
 public:
  static constexpr std::size_t kBuckets = 25;

  // Forget the history (a trial starts, or the axis stops being driven).
  void reset() noexcept;
  // One cycle's command and the clamp of the law that computed it (> 0). Returns true when the window
  // shows chattering. Real-time safe.
  bool update(const TorqueChatterLimits& l, double torque_cmd_Nm, double clamp_Nm, double dt_s) noexcept;
  TorqueChatterState state() const noexcept;

 private:
  struct Bucket {
    std::uint32_t cycles = 0;
    std::uint32_t at_clamp = 0;
    std::uint32_t reversals = 0;
  };
  void advance(double bucket_s) noexcept;

  std::array<Bucket, kBuckets> b_{};
  std::size_t head_ = 0;
  double head_elapsed_s_ = 0.0;
  double filled_s_ = 0.0;
  std::uint32_t cycles_ = 0;
  std::uint32_t at_clamp_ = 0;
  std::uint32_t reversals_ = 0;
  int last_side_ = 0;  // +1 / -1: the clamp last reached; 0: none yet
};

}  // namespace rrf
