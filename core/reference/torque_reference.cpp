#include "reference/torque_reference.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rrf {

HalfSineContactTorque::HalfSineContactTorque(double period_s, std::vector<Phase> phases, double peak_Nm)
    : period_s_(period_s), phases_(std::move(phases)), peak_Nm_(peak_Nm) {
  if (!(std::isfinite(period_s) && period_s > 0.0))
    throw std::invalid_argument("torque reference: period must be > 0 s");
  for (const auto& p : phases_)
    if (!(p.start_s >= 0.0 && p.end_s > p.start_s && p.end_s <= period_s))
      throw std::invalid_argument("torque reference: a contact phase lies outside the cycle");
  if (!std::isfinite(peak_Nm)) throw std::invalid_argument("torque reference: peak must be finite");
}

double HalfSineContactTorque::torqueAtNm(double t_s) const noexcept {
  double tc = std::fmod(t_s, period_s_);
  if (tc < 0.0) tc += period_s_;
  for (const auto& p : phases_)
    if (tc >= p.start_s && tc < p.end_s)
      return -peak_Nm_ * std::sin(std::numbers::pi * (tc - p.start_s) / (p.end_s - p.start_s));
  return 0.0;
}

std::vector<HalfSineContactTorque::Phase> contactPhases(const std::vector<double>& time_s,
                                                        const std::vector<bool>& contact, double period_s) {
  std::vector<HalfSineContactTorque::Phase> out;
  const std::size_t n = std::min(time_s.size(), contact.size());
  std::size_t i = 0;
  while (i < n) {
    if (!contact[i]) {
      ++i;
      continue;
    }
    const double start = time_s[i];
    while (i < n && contact[i]) ++i;
    out.push_back({start, i < n ? time_s[i] : period_s});
  }
  return out;
}

}  // namespace rrf
