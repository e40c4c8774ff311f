#pragma once
// Trials, events and batches for the lab store's tests (tests/labstore), and catching the store's errors.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "store_test_support.hpp"
#include "trial/store/crc32c.hpp"
#include "trial/store/store_backend.hpp"

namespace rrf::labtest {

using test::errorOf;

inline std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

// A trial's metadata with every text field set (distinct per n) and a uid of its own.
inline TrialMeta sampleMeta(int n, const std::string& tag_prefix = "tag") {
  TrialMeta m;
  const std::string s = std::to_string(n);
  m.started_utc = "2025-01-31T14:05:0" + std::to_string(n % 10) + ".123Z";
  m.controller = "pid";
  m.mode = "position";
  m.rate_hz = 1000.0;
  m.profile_name = "walk-" + s;
  m.profile_hash = "fnv1a64:00ff" + s;
  m.twin_params_json = "{\"mass\": 1.5}";
  m.drive_identity = "vendor X serial " + s;
  m.software_version = "rrf 1.2.3";
  m.operator_name = "Operator " + s;
  m.footwear_id = "shoe-" + s;
  m.notes = "notes " + s;
  m.config_json = "{\"gains\": [1, 2, 3]}";
  m.tags = {tag_prefix + "-a", tag_prefix + "-b"};
  char uid[40];
  std::snprintf(uid, sizeof uid, "tr-%032x", static_cast<unsigned>(n) * 2654435761U);
  m.trial_uid = uid;
  m.rig_id = "rig-" + s;
  m.rig_name = "Rig " + s;
  return m;
}

// Events whose doubles are every awkward value: NaN (two payloads and a negative one), -0.0,
// denormals, infinities, and cycles beyond INT64_MAX.
inline std::vector<EngineEvent> awkwardEvents() {
  std::vector<EngineEvent> out;
  const double nan_payload = std::bit_cast<double>(std::uint64_t{0x7ff8000000abcdefULL});
  const double neg_nan = std::bit_cast<double>(std::uint64_t{0xfff8000000000001ULL});
  const std::vector<double> values{std::numeric_limits<double>::quiet_NaN(),
                                   -0.0,
                                   std::numeric_limits<double>::denorm_min(),
                                   -std::numeric_limits<double>::denorm_min(),
                                   std::numeric_limits<double>::infinity(),
                                   -std::numeric_limits<double>::infinity(),
                                   nan_payload,
                                   neg_nan,
                                   1.0 / 3.0,
                                   std::numeric_limits<double>::max()};
  for (std::size_t i = 0; i < values.size(); ++i) {
    EngineEvent e;
    e.kind = i % 2 == 0 ? EventKind::Trip : EventKind::StateChanged;
    e.cycle = std::numeric_limits<std::uint64_t>::max() - i;
    e.t_s = values[i];
    e.joint = i % 2 == 0 ? Joint::Ankle : Joint::Mtp;
    e.a = i == 0 ? 0xffffffffU : static_cast<std::uint32_t>(i);
    e.value = values[(i + 1) % values.size()];
    e.trip.cause = i % 2 == 0 ? TripCause::TorqueLimit : TripCause::None;
    e.trip.cycle = 0x8000000000000000ULL + i;
    e.trip.t_s = values[(i + 2) % values.size()];
    e.trip.joint = Joint::Mtp;
    e.trip.value = values[(i + 3) % values.size()];
    e.trip.limit = values[(i + 4) % values.size()];
    if (e.kind == EventKind::Trip) e.trip.detail = e.a;
    out.push_back(e);
  }
  return out;
}

inline void expectSameEvents(const std::vector<EngineEvent>& got, const std::vector<EngineEvent>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    SCOPED_TRACE("event " + std::to_string(i));
    EXPECT_EQ(got[i].kind, want[i].kind);
    EXPECT_EQ(got[i].cycle, want[i].cycle);
    EXPECT_EQ(bits(got[i].t_s), bits(want[i].t_s));
    EXPECT_EQ(got[i].joint, want[i].joint);
    EXPECT_EQ(got[i].a, want[i].a);
    EXPECT_EQ(bits(got[i].value), bits(want[i].value));
    EXPECT_EQ(got[i].trip.cause, want[i].trip.cause);
    EXPECT_EQ(got[i].trip.cycle, want[i].trip.cycle);
    EXPECT_EQ(bits(got[i].trip.t_s), bits(want[i].trip.t_s));
    EXPECT_EQ(got[i].trip.joint, want[i].trip.joint);
    EXPECT_EQ(bits(got[i].trip.value), bits(want[i].trip.value));
    EXPECT_EQ(bits(got[i].trip.limit), bits(want[i].trip.limit));
    EXPECT_EQ(got[i].trip.detail, want[i].trip.detail);
  }
}

// Bytes that stand for an encoded batch (the backend stores them as given), with their CRC.
struct OwnedBatch {
  store_detail::BatchRecord rec;
  std::vector<std::uint8_t> bytes;
};

inline OwnedBatch sampleBatch(std::int64_t seq, std::size_t size) {
  OwnedBatch b;
  b.bytes.resize(size);
  for (std::size_t i = 0; i < size; ++i)
    b.bytes[i] = static_cast<std::uint8_t>((i * 131 + static_cast<std::size_t>(seq) * 7) & 0xff);
  if (size > 3) b.bytes[3] = 0;  // a NUL inside
  b.rec.seq = seq;
  b.rec.first_cycle = 0xfffffffffffff000ULL + static_cast<std::uint64_t>(seq) * 1000;
  b.rec.last_cycle = b.rec.first_cycle + 999;
  b.rec.first_t_s = static_cast<double>(seq);
  b.rec.last_t_s = static_cast<double>(seq) + 0.999;
  b.rec.sample_count = 1000;
  b.rec.crc32c = static_cast<std::int64_t>(crc32c(b.bytes));
  b.rec.data = b.bytes;
  return b;
}

}  // namespace rrf::labtest
