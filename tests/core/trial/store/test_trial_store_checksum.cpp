// The sample batches' checksums: CRC-32C itself, a batch damaged inside its doubles (which the decoder's
// checks of the codes cannot see) named with its trial, batch and time range, the rest of the trial
// still readable, TrialStore::verify over the whole workspace, and bytes flipped in the file itself.
#include <gtest/gtest.h>

#include <cstring>
#include <string_view>

#include "store_test_support.hpp"
#include "trial/store/crc32c.hpp"
#include "trial/store/sample_batch_codec.hpp"
#include "trial/store/trial_store.hpp"

namespace rrf {
namespace {

using test::RawDb;
using test::syntheticSamples;
using test::TempDir;

std::span<const std::uint8_t> bytesOf(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// The bit-by-bit definition, to check the table-driven one against.
std::uint32_t crc32cBitwise(std::span<const std::uint8_t> bytes) {
  std::uint32_t c = 0xffffffffu;
  for (std::uint8_t b : bytes) {
    c ^= b;
    for (int i = 0; i < 8; ++i) c = (c & 1u) != 0 ? (c >> 1) ^ 0x82F63B78u : c >> 1;
  }
  return ~c;
}

TEST(Crc32c, MatchesTheStandardCheckValue) {
  EXPECT_EQ(crc32c(bytesOf("123456789")), 0xE3069283u);
  EXPECT_EQ(crc32c({}), 0u);
  // RFC 3720 (iSCSI) B.4: 32 bytes of zeros, of 0xff, ascending.
  std::vector<std::uint8_t> v(32, 0);
  EXPECT_EQ(crc32c(v), 0x8A9136AAu);
  std::fill(v.begin(), v.end(), 0xff);
  EXPECT_EQ(crc32c(v), 0x62A8AB43u);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<std::uint8_t>(i);
  EXPECT_EQ(crc32c(v), 0x46DD794Eu);
}

TEST(Crc32c, EqualsTheBitwiseDefinitionAtEveryLengthAndAlignment) {
  std::vector<std::uint8_t> data(300);
  std::uint32_t x = 12345;
  for (auto& b : data) {
    x = x * 1103515245u + 12345u;
    b = static_cast<std::uint8_t>(x >> 16);
  }
  for (std::size_t start = 0; start < 9; ++start)
    for (std::size_t n = 0; start + n <= data.size(); n += 7) {
      const std::span<const std::uint8_t> part(data.data() + start, n);
      ASSERT_EQ(crc32c(part), crc32cBitwise(part)) << start << " " << n;
    }
  const std::span<const std::uint8_t> all(data);
  EXPECT_EQ(crc32cExtend(crc32c(all.first(101)), all.subspan(101)), crc32c(all));
}

// A workspace of trials of 3 one-second batches each (1 kHz, samples at t = cycle / 1000 s).
struct Workspace {
  TempDir dir;
  std::filesystem::path file = dir / "ws.rrf";
  std::vector<TrialId> ids;
  std::vector<EngineSample> samples = syntheticSamples(0, 3000);

  explicit Workspace(int trials = 2) {
    auto store = TrialStore::open(file);
    for (int i = 0; i < trials; ++i) {
      TrialMeta m;
      m.controller = "pid";
      m.mode = "position";
      const TrialId id = store.beginTrial(m);
      store.appendSamples(id, samples.data(), samples.size());
      store.finishTrial(id);
      ids.push_back(id);
    }
  }
};

std::vector<std::uint8_t> batchBlob(RawDb& raw, TrialId id, int seq) {
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(raw.get(), "SELECT data FROM sample_batches WHERE trial_id = ?1 AND seq = ?2", -1, &st, nullptr);
  sqlite3_bind_int64(st, 1, id.value);
  sqlite3_bind_int64(st, 2, seq);
  std::vector<std::uint8_t> out;
  if (sqlite3_step(st) == SQLITE_ROW) {
    const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(st, 0));
    out.assign(p, p + sqlite3_column_bytes(st, 0));
  }
  sqlite3_finalize(st);
  return out;
}

void setBatchBlob(RawDb& raw, TrialId id, int seq, const std::vector<std::uint8_t>& blob) {
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(raw.get(), "UPDATE sample_batches SET data = ?1 WHERE trial_id = ?2 AND seq = ?3", -1, &st,
                     nullptr);
  sqlite3_bind_blob(st, 1, blob.data(), static_cast<int>(blob.size()), SQLITE_TRANSIENT);
  sqlite3_bind_int64(st, 2, id.value);
  sqlite3_bind_int64(st, 3, seq);
  ASSERT_EQ(sqlite3_step(st), SQLITE_DONE);
  sqlite3_finalize(st);
}

void setBatchColumn(RawDb& raw, TrialId id, int seq, const char* column, std::int64_t v) {
  sqlite3_stmt* st = nullptr;
  const std::string sql = std::string("UPDATE sample_batches SET ") + column + " = ?1 WHERE trial_id = ?2 AND seq = ?3";
  sqlite3_prepare_v2(raw.get(), sql.c_str(), -1, &st, nullptr);
  sqlite3_bind_int64(st, 1, v);
  sqlite3_bind_int64(st, 2, id.value);
  sqlite3_bind_int64(st, 3, seq);
  ASSERT_EQ(sqlite3_step(st), SQLITE_DONE);
  sqlite3_finalize(st);
}

// Flips one bit of the joint angle of the ankle in sample 10 of the batch: a double, so the batch still
// decodes (no code or flag is touched) and only the checksum can tell.
void flipADouble(const std::filesystem::path& file, TrialId id, int seq) {
  RawDb raw(file);
  std::vector<std::uint8_t> blob = batchBlob(raw, id, seq);
  ASSERT_FALSE(blob.empty());
  const std::size_t at = kSampleBatchHeaderBytes + 10 * kSampleRecordBytes + (kSampleHeaderWords + 4) * 8 + 3;
  blob[at] ^= 0x10;
  std::vector<EngineSample> decoded;
  ASSERT_FALSE(decodeSampleBatch(blob, decoded).has_value()) << "the flip should leave a batch that decodes";
  setBatchBlob(raw, id, seq, blob);
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(TrialStoreChecksum, EachBatchIsWrittenWithTheCrc32cOfItsBlob) {
  Workspace ws(1);
  RawDb raw(ws.file, SQLITE_OPEN_READONLY);
  for (int seq = 0; seq < 3; ++seq) {
    const auto blob = batchBlob(raw, ws.ids[0], seq);
    EXPECT_EQ(raw.value("SELECT data_crc32c FROM sample_batches WHERE seq = " + std::to_string(seq)),
              std::to_string(crc32c(blob)));
  }
  auto store = TrialStore::open(ws.file);
  const WorkspaceCheck c = store.verify();
  EXPECT_TRUE(c.intact());
  EXPECT_EQ(c.summary(), "1 trial, 3 batches: all intact");
}

TEST(TrialStoreChecksum, AFlippedDoubleIsNamedWithItsTrialBatchAndTimeRange) {
  Workspace ws;
  flipADouble(ws.file, ws.ids[1], 1);
  auto store = TrialStore::open(ws.file);
  EXPECT_TRUE(test::sameBits(store.loadSamples(ws.ids[0]), ws.samples));  // the other trial is untouched
  try {
    store.loadSamples(ws.ids[1]);
    ADD_FAILURE() << "a damaged batch was read";
  } catch (const TrialStoreError& e) {
    EXPECT_EQ(e.kind(), TrialStoreError::Kind::Corrupt);
    const std::string m = e.what();
    EXPECT_TRUE(contains(m, ws.file.string())) << m;
    EXPECT_TRUE(contains(m, "trial 2, sample batch 1 (t = 1.000-1.999 s): checksum mismatch (stored 0x")) << m;
    EXPECT_TRUE(contains(m, "the batch is damaged")) << m;
  }

  // Read around it: the batches before and after, the damaged one reported.
  const CheckedSamples c = store.loadSamplesChecked(ws.ids[1]);
  ASSERT_EQ(c.damaged.size(), 1u);
  EXPECT_FALSE(c.intact());
  EXPECT_EQ(c.damaged[0].trial, ws.ids[1]);
  EXPECT_EQ(c.damaged[0].seq, 1);
  EXPECT_EQ(c.damaged[0].first_t_s, 1.0);
  EXPECT_EQ(c.damaged[0].last_t_s, 1.999);
  EXPECT_EQ(c.damaged[0].sample_count, 1000u);
  std::vector<EngineSample> rest(ws.samples.begin(), ws.samples.begin() + 1000);
  rest.insert(rest.end(), ws.samples.begin() + 2000, ws.samples.end());
  EXPECT_TRUE(test::sameBits(c.samples, rest));
  EXPECT_TRUE(store.loadSamplesChecked(ws.ids[0]).intact());

  // verify names exactly that batch; SQLite itself sees nothing wrong.
  const WorkspaceCheck v = store.verify();
  EXPECT_TRUE(v.integrity.empty());
  EXPECT_TRUE(v.problems.empty());
  ASSERT_EQ(v.damaged.size(), 1u);
  EXPECT_EQ(v.damaged[0].trial, ws.ids[1]);
  EXPECT_EQ(v.damaged[0].seq, 1);
  EXPECT_EQ(v.summary(), "2 trials, 6 batches: 1 damaged batch in trial 2");
  EXPECT_EQ(v.damaged[0].describe().rfind("trial 2, sample batch 1 (t = 1.000-1.999 s): checksum mismatch", 0), 0u)
      << v.damaged[0].describe();
}

TEST(TrialStoreChecksum, AFlippedChecksumColumnIsCaughtToo) {
  Workspace ws(1);
  {
    RawDb raw(ws.file);
    const auto blob = batchBlob(raw, ws.ids[0], 2);
    setBatchColumn(raw, ws.ids[0], 2, "data_crc32c", static_cast<std::int64_t>(crc32c(blob) ^ 0x00010000u));
  }
  auto store = TrialStore::open(ws.file);
  EXPECT_THROW(store.loadSamples(ws.ids[0]), TrialStoreError);
  const CheckedSamples c = store.loadSamplesChecked(ws.ids[0]);
  ASSERT_EQ(c.damaged.size(), 1u);
  EXPECT_EQ(c.damaged[0].seq, 2);
  EXPECT_EQ(c.samples.size(), 2000u);
  const WorkspaceCheck v = store.verify();
  ASSERT_EQ(v.damaged.size(), 1u);
  EXPECT_EQ(v.damaged[0].seq, 2);
}

TEST(TrialStoreChecksum, ABatchThatDoesNotDecodeOrHoldsAnotherCountIsDamaged) {
  Workspace ws(1);
  {
    RawDb raw(ws.file);
    // A valid checksum over bytes that are not a batch (another program's write, or this build's bug).
    std::vector<std::uint8_t> blob = batchBlob(raw, ws.ids[0], 0);
    blob[0] = 'X';
    setBatchBlob(raw, ws.ids[0], 0, blob);
    setBatchColumn(raw, ws.ids[0], 0, "data_crc32c", static_cast<std::int64_t>(crc32c(blob)));
    setBatchColumn(raw, ws.ids[0], 1, "sample_count", 999);
  }
  auto store = TrialStore::open(ws.file);
  const CheckedSamples c = store.loadSamplesChecked(ws.ids[0]);
  ASSERT_EQ(c.damaged.size(), 2u);
  EXPECT_TRUE(contains(c.damaged[0].problem, "RRFB magic")) << c.damaged[0].problem;
  EXPECT_TRUE(contains(c.damaged[1].problem, "holds 1000 samples, its row says 999")) << c.damaged[1].problem;
  EXPECT_TRUE(test::sameBits(c.samples, std::vector<EngineSample>(ws.samples.begin() + 2000, ws.samples.end())));
  EXPECT_EQ(store.verify().summary(), "1 trial, 3 batches: 2 damaged batches in trial 1");
}

TEST(TrialStoreChecksum, VerifyReportsAMissingBatch) {
  Workspace ws;
  {
    RawDb raw(ws.file);
    raw.exec("DELETE FROM sample_batches WHERE trial_id = 1 AND seq = 1");
  }
  auto store = TrialStore::open(ws.file);
  const WorkspaceCheck v = store.verify();
  EXPECT_TRUE(v.damaged.empty());
  ASSERT_EQ(v.problems.size(), 1u);
  EXPECT_EQ(v.problems[0], "trial 1: sample batch 1 is missing (after t = 0.999 s, before batch 2 at t = 2.000 s)");
  EXPECT_EQ(v.summary(), "2 trials, 5 batches: 1 other problem");
}

// Which pages of the file hold what (SQLite's dbstat table; empty when this SQLite lacks it).
std::vector<std::pair<std::int64_t, std::string>> pagesOf(const std::filesystem::path& file, const char* table) {
  RawDb raw(file, SQLITE_OPEN_READONLY);
  sqlite3_stmt* st = nullptr;
  std::vector<std::pair<std::int64_t, std::string>> out;
  if (sqlite3_prepare_v2(raw.get(), "SELECT pageno, pagetype FROM dbstat WHERE name = ?1 ORDER BY pageno", -1, &st,
                         nullptr) != SQLITE_OK)
    return out;
  sqlite3_bind_text(st, 1, table, -1, SQLITE_STATIC);
  while (sqlite3_step(st) == SQLITE_ROW)
    out.emplace_back(sqlite3_column_int64(st, 0), reinterpret_cast<const char*>(sqlite3_column_text(st, 1)));
  sqlite3_finalize(st);
  return out;
}

void flipFileByte(const std::filesystem::path& file, std::size_t offset) {
  std::vector<char> bytes = test::readBytes(file);
  ASSERT_LT(offset, bytes.size());
  bytes[offset] = static_cast<char>(bytes[offset] ^ 0x5a);
  test::writeBytes(file, bytes);
}

// Opens and verifies; a file too damaged to open counts as found (it was refused, not read wrong).
bool damageFound(const std::filesystem::path& file, std::string& what) {
  try {
    auto store = TrialStore::open(file);
    const WorkspaceCheck v = store.verify();
    what = v.summary();
    return !v.intact();
  } catch (const TrialStoreError& e) {
    what = e.what();
    return true;
  }
}

TEST(TrialStoreChecksum, AByteFlippedInTheFileIsFoundNotReadWrong) {
  Workspace ws;
  ASSERT_FALSE(std::filesystem::exists(ws.file.string() + "-wal"));  // all in the main file
  const std::size_t page = 16384;
  const auto pages = pagesOf(ws.file, "sample_batches");
  if (pages.empty()) GTEST_SKIP() << "this SQLite has no dbstat table";

  // In a page of batch bytes: only the checksum can see it, and it names one batch.
  const auto overflow = std::find_if(pages.begin(), pages.end(), [](const auto& p) { return p.second == "overflow"; });
  ASSERT_NE(overflow, pages.end());
  const auto copy = ws.dir / "flipped.rrf";
  std::filesystem::copy_file(ws.file, copy);
  flipFileByte(copy, static_cast<std::size_t>(overflow->first - 1) * page + page / 2);
  {
    auto store = TrialStore::open(copy);
    const WorkspaceCheck v = store.verify();
    EXPECT_TRUE(v.integrity.empty());
    ASSERT_EQ(v.damaged.size(), 1u) << v.summary();
    EXPECT_TRUE(contains(v.damaged[0].problem, "checksum mismatch")) << v.damaged[0].problem;
  }

  // In the table's b-tree pages (the rows, the pointers to the overflow chains): SQLite's own check, or
  // the reads failing with Corrupt, report it; nothing crashes and nothing reads as intact.
  for (const auto& [pageno, type] : pages) {
    if (type == "overflow") continue;
    for (const std::size_t at : {std::size_t{0}, std::size_t{3}, std::size_t{5}, page - 20}) {
      std::filesystem::remove(copy);
      std::filesystem::copy_file(ws.file, copy);
      flipFileByte(copy, static_cast<std::size_t>(pageno - 1) * page + at);
      std::string what;
      EXPECT_TRUE(damageFound(copy, what)) << "page " << pageno << " (" << type << ") byte " << at << ": " << what;
    }
  }
}

}  // namespace
}  // namespace rrf
