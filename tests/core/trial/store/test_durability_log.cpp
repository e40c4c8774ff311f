#include "trial/store/durability_log.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "footwear/cycle_fields.hpp"
#include "store_test_support.hpp"

namespace rrf {
namespace {

using test::RawDb;
using test::TempDir;

CycleMetrics cycleNo(std::uint64_t k) {
  CycleMetrics m;
  m.index = k;
  m.start_s = 1.728 + 0.864 * static_cast<double>(k);
  m.end_s = m.start_s + 0.864;
  m.samples = 864;
  for (Joint j : kAllJoints) {
    JointCycleMetrics& jm = m.joints[jointIndex(j)];
    jm.present = 1;
    double v = 1.0 + static_cast<double>(k) + (j == Joint::Mtp ? 0.5 : 0.0);
    for (const CycleField& f : kCycleFields) jm.*(f.member) = (v *= 1.1);
    jm.speed_limited_samples = static_cast<std::uint32_t>(k);
  }
  m.joints[jointIndex(Joint::Ankle)].bending_stiffness_Nm_per_rad = std::nan("");  // not determinable
  return m;
}

std::vector<StoredCycle> cycles(std::uint64_t from, std::uint64_t to, std::int64_t segment) {
  std::vector<StoredCycle> v;
  for (std::uint64_t k = from; k < to; ++k)
    v.push_back(StoredCycle{cycleNo(k), segment, k % 3 == 0 ? kCycleOutlier : 0u, k < 2});
  return v;
}

struct Workspace {
  TempDir dir;
  std::filesystem::path file = dir / "ws.rrfw";
  TrialStore store = TrialStore::open(file);
  DurabilityLog log = DurabilityLog::open(file);
};

DurabilityRun someRun() {
  DurabilityRun r;
  r.name = "10k cycles";
  r.footwear_id = "shoe-'A'; DROP TABLE trials; --";
  r.operator_name = "M. Nguyen";
  r.planned_cycles = 10000;
  r.stride_s = 0.864;
  r.protocol_json = R"({"name":"10k cycles"})";
  r.setup_json = R"({"args":[]})";
  return r;
}

TEST(DurabilityLog, StoresARunItsSegmentsCyclesAndNoticesAndReadsThemBackExactly) {
  Workspace w;
  const std::int64_t run = w.log.createRun(someRun());
  const TrialId t = w.store.beginTrial(TrialMeta{});
  EXPECT_EQ(w.log.beginSegment(run, t, 0), 0);
  const auto in = cycles(0, 5, 0);
  w.log.appendCycles(run, in.data(), in.size());
  w.log.addNotice(run, DurabilityNotice{3, {}, NoticeKind::Detection, "MTP bending stiffness down 10 %", R"({"x":1})"});
  EXPECT_EQ(w.log.cyclesDone(run), 5u);

  const DurabilityRun r = w.log.run(run);
  EXPECT_EQ(r.footwear_id, "shoe-'A'; DROP TABLE trials; --");  // data, not SQL
  EXPECT_EQ(r.status, RunStatus::Running);
  EXPECT_EQ(r.cycles_done, 5u);
  EXPECT_EQ(r.run_uid.rfind("run-", 0), 0u);
  const auto out = w.log.cycles(run);
  ASSERT_EQ(out.size(), 5u);
  for (std::size_t k = 0; k < out.size(); ++k) {
    EXPECT_EQ(out[k].metrics.index, in[k].metrics.index);
    EXPECT_EQ(out[k].flags, in[k].flags);
    EXPECT_EQ(out[k].raw_kept, in[k].raw_kept);
    EXPECT_EQ(out[k].metrics.start_s, in[k].metrics.start_s);
    for (Joint j : kAllJoints) {
      const auto& a = out[k].metrics.joints[jointIndex(j)];
      const auto& b = in[k].metrics.joints[jointIndex(j)];
      EXPECT_EQ(a.present, b.present);
      EXPECT_EQ(a.speed_limited_samples, b.speed_limited_samples);
      for (const CycleField& f : kCycleFields) {
        if (std::isnan(b.*(f.member)))
          EXPECT_TRUE(std::isnan(a.*(f.member))) << f.name;
        else
          EXPECT_EQ(a.*(f.member), b.*(f.member)) << f.name;  // REAL keeps a double bit for bit
      }
    }
  }
  const auto n = w.log.notices(run);
  ASSERT_EQ(n.size(), 1u);
  EXPECT_EQ(n[0].kind, NoticeKind::Detection);
  EXPECT_EQ(n[0].cycle, 3u);
  EXPECT_EQ(n[0].data_json, R"({"x":1})");
  EXPECT_FALSE(n[0].utc.empty());
  const auto seg = w.log.segments(run);
  ASSERT_EQ(seg.size(), 1u);
  EXPECT_EQ(seg[0].trial, t);
  // A range of cycles.
  const auto mid = w.log.cycles(run, 1, 3);
  ASSERT_EQ(mid.size(), 2u);
  EXPECT_EQ(mid[0].metrics.index, 1u);
  EXPECT_EQ(mid[1].metrics.joints[1].speed_limited_samples, 2u);
}

TEST(DurabilityLog, CyclesMustContinueTheRunWithoutGapOrRepeat) {
  Workspace w;
  const std::int64_t run = w.log.createRun(someRun());
  const auto a = cycles(0, 3, 0);
  w.log.appendCycles(run, a.data(), a.size());
  const auto gap = cycles(4, 5, 0);
  EXPECT_THROW(w.log.appendCycles(run, gap.data(), gap.size()), TrialStoreError);
  const auto again = cycles(2, 4, 0);
  EXPECT_THROW(w.log.appendCycles(run, again.data(), again.size()), TrialStoreError);
  EXPECT_EQ(w.log.cyclesDone(run), 3u) << "a refused batch leaves nothing behind";
  const auto next = cycles(3, 6, 1);
  w.log.appendCycles(run, next.data(), next.size());
  EXPECT_EQ(w.log.cyclesDone(run), 6u);
}

TEST(DurabilityLog, ARunLeftRunningByADeadProcessReadsInterruptedOnTheNextOpen) {
  TempDir dir;
  const auto file = dir / "ws.rrfw";
  std::int64_t run = 0;
  {
    TrialStore store = TrialStore::open(file);
    DurabilityLog log = DurabilityLog::open(file);
    run = log.createRun(someRun());
    const auto c = cycles(0, 4, 0);
    log.appendCycles(run, c.data(), c.size());
  }  // no status set: as if the process had died
  TrialStore store = TrialStore::open(file);
  DurabilityLog log = DurabilityLog::open(file);
  const DurabilityRun r = log.run(run);
  EXPECT_EQ(r.status, RunStatus::Interrupted);
  EXPECT_NE(r.status_reason.find("resume it from its last complete cycle"), std::string::npos) << r.status_reason;
  EXPECT_EQ(r.cycles_done, 4u);
}

TEST(DurabilityLog, DeletingASegmentsTrialKeepsTheRunsFigures) {
  Workspace w;
  const std::int64_t run = w.log.createRun(someRun());
  const TrialId t = w.store.beginTrial(TrialMeta{});
  w.store.finishTrial(t);
  w.log.beginSegment(run, t, 0);
  const auto c = cycles(0, 3, 0);
  w.log.appendCycles(run, c.data(), c.size());
  w.store.deleteTrial(t);
  EXPECT_EQ(w.log.cyclesDone(run), 3u);
  const auto seg = w.log.segments(run);
  ASSERT_EQ(seg.size(), 1u);
  EXPECT_FALSE(seg[0].trial.has_value());
}

TEST(DurabilityLog, StatusChangesAndUnknownRunsAreNamed) {
  Workspace w;
  const std::int64_t run = w.log.createRun(someRun());
  w.log.setStatus(run, RunStatus::Paused, "check the upper");
  EXPECT_EQ(w.log.run(run).status, RunStatus::Paused);
  EXPECT_EQ(w.log.run(run).status_reason, "check the upper");
  EXPECT_EQ(w.log.listRuns().size(), 1u);
  try {
    w.log.run(99);
    FAIL();
  } catch (const TrialStoreError& e) {
    EXPECT_EQ(e.kind(), TrialStoreError::Kind::NotFound);
    EXPECT_NE(std::string(e.what()).find("no durability run 99"), std::string::npos) << e.what();
  }
  EXPECT_THROW(w.log.setStatus(99, RunStatus::Stopped), TrialStoreError);
}

TEST(DurabilityLog, TheJointTableHasOneColumnPerCycleFieldInOrder) {
  Workspace w;
  RawDb raw(w.file, SQLITE_OPEN_READONLY);
  std::string expected = "run_id,cycle,joint,present";
  for (const CycleField& f : kCycleFields) expected += std::string(",") + f.name;
  expected += ",speed_limited_samples";
  EXPECT_EQ(raw.value("SELECT group_concat(name, ',') FROM pragma_table_info('durability_cycle_joints')"), expected);
}

}  // namespace
}  // namespace rrf
