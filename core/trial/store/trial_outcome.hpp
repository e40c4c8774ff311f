#pragma once
// How a trial ended, stored with it (workspace schema 2, README.md in this folder):
//
//   completed   it ran to its planned end and was stopped there (rrf-trial: after --duration)
//   stopped     the operator stopped it (Stop in the workbench)
//   e-stop      an E-stop ended it (a trip of cause TripCause::EStop)
//   trip        the supervisor tripped (any other cause); the cause and its description are kept
//   quit        the workbench was closed during the trial
//   incomplete  no end was recorded: the process died during the trial (the next open says so), or
//               the recording failed (disk full, I/O error) and the trial was abandoned
//
// A trial still recording has no outcome yet (TrialOutcome::Unknown, NULL in the file).
//
// TrialEndTracker decides the trip part from a trial's engine events (the first Trip event wins:
// a stop during which a trip or an E-stop happens ends faulted, so the trip is how it ended); the
// caller supplies what a trial without a trip counts as (rrf-trial: completed; the workbench: stopped,
// or quit when it stops the trial because it is closing).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "engine/engine_types.hpp"

namespace rrf {

enum class TrialOutcome : std::uint8_t { Unknown, Completed, Stopped, EStop, Trip, Quit, Incomplete };

// "" (Unknown) | "completed" | "stopped" | "e-stop" | "trip" | "quit" | "incomplete": the stored codes.
std::string_view trialOutcomeName(TrialOutcome o) noexcept;
// The stored code back; nothing for an unknown code (an empty one is Unknown).
std::optional<TrialOutcome> parseTrialOutcome(std::string_view code) noexcept;

struct TrialEnd {
  TrialOutcome outcome = TrialOutcome::Unknown;
  TripCause trip_cause = TripCause::None;  // EStop and Trip: the trip's cause
  std::string reason;                      // EStop / Trip: the trip described; Incomplete: why, when known
  friend bool operator==(const TrialEnd&, const TrialEnd&) = default;
};

// One line for people: "completed", "stopped by the operator", "E-stop", "trip: <reason>",
// "quit (the workbench was closed during the trial)", "incomplete: <reason>", "recording".
std::string describeTrialEnd(const TrialEnd& end);

// A trip described without the GUI's units: "<tripName> on the <joint> at t = 1.234 s (cycle 1234)",
// with the I/O fault's reason for an I/O fault. The workbench describes trips in its own units
// (panels/status_panel.hpp describeTrip) and stores that text instead.
std::string tripReasonText(const TripRecord& t);

// Watches one trial's events. observe() is real-time safe (no allocation, lock or I/O).
class TrialEndTracker {
 public:
  void reset() noexcept { *this = TrialEndTracker{}; }
  void observe(const EngineEvent& e) noexcept;
  // The first trip of the trial, if any.
  const std::optional<TripRecord>& firstTrip() const noexcept { return trip_; }
  // A stop was applied without a trip before it (the engine went Running -> Stopping on a command).
  bool stopCommanded() const noexcept { return stop_commanded_; }
  // The first trip decides (E-stop or trip, described by tripReasonText); without one, `otherwise`.
  TrialEnd conclude(TrialOutcome otherwise) const;

 private:
  std::optional<TripRecord> trip_;
  bool stop_commanded_ = false;
};

}  // namespace rrf
