#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "ccm_check.hpp"
#include "cli_run.hpp"
#include "footwear/cycle_trends.hpp"
#include "trial/store/durability_log.hpp"
#include "twin/shoe_model.hpp"
#include "twin/twin_params_file.hpp"

namespace rrf::cli {
namespace {

constexpr double kStride = 0.864;

std::filesystem::path tempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("rrf-durability-" + std::to_string(::getpid()) + "-" + name);
}

std::string resource(const std::string& rel) { return std::string(RRF_RESOURCES_DIR) + "/" + rel; }

// The protocol key naming the shipped profiles (the Fukuchi ankle and the synthetic MTP).
const std::string kShippedProfile =
    R"("profile": {"file": ")" + resource("profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv") + R"(",
    "map": "pct=pct_gait_cycle,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms",
    "mtp_file": ")" +
    resource("profiles/synthetic_mtp_running_3p5ms.csv") +
    R"(", "mtp_map": "pct=pct_gait_cycle,mtp=mtp_deg,contact=contact", "stride_s": 0.864})";

// A short protocol over the shipped profiles: small baselines so that the rules run within it.
std::string protocolFile(
    const std::string& name, std::uint64_t cycles, const std::string& pauses,
    const std::string& raw = R"({"first_cycles": 2, "every_cycles": 5, "last_cycles": 2, "flagged": false})") {
  const auto file = tempPath(name);
  std::ofstream(file) << R"({"format": "rrf-durability-protocol", "version": 1, "name": ")" << name << R"(",
    )" << kShippedProfile
                      << R"(, "controller": "pid", "cycles": )" << cycles << R"(, "ramp_in_cycles": 1,
    "pauses": )" << pauses
                      << R"(, "raw_samples": )" << raw << R"(,
    "trends": [{"quantity": "bending_stiffness", "joint": "mtp", "baseline_cycles": 5, "window_cycles": 3, "confirm_cycles": 2}],
    "maintenance": {"baseline_cycles": 5}})";
  return file.string();
}

struct Ws {
  std::filesystem::path file;
  explicit Ws(const std::string& name) : file(tempPath(name)) { std::filesystem::remove(file); }
  ~Ws() {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(file.string() + suffix);
  }
};

// The running samples of a trial, as the cycle numbers they belong to (cycle -1: the ramp-in).
std::set<long> cyclesWithSamples(const std::vector<EngineSample>& samples, double ramp_s, std::uint64_t first) {
  std::set<long> out;
  for (const EngineSample& s : samples)
    if (s.state == EngineState::Running)
      out.insert(s.t_s < ramp_s
                     ? -1L
                     : static_cast<long>(first) + static_cast<long>(std::floor((s.t_s - ramp_s) / kStride + 1e-9)));
  return out;
}

