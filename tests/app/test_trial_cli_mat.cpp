// rrf-trial export --mat: the file read back with libmatio holds each trial's samples bit for bit, its
// metadata, and the comparison as compare computes it.
#include <gtest/gtest.h>
#include <matio.h>
#include <stdlib.h>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "trial/store/trial_store.hpp"
#include "trial/trial_comparison.hpp"

namespace rrf::cli {
namespace {

struct MatFile {
  mat_t* mat = nullptr;
  explicit MatFile(const std::string& path) : mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY)) {}
  ~MatFile() {
    if (mat != nullptr) Mat_Close(mat);
  }
};

struct Var {
  matvar_t* v = nullptr;
  explicit Var(matvar_t* p) : v(p) {}
  ~Var() { Mat_VarFree(v); }
  Var(const Var&) = delete;
  Var& operator=(const Var&) = delete;
};

matvar_t* field(matvar_t* s, const char* name) {
  matvar_t* f = Mat_VarGetStructFieldByName(s, name, 0);
  EXPECT_NE(f, nullptr) << "no field " << name;
  return f;
}

std::size_t rows(const matvar_t* v) { return v->rank >= 1 ? v->dims[0] : 0; }

template <typename T>
std::vector<T> column(matvar_t* s, const char* name, matio_classes cls) {
  matvar_t* f = field(s, name);
  if (f == nullptr) return {};
  EXPECT_EQ(f->class_type, cls) << name;
  EXPECT_EQ(f->rank, 2) << name;
  EXPECT_EQ(f->dims[1], 1u) << name;
  std::vector<T> out(rows(f));
  if (!out.empty()) std::memcpy(out.data(), f->data, out.size() * sizeof(T));
  return out;
}

std::string chars(const matvar_t* f) {
  if (f == nullptr || f->class_type != MAT_C_CHAR) return "<not char>";
  const std::size_t n = f->nbytes / static_cast<std::size_t>(Mat_SizeOf(f->data_type));
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    if (f->data_type == MAT_T_UINT16 || f->data_type == MAT_T_UTF16)
      s += static_cast<char>(static_cast<const std::uint16_t*>(f->data)[i]);
    else
      s += static_cast<const char*>(f->data)[i];
  }
  return s;
}

std::string text(matvar_t* s, const char* name) { return chars(field(s, name)); }

std::vector<std::string> cellText(matvar_t* s, const char* name) {
  matvar_t* c = field(s, name);
  std::vector<std::string> out;
  if (c == nullptr || c->class_type != MAT_C_CELL) return out;
  const std::size_t n = c->dims[0] * c->dims[1];
  for (std::size_t i = 0; i < n; ++i) out.push_back(chars(Mat_VarGetCell(c, static_cast<int>(i))));
  return out;
}

bool sameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

class MatExport : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "rrf-cli-mat-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    ws_ = (dir_ / "ws.rrf").string();
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::filesystem::path dir_;
  std::string ws_;
};

