#include "trial/trial_filter.hpp"

#include <algorithm>
#include <cctype>

namespace rrf {

bool TrialFilter::empty() const noexcept {
  return rig.empty() && footwear.empty() && operator_name.empty() && tag.empty() && controller.empty() &&
         profile.empty() && since_utc.empty() && until_utc.empty();
}

bool matches(const TrialSummary& t, const TrialFilter& f) {
  const auto same = [](const std::string& want, const std::string& have) { return want.empty() || want == have; };
  if (!f.rig.empty() && f.rig != t.rig_id && f.rig != t.rig_name) return false;
  if (!same(f.footwear, t.footwear_id) || !same(f.operator_name, t.operator_name) ||
      !same(f.controller, t.controller) || !same(f.profile, t.profile_name))
    return false;
  if (!f.tag.empty() && std::find(t.tags.begin(), t.tags.end(), f.tag) == t.tags.end()) return false;
  // ISO 8601 UTC text sorts as time does. A bare date as the upper bound means its whole day.
  if (!f.since_utc.empty() && t.started_utc < f.since_utc) return false;
  if (!f.until_utc.empty()) {
    const std::string until = f.until_utc.size() == 10 ? f.until_utc + "T99" : f.until_utc;
    if (t.started_utc > until) return false;
  }
  return true;
}

std::string utcDateProblem(std::string_view s) {
  const auto digits = [&](std::size_t from, std::size_t n) {
    if (s.size() < from + n) return false;
    for (std::size_t i = from; i < from + n; ++i)
      if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
    return true;
  };
  const bool date = s.size() >= 10 && digits(0, 4) && s[4] == '-' && digits(5, 2) && s[7] == '-' && digits(8, 2);
  if (!date) return "not a date: write YYYY-MM-DD (UTC), e.g. 2026-01-31";
  if (s.size() == 10) return {};
  if (s[10] != 'T' || !digits(11, 2) || s.size() < 13)
    return "after the date comes T and the UTC time, e.g. 2026-01-31T14:05:00Z";
  return {};
}

}  // namespace rrf