TEST(TrialCliDurability, RunsPausesResumesAndCompletesWithEveryCycleStoredOnce) {
  Ws ws("pauses.rrfw");
  const std::string protocol = protocolFile("pauses", 24, R"([{"every_cycles": 10, "prompt": "check the upper"}])");
  CliRun r = run({"durability", "--protocol", protocol, "--workspace", ws.file.string(), "--footwear", "shoe-A",
                  "--operator", "M. Nguyen"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("paused after 10 cycles: check the upper"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("resume with: rrf-trial durability --resume 1 --workspace"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("disk needed about"), std::string::npos) << r.out;

  r = run({"durability-list", "--workspace", ws.file.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("1  paused  10/24 cycles"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("footwear shoe-A"), std::string::npos) << r.out;

  r = run({"durability", "--resume", "1", "--workspace", ws.file.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("paused after 20 cycles"), std::string::npos) << r.out;
  r = run({"durability", "--resume", "1", "--workspace", ws.file.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("completed: 24 cycles"), std::string::npos) << r.out;

  TrialStore store = TrialStore::open(ws.file);
  DurabilityLog log = DurabilityLog::open(ws.file);
  const DurabilityRun run1 = log.run(1);
  EXPECT_EQ(run1.status, RunStatus::Completed);
  EXPECT_EQ(run1.footwear_id, "shoe-A");
  const auto cycles = log.cycles(1);
  ASSERT_EQ(cycles.size(), 24u);
  for (std::size_t k = 0; k < cycles.size(); ++k) {
    EXPECT_EQ(cycles[k].metrics.index, k);
    EXPECT_TRUE(cycles[k].metrics.complete) << k;
    EXPECT_EQ(cycles[k].segment, static_cast<std::int64_t>(k / 10)) << k;
    for (Joint j : kAllJoints) EXPECT_TRUE(cycles[k].metrics.joints[jointIndex(j)].present) << k;
  }
  const auto segments = log.segments(1);
  ASSERT_EQ(segments.size(), 3u);
  EXPECT_EQ(segments[1].first_cycle, 10u);
  EXPECT_EQ(segments[2].first_cycle, 20u);
  std::vector<NoticeKind> kinds;
  for (const auto& n : log.notices(1))
    if (n.kind != NoticeKind::Detection && n.kind != NoticeKind::Maintenance) kinds.push_back(n.kind);
  EXPECT_EQ(kinds, (std::vector<NoticeKind>{NoticeKind::Start, NoticeKind::Pause, NoticeKind::Resume, NoticeKind::Pause,
                                            NoticeKind::Resume, NoticeKind::End}));

  // The raw samples of segment 0 (cycles 0-9): the ramp-in, the first 2, every 5th (4, 9), the last 2
  // (8, 9), and the tail after the last cycle (its first sample is "cycle 10").
  const auto samples = store.loadSamples(*segments[0].trial);
  EXPECT_EQ(cyclesWithSamples(samples, kStride, 0), (std::set<long>{-1, 0, 1, 4, 8, 9, 10}));
  for (std::size_t i = 1; i < samples.size(); ++i) {
    ASSERT_GT(samples[i].cycle, samples[i - 1].cycle) << "in the engine's order";
    if (samples[i].state == EngineState::Running && samples[i - 1].state == EngineState::Running) {
      ASSERT_GT(samples[i].t_s, samples[i - 1].t_s) << "running samples in time order";
    }
  }
  // Segment 2 (cycles 20-23) restarts its trial time: first 2 are not among them; 24th (index 24 - 1) is.
  const auto last = store.loadSamples(*segments[2].trial);
  EXPECT_EQ(cyclesWithSamples(last, kStride, 20), (std::set<long>{-1, 22, 23, 24}))
      << "cycle 24 is the tail after the last cycle (stopping)";
  for (const auto& c : log.cycles(1, 20, 24)) EXPECT_EQ(c.raw_kept, c.metrics.index >= 22) << c.metrics.index;
  // Each segment is a trial in hybrid mode, tagged, with the footwear id.
  const TrialMeta meta = store.meta(*segments[1].trial);
  EXPECT_EQ(meta.mode, "hybrid");
  EXPECT_EQ(meta.footwear_id, "shoe-A");
  EXPECT_NE(std::find(meta.tags.begin(), meta.tags.end(), "durability"), meta.tags.end());
}

TEST(TrialCliDurability, WritesTheReportAndThePerCycleTable) {
  Ws ws("report.rrfw");
  const std::string protocol = protocolFile("report", 12, "[]");
  ASSERT_EQ(run({"durability", "--protocol", protocol, "--workspace", ws.file.string(), "--footwear", "shoe <B>"}).code,
            0);
  const auto csv = tempPath("cycles.csv"), html = tempPath("report.html");
  const CliRun r = run({"durability-report", "--workspace", ws.file.string(), "--run", "1", "--csv", csv.string(),
                        "--html", html.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream c(csv);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(c, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 2u + 12u);
  EXPECT_EQ(lines[1].rfind(
                "cycle,segment,start_s,end_s,samples,complete,flags,raw_kept,ankle_present,ankle_angle_max_rad", 0),
            0u);
  EXPECT_NE(lines[1].find("mtp_bending_stiffness_Nm_per_rad"), std::string::npos);
  EXPECT_EQ(lines[2].rfind("0,0,", 0), 0u);
  std::stringstream h;
  h << std::ifstream(html).rdbuf();
  EXPECT_NE(h.str().find("Footwear shoe &lt;B&gt;"), std::string::npos) << "escaped";
  EXPECT_NE(h.str().find("<svg"), std::string::npos);
  EXPECT_NE(h.str().find("bending stiffness"), std::string::npos);
  // Two shoes side by side; the per-cycle table is one run's.
  ASSERT_EQ(run({"durability", "--protocol", protocol, "--workspace", ws.file.string(), "--footwear", "shoe-C"}).code,
            0);
  const CliRun both =
      run({"durability-report", "--workspace", ws.file.string(), "--run", "1", "--run", "2", "--html", html.string()});
  ASSERT_EQ(both.code, 0) << both.err;
  std::stringstream h2;
  h2 << std::ifstream(html).rdbuf();
  EXPECT_NE(h2.str().find("<h2>Across shoes</h2>"), std::string::npos);
  EXPECT_NE(h2.str().find("shoe-C"), std::string::npos);
  EXPECT_NE(h2.str().find("controller, mode</th><td class=l>pid, hybrid"), std::string::npos);
  const CliRun two_csv =
      run({"durability-report", "--workspace", ws.file.string(), "--run", "1", "--run", "2", "--csv", csv.string()});
  EXPECT_EQ(two_csv.code, 2);
  EXPECT_NE(two_csv.err.find("--csv writes one run's per-cycle table: give one --run"), std::string::npos);
  std::filesystem::remove(csv);
  std::filesystem::remove(html);
}

TEST(TrialCliDurability, AnOperatorStopKeepsTheCyclesAndResumeContinuesThem) {
  Ws ws("stop.rrfw");
  const std::string protocol = protocolFile("stop", 8, "[]");
  CliRun r = run({"durability", "--protocol", protocol, "--workspace", ws.file.string(), "--stop-after-cycles", "2"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("stopped after the cycles asked for at cycle"), std::string::npos) << r.out;
  std::uint64_t done = 0;
  {
    TrialStore store = TrialStore::open(ws.file);
    DurabilityLog log = DurabilityLog::open(ws.file);
    EXPECT_EQ(log.run(1).status, RunStatus::Stopped);
    done = log.cyclesDone(1);
    EXPECT_GE(done, 2u);
    EXPECT_LT(done, 8u);
  }
  r = run({"durability", "--resume", "1", "--workspace", ws.file.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  TrialStore store = TrialStore::open(ws.file);
  DurabilityLog log = DurabilityLog::open(ws.file);
  const auto cycles = log.cycles(1);
  ASSERT_EQ(cycles.size(), 8u);
  for (std::size_t k = 0; k < cycles.size(); ++k) EXPECT_EQ(cycles[k].metrics.index, k);
  EXPECT_EQ(log.segments(1)[1].first_cycle, done);
  r = run({"durability", "--resume", "1", "--workspace", ws.file.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("durability run 1 is completed (8 cycles); there is nothing to resume"), std::string::npos)
      << r.err;
}

// A power cut: the process is killed mid-run. The next resume finds the run interrupted and goes on
// from its last stored cycle; no cycle is lost or stored twice.
TEST(TrialCliDurability, AKilledRunResumesFromItsLastStoredCycle) {
  Ws ws("crash.rrfw");
  const std::string protocol = protocolFile("crash", 3000, "[]");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    run({"durability", "--protocol", protocol, "--workspace", ws.file.string()});
    _exit(0);
  }
  // Wait until some cycles are stored, then kill it.
  std::uint64_t seen = 0;
  for (int i = 0; i < 600 && seen < 200; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    try {
      if (!std::filesystem::exists(ws.file)) continue;
      DurabilityLog log = DurabilityLog::open(ws.file);
      seen = log.listRuns().empty() ? 0 : log.cyclesDone(1);
    } catch (const TrialStoreError&) {
    }
  }
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed (" << seen << " cycles seen)";
  ASSERT_GE(seen, 200u);
  std::uint64_t stored = 0;
  {
    TrialStore store = TrialStore::open(ws.file);
    DurabilityLog log = DurabilityLog::open(ws.file);
    EXPECT_EQ(log.run(1).status, RunStatus::Interrupted);
    stored = log.cyclesDone(1);
    EXPECT_GE(stored, seen);
    EXPECT_LT(stored, 3000u);
  }
  const CliRun r = run({"durability", "--resume", "1", "--workspace", ws.file.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  TrialStore store = TrialStore::open(ws.file);
  DurabilityLog log = DurabilityLog::open(ws.file);
  const auto cycles = log.cycles(1);
  ASSERT_EQ(cycles.size(), 3000u);
  for (std::size_t k = 0; k < cycles.size(); ++k) ASSERT_EQ(cycles[k].metrics.index, k);
  EXPECT_EQ(log.segments(1).back().first_cycle, stored);
  bool interrupted = false;
  for (const auto& n : log.notices(1)) interrupted = interrupted || n.kind == NoticeKind::Interrupted;
  EXPECT_TRUE(interrupted);
  EXPECT_EQ(store.checkIntegrity(), "ok");
}

TEST(TrialCliDurability, RefusesWhatItCannotRunAndSaysWhy) {
  Ws ws("refuse.rrfw");
  const std::string protocol = protocolFile("refuse", 5, "[]");
  CliRun r = run({"durability", "--protocol", protocol, "--workspace", ws.file.string(), "--profile", "x.csv"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--profile is given by the protocol (\"refuse\"): drop it from the command line"),
            std::string::npos)
      << r.err;
  r = run({"durability", "--workspace", ws.file.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("give --protocol FILE (a new run) or --resume RUN (continue one)"), std::string::npos) << r.err;
  r = run({"durability", "--protocol", protocol, "--workspace", ws.file.string(), "--duration", "5"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--duration: the protocol says how long the run lasts"), std::string::npos) << r.err;
  const auto bad = tempPath("bad.json");
  std::ofstream(bad) << R"({"format": "rrf-durability-protocol", "version": 1, "name": "b", "cycles": 5, "pauses": 3})";
  r = run({"durability", "--protocol", bad.string(), "--workspace", ws.file.string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("durability protocol: " + bad.string() + ": pauses: must be a list"), std::string::npos)
      << r.err;
  r = run({"durability", "--resume", "7", "--workspace", ws.file.string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no durability run 7"), std::string::npos) << r.err;
  std::filesystem::remove(bad);
}

TEST(TrialCliDurability, TheShippedProtocolReadsAndPlansItsCycles) {
  Ws ws("shipped.rrfw");
  const CliRun r = run({"durability", "--protocol", resource("protocols/running-shoe-10k.json"), "--workspace",
                        ws.file.string(), "--stop-after-cycles", "1"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"Running shoe, 10,000 cycles, inspection every 2,000\": 0 of 10000 cycles done"),
            std::string::npos)
      << r.out;
}

}  // namespace
}  // namespace rrf::cli

namespace rrf::cli {
namespace {

// The CCM health check: a twin whose cables wear fast (friction +2 per 1000 rad of proximal travel,
// about +6.6 % per 5 ankle cycles and +1.9 % at the MTP, whose pulley travels less). Checks at cycles 0
// and 30: the ankle's kappa_eta is re-identified about 40 % higher (the wear law gives 1 + 2 x 32 cycles x
// 6.18 rad / 1000 = 1.40; the 5 s excitations' fit is good to a few %), past the 25 % limit: a warning;
// the MTP's about 12 %: none.
TEST(TrialCliDurability, TheCcmCheckReidentifiesTheFrictionAndWarnsWhenItRises) {
  Ws ws("ccm.rrfw");
  RigTwinParams twin = loadTwinParamsFile(resource("twin/durability-twin.json"));
  for (AxisTwinParams* a : {&twin.ankle, &twin.mtp}) a->wear.friction_rise_per_krad = 2.0;
  const auto twin_file = tempPath("wear-twin.json");
  std::ofstream(twin_file) << twinParamsToJson(twin);
  const auto file = tempPath("ccm.json");
  std::ofstream(file) << R"({"format": "rrf-durability-protocol", "version": 1, "name": "ccm",
    )" << kShippedProfile
                      << R"(, "controller": "pid", "cycles": 40, "ramp_in_cycles": 1,
    "reidentify_every_cycles": 30, "reidentify_excitation_s": 5, "reidentify_max_iterations": 12})";
  const CliRun r =
      run({"durability", "--protocol", file.string(), "--workspace", ws.file.string(), "--twin", twin_file.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  TrialStore store = TrialStore::open(ws.file);
  DurabilityLog log = DurabilityLog::open(ws.file);
  std::vector<DurabilityNotice> checks, warnings;
  for (const auto& n : log.notices(1)) {
    if (n.kind == NoticeKind::Reidentification) checks.push_back(n);
    if (n.kind == NoticeKind::Maintenance) warnings.push_back(n);
  }
  ASSERT_EQ(checks.size(), 2u) << r.out;
  EXPECT_EQ(checks[0].cycle, 0u);
  EXPECT_EQ(checks[1].cycle, 30u);
  const auto first = ccmCheckFromJson(checks[0].data_json), second = ccmCheckFromJson(checks[1].data_json);
  ASSERT_EQ(first.size(), 2u);
  ASSERT_EQ(second.size(), 2u);
  const double ankle_rise = second[0].kappa_eta_Nm / first[0].kappa_eta_Nm - 1.0;
  const double mtp_rise = second[1].kappa_eta_Nm / first[1].kappa_eta_Nm - 1.0;
  EXPECT_NEAR(ankle_rise, 0.40, 0.12) << r.out;
  EXPECT_NEAR(mtp_rise, 0.12, 0.10) << r.out;
  ASSERT_EQ(warnings.size(), 1u) << r.out;
  EXPECT_NE(warnings[0].text.find("CCM maintenance due (ankle): friction (kappa_eta) up"), std::string::npos)
      << warnings[0].text;
  // Each check's excitations are trials of the workspace, tagged.
  const TrialMeta m = store.meta(first[0].trial);
  EXPECT_NE(std::find(m.tags.begin(), m.tags.end(), "ccm-check"), m.tags.end());
  EXPECT_EQ(m.mode, "position");
  EXPECT_EQ(log.cyclesDone(1), 40u);
  std::filesystem::remove(twin_file);
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace rrf::cli

namespace rrf::cli {
namespace {

// The detection of a softening shoe, end to end: a twin whose MTP shoe loses 30 % of its stiffness with
// a 300-touchdown scale. The cycle the rule should name is what the same rule names on the shoe's true
// stiffness, cycle by cycle (s(N) k, N = the touchdowns up to that cycle: the 2 ramp-in cycles and this
// one). The measured one may differ by the noise of the fitted stiffness (about 2 % per cycle: the
// window's mean moves by 0.3 %, at the crossing's 0.06 % per cycle about 5 cycles) and by its departure
// from proportionality at 5 N m (under 1.5 % of the change, docs/footwear.md: about 10 cycles here):
// within 30 cycles.
TEST(TrialCliDurability, ASofteningShoeIsDetectedAtTheCycleItsTrueStiffnessSays) {
  Ws ws("soften.rrfw");
  RigTwinParams twin;
  twin.mtp.shoe.softening_loss_fraction = 0.3;
  twin.mtp.shoe.softening_cycles = 300.0;
  const auto twin_file = tempPath("soft-twin.json");
  std::ofstream(twin_file) << twinParamsToJson(twin);
  const auto file = tempPath("soften.json");
  std::ofstream(file) << R"({"format": "rrf-durability-protocol", "version": 1, "name": "soften",
    )" << kShippedProfile
                      << R"(, "controller": "pid", "cycles": 500, "ramp_in_cycles": 2,
    "trends": [{"quantity": "bending_stiffness", "joint": "mtp", "limit_fraction": 0.10}]})";
  const CliRun r =
      run({"durability", "--protocol", file.string(), "--workspace", ws.file.string(), "--twin", twin_file.string()});
  ASSERT_EQ(r.code, 0) << r.err;

  // What the rule names on the true stiffness.
  CycleTrendMonitor truth({TrendRule{CycleQuantity::BendingStiffness, Joint::Mtp, 0.10}});
  std::optional<std::uint64_t> expected;
  for (std::uint64_t k = 0; k < 500 && !expected; ++k) {
    CycleMetrics m;
    m.index = k;
    m.joints[jointIndex(Joint::Mtp)].present = 1;
    m.joints[jointIndex(Joint::Mtp)].bending_stiffness_Nm_per_rad =
        twin.mtp.shoe.stiffness_Nm_per_rad * shoeSofteningFactor(twin.mtp.shoe, static_cast<double>(k + 2 + 1));
    for (const TrendDetection& d : truth.add(m)) expected = d.cycle;
  }
  ASSERT_TRUE(expected.has_value());

  TrialStore store = TrialStore::open(ws.file);
  DurabilityLog log = DurabilityLog::open(ws.file);
  std::optional<std::uint64_t> named;
  for (const auto& n : log.notices(1))
    if (n.kind == NoticeKind::Detection && n.text.find("MTP bending stiffness down") != std::string::npos)
      named = nlohmann::json::parse(n.data_json).at("cycle").get<std::uint64_t>();
  ASSERT_TRUE(named.has_value()) << r.out;
  std::printf("softening shoe: the true stiffness names cycle %llu, the measured one %llu\n",
              static_cast<unsigned long long>(*expected), static_cast<unsigned long long>(*named));
  EXPECT_NEAR(static_cast<double>(*named), static_cast<double>(*expected), 30.0) << r.out;
  std::filesystem::remove(twin_file);
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace rrf::cli
