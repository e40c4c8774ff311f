// rrf-trial on a workspace with a damaged sample batch: verify names it, compare and export --report
// report the other trials and flag it (exit 1), show says so, and a byte flipped anywhere in the file's
// pages is reported by verify rather than crashing it.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"

namespace rrf::cli {
namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::string readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

class DamagedWorkspace : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "rrf-cli-crc-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    ws_ = (dir_ / "ws.rrf").string();
    const CliRun r =
        run({"run", "--controller", "pid", "--trials", "3", "--duration", "3", "--workspace", ws_, "--format", "json"});
    ASSERT_EQ(r.code, 0) << r.err;
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  // Flips one bit inside a double of trial 2's batch 1 (the ankle's joint angle of its 10th sample):
  // the batch still decodes, only its checksum tells. Returns the batch's time range as verify prints it.
  std::string damageTrial2Batch1() {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open_v2(ws_.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(db, "SELECT data, first_t_s, last_t_s FROM sample_batches WHERE trial_id = 2 AND seq = 1", -1,
                       &st, nullptr);
    EXPECT_EQ(sqlite3_step(st), SQLITE_ROW);
    const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(st, 0));
    std::vector<std::uint8_t> blob(p, p + sqlite3_column_bytes(st, 0));
    char range[64];
    std::snprintf(range, sizeof range, "(t = %.3f-%.3f s)", sqlite3_column_double(st, 1), sqlite3_column_double(st, 2));
    sqlite3_finalize(st);
    const std::size_t at = 16 + 10 * 328 + 9 * 8 + 2;  // header, 10 samples, sample header + 4 axis words
    blob.at(at) ^= 0x01;
    sqlite3_prepare_v2(db, "UPDATE sample_batches SET data = ?1 WHERE trial_id = 2 AND seq = 1", -1, &st, nullptr);
    sqlite3_bind_blob(st, 1, blob.data(), static_cast<int>(blob.size()), SQLITE_TRANSIENT);
    EXPECT_EQ(sqlite3_step(st), SQLITE_DONE);
    sqlite3_finalize(st);
    sqlite3_close(db);
    return range;
  }

  std::filesystem::path dir_;
  std::string ws_;
};

TEST_F(DamagedWorkspace, VerifySaysIntactThenNamesTheDamagedBatch) {
  const CliRun ok = run({"verify", "--workspace", ws_});
  EXPECT_EQ(ok.code, 0) << ok.out << ok.err;
  EXPECT_TRUE(contains(ok.out, "3 trials, ")) << ok.out;
  EXPECT_TRUE(contains(ok.out, " batches: all intact\n")) << ok.out;

  const std::string range = damageTrial2Batch1();
  const CliRun bad = run({"verify", "--workspace", ws_});
  EXPECT_EQ(bad.code, 1) << bad.out << bad.err;
  EXPECT_TRUE(contains(bad.out, "trial 2, sample batch 1 " + range + ": checksum mismatch (stored 0x")) << bad.out;
  EXPECT_TRUE(contains(bad.out, " batches: 1 damaged batch in trial 2\n")) << bad.out;
  // Exactly one line names a problem, then the summary.
  EXPECT_EQ(std::count(bad.out.begin(), bad.out.end(), '\n'), 2) << bad.out;

  const CliRun j = run({"verify", "--workspace", ws_, "--format", "json"});
  EXPECT_EQ(j.code, 1);
  const auto v = nlohmann::json::parse(j.out);
  EXPECT_FALSE(v["intact"].get<bool>());
  ASSERT_EQ(v["damaged_batches"].size(), 1u);
  EXPECT_EQ(v["damaged_batches"][0]["trial"], 2);
  EXPECT_EQ(v["damaged_batches"][0]["seq"], 1);
}

