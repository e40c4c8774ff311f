// Export: the sample CSV round trip (SI exact, degrees within printing precision), its header, clear
// errors for malformed files, the comparison table as CSV and JSON, and the HTML report.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "store/store_test_support.hpp"
#include "synthetic_trial.hpp"
#include "trial/trial_export.hpp"
#include "trial/trial_metadata.hpp"

namespace rrf {
namespace {

// Equal, or both NaN (a CSV keeps no NaN payload), or within rel of each other.
::testing::AssertionResult close(double a, double b, double rel) {
  if ((std::isnan(a) && std::isnan(b)) || a == b) return ::testing::AssertionSuccess();
  if (std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b))) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs " << b;
}

void expectSame(const std::vector<EngineSample>& a, const std::vector<EngineSample>& b, double rel) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const EngineSample& x = a[i];
    const EngineSample& y = b[i];
    ASSERT_EQ(x.cycle, y.cycle);
    ASSERT_TRUE(close(x.t_s, y.t_s, 0.0));
    ASSERT_EQ(x.state, y.state);
    ASSERT_EQ(x.mode, y.mode);
    ASSERT_EQ(x.wake_latency_ns, y.wake_latency_ns);
    ASSERT_EQ(x.compute_ns, y.compute_ns);
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const AxisSample& p = x.axes[j];
      const AxisSample& q = y.axes[j];
      const double dp[] = {p.ref_angle_rad,
                           p.ref_velocity_rad_s,
                           p.ref_accel_rad_s2,
                           p.torque_ref_Nm,
                           p.joint_angle_rad,
                           p.proximal_angle_rad,
                           p.motor_velocity_rad_s,
                           p.joint_torque_est_Nm,
                           p.torque_cmd_Nm,
                           p.speed_limit_motor_rad_s,
                           p.error_rad,
                           p.estimates.psi,
                           p.estimates.b,
                           p.estimates.H,
                           p.estimates.theta[0],
                           p.estimates.theta[1],
                           p.estimates.theta[2]};
      const double dq[] = {q.ref_angle_rad,
                           q.ref_velocity_rad_s,
                           q.ref_accel_rad_s2,
                           q.torque_ref_Nm,
                           q.joint_angle_rad,
                           q.proximal_angle_rad,
                           q.motor_velocity_rad_s,
                           q.joint_torque_est_Nm,
                           q.torque_cmd_Nm,
                           q.speed_limit_motor_rad_s,
                           q.error_rad,
                           q.estimates.psi,
                           q.estimates.b,
                           q.estimates.H,
                           q.estimates.theta[0],
                           q.estimates.theta[1],
                           q.estimates.theta[2]};
      for (std::size_t k = 0; k < std::size(dp); ++k)
        ASSERT_TRUE(close(dp[k], dq[k], rel)) << "sample " << i << " joint " << j << " channel " << k;
      ASSERT_EQ(p.in_contact, q.in_contact);
      ASSERT_EQ(p.active, q.active);
      ASSERT_EQ(p.enabled, q.enabled);
      ASSERT_EQ(p.io_ok, q.io_ok);
    }
  }
}

TEST(TrialExport, SampleCsvRoundTripsEveryChannel) {
  const auto samples = test::syntheticSamples(0, 3000);  // NaN, infinities, -0, subnormals included
  std::stringstream si;
  writeSamplesCsv(si, samples);
  const auto back = readSamplesCsv(si);
  expectSame(samples, back, 0.0);  // 17 significant digits: exact
  // -0.0 survives as -0.
  EXPECT_TRUE(std::signbit(back[0].axes[0].estimates.b));

  std::stringstream deg;
  writeSamplesCsv(deg, samples, ExportUnit::Degrees);
  expectSame(samples, readSamplesCsv(deg), 1e-15);  // rad -> deg -> rad: a rounding or two
}

