#include "engine/torque_chatter_detector.hpp"

#include <cmath>

namespace rrf {

std::optional<std::string> validate(const TorqueChatterLimits& l) {
  if (!(std::isfinite(l.window_s) && l.window_s >= 0.05 && l.window_s <= 10.0))
    return "safety: torque chattering window must be within 0.05-10 s";
  if (!(std::isfinite(l.clamp_band) && l.clamp_band >= 0.0 && l.clamp_band < 0.5))
    return "safety: torque chattering clamp band must be within 0-0.5 of the output limit";
  if (!(std::isfinite(l.min_clamp_share) && l.min_clamp_share > 0.0 && l.min_clamp_share <= 1.0))
    return "safety: torque chattering share at the clamp must be within 0-1 (above 0)";
  if (l.min_reversals < 1) return "safety: torque chattering needs at least 1 reversal";
  return std::nullopt;
}

void TorqueChatterDetector::reset() noexcept { *this = TorqueChatterDetector{}; }

void TorqueChatterDetector::advance(double bucket_s) noexcept {
  // The oldest slice leaves the window and becomes the new head.
  head_ = (head_ + 1) % kBuckets;
  Bucket& old = b_[head_];
  cycles_ -= old.cycles;
  at_clamp_ -= old.at_clamp;
  reversals_ -= old.reversals;
  old = Bucket{};
  head_elapsed_s_ -= bucket_s;
}

bool TorqueChatterDetector::update(const TorqueChatterLimits& l, double torque_cmd_Nm, double clamp_Nm,
                                   double dt_s) noexcept {
  if (!l.enabled || !(clamp_Nm > 0.0) || !(dt_s > 0.0)) return false;
  const double bucket_s = l.window_s / static_cast<double>(kBuckets);
  // Bounded: a cycle longer than the whole window clears it in kBuckets steps.
  for (std::size_t i = 0; i < kBuckets && head_elapsed_s_ >= bucket_s; ++i) advance(bucket_s);
  if (head_elapsed_s_ >= bucket_s) head_elapsed_s_ = 0.0;

  Bucket& h = b_[head_];
  ++h.cycles;
  ++cycles_;
  const double level = (1.0 - l.clamp_band) * clamp_Nm;
  const int side = torque_cmd_Nm >= level ? 1 : (torque_cmd_Nm <= -level ? -1 : 0);
  if (side != 0) {
    ++h.at_clamp;
    ++at_clamp_;
    if (last_side_ != 0 && side != last_side_) {
      ++h.reversals;
      ++reversals_;
    }
    last_side_ = side;
  }
  head_elapsed_s_ += dt_s;
  if (filled_s_ < l.window_s) filled_s_ += dt_s;
  return reversals_ >= l.min_reversals &&
         static_cast<double>(at_clamp_) >= l.min_clamp_share * static_cast<double>(cycles_);
}

TorqueChatterState TorqueChatterDetector::state() const noexcept {
  TorqueChatterState s;
  s.clamp_share = cycles_ ? static_cast<double>(at_clamp_) / static_cast<double>(cycles_) : 0.0;
  s.reversals = reversals_;
  s.window_filled_s = filled_s_;
  return s;
}

}  // namespace rrf
