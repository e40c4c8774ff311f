#pragma once
// Which trials a list shows: by rig, footwear, operator, tag, controller, profile and date, as a lab
// store holding several rigs' trials is browsed. Every field left empty matches everything; text
// fields match exactly (case-sensitive), the rig by its id or its name.
#include <string>
#include <string_view>

#include "trial/store/trial_store.hpp"

namespace rrf {

struct TrialFilter {
  std::string rig;       // rig id or rig name
  std::string footwear;  // footwear_id
  std::string operator_name;
  std::string tag;         // one of the trial's tags
  std::string controller;  // "pid", "adaptive", ...
  std::string profile;     // profile_name
  std::string since_utc;   // started at or after: "2026-01-31" or a full ISO 8601 UTC time
  std::string until_utc;   // started before the end of: "2026-02-28" (the whole day) or a full time
  bool empty() const noexcept;
};

bool matches(const TrialSummary& t, const TrialFilter& f);

// "" when s is a date (YYYY-MM-DD) or an ISO 8601 UTC time as the store writes them; else what is wrong.
std::string utcDateProblem(std::string_view s);

}  // namespace rrf