TEST_F(MatExport, TheFileHoldsTheSamplesBitForBitTheMetadataAndTheComparison) {
  for (const char* c : {"pid", "adaptive"}) {
    const CliRun r =
        run({"run", "--controller", c, "--trials", "1", "--duration", "3", "--workspace", ws_, "--operator", "ana",
             "--footwear", std::string("shoe-") + c, "--tag", "dry", "--tag", "warm", "--format", "json"});
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const std::string file = (dir_ / "trials.mat").string();
  const CliRun e = run({"export", "--workspace", ws_, "1", "2", "--mat", file, "--group-by", "footwear"});
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_NE(e.out.find("wrote " + file), std::string::npos) << e.out;
  EXPECT_FALSE(std::filesystem::exists(file + ".tmp"));

  TrialStore store = TrialStore::open(ws_);
  ComparisonOptions o;
  o.group_by = GroupBy::Footwear;
  const TrialComparison cmp = compareTrials(store, {TrialId{1}, TrialId{2}}, o);

  MatFile mat(file);
  ASSERT_NE(mat.mat, nullptr);
  EXPECT_EQ(Mat_GetVersion(mat.mat), MAT_FT_MAT5);
  for (std::int64_t id : {1, 2}) {
    Var t(Mat_VarRead(mat.mat, ("trial_" + std::to_string(id)).c_str()));
    ASSERT_NE(t.v, nullptr) << id;
    ASSERT_EQ(t.v->class_type, MAT_C_STRUCT);
    const TrialMeta meta = store.meta(TrialId{id});
    const auto samples = store.loadSamples(TrialId{id});
    EXPECT_EQ(text(t.v, "controller"), meta.controller);
    EXPECT_EQ(text(t.v, "mode"), meta.mode);
    EXPECT_EQ(text(t.v, "operator"), "ana");
    EXPECT_EQ(text(t.v, "footwear_id"), meta.footwear_id);
    EXPECT_EQ(text(t.v, "profile_name"), meta.profile_name);
    EXPECT_EQ(text(t.v, "started_utc"), meta.started_utc);
    EXPECT_EQ(text(t.v, "outcome"), "completed");
    EXPECT_EQ(text(t.v, "config_json"), meta.config_json);
    EXPECT_EQ(cellText(t.v, "tags"), (std::vector<std::string>{"dry", "warm"}));
    EXPECT_EQ(column<double>(t.v, "id", MAT_C_DOUBLE), std::vector<double>{static_cast<double>(id)});

    const auto t_s = column<double>(t.v, "t_s", MAT_C_DOUBLE);
    const auto cycle = column<std::uint64_t>(t.v, "cycle", MAT_C_UINT64);
    const auto state = column<std::uint8_t>(t.v, "state", MAT_C_UINT8);
    const auto angle = column<double>(t.v, "ankle_joint_angle_rad", MAT_C_DOUBLE);
    const auto ref = column<double>(t.v, "ankle_ref_angle_rad", MAT_C_DOUBLE);
    const auto mtp_err = column<double>(t.v, "mtp_error_rad", MAT_C_DOUBLE);
    const auto psi = column<double>(t.v, "ankle_est_psi_Nm_s2_per_rad", MAT_C_DOUBLE);
    const auto active = column<std::uint8_t>(t.v, "ankle_active", MAT_C_UINT8);
    const auto contact = column<std::uint8_t>(t.v, "ankle_in_contact", MAT_C_UINT8);
    const auto latency = column<std::int64_t>(t.v, "wake_latency_ns", MAT_C_INT64);
    EXPECT_TRUE(field(t.v, "ankle_in_contact")->isLogical);
    ASSERT_EQ(t_s.size(), samples.size());
    ASSERT_EQ(angle.size(), samples.size());
    ASSERT_EQ(mtp_err.size(), samples.size());
    ASSERT_EQ(psi.size(), samples.size());
    ASSERT_EQ(active.size(), samples.size());
    ASSERT_EQ(latency.size(), samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const EngineSample& s = samples[i];
      ASSERT_TRUE(sameBits(t_s[i], s.t_s)) << i;
      ASSERT_EQ(cycle[i], s.cycle) << i;
      ASSERT_EQ(state[i], static_cast<std::uint8_t>(s.state)) << i;
      ASSERT_TRUE(sameBits(angle[i], s.axes[0].joint_angle_rad)) << i;
      ASSERT_TRUE(sameBits(ref[i], s.axes[0].ref_angle_rad)) << i;
      ASSERT_TRUE(sameBits(mtp_err[i], s.axes[1].error_rad)) << i;
      ASSERT_TRUE(sameBits(psi[i], s.axes[0].estimates.psi)) << i;
      ASSERT_EQ(active[i], static_cast<std::uint8_t>(s.axes[0].active)) << i;
      ASSERT_EQ(contact[i], s.axes[0].in_contact) << i;
      ASSERT_EQ(latency[i], s.wake_latency_ns) << i;
    }
  }

  // The comparison: the CSV's lines as columns, the figures compare computes, bit for bit.
  Var c(Mat_VarRead(mat.mat, "comparison"));
  ASSERT_NE(c.v, nullptr);
  const auto kind = cellText(c.v, "row_kind");
  const auto joint = cellText(c.v, "joint");
  const auto group = cellText(c.v, "group");
  const auto ids = column<double>(c.v, "trial_id", MAT_C_DOUBLE);
  const auto steady = column<double>(c.v, "steady_rmse_rad", MAT_C_DOUBLE);
  ASSERT_EQ(kind.size(), ids.size());
  ASSERT_EQ(steady.size(), ids.size());
  std::size_t trial_rows = 0;
  for (std::size_t i = 0; i < kind.size(); ++i) {
    if (kind[i] != "trial") continue;
    ++trial_rows;
    const auto row = std::find_if(cmp.rows.begin(), cmp.rows.end(), [&](const ComparisonRow& r) {
      return static_cast<double>(r.summary.id.value) == ids[i];
    });
    ASSERT_NE(row, cmp.rows.end()) << ids[i];
    const Joint j = joint[i] == "ankle" ? Joint::Ankle : Joint::Mtp;
    EXPECT_TRUE(sameBits(steady[i], row->metrics.joints[jointIndex(j)].metrics.steady_rmse_rad)) << i;
    EXPECT_EQ(group[i], row->summary.footwear_id);
  }
  std::size_t expected = 0;
  for (const auto& r : cmp.rows)
    for (const auto& jm : r.metrics.joints) expected += jm.present ? 1 : 0;
  EXPECT_EQ(trial_rows, expected);
  EXPECT_GT(kind.size(), trial_rows);  // the groups' lines

  Var opts(Mat_VarRead(mat.mat, "comparison_options"));
  ASSERT_NE(opts.v, nullptr);
  EXPECT_EQ(text(opts.v, "group_by"), "footwear");
  EXPECT_EQ(text(opts.v, "units"), "SI (rad)");
}

TEST_F(MatExport, NeedsATrialAndAWritableFile) {
  const CliRun r = run({"run", "--controller", "pid", "--trials", "1", "--duration", "2", "--workspace", ws_});
  ASSERT_EQ(r.code, 0) << r.err;
  const CliRun no_id = run({"export", "--workspace", ws_, "--mat", (dir_ / "x.mat").string()});
  EXPECT_EQ(no_id.code, 2) << no_id.err;
  const CliRun two = run({"export", "--workspace", ws_, "1", "--mat", (dir_ / "x.mat").string(), "--csv", "y.csv"});
  EXPECT_EQ(two.code, 2) << two.err;
  const CliRun bad = run({"export", "--workspace", ws_, "1", "--mat", (dir_ / "no-such-dir" / "x.mat").string()});
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("no-such-dir"), std::string::npos) << bad.err;
}