TEST(TrialExport, SampleCsvHeaderNamesEveryChannelWithItsUnit) {
  const auto si = sampleCsvColumns(ExportUnit::Si);
  ASSERT_EQ(si.size(), 6u + 2u * 21u);
  EXPECT_EQ(si[0], "cycle");
  EXPECT_EQ(si[1], "t_s");
  EXPECT_EQ(si[6], "ankle_ref_angle_rad");
  EXPECT_EQ(si[27], "mtp_ref_angle_rad");
  const auto deg = sampleCsvColumns(ExportUnit::Degrees);
  EXPECT_EQ(deg[6], "ankle_ref_angle_deg");
  EXPECT_EQ(deg[7], "ankle_ref_velocity_deg_s");
  EXPECT_EQ(deg[9], "ankle_torque_ref_Nm");  // torques stay N m
  for (const auto& c : si) {
    if (c.find("angle") != std::string::npos) {
      EXPECT_NE(c.find("_rad"), std::string::npos) << c;
    }
  }
  std::stringstream out;
  writeSamplesCsv(out, {});
  std::string header;
  std::getline(out, header);
  EXPECT_EQ(header.substr(0, 20), "cycle,t_s,state,mode");
}

TEST(TrialExport, MalformedCsvSaysWhereAndWhat) {
  const auto samples = test::syntheticSamples(0, 3);
  std::stringstream good;
  writeSamplesCsv(good, samples);
  std::string text = good.str();
  // Break line 3, column 2 (t_s).
  std::size_t line3 = text.find('\n', text.find('\n') + 1) + 1;
  const std::size_t comma = text.find(',', line3);
  text.replace(comma + 1, text.find(',', comma + 1) - comma - 1, "abc");
  std::stringstream bad(text);
  try {
    readSamplesCsv(bad);
    FAIL();
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("line 3"), std::string::npos) << m;
    EXPECT_NE(m.find("t_s"), std::string::npos) << m;
    EXPECT_NE(m.find("abc"), std::string::npos) << m;
  }
  std::stringstream foreign("time,angle\n0,1\n");
  EXPECT_THROW(readSamplesCsv(foreign), std::runtime_error);
  std::stringstream empty;
  EXPECT_THROW(readSamplesCsv(empty), std::runtime_error);
}

TEST(TrialExport, StoredTrialToCsvFile) {
  test::TempDir dir;
  auto store = TrialStore::open(dir / "ws.rrf");
  const TrialId id = store.beginTrial(TrialMeta{});
  const auto samples = test::syntheticSamples(0, 2500);
  store.appendSamples(id, samples.data(), samples.size());
  store.finishTrial(id);
  exportTrialCsv(store, id, dir / "t.csv");
  std::ifstream in(dir / "t.csv");
  expectSame(samples, readSamplesCsv(in), 0.0);
  EXPECT_THROW(exportTrialCsv(store, id, dir / "no-such-dir" / "t.csv"), std::runtime_error);
}

TrialComparison sampleComparison(bool with_baseline) {
  std::vector<LoadedTrial> trials;
  for (int k = 0; k < 3; ++k) {
    test::SyntheticTrialSpec sp;
    const double e = 0.001 * (k + 1);
    sp.error = [e](double, bool) { return e; };
    sp.mtp = k == 0;
    LoadedTrial t;
    t.summary.id = TrialId{k + 1};
    t.summary.controller = k < 2 ? "pid" : "adaptive";
    t.summary.footwear_id = "shoe,\"A\"";  // needs CSV quoting
    t.summary.tags = {"a<b"};              // needs HTML escaping
    TrialContext ctx;
    ctx.steady_start_s = 2.0;
    ctx.reference_period_s = 0.8;
    t.meta.config_json = trialConfigJson(EngineConfig{}, ctx);
    t.samples = test::syntheticTrial(sp);
    trials.push_back(std::move(t));
  }
  return compareLoadedTrials(trials, ComparisonOptions{}, with_baseline ? &trials[0] : nullptr);
}

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (ch == '"') {
        quoted = false;
      } else {
        cell += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      out.push_back(cell);
      cell.clear();
    } else {
      cell += ch;
    }
  }
  out.push_back(cell);
  return out;
}

