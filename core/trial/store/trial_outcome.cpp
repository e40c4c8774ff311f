#include "trial/store/trial_outcome.hpp"

#include <cstdio>

#include "engine/io_fault.hpp"

namespace rrf {

std::string_view trialOutcomeName(TrialOutcome o) noexcept {
  switch (o) {
    case TrialOutcome::Unknown:
      return "";
    case TrialOutcome::Completed:
      return "completed";
    case TrialOutcome::Stopped:
      return "stopped";
    case TrialOutcome::EStop:
      return "e-stop";
    case TrialOutcome::Trip:
      return "trip";
    case TrialOutcome::Quit:
      return "quit";
    case TrialOutcome::Incomplete:
      return "incomplete";
  }
  return "";
}

std::optional<TrialOutcome> parseTrialOutcome(std::string_view code) noexcept {
  for (TrialOutcome o : {TrialOutcome::Unknown, TrialOutcome::Completed, TrialOutcome::Stopped, TrialOutcome::EStop,
                         TrialOutcome::Trip, TrialOutcome::Quit, TrialOutcome::Incomplete})
    if (code == trialOutcomeName(o)) return o;
  return std::nullopt;
}

std::string describeTrialEnd(const TrialEnd& end) {
  switch (end.outcome) {
    case TrialOutcome::Unknown:
      return "recording";
    case TrialOutcome::Completed:
      return "completed";
    case TrialOutcome::Stopped:
      return "stopped by the operator";
    case TrialOutcome::EStop:
      return end.reason.empty() ? "E-stop" : "E-stop: " + end.reason;
    case TrialOutcome::Trip:
      return end.reason.empty() ? "trip: " + std::string(tripName(end.trip_cause)) : "trip: " + end.reason;
    case TrialOutcome::Quit:
      return "quit (the workbench was closed during the trial)";
    case TrialOutcome::Incomplete:
      return end.reason.empty() ? "incomplete" : "incomplete: " + end.reason;
  }
  return "?";
}

std::string tripReasonText(const TripRecord& t) {
  char where[96];
  std::snprintf(where, sizeof where, " on the %s at t = %.3f s (cycle %llu)", std::string(jointName(t.joint)).c_str(),
                t.t_s, static_cast<unsigned long long>(t.cycle));
  std::string s = std::string(tripName(t.cause)) + where;
  if (t.cause == TripCause::IoFault && t.detail != 0) s += ": " + describeIoFault(t.detail);
  return s;
}

void TrialEndTracker::observe(const EngineEvent& e) noexcept {
  if (e.kind == EventKind::Trip) {
    if (!trip_) trip_ = e.trip;
  } else if (e.kind == EventKind::StateChanged && static_cast<EngineState>(e.a) == EngineState::Stopping && !trip_) {
    stop_commanded_ = true;
  }
}

TrialEnd TrialEndTracker::conclude(TrialOutcome otherwise) const {
  TrialEnd end;
  if (trip_) {
    end.outcome = trip_->cause == TripCause::EStop ? TrialOutcome::EStop : TrialOutcome::Trip;
    end.trip_cause = trip_->cause;
    end.reason = tripReasonText(*trip_);
    return end;
  }
  end.outcome = otherwise;
  return end;
}

}  // namespace rrf