// The file as an analyst opens it: Octave's `load` (Debian's octave package, which the README's test
// command installs). Without octave-cli the test skips, unless RRF_TEST_OCTAVE_REQUIRED=1 (CI).
TEST_F(MatExport, OctaveLoadsTheTrialsAndTheComparison) {
  const bool required =
      std::getenv("RRF_TEST_OCTAVE_REQUIRED") != nullptr && std::string(std::getenv("RRF_TEST_OCTAVE_REQUIRED")) == "1";
  if (std::system("command -v octave-cli >/dev/null 2>&1") != 0) {
    if (required) FAIL() << "octave-cli is not installed (RRF_TEST_OCTAVE_REQUIRED=1)";
    GTEST_SKIP() << "octave-cli is not installed (apt-get install octave)";
  }
  const CliRun r = run({"run", "--controller", "adaptive", "--trials", "2", "--duration", "3", "--workspace", ws_,
                        "--footwear", "shoe-7", "--tag", "dry"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string file = (dir_ / "trials.mat").string();
  ASSERT_EQ(run({"export", "--workspace", ws_, "1", "2", "--mat", file}).code, 0);

  // Octave prints what it loaded with every digit a double has; the values are compared to the store's.
  const std::string script = (dir_ / "read.m").string();
  {
    std::FILE* f = std::fopen(script.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(f,
                 "s = load('%s');\n"
                 "t = s.trial_2;\n"
                 "printf('n %%d\\n', numel(t.t_s));\n"
                 "printf('controller %%s\\n', t.controller);\n"
                 "printf('footwear %%s\\n', t.footwear_id);\n"
                 "printf('tag %%s\\n', t.tags{1});\n"
                 "printf('last_angle %%.17g\\n', t.ankle_joint_angle_rad(end));\n"
                 "printf('angle_500 %%.17g\\n', t.ankle_joint_angle_rad(501));\n"
                 "printf('last_cycle %%d\\n', t.cycle(end));\n"
                 "k = find(strcmp(s.comparison.row_kind, 'trial') & s.comparison.trial_id == 2 & "
                 "strcmp(s.comparison.joint, 'ankle'));\n"
                 "printf('steady_rmse %%.17g\\n', s.comparison.steady_rmse_rad(k(1)));\n",
                 file.c_str());
    std::fclose(f);
  }
  const std::string out_file = (dir_ / "octave.out").string();
  const int rc =
      std::system(("octave-cli --no-gui --quiet --no-window-system " + script + " > " + out_file + " 2>&1").c_str());
  std::string out;
  {
    std::FILE* f = std::fopen(out_file.c_str(), "r");
    ASSERT_NE(f, nullptr);
    char buf[512];
    while (std::fgets(buf, sizeof buf, f) != nullptr) out += buf;
    std::fclose(f);
  }
  ASSERT_EQ(rc, 0) << out;
  TrialStore store = TrialStore::open(ws_);
  const auto samples = store.loadSamples(TrialId{2});
  ComparisonOptions o;
  const TrialComparison cmp = compareTrials(store, {TrialId{1}, TrialId{2}}, o);
  const auto row =
      std::find_if(cmp.rows.begin(), cmp.rows.end(), [](const ComparisonRow& x) { return x.summary.id.value == 2; });
  ASSERT_NE(row, cmp.rows.end());
  char want[512];
  std::snprintf(want, sizeof want,
                "n %zu\ncontroller adaptive\nfootwear shoe-7\ntag dry\nlast_angle %.17g\nangle_500 %.17g\n"
                "last_cycle %llu\nsteady_rmse %.17g\n",
                samples.size(), samples.back().axes[0].joint_angle_rad, samples[500].axes[0].joint_angle_rad,
                static_cast<unsigned long long>(samples.back().cycle),
                row->metrics.joints[jointIndex(Joint::Ankle)].metrics.steady_rmse_rad);
  EXPECT_EQ(out, want);
}

}  // namespace
}  // namespace rrf::cli
