#pragma once
// Helpers for the trial store tests: a temporary folder, deterministic samples and events that use
// every channel (with NaN payloads, -0.0 and infinities), a trial's metadata, bitwise comparison, and
// raw SQLite access for building, inspecting and damaging workspaces the way another program (or an
// older build) would.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <stdlib.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "engine/engine_types.hpp"
#include "trial/store/trial_store.hpp"

namespace rrf::test {

class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "rrf-store-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const noexcept { return path_; }
  std::filesystem::path operator/(const char* name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// How a trial ended, in one expression.
inline TrialEnd endOf(TrialOutcome o, TripCause cause = TripCause::None, std::string reason = {}) {
  TrialEnd e;
  e.outcome = o;
  e.trip_cause = cause;
  e.reason = std::move(reason);
  return e;
}

inline double nanWithPayload(std::uint64_t payload, bool negative = false) {
  return std::bit_cast<double>((negative ? 0xfff0000000000000ull : 0x7ff0000000000000ull) |
                               (payload & 0x000fffffffffffffull) | 1ull);  // | 1: never infinity
}

inline bool sameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// A sample whose every channel depends on the cycle, with awkward values sprinkled in.
inline EngineSample syntheticSample(std::uint64_t cycle, double rate_hz = 1000.0) {
  EngineSample s;
  s.cycle = cycle;
  s.t_s = static_cast<double>(cycle) / rate_hz;
  s.state = static_cast<EngineState>(cycle % 5);
  s.mode = static_cast<ControlMode>(cycle % 3);
  s.wake_latency_ns = static_cast<std::int64_t>(cycle * 7919 % 100000) - 50000;
  s.compute_ns = static_cast<std::int64_t>(cycle * 104729 % 30000);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    AxisSample& a = s.axes[j];
    const double x = static_cast<double>(cycle) * 1e-3 + static_cast<double>(j);
    a.ref_angle_rad = 0.4 * std::sin(x);
    a.ref_velocity_rad_s = 0.4 * std::cos(x);
    a.ref_accel_rad_s2 = -0.4 * std::sin(x);
    a.torque_ref_Nm = 3.0 * std::sin(2.0 * x);
    a.joint_angle_rad = a.ref_angle_rad + 1e-3 * std::sin(37.0 * x);
    a.proximal_angle_rad = 3.1 * a.joint_angle_rad;
    a.motor_velocity_rad_s = 100.0 * std::cos(x);
    a.joint_torque_est_Nm = 2.0 * std::cos(3.0 * x);
    a.torque_cmd_Nm = 1.5 * std::sin(5.0 * x);
    a.speed_limit_motor_rad_s = 300.0;
    a.error_rad = a.joint_angle_rad - a.ref_angle_rad;
    a.estimates.psi = 0.01 * x;
    a.estimates.b = -0.0;
    a.estimates.H = 1e-310 * static_cast<double>(cycle % 7);  // subnormal
    a.estimates.theta = {std::sqrt(x), 1.0 / 3.0, -x};
    a.in_contact = static_cast<std::uint8_t>(cycle % 2);
    a.active = static_cast<ActiveLaw>((cycle + j) % 4);
    a.enabled = static_cast<std::uint8_t>(j == 0 ? 1 : cycle % 2);
    a.io_ok = static_cast<std::uint8_t>(cycle % 11 != 0);
  }
  if (cycle % 97 == 5) s.axes[0].torque_cmd_Nm = nanWithPayload(cycle, cycle % 2 == 0);
  if (cycle % 89 == 3) s.axes[1].error_rad = -std::numeric_limits<double>::infinity();
  if (cycle % 83 == 1) s.axes[1].estimates.psi = std::numeric_limits<double>::max();
  return s;
}

// SYNTHETIC samples (a ramp in trial time at 1 kHz, the engine running), not recorded on any rig: for
// tests that need a trial's length and count, not its signals.
inline std::vector<EngineSample> rampSamples(std::size_t n) {
  std::vector<EngineSample> s(n);
  for (std::size_t i = 0; i < n; ++i) {
    s[i].cycle = i;
    s[i].t_s = static_cast<double>(i) * 1e-3;
    s[i].state = EngineState::Running;
  }
  return s;
}

// Runs f and returns the TrialStoreError it throws (a failure when it throws none).
template <class F>
TrialStoreError errorOf(F&& f) {
  try {
    f();
  } catch (const TrialStoreError& e) {
    return e;
  }
  ADD_FAILURE() << "no TrialStoreError thrown";
  return TrialStoreError(TrialStoreError::Kind::Sql, "none");
}

inline std::vector<EngineSample> syntheticSamples(std::uint64_t first, std::size_t n, double rate_hz = 1000.0) {
  std::vector<EngineSample> v;
  v.reserve(n);
  for (std::size_t i = 0; i < n; ++i) v.push_back(syntheticSample(first + i, rate_hz));
  return v;
}

// A trial's metadata with every text field a recording sets, quotes in the notes and a repeated tag.
inline TrialMeta sampleMeta(const std::string& footwear = "shoe-A") {
  TrialMeta m;
  m.controller = "adaptive";
  m.mode = "hybrid";
  m.rate_hz = 1000.0;
  m.profile_name = "fukuchi2017_RBDS001_mean_cycle_ankle";
  m.profile_hash = "sha256:0123abcd";
  m.twin_params_json = R"({"ankle":{"n":6.0}})";
  m.operator_name = "M. Nguyen";
  m.footwear_id = footwear;
  m.notes = "first run; \"quotes\" and 'apostrophes' are data, not SQL";
  m.config_json = R"({"gains":"paper"})";
  m.tags = {"warmup", "paper", "warmup"};
  return m;
}

// Four events, one of each kind a trial records, with -0.0, a NaN payload, infinity, a denormal and
// the largest cycle.
inline std::vector<EngineEvent> someEvents() {
  std::vector<EngineEvent> ev(4);
  ev[0].kind = EventKind::StateChanged;
  ev[0].cycle = 0;
  ev[0].a = static_cast<std::uint32_t>(EngineState::Running);
  ev[1].kind = EventKind::ParamsApplied;
  ev[1].cycle = 1200;
  ev[1].t_s = 1.2;
  ev[1].joint = Joint::Mtp;
  ev[1].a = 3;
  ev[1].value = -0.0;  // a REAL column would read this back as +0.0
  ev[2].kind = EventKind::Trip;
  ev[2].cycle = 2345;
  ev[2].t_s = 2.345;
  ev[2].joint = Joint::Ankle;
  ev[2].trip = TripRecord{TripCause::TorqueLimit, 2345, 2.345, Joint::Ankle, nanWithPayload(0xbeef, true), 20.0};
  ev[3].kind = EventKind::OverrunsDropped;
  ev[3].cycle = std::numeric_limits<std::uint64_t>::max();
  ev[3].t_s = std::numeric_limits<double>::infinity();
  ev[3].a = 0xffffffffu;
  ev[3].value = 5e-324;
  return ev;
}

inline ::testing::AssertionResult sameBits(const EngineSample& a, const EngineSample& b) {
  const auto differ = [&](const char* what) {
    return ::testing::AssertionFailure() << "cycle " << a.cycle << ": " << what << " differs";
  };
  if (a.cycle != b.cycle) return differ("cycle");
  if (!sameBits(a.t_s, b.t_s)) return differ("t_s");
  if (a.state != b.state || a.mode != b.mode) return differ("state/mode");
  if (a.wake_latency_ns != b.wake_latency_ns || a.compute_ns != b.compute_ns) return differ("latency");
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const AxisSample& x = a.axes[j];
    const AxisSample& y = b.axes[j];
    const double dx[] = {
        x.ref_angle_rad,      x.ref_velocity_rad_s,   x.ref_accel_rad_s2,    x.torque_ref_Nm, x.joint_angle_rad,
        x.proximal_angle_rad, x.motor_velocity_rad_s, x.joint_torque_est_Nm, x.torque_cmd_Nm, x.speed_limit_motor_rad_s,
        x.error_rad,          x.estimates.psi,        x.estimates.b,         x.estimates.H,   x.estimates.theta[0],
        x.estimates.theta[1], x.estimates.theta[2]};
    const double dy[] = {
        y.ref_angle_rad,      y.ref_velocity_rad_s,   y.ref_accel_rad_s2,    y.torque_ref_Nm, y.joint_angle_rad,
        y.proximal_angle_rad, y.motor_velocity_rad_s, y.joint_torque_est_Nm, y.torque_cmd_Nm, y.speed_limit_motor_rad_s,
        y.error_rad,          y.estimates.psi,        y.estimates.b,         y.estimates.H,   y.estimates.theta[0],
        y.estimates.theta[1], y.estimates.theta[2]};
    for (std::size_t i = 0; i < std::size(dx); ++i)
      if (!sameBits(dx[i], dy[i])) return differ("an axis double");
    if (x.in_contact != y.in_contact || x.active != y.active || x.enabled != y.enabled || x.io_ok != y.io_ok)
      return differ("an axis flag");
  }
  return ::testing::AssertionSuccess();
}