TEST(TrialExport, ComparisonCsvHasOneLinePerTrialJointAndGroupJoint) {
  const TrialComparison c = sampleComparison(true);
  std::stringstream out;
  writeComparisonCsv(out, c, ExportUnit::Degrees);
  std::string line;
  std::getline(out, line);
  const auto header = splitCsvLine(line);
  ASSERT_EQ(header.size(), 24u);
  EXPECT_EQ(header[9], "steady_rmse_deg");
  std::vector<std::vector<std::string>> rows;
  while (std::getline(out, line)) rows.push_back(splitCsvLine(line));
  // Trials: 1 (ankle + MTP), 2, 3 -> 4 lines; groups: pid (ankle, MTP), adaptive (ankle) -> 3 lines.
  ASSERT_EQ(rows.size(), 7u);
  for (const auto& r : rows) ASSERT_EQ(r.size(), header.size());
  EXPECT_EQ(rows[0][0], "trial");
  EXPECT_EQ(rows[0][4], "shoe,\"A\"");
  EXPECT_NEAR(std::stod(rows[0][9]), radToDeg(0.001), 1e-9);
  EXPECT_EQ(rows[0][23], "1");  // the baseline
  // Trial 2 (pid, ankle): 2 mrad, 1 mrad above the baseline.
  EXPECT_EQ(rows[2][2], "2");
  EXPECT_NEAR(std::stod(rows[2][18]), radToDeg(0.001), 1e-9);
  // The pid group's ankle line: mean 1.5 mrad, SD 0.707 mrad, n 2.
  EXPECT_EQ(rows[3][0], "group");
  EXPECT_EQ(rows[3][1], "pid");
  EXPECT_EQ(rows[3][7], "ankle");
  EXPECT_EQ(rows[3][16], "2");
  EXPECT_NEAR(std::stod(rows[3][9]), radToDeg(0.0015), 1e-9);
  EXPECT_NEAR(std::stod(rows[3][17]), radToDeg(0.001 / std::sqrt(2.0)), 1e-9);
}

TEST(TrialExport, ComparisonJsonCarriesTheSameFigures) {
  const TrialComparison c = sampleComparison(true);
  std::stringstream out;
  writeComparisonJson(out, c);
  const auto j = nlohmann::json::parse(out.str());
  EXPECT_EQ(j["group_by"], "controller");
  EXPECT_EQ(j["baseline"], 1);
  ASSERT_EQ(j["rows"].size(), 3u);
  EXPECT_NEAR(j["rows"][1]["joints"]["ankle"]["steady_rmse_rad"].get<double>(), 0.002, 1e-12);
  EXPECT_NEAR(j["rows"][1]["joints"]["ankle"]["baseline_deviation"]["delta_steady_rmse_rad"].get<double>(), 0.001,
              1e-12);
  EXPECT_FALSE(j["rows"][1]["joints"].contains("mtp"));  // trial 2 ran the ankle only
  ASSERT_EQ(j["groups"].size(), 2u);
  EXPECT_NEAR(j["groups"][0]["joints"]["ankle"]["steady_rmse_rad"]["mean"].get<double>(), 0.0015, 1e-12);
  EXPECT_TRUE(j["groups"][1]["joints"]["ankle"]["steady_rmse_rad"]["sd"].is_null());  // one trial
}

TEST(TrialExport, HtmlReportHasTheTableChartsAndImages) {
  const TrialComparison c = sampleComparison(false);
  HtmlReportOptions o;
  o.images.push_back({"plots/overlay.png", "Overlay <all>"});
  test::SyntheticTrialSpec sp;
  GaitCycleOptions go;
  go.period_s = 0.8;
  o.gait_cycles.push_back({TrialId{1}, "#1 pid", segmentGaitCycles(test::syntheticTrial(sp), go)});
  std::stringstream out;
  writeHtmlReport(out, c, o);
  const std::string h = out.str();
  EXPECT_EQ(h.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(h.find("</html>"), std::string::npos);
  EXPECT_NE(h.find("<h2>Ankle</h2>"), std::string::npos);
  EXPECT_NE(h.find("<h2>MTP</h2>"), std::string::npos);
  EXPECT_NE(h.find("a&lt;b"), std::string::npos);  // escaped
  EXPECT_EQ(h.find("a<b"), std::string::npos);
  EXPECT_NE(h.find("<img src='plots/overlay.png'"), std::string::npos);
  EXPECT_NE(h.find("Overlay &lt;all&gt;"), std::string::npos);
  // Bar charts (ankle, MTP) and gait-cycle charts (angle and error of trial 1's ankle).
  std::size_t svgs = 0;
  for (std::size_t p = h.find("<svg"); p != std::string::npos; p = h.find("<svg", p + 1)) ++svgs;
  EXPECT_EQ(svgs, 4u);
  EXPECT_NE(h.find("12 cycles (period"), std::string::npos);
  // The table's figure for trial 2 in degrees, 4 significant digits: 0.002 rad = 0.1146 deg.
  EXPECT_NE(h.find("<td>0.1146</td>"), std::string::npos);
}

}  // namespace
}  // namespace rrf
