// One control loop for every trial: the same trial run by `rrf-trial run` (measured only), by
// `rrf-trial run --workspace` (recorded), by runSimTrial (the calibration tests' and benchmarks' path)
// and in the workbench's session (configured through the engine calls the panels make, armed and
// started at the same cycle boundaries) gives bit-identical samples and the same RMSE to the last bit.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/units.hpp"
#include "reference/sine_reference.hpp"
#include "reference/torque_reference.hpp"
#include "trial/sim_trial.hpp"
#include "trial/store/trial_store.hpp"
#include "trial/trial_comparison.hpp"
#include "trial/trial_sequence.hpp"
#include "trial_cli.hpp"
#include "window/workbench_session.hpp"

namespace rrf::gui {
namespace {

constexpr std::uint64_t kSeed = 3;
constexpr double kDurationS = 4.0;

std::vector<std::string> cliArgs(const char* controller) {
  return {"run",
          "--trials",
          "1",
          "--seed",
          std::to_string(kSeed),
          "--duration",
          "4",
          "--steady-start",
          "1",
          "--ramp",
          "1",
          "--controller",
          controller,
          "--format",
          "json"};
}

std::vector<EngineSample> running(const std::vector<EngineSample>& all) {
  std::vector<EngineSample> r;
  for (const EngineSample& s : all)
    if (s.state == EngineState::Running) r.push_back(s);
  return r;
}

// Every field but the two timings of the machine (wake latency, compute time), bit for bit.
void expectSameSamples(const std::vector<EngineSample>& a, const std::vector<EngineSample>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  ASSERT_GT(a.size(), 3000u) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EngineSample x = a[i], y = b[i];
    x.wake_latency_ns = y.wake_latency_ns = 0;
    x.compute_ns = y.compute_ns = 0;
    ASSERT_EQ(x.t_s, y.t_s) << what << ", sample " << i;
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const AxisSample &p = x.axes[j], &q = y.axes[j];
      ASSERT_EQ(0, std::memcmp(&p.joint_angle_rad, &q.joint_angle_rad, sizeof(double))) << what << ", sample " << i;
      ASSERT_EQ(0, std::memcmp(&p.torque_cmd_Nm, &q.torque_cmd_Nm, sizeof(double))) << what << ", sample " << i;
      ASSERT_EQ(0, std::memcmp(&p.estimates, &q.estimates, sizeof(AdaptiveEstimates))) << what << ", sample " << i;
      for (double AxisSample::*f :
           {&AxisSample::ref_angle_rad, &AxisSample::ref_velocity_rad_s, &AxisSample::ref_accel_rad_s2,
            &AxisSample::torque_ref_Nm, &AxisSample::proximal_angle_rad, &AxisSample::motor_velocity_rad_s,
            &AxisSample::joint_torque_est_Nm, &AxisSample::speed_limit_motor_rad_s, &AxisSample::error_rad})
        ASSERT_EQ(std::bit_cast<std::uint64_t>(p.*f), std::bit_cast<std::uint64_t>(q.*f)) << what << ", sample " << i;
      ASSERT_EQ(p.in_contact, q.in_contact);
      ASSERT_EQ(p.active, q.active);
      ASSERT_EQ(p.enabled, q.enabled);
    }
  }
}

class KeepAll final : public SampleSink {
 public:
  void onSamples(const EngineSample* s, std::size_t n) override { samples.insert(samples.end(), s, s + n); }
  std::vector<EngineSample> samples;
};