inline ::testing::AssertionResult sameBits(const std::vector<EngineSample>& a, const std::vector<EngineSample>& b) {
  if (a.size() != b.size()) return ::testing::AssertionFailure() << a.size() << " vs " << b.size() << " samples";
  for (std::size_t i = 0; i < a.size(); ++i)
    if (auto r = sameBits(a[i], b[i]); !r) return r << " (sample " << i << ")";
  return ::testing::AssertionSuccess();
}

inline ::testing::AssertionResult sameBits(const EngineEvent& a, const EngineEvent& b) {
  if (a.kind != b.kind || a.cycle != b.cycle || !sameBits(a.t_s, b.t_s) || a.joint != b.joint || a.a != b.a ||
      !sameBits(a.value, b.value) || a.trip.cause != b.trip.cause || a.trip.cycle != b.trip.cycle ||
      !sameBits(a.trip.t_s, b.trip.t_s) || a.trip.joint != b.trip.joint || !sameBits(a.trip.value, b.trip.value) ||
      !sameBits(a.trip.limit, b.trip.limit))
    return ::testing::AssertionFailure() << "event at cycle " << a.cycle << " differs";
  return ::testing::AssertionSuccess();
}

inline std::vector<char> readBytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

inline void writeBytes(const std::filesystem::path& p, const std::vector<char>& bytes) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Files in a folder (to see that nothing was created beside a rejected file).
inline std::vector<std::string> listFolder(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Direct SQLite access, as another program would have (tests only; values are bound).
class RawDb {
 public:
  explicit RawDb(const std::filesystem::path& p, int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) {
    if (sqlite3_open_v2(p.string().c_str(), &db_, flags, nullptr) != SQLITE_OK)
      throw std::runtime_error(std::string("sqlite3_open_v2: ") + sqlite3_errmsg(db_));
  }
  ~RawDb() { sqlite3_close_v2(db_); }
  RawDb(const RawDb&) = delete;
  RawDb& operator=(const RawDb&) = delete;
  sqlite3* get() const noexcept { return db_; }

  // Fixed SQL without values.
  void exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err != nullptr ? err : "?";
      sqlite3_free(err);
      throw std::runtime_error("sqlite3_exec: " + msg + " in: " + sql);
    }
  }
  // The first column of every row, as text.
  std::vector<std::string> column(const std::string& sql) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK)
      throw std::runtime_error(std::string("prepare: ") + sqlite3_errmsg(db_));
    std::vector<std::string> out;
    while (sqlite3_step(st) == SQLITE_ROW) {
      const auto* t = sqlite3_column_text(st, 0);
      out.emplace_back(t != nullptr ? reinterpret_cast<const char*>(t) : "");
    }
    sqlite3_finalize(st);
    return out;
  }
  std::string value(const std::string& sql) {
    const auto c = column(sql);
    return c.empty() ? std::string() : c.front();
  }

 private:
  sqlite3* db_ = nullptr;
};

// Flips one byte in the middle of a sample batch's BLOB in a workspace file, below the store (its
// checksum must catch it).
inline void damageWorkspaceBatch(const std::filesystem::path& workspace, TrialId id, int seq) {
  RawDb raw(workspace);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(raw.get(),
                               "UPDATE sample_batches SET data = CAST(substr(data, 1, 200) || x'ff' || "
                               "substr(data, 202) AS BLOB) WHERE trial_id = ?1 AND seq = ?2 AND "
                               "substr(data, 201, 1) <> x'ff'",
                               -1, &st, nullptr),
            SQLITE_OK);
  sqlite3_bind_int64(st, 1, id.value);
  sqlite3_bind_int64(st, 2, seq);
  const int rc = sqlite3_step(st);
  sqlite3_finalize(st);
  ASSERT_EQ(rc, SQLITE_DONE);
  ASSERT_EQ(sqlite3_changes(raw.get()), 1) << "the byte was 0xff already: flip another";
}

}  // namespace rrf::test
