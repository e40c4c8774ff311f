// Opening: what is created, and what is refused without touching the file.
#include <gtest/gtest.h>

#include <random>

#include "store_test_support.hpp"
#include "trial/store/trial_store.hpp"

namespace rrf {
namespace {

using test::RawDb;
using test::TempDir;
using Kind = TrialStoreError::Kind;

// Opening must throw a TrialStoreError of the kind, naming the file and saying what is wrong.
::testing::AssertionResult refuses(const std::filesystem::path& file, Kind kind, const std::string& says) {
  try {
    TrialStore::open(file);
  } catch (const TrialStoreError& e) {
    const std::string msg = e.what();
    if (e.kind() != kind) return ::testing::AssertionFailure() << "wrong kind: " << msg;
    if (msg.find(file.string()) == std::string::npos) return ::testing::AssertionFailure() << "no file name: " << msg;
    if (msg.find(says) == std::string::npos)
      return ::testing::AssertionFailure() << "does not say '" << says << "': " << msg;
    return ::testing::AssertionSuccess() << msg;
  }
  return ::testing::AssertionFailure() << "opened";
}

std::vector<char> randomBytes(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<char> b(n);
  for (auto& c : b) c = static_cast<char>(rng() & 0xff);
  return b;
}

TEST(TrialStoreOpen, CreatesAMissingFileAndAcceptsAnEmptyOne) {
  TempDir dir;
  { TrialStore::open(dir / "new.rrf"); }
  EXPECT_TRUE(std::filesystem::exists(dir / "new.rrf"));
  test::writeBytes(dir / "empty.rrf", {});
  {
    auto store = TrialStore::open(dir / "empty.rrf");
    EXPECT_TRUE(store.listTrials().empty());
  }
  RawDb raw(dir / "empty.rrf", SQLITE_OPEN_READONLY);
  EXPECT_EQ(raw.value("PRAGMA user_version"), std::to_string(TrialStore::kSchemaVersion));

  // Names that mean something in a URI or to a shell are just names.
  const auto odd = dir / "trials 100% ?#&=.rrf";
  {
    auto store = TrialStore::open(odd);
    store.finishTrial(store.beginTrial(TrialMeta{}));
  }
  EXPECT_EQ(TrialStore::open(odd).listTrials().size(), 1u);
}

TEST(TrialStoreOpen, AMissingFolderOrAFolderIsReported) {
  TempDir dir;
  EXPECT_TRUE(refuses(dir.path() / "no-such-folder" / "ws.rrf", Kind::CannotOpen, "does not exist"));
  EXPECT_TRUE(refuses(dir.path(), Kind::CannotOpen, "not a regular file"));
}

TEST(TrialStoreOpen, RandomBytesAreRefusedAndLeftUnchanged) {
  TempDir dir;
  const auto file = dir / "noise.rrf";
  const auto bytes = randomBytes(64 * 1024, 42);
  test::writeBytes(file, bytes);
  EXPECT_TRUE(refuses(file, Kind::NotSqlite, "not an SQLite database"));
  EXPECT_EQ(test::readBytes(file), bytes);
  EXPECT_EQ(test::listFolder(dir.path()), std::vector<std::string>{"noise.rrf"});  // no journal, no WAL
}

TEST(TrialStoreOpen, ADamagedSqliteFileIsRefusedAndLeftUnchanged) {
  TempDir dir;
  const auto file = dir / "damaged.rrf";
  {
    auto store = TrialStore::open(file);
    store.finishTrial(store.beginTrial(TrialMeta{}));
  }
  // Keep the SQLite header, overwrite the rest of the first page and beyond with noise.
  auto bytes = test::readBytes(file);
  ASSERT_GE(bytes.size(), 8192u);
  const auto noise = randomBytes(bytes.size() - 100, 7);
  std::copy(noise.begin(), noise.end(), bytes.begin() + 100);
  test::writeBytes(file, bytes);
  try {
    TrialStore::open(file);
    ADD_FAILURE() << "opened";
  } catch (const TrialStoreError& e) {
    EXPECT_TRUE(e.kind() == Kind::Corrupt || e.kind() == Kind::NotSqlite) << e.what();
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
  EXPECT_EQ(test::readBytes(file), bytes);
}

TEST(TrialStoreOpen, AnotherApplicationsDatabaseIsRefusedAndLeftUnchanged) {
  TempDir dir;
  const auto file = dir / "other.db";
  {
    RawDb raw(file);
    raw.exec(
        "PRAGMA application_id = 1179799108;"  // 'FRND'
        "CREATE TABLE customers (id INTEGER PRIMARY KEY, name TEXT);"
        "INSERT INTO customers (name) VALUES ('Ada'), ('Grace');");
  }
  const auto bytes = test::readBytes(file);
  EXPECT_TRUE(refuses(file, Kind::ForeignDatabase, "not an RRF workspace"));
  EXPECT_TRUE(refuses(file, Kind::ForeignDatabase, "0x46524e44"));
  EXPECT_EQ(test::readBytes(file), bytes);
  EXPECT_EQ(test::listFolder(dir.path()), std::vector<std::string>{"other.db"});

  // Without an application id at all, and with tables that look like ours.
  const auto file2 = dir / "lookalike.db";
  {
    RawDb raw(file2);
    raw.exec("CREATE TABLE trials (id INTEGER PRIMARY KEY, started_utc TEXT);");
  }
  const auto bytes2 = test::readBytes(file2);
  EXPECT_TRUE(refuses(file2, Kind::ForeignDatabase, "without an application id"));
  EXPECT_EQ(test::readBytes(file2), bytes2);
}

TEST(TrialStoreOpen, ANewerSchemaIsRefusedAndLeftUnchanged) {
  TempDir dir;
  const auto file = dir / "future.rrf";
  {
    auto store = TrialStore::open(file);
    store.finishTrial(store.beginTrial(TrialMeta{}));
  }
  {
    RawDb raw(file);  // what a future build would have written
    raw.exec("PRAGMA user_version = 5; CREATE TABLE future_things (x);");
  }
  static_assert(TrialStore::kSchemaVersion == 4, "this test writes the version after this build's");
  const auto bytes = test::readBytes(file);
  EXPECT_TRUE(refuses(file, Kind::NewerSchema, "schema version 5 is newer than this build reads (4)"));
  EXPECT_EQ(test::readBytes(file), bytes);
  EXPECT_EQ(test::listFolder(dir.path()), std::vector<std::string>{"future.rrf"});
  RawDb raw(file, SQLITE_OPEN_READONLY);
  EXPECT_EQ(raw.value("PRAGMA user_version"), "5");
  EXPECT_EQ(raw.value("SELECT status FROM trials"), "complete");
}

}  // namespace
}  // namespace rrf
