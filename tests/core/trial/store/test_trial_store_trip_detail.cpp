// A trip stored with a trial keeps its reason: the I/O fault code (kind + EMCY code or node id) of an
// IoFault trip survives the workspace, so a reloaded trial still says "drive emergency 0x2310 ...".
#include <gtest/gtest.h>

#include <filesystem>

#include "engine/io_fault.hpp"
#include "trial/store/trial_store.hpp"

namespace rrf {
namespace {

TEST(TrialStoreTripDetail, AnIoFaultTripKeepsItsDecodedReason) {
  const auto dir = std::filesystem::temp_directory_path() / "rrf_store_trip_detail";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto file = dir / "w.rrfw";
  const std::uint32_t detail = packIoFault(IoFaultKind::Emergency, 0x2310);
  TrialId id;
  {
    TrialStore store = TrialStore::open(file);
    TrialMeta meta;
    meta.controller = "pid";
    meta.mode = "position";
    id = store.beginTrial(meta);
    EngineEvent e;
    e.kind = EventKind::Trip;
    e.cycle = 77;
    e.trip = TripRecord{TripCause::IoFault, 77, 0.077, Joint::Mtp, 0.0, 0.0};
    e.trip.detail = detail;
    e.a = detail;  // as the engine emits it (engine_types.hpp: Trip)
    store.appendEvents(id, &e, 1);
    store.finishTrial(id);
  }
  TrialStore store = TrialStore::open(file);
  const auto events = store.loadEvents(id);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].trip.cause, TripCause::IoFault);
  EXPECT_EQ(events[0].trip.detail, detail);
  EXPECT_NE(describeIoFault(events[0].trip.detail).find("0x2310"), std::string::npos);
}

}  // namespace
}  // namespace rrf
