#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "common/units.hpp"
#include "engine/engine_types.hpp"
#include "plot/plot_data_model.hpp"

namespace rrf::gui {
namespace {

// Every field of an axis different, from a base value: base + 0.01 x field number.
AxisSample axisSample(double base) {
  AxisSample a;
  a.ref_angle_rad = base + 0.01;
  a.joint_angle_rad = base + 0.02;
  a.error_rad = base + 0.03;
  a.torque_cmd_Nm = base + 0.04;
  a.speed_limit_motor_rad_s = base + 0.05;
  a.torque_ref_Nm = base + 0.06;
  a.joint_torque_est_Nm = base + 0.07;
  a.estimates.psi = base + 0.08;
  a.estimates.b = base + 0.09;
  a.estimates.H = base + 0.10;
  a.estimates.theta = {base + 0.11, base + 0.12, base + 0.13};
  a.ref_velocity_rad_s = -99.0;  // not plotted
  return a;
}

EngineSample sample(std::uint64_t cycle, EngineState state = EngineState::Running) {
  EngineSample s;
  s.cycle = cycle;
  s.t_s = state == EngineState::Running ? static_cast<double>(cycle) * 1e-3 : 0.0;
  s.state = state;
  s.axes[jointIndex(Joint::Ankle)] = axisSample(1.0 + static_cast<double>(cycle));
  s.axes[jointIndex(Joint::Mtp)] = axisSample(-1.0 - static_cast<double>(cycle));
  return s;
}

void feed(PlotDataModel& m, std::uint64_t first_cycle, std::size_t n, EngineState state = EngineState::Running) {
  std::vector<EngineSample> batch;
  for (std::size_t i = 0; i < n; ++i) batch.push_back(sample(first_cycle + i, state));
  SampleSink& sink = m;  // as the hub sees it
  sink.onSamples(batch.data(), batch.size());
}

TEST(PlotDataModel, FillsEveryChannelOfBothJointsInSi) {
  PlotDataModel m(1000.0);
  feed(m, 0, 3);
  for (Joint j : kAllJoints) {
    for (std::size_t k = 0; k < kPlotChannelCount; ++k) {
      const SignalBuffer& b = m.buffer(j, kAllPlotChannels[k]);
      ASSERT_EQ(b.size(), 3u);
      for (std::size_t i = 0; i < 3; ++i) {
        const double base = j == Joint::Ankle ? 1.0 + static_cast<double>(i) : -1.0 - static_cast<double>(i);
        EXPECT_DOUBLE_EQ(b.v(i), base + 0.01 * static_cast<double>(k + 1))
            << PlotDataModel::channelName(kAllPlotChannels[k]) << " of " << jointName(j);
      }
    }
  }
  // Spot checks by name: SI, not degrees.
  EXPECT_DOUBLE_EQ(m.buffer(Joint::Ankle, PlotChannel::Angle).v(0), 1.02);
  EXPECT_DOUBLE_EQ(m.buffer(Joint::Mtp, PlotChannel::Theta3).v(2), -3.0 + 0.13);
}

TEST(PlotDataModel, TimeIsTheCycleOverTheRate) {
  PlotDataModel m(500.0);
  feed(m, 1000, 10);
  const SignalBuffer& b = m.buffer(Joint::Ankle, PlotChannel::Angle);
  ASSERT_EQ(b.size(), 10u);
  for (std::size_t i = 0; i < 10; ++i) EXPECT_DOUBLE_EQ(b.t(i), static_cast<double>(1000 + i) / 500.0);
  EXPECT_DOUBLE_EQ(m.latestT(), 1009.0 / 500.0);
  EXPECT_DOUBLE_EQ(m.earliestT(), 2.0);
  EXPECT_EQ(m.samplesReceived(), 10u);
}

TEST(PlotDataModel, TimeKeepsAdvancingWhileTheEngineIdles) {
  PlotDataModel m(1000.0);
  feed(m, 0, 100, EngineState::Running);
  feed(m, 100, 100, EngineState::Idle);  // t_s is 0 when idle; the plot time is not
  const SignalBuffer& b = m.buffer(Joint::Ankle, PlotChannel::RefAngle);
  ASSERT_EQ(b.size(), 200u);
  for (std::size_t i = 1; i < b.size(); ++i) EXPECT_GT(b.t(i), b.t(i - 1));
  EXPECT_DOUBLE_EQ(m.latestT(), 0.199);
}

TEST(PlotDataModel, TimeNeverGoesBackWhenTheCycleCountRestarts) {
  PlotDataModel m(1000.0);
  feed(m, 5000, 10);  // up to 5.009 s
  feed(m, 0, 10);     // a new engine
  const SignalBuffer& b = m.buffer(Joint::Mtp, PlotChannel::Error);
  ASSERT_EQ(b.size(), 20u);
  for (std::size_t i = 1; i < b.size(); ++i) EXPECT_NEAR(b.t(i) - b.t(i - 1), 1e-3, 1e-9);
  EXPECT_NEAR(m.latestT(), 5.019, 1e-9);
  feed(m, 10, 1);  // and continues at the new engine's pace
  EXPECT_NEAR(m.latestT(), 5.020, 1e-9);
}

TEST(PlotDataModel, KeepsTheHistoryItWasSizedFor) {
  PlotDataModel m(100.0, 2.0);
  EXPECT_EQ(m.capacity(), 200u);
  feed(m, 0, 350);
  const SignalBuffer& b = m.buffer(Joint::Ankle, PlotChannel::TorqueCmd);
  EXPECT_EQ(b.size(), 200u);
  EXPECT_DOUBLE_EQ(m.earliestT(), 1.5);
  EXPECT_DOUBLE_EQ(m.latestT(), 3.49);
  EXPECT_DOUBLE_EQ(b.v(0), 1.0 + 150.0 + 0.04);
}

TEST(PlotDataModel, DefaultHistoryIsSixtySecondsPreallocated) {
  const PlotDataModel m(1000.0);
  EXPECT_EQ(m.capacity(), 60'000u);
  EXPECT_EQ(m.buffer(Joint::Mtp, PlotChannel::H).capacity(), 60'000u);
  EXPECT_TRUE(m.empty());
}

TEST(PlotDataModel, ClearDropsThePointsButTheTimeContinues) {
  PlotDataModel m(1000.0);
  feed(m, 0, 50);
  m.clear();
  EXPECT_TRUE(m.empty());
  EXPECT_EQ(m.buffer(Joint::Ankle, PlotChannel::Angle).size(), 0u);
  feed(m, 50, 5);
  EXPECT_EQ(m.buffer(Joint::Ankle, PlotChannel::Angle).size(), 5u);
  EXPECT_DOUBLE_EQ(m.earliestT(), 0.050);
}

TEST(PlotDataModel, AnglesAreShownInDegreesAndTheRestInSi) {
  for (PlotChannel c : kAllPlotChannels) {
    const bool angle = c == PlotChannel::RefAngle || c == PlotChannel::Angle || c == PlotChannel::Error;
    EXPECT_EQ(PlotDataModel::isAngle(c), angle) << PlotDataModel::channelName(c);
    EXPECT_DOUBLE_EQ(PlotDataModel::toDisplay(c, 0.5), angle ? radToDeg(0.5) : 0.5);
    EXPECT_EQ(std::string(PlotDataModel::displayUnit(c)) == "deg", angle);
  }
  EXPECT_STREQ(PlotDataModel::displayUnit(PlotChannel::TorqueCmd), "N m");
  EXPECT_STREQ(PlotDataModel::displayUnit(PlotChannel::JointTorque), "N m");
  EXPECT_STREQ(PlotDataModel::displayUnit(PlotChannel::SpeedLimit), "rad/s");
  EXPECT_STREQ(PlotDataModel::displayUnit(PlotChannel::H), "rad/s^2");
}

TEST(PlotDataModel, ChannelNamesAreDistinct) {
  std::set<std::string> names;
  for (PlotChannel c : kAllPlotChannels) names.insert(PlotDataModel::channelName(c));
  EXPECT_EQ(names.size(), kPlotChannelCount);
  EXPECT_STREQ(PlotDataModel::channelName(PlotChannel::Angle), "angle");
}

TEST(PlotDataModel, ANonPositiveRateIsTakenAsOneKilohertz) {
  const PlotDataModel m(0.0);
  EXPECT_DOUBLE_EQ(m.rateHz(), 1000.0);
  EXPECT_EQ(m.capacity(), 60'000u);
}

}  // namespace
}  // namespace rrf::gui
