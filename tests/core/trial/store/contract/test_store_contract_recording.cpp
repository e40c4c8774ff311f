// TrialStore's contract on every backend (store_contract.hpp): samples and events read back bit for
// bit, batches of at most one second, the trial list's summaries, metadata, notes and tags, only
// recording trials take samples, closing keeps an open trial as incomplete, a moved store records on,
// two threads record two trials.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <thread>

#include "../store_test_support.hpp"
#include "store_contract.hpp"
#include "trial/store/trial_store.hpp"

namespace rrf::test {
namespace {

using Kind = TrialStoreError::Kind;

TEST_P(StoreContract, SamplesAndEventsRoundTripBitExact) {
  const std::string file = location();
  const auto samples = syntheticSamples(0, 2600);
  const auto events = someEvents();
  TrialId id;
  {
    auto store = TrialStore::open(file);
    id = store.beginTrial(sampleMeta());
    // Uneven chunks, as a sample hub delivers them.
    std::size_t i = 0;
    for (std::size_t chunk = 1; i < samples.size(); chunk = chunk % 37 + 1) {
      const std::size_t n = std::min(chunk, samples.size() - i);
      store.appendSamples(id, samples.data() + i, n);
      i += n;
    }
    store.appendEvents(id, events.data(), 2);
    store.appendEvents(id, events.data() + 2, events.size() - 2);
    store.finishTrial(id);
    EXPECT_TRUE(test::sameBits(store.loadSamples(id), samples));
  }
  auto store = TrialStore::open(file);
  EXPECT_TRUE(test::sameBits(store.loadSamples(id), samples));
  const auto back = store.loadEvents(id);
  ASSERT_EQ(back.size(), events.size());
  for (std::size_t k = 0; k < events.size(); ++k) EXPECT_TRUE(test::sameBits(back[k], events[k])) << k;
  const TrialMeta m = store.meta(id);
  EXPECT_EQ(m.status, TrialStatus::Complete);
  EXPECT_FALSE(m.ended_utc.empty());
}

TEST_P(StoreContract, BatchesHoldAtMostOneSecondOfSamples) {
  const std::string file = location();
  auto store = TrialStore::open(file);
  // A second reader beside the writer (the workspace file: WAL; the lab store: another session).
  const auto batches = [&](TrialId id) {
    return column("SELECT sample_count FROM sample_batches WHERE trial_id = " + std::to_string(id.value) +
                  " ORDER BY seq");
  };

  const TrialId a = store.beginTrial(sampleMeta());  // 1 kHz: 1000 samples per batch
  const auto s = syntheticSamples(0, 2500);
  store.appendSamples(a, s.data(), s.size());
  EXPECT_EQ(batches(a), (std::vector<std::string>{"1000", "1000"}));  // 500 still buffered
  EXPECT_EQ(store.listTrials().at(0).sample_count, 2000u);
  store.flush(a);
  EXPECT_EQ(batches(a), (std::vector<std::string>{"1000", "1000", "500"}));

  TrialMeta slow = sampleMeta();
  slow.rate_hz = 200.0;  // 200 samples per batch
  const TrialId b = store.beginTrial(slow);
  const auto s2 = syntheticSamples(0, 450, 200.0);
  store.appendSamples(b, s2.data(), s2.size());
  EXPECT_EQ(batches(b), (std::vector<std::string>{"200", "200"}));

  // Gaps in trial time (dropped samples) close a batch before it spans a second.
  const TrialId c = store.beginTrial(sampleMeta());
  std::vector<EngineSample> gappy = syntheticSamples(0, 10);
  for (std::size_t i = 0; i < gappy.size(); ++i) gappy[i].t_s = 0.3 * static_cast<double>(i);
  store.appendSamples(c, gappy.data(), gappy.size());
  store.finishTrial(c);
  EXPECT_EQ(batches(c), (std::vector<std::string>{"4", "4", "2"}));  // 0-0.9 s, 1.2-2.1 s, 2.4-2.7 s
}

TEST_P(StoreContract, ListsTrialsWithSummaries) {
  const std::string file = location();
  {
    auto store = TrialStore::open(file);
    const TrialId a = store.beginTrial(sampleMeta("shoe-A"));
    const auto s = syntheticSamples(0, 1500);
    store.appendSamples(a, s.data(), s.size());
    const auto ev = someEvents();
    store.appendEvents(a, ev.data(), 3);
    store.finishTrial(a);

    TrialMeta pid = sampleMeta("shoe-B");
    pid.controller = "pid";
    pid.tags = {};
    store.beginTrial(pid);  // left unfinished: 'incomplete' once the store closes

    TrialMeta c = sampleMeta("shoe-C");
    c.rate_hz = 500.0;
    const TrialId cid = store.beginTrial(c);
    const auto s3 = syntheticSamples(0, 750, 500.0);
    store.appendSamples(cid, s3.data(), s3.size());
    store.finishTrial(cid);
  }
  auto store = TrialStore::open(file);
  const auto list = store.listTrials();
  ASSERT_EQ(list.size(), 3u);
  EXPECT_LT(list[0].id, list[1].id);
  EXPECT_LT(list[1].id, list[2].id);

  EXPECT_EQ(list[0].status, TrialStatus::Complete);
  EXPECT_EQ(list[0].controller, "adaptive");
  EXPECT_EQ(list[0].mode, "hybrid");
  EXPECT_EQ(list[0].footwear_id, "shoe-A");
  EXPECT_EQ(list[0].operator_name, "M. Nguyen");
  EXPECT_EQ(list[0].profile_name, "fukuchi2017_RBDS001_mean_cycle_ankle");
  EXPECT_EQ(list[0].rate_hz, 1000.0);
  EXPECT_EQ(list[0].tags, (std::vector<std::string>{"paper", "warmup"}));
  EXPECT_EQ(list[0].sample_count, 1500u);
  EXPECT_DOUBLE_EQ(list[0].last_t_s, 1.499);
  EXPECT_EQ(list[0].event_count, 3u);
  EXPECT_FALSE(list[0].started_utc.empty());
  EXPECT_FALSE(list[0].ended_utc.empty());

  EXPECT_EQ(list[1].status, TrialStatus::Incomplete);
  EXPECT_EQ(list[1].controller, "pid");
  EXPECT_TRUE(list[1].tags.empty());
  EXPECT_EQ(list[1].sample_count, 0u);
  EXPECT_TRUE(std::isnan(list[1].last_t_s));
  EXPECT_EQ(list[1].event_count, 0u);

  EXPECT_EQ(list[2].sample_count, 750u);
  EXPECT_DOUBLE_EQ(list[2].last_t_s, 1.498);
  EXPECT_EQ(trialStatusName(list[2].status), "complete");
}

TEST_P(StoreContract, MetaNotesAndTags) {
  auto store = TrialStore::open(location());
  TrialMeta in = sampleMeta();
  in.started_utc = "2025-03-01T09:30:00.000Z";
  in.drive_identity = "sim-drive 0.1";
  const TrialId id = store.beginTrial(in);
  TrialMeta m = store.meta(id);
  EXPECT_EQ(m.started_utc, in.started_utc);
  EXPECT_TRUE(m.ended_utc.empty());
  EXPECT_EQ(m.status, TrialStatus::Recording);
  EXPECT_EQ(m.controller, in.controller);
  EXPECT_EQ(m.mode, in.mode);
  EXPECT_EQ(m.rate_hz, in.rate_hz);
  EXPECT_EQ(m.profile_name, in.profile_name);
  EXPECT_EQ(m.profile_hash, in.profile_hash);
  EXPECT_EQ(m.twin_params_json, in.twin_params_json);
  EXPECT_EQ(m.drive_identity, in.drive_identity);
  EXPECT_FALSE(m.software_version.empty());  // this build's, filled in
  EXPECT_EQ(m.operator_name, in.operator_name);
  EXPECT_EQ(m.footwear_id, in.footwear_id);
  EXPECT_EQ(m.notes, in.notes);
  EXPECT_EQ(m.config_json, in.config_json);
  EXPECT_EQ(m.tags, (std::vector<std::string>{"paper", "warmup"}));

  store.setNotes(id, "heel strike looked late; re-run");
  store.setTags(id, {"rerun", "ankle", "rerun"});
  m = store.meta(id);
  EXPECT_EQ(m.notes, "heel strike looked late; re-run");
  EXPECT_EQ(m.tags, (std::vector<std::string>{"ankle", "rerun"}));
  store.setTags(id, {});
  EXPECT_TRUE(store.meta(id).tags.empty());

  const TrialId missing{id.value + 100};
  EXPECT_EQ(errorOf([&] { store.meta(missing); }).kind(), TrialStoreError::Kind::NotFound);
  EXPECT_EQ(errorOf([&] { store.loadSamples(missing); }).kind(), TrialStoreError::Kind::NotFound);
  EXPECT_EQ(errorOf([&] { store.loadEvents(missing); }).kind(), TrialStoreError::Kind::NotFound);
  EXPECT_EQ(errorOf([&] { store.setNotes(missing, "x"); }).kind(), TrialStoreError::Kind::NotFound);
  EXPECT_EQ(errorOf([&] { store.setTags(missing, {"x"}); }).kind(), TrialStoreError::Kind::NotFound);

  TrialMeta bad = sampleMeta();
  bad.rate_hz = 0.0;
  EXPECT_EQ(errorOf([&] { store.beginTrial(bad); }).kind(), TrialStoreError::Kind::InvalidArgument);
}

// What a sync uses to update a lab store copy's tags without touching its 'golden'.
TEST_P(StoreContract, SetTagsExceptLeavesTheNamedTagAsItWas) {
  auto store = TrialStore::open(location());
  const TrialId id = store.beginTrial(sampleMeta());
  store.setTagsExcept(id, {"wet", "golden"}, "golden");  // absent: stays absent, whatever `tags` says
  EXPECT_EQ(store.meta(id).tags, (std::vector<std::string>{"wet"}));
  store.setTags(id, {"golden", "wet"});
  store.setTagsExcept(id, {"dry", "dry"}, "golden");  // present: stays
  EXPECT_EQ(store.meta(id).tags, (std::vector<std::string>{"dry", "golden"}));
  store.setTagsExcept(id, {}, "golden");
  EXPECT_EQ(store.meta(id).tags, (std::vector<std::string>{"golden"}));
  EXPECT_EQ(errorOf([&] { store.setTagsExcept(id, {"x"}, ""); }).kind(), TrialStoreError::Kind::InvalidArgument);
  EXPECT_EQ(errorOf([&] { store.setTagsExcept(TrialId{id.value + 100}, {"x"}, "golden"); }).kind(),
            TrialStoreError::Kind::NotFound);
  EXPECT_EQ(store.meta(id).tags, (std::vector<std::string>{"golden"}));
}

TEST_P(StoreContract, OnlyRecordingTrialsTakeSamplesAndEvents) {
  auto store = TrialStore::open(location());
  const TrialId id = store.beginTrial(sampleMeta());
  store.finishTrial(id);
  const auto s = syntheticSamples(0, 1);
  EXPECT_THROW(store.appendSamples(id, s.data(), 1), TrialStoreError);
  const auto ev = someEvents();
  EXPECT_THROW(store.appendEvents(id, ev.data(), 1), TrialStoreError);
  EXPECT_THROW(store.finishTrial(id), TrialStoreError);
  EXPECT_THROW(store.appendSamples(TrialId{999}, s.data(), 1), TrialStoreError);
}

TEST_P(StoreContract, ClosingWithATrialOpenKeepsItsSamplesAsIncomplete) {
  const std::string file = location();
  const auto s = syntheticSamples(0, 1234);
  TrialId id;
  {
    auto store = TrialStore::open(file);
    id = store.beginTrial(sampleMeta());
    store.appendSamples(id, s.data(), s.size());
  }  // never finished: the destructor writes the buffered 234 and marks it incomplete
  auto store = TrialStore::open(file);
  EXPECT_EQ(store.meta(id).status, TrialStatus::Incomplete);
  EXPECT_TRUE(test::sameBits(store.loadSamples(id), s));
}

TEST_P(StoreContract, MovedStoreKeepsRecording) {
  auto a = TrialStore::open(location());
  const TrialId id = a.beginTrial(sampleMeta());
  TrialStore b = std::move(a);
  const auto s = syntheticSamples(0, 10);
  b.appendSamples(id, s.data(), s.size());
  b.finishTrial(id);
  EXPECT_EQ(b.loadSamples(id).size(), 10u);
}

TEST_P(StoreContract, TwoThreadsRecordTwoTrials) {
  auto store = TrialStore::open(location());
  const TrialId ids[2] = {store.beginTrial(sampleMeta("left")), store.beginTrial(sampleMeta("right"))};
  const auto s = syntheticSamples(0, 3000);
  std::thread threads[2];
  for (int t = 0; t < 2; ++t)
    threads[t] = std::thread([&, t] {
      for (std::size_t i = 0; i < s.size(); i += 50) store.appendSamples(ids[t], s.data() + i, 50);
      store.finishTrial(ids[t]);
    });
  for (auto& th : threads) th.join();
  for (const TrialId id : ids) EXPECT_TRUE(test::sameBits(store.loadSamples(id), s));
  EXPECT_EQ(store.checkIntegrity(), "ok");
}

}  // namespace
}  // namespace rrf::test