TEST_F(DamagedWorkspace, CompareReportsTheOthersAndFlagsTheDamagedTrial) {
  const CliRun before = run({"compare", "--workspace", ws_, "1", "2", "3", "--format", "json"});
  ASSERT_EQ(before.code, 0) << before.err;
  const auto b = nlohmann::json::parse(before.out);
  damageTrial2Batch1();

  const CliRun text = run({"compare", "--workspace", ws_, "1", "2", "3"});
  EXPECT_EQ(text.code, 1);
  EXPECT_TRUE(contains(text.err, "rrf-trial compare: trial #2 left out: trial 2, sample batch 1 (t = ")) << text.err;
  EXPECT_TRUE(contains(text.out, "Comparison of 2 trial(s)")) << text.out;
  EXPECT_TRUE(contains(text.out, "WARNING: trial #2 is left out: trial 2, sample batch 1")) << text.out;
  EXPECT_TRUE(contains(text.out, "\n#1 ")) << text.out;
  EXPECT_TRUE(contains(text.out, "\n#3 ")) << text.out;
  EXPECT_FALSE(contains(text.out, "\n#2 ")) << text.out;

  const CliRun js = run({"compare", "--workspace", ws_, "1", "2", "3", "--format", "json"});
  EXPECT_EQ(js.code, 1);
  const auto c = nlohmann::json::parse(js.out);
  ASSERT_EQ(c["rows"].size(), 2u);
  EXPECT_EQ(c["rows"][0]["id"], 1);
  EXPECT_EQ(c["rows"][1]["id"], 3);
  // The others' figures are what they were.
  EXPECT_EQ(c["rows"][0]["joints"]["ankle"]["steady_rmse_rad"], b["rows"][0]["joints"]["ankle"]["steady_rmse_rad"]);
  EXPECT_EQ(c["rows"][1]["joints"]["ankle"]["steady_rmse_rad"], b["rows"][2]["joints"]["ankle"]["steady_rmse_rad"]);
  ASSERT_EQ(c["left_out"].size(), 1u);
  EXPECT_EQ(c["left_out"][0]["id"], 2);
  EXPECT_EQ(c["left_out"][0]["damaged_batches"][0]["seq"], 1);

  // Only the damaged trial: nothing to compare, still named.
  const CliRun only = run({"compare", "--workspace", ws_, "2"});
  EXPECT_EQ(only.code, 1);
  EXPECT_TRUE(contains(only.err, "trial #2 left out")) << only.err;
}

TEST_F(DamagedWorkspace, ExportReportShowAndCsvNameTheDamagedTrial) {
  damageTrial2Batch1();
  const std::string html = (dir_ / "r.html").string();
  const CliRun rep = run({"export", "--workspace", ws_, "1", "2", "3", "--report", html});
  EXPECT_EQ(rep.code, 1);
  EXPECT_TRUE(contains(rep.err, "rrf-trial export: trial #2 left out: trial 2, sample batch 1")) << rep.err;
  EXPECT_TRUE(contains(rep.out, "(2 trial(s); 1 left out: damaged)")) << rep.out;
  const std::string page = readFile(html);
  EXPECT_TRUE(contains(page, "Trial #2 is left out: its samples are damaged.")) << page.substr(0, 2000);

  const CliRun show = run({"show", "--workspace", ws_, "2"});
  EXPECT_EQ(show.code, 1);
  EXPECT_TRUE(contains(show.out, "  DAMAGED      trial 2, sample batch 1 (t = ")) << show.out;
  EXPECT_EQ(run({"show", "--workspace", ws_, "1"}).code, 0);

  const CliRun csv = run({"export", "--workspace", ws_, "2", "--csv", (dir_ / "t.csv").string()});
  EXPECT_EQ(csv.code, 1);
  EXPECT_TRUE(contains(csv.err, "trial 2, sample batch 1 (t = ")) << csv.err;
  const CliRun mat = run({"export", "--workspace", ws_, "1", "2", "--mat", (dir_ / "t.mat").string()});
  EXPECT_EQ(mat.code, 1);
  EXPECT_TRUE(contains(mat.err, "trial 2, sample batch 1 (t = ")) << mat.err;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "t.mat"));
}

// Every page SQLite uses (dbstat), by number; empty when this SQLite lacks dbstat.
std::vector<std::int64_t> usedPages(const std::string& file) {
  sqlite3* db = nullptr;
  std::vector<std::int64_t> out;
  if (sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) return out;
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, "SELECT DISTINCT pageno FROM dbstat ORDER BY pageno", -1, &st, nullptr) == SQLITE_OK) {
    while (sqlite3_step(st) == SQLITE_ROW) out.push_back(sqlite3_column_int64(st, 0));
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return out;
}

TEST_F(DamagedWorkspace, VerifyReportsAByteFlippedInAnyPageOfTheFile) {
  const auto pages = usedPages(ws_);
  if (pages.empty()) GTEST_SKIP() << "this SQLite has no dbstat table";
  const std::string original = readFile(ws_);
  const std::size_t page = 16384;
  const std::string copy = (dir_ / "flipped.rrf").string();
  std::size_t checked = 0;
  for (const std::int64_t p : pages) {
    if (p == 1) continue;  // the file header's page: open refuses it before verify runs
    // The page's first byte: a b-tree page's type, an overflow page's link to the next one.
    std::string bytes = original;
    char& b = bytes.at(static_cast<std::size_t>(p - 1) * page);
    b = static_cast<char>(b ^ 0x5a);
    {
      std::ofstream out(copy, std::ios::binary | std::ios::trunc);
      out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
    std::filesystem::remove(copy + "-wal");
    std::filesystem::remove(copy + "-shm");
    const CliRun r = run({"verify", "--workspace", copy});
    EXPECT_EQ(r.code, 1) << "page " << p << ":\n" << r.out << r.err;
    EXPECT_TRUE(contains(r.out, "damaged") || contains(r.out, "integrity_check") || contains(r.out, "cannot be read"))
        << "page " << p << ":\n"
        << r.out << r.err;
    ++checked;
  }
  EXPECT_GT(checked, 10u);
}

}  // namespace
}  // namespace rrf::cli
