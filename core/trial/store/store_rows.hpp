#pragma once
// Internal to the trial store: what the workspace (sqlite_backend.cpp) and lab store (pg_backend.cpp)
// backends share in turning their rows into trials and events. The two schemas store the same codes
// the same way (README.md): integers keep the bit pattern of unsigned values, a trip cause is a code
// tripName knows, and a value no build wrote is corruption, reported through the backend's fail.
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

#include "trial/store/store_backend.hpp"
#include "trial/store/trial_outcome.hpp"

namespace rrf::store_detail {

inline std::string trialName(TrialId id) { return "trial " + std::to_string(id.value); }

inline std::int64_t asInt(std::uint64_t v) noexcept { return static_cast<std::int64_t>(v); }  // bit pattern kept
inline std::uint64_t asUint(std::int64_t v) noexcept { return static_cast<std::uint64_t>(v); }

// A trip cause this build can name (tripName knows it): new causes are accepted as soon as the engine
// names them, a code no build wrote is corruption.
inline bool knownTripCause(std::int64_t v) noexcept {
  return v >= 0 && v <= 0xff && std::string_view(tripName(static_cast<TripCause>(v))) != "?";
}

// A trials row's status column.
inline TrialStatus parseStatus(const StoreBackend& store, const std::string& s) {
  if (s == "recording") return TrialStatus::Recording;
  if (s == "complete") return TrialStatus::Complete;
  if (s != "incomplete") store.fail(TrialStoreError::Kind::Corrupt, "unknown trial status '" + s + "'");
  return TrialStatus::Incomplete;
}

// A trials row's outcome, outcome_trip_cause and outcome_reason columns.
inline TrialEnd trialEnd(const StoreBackend& store, const std::string& outcome, std::int64_t trip_cause,
                         std::string reason) {
  TrialEnd e;
  const auto o = parseTrialOutcome(outcome);
  if (!o) store.fail(TrialStoreError::Kind::Corrupt, "unknown trial outcome '" + outcome + "'");
  e.outcome = *o;
  e.trip_cause = static_cast<TripCause>(trip_cause & 0xff);
  e.reason = std::move(reason);
  return e;
}

// An events row read as (cycle, t_s, kind, joint, a, value_si, trip_cause, trip_cycle, trip_t_s,
// trip_joint, trip_value_si, trip_limit_si): int64(col) and real(col) read its columns; what names
// the reading in the message of a code out of range.
template <class Int64, class Real>
EngineEvent eventFromRow(const StoreBackend& store, const Int64& int64, const Real& real, const std::string& what) {
  using Kind = TrialStoreError::Kind;
  const auto code = [&](int col, std::int64_t max) {
    const std::int64_t v = int64(col);
    if (v < 0 || v > max) store.fail(Kind::Corrupt, what + ": code " + std::to_string(v) + " out of range");
    return v;
  };
  EngineEvent e;
  e.cycle = asUint(int64(0));
  e.t_s = real(1);
  e.kind = static_cast<EventKind>(code(2, static_cast<std::int64_t>(EventKind::OverrunsDropped)));
  e.joint = static_cast<Joint>(code(3, static_cast<std::int64_t>(kJointCount) - 1));
  e.a = static_cast<std::uint32_t>(code(4, 0xffffffffLL));
  e.value = real(5);
  if (!knownTripCause(int64(6)))
    store.fail(Kind::Corrupt, what + ": trip cause " + std::to_string(int64(6)) + " is not one this build knows");
  e.trip.cause = static_cast<TripCause>(int64(6));
  e.trip.cycle = asUint(int64(7));
  e.trip.t_s = real(8);
  e.trip.joint = static_cast<Joint>(code(9, static_cast<std::int64_t>(kJointCount) - 1));
  e.trip.value = real(10);
  e.trip.limit = real(11);
  // A trip's I/O fault code travels in `a` (engine_types.hpp), which both schemas store.
  if (e.kind == EventKind::Trip) e.trip.detail = e.a;
  return e;
}

}  // namespace rrf::store_detail