// The workbench's session, set up as an operator sets up this trial: the MTP off, the paper's sine on
// the ankle, the chosen law; then Arm, and Start once the rig takes torque.
std::vector<EngineSample> workbenchTrial(PositionLaw law) {
  SessionOptions o;
  o.realtime_thread = false;
  o.seed = kSeed;
  WorkbenchSession session(o);
  Engine& e = session.engine();
  EXPECT_FALSE(e.setAxisEnabled(Joint::Mtp, false));
  EXPECT_FALSE(e.setReference(Joint::Ankle, std::make_shared<SineReference>(paperSine())));
  EXPECT_FALSE(e.setTorqueReference(Joint::Ankle, std::make_shared<ConstantTorque>(0.0)));
  EXPECT_FALSE(e.setPositionLaw(Joint::Ankle, law));
  KeepAll keep;
  session.hub().addSink(&keep);
  TrialSequenceHooks hooks;
  hooks.advance = [&](std::uint64_t n) { e.runCycles(n); };
  hooks.pump = [&] { session.pump(); };
  runTrialSequence(e, static_cast<std::uint64_t>(kDurationS * 1000.0), hooks);
  session.hub().removeSink(&keep);
  return running(keep.samples);
}

double cliRmseDeg(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  EXPECT_EQ(0, cli::runTrialCli(args, out, err)) << err.str();
  const auto j = nlohmann::json::parse(out.str());
  return j["rows"][0]["rmse_deg"][0].get<double>();
}

class OneTrialLoop : public ::testing::TestWithParam<const char*> {};

TEST_P(OneTrialLoop, CliWorkspaceBatchAndWorkbenchGiveBitIdenticalSamples) {
  const std::string controller = GetParam();
  const auto dir =
      std::filesystem::temp_directory_path() / ("rrf-one-loop-" + controller + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string ws = (dir / "w.rrfw").string();

  // rrf-trial run, measured only, and the same run saved into a workspace.
  const double measured_deg = cliRmseDeg(cliArgs(controller.c_str()));
  auto args = cliArgs(controller.c_str());
  args.insert(args.end(), {"--workspace", ws});
  const double saved_deg = cliRmseDeg(args);
  EXPECT_EQ(measured_deg, saved_deg);
  std::vector<EngineSample> stored;
  {
    TrialStore store = TrialStore::open(ws);
    const auto list = store.listTrials();
    ASSERT_EQ(list.size(), 1u);
    stored = running(store.loadSamples(list[0].id));
  }
  // What `rrf-trial compare` computes from the stored samples is what `run` printed.
  EXPECT_EQ(radToDeg(computeTrialMetrics(stored, 1.0).joints[0].metrics.steady_rmse_rad), measured_deg);

  // The workbench.
  const auto law = controller == "pid" ? PositionLaw::Pid : PositionLaw::Adaptive;
  expectSameSamples(stored, workbenchTrial(law), "workspace vs workbench session");

  // runSimTrial (calibration tests, benchmarks).
  SimTrialConfig cfg;
  cfg.controller = controller == "pid" ? ControllerKind::Pid : ControllerKind::Adaptive;
  cfg.joints[0] = JointTrialSetup{std::make_shared<SineReference>(paperSine()), pidFromPaper(), adaptiveFromPaper()};
  cfg.duration_s = kDurationS;
  cfg.steady_start_s = 1.0;
  cfg.ramp_in_s = 1.0;
  cfg.seed = kSeed;
  cfg.record_trace = true;
  const SimTrialResult r = runSimTrial(cfg);
  EXPECT_EQ(radToDeg(r.joints[0].metrics.steady_rmse_rad), measured_deg);
  const JointTrace& tr = r.joints[0].trace;
  ASSERT_EQ(tr.measured_rad.size(), stored.size());
  for (std::size_t i = 0; i < stored.size(); ++i) {
    ASSERT_EQ(std::bit_cast<std::uint64_t>(tr.measured_rad[i]),
              std::bit_cast<std::uint64_t>(stored[i].axes[0].joint_angle_rad))
        << "sample " << i;
    ASSERT_EQ(std::bit_cast<std::uint64_t>(tr.torque_cmd_Nm[i]),
              std::bit_cast<std::uint64_t>(stored[i].axes[0].torque_cmd_Nm))
        << "sample " << i;
  }
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(BothLaws, OneTrialLoop, ::testing::Values("pid", "adaptive"));

}  // namespace
}  // namespace rrf::gui
