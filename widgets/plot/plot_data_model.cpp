#include "plot/plot_data_model.hpp"

#include <cmath>

#include "common/units.hpp"

namespace rrf::gui {

PlotDataModel::PlotDataModel(double rate_hz, double history_s)
    : rate_hz_(rate_hz > 0.0 && std::isfinite(rate_hz) ? rate_hz : 1000.0),
      period_s_(1.0 / rate_hz_),
      capacity_(static_cast<std::size_t>(
          std::ceil(rate_hz_ * (history_s > 0.0 && std::isfinite(history_s) ? history_s : 60.0)))) {
  if (capacity_ == 0) capacity_ = 1;
  buffers_.reserve(rrf::kJointCount * kPlotChannelCount);
  for (std::size_t i = 0; i < rrf::kJointCount * kPlotChannelCount; ++i) buffers_.emplace_back(capacity_);
}

void PlotDataModel::onSamples(const rrf::EngineSample* samples, std::size_t count) {
  for (std::size_t k = 0; k < count; ++k) {
    const rrf::EngineSample& s = samples[k];
    double t = static_cast<double>(s.cycle) / rate_hz_ + offset_s_;
    if (have_time_ && !(t > last_time_s_)) {
      // The cycle count restarted (or repeated): continue one period after the last point.
      offset_s_ += last_time_s_ + period_s_ - t;
      t = last_time_s_ + period_s_;
    }
    have_time_ = true;
    last_time_s_ = t;
    for (rrf::Joint j : rrf::kAllJoints) {
      const rrf::AxisSample& a = s.axes[rrf::jointIndex(j)];
      for (PlotChannel c : kAllPlotChannels) buffers_[slot(j, c)].append(t, valueOf(a, c));
    }
  }
  received_ += count;
}

void PlotDataModel::clear() {
  for (SignalBuffer& b : buffers_) b.clear();
}

const char* PlotDataModel::channelName(PlotChannel channel) noexcept {
  switch (channel) {
    case PlotChannel::RefAngle:
      return "reference angle";
    case PlotChannel::Angle:
      return "angle";
    case PlotChannel::Error:
      return "tracking error";
    case PlotChannel::TorqueCmd:
      return "torque command";
    case PlotChannel::SpeedLimit:
      return "speed limit";
    case PlotChannel::TorqueRef:
      return "torque reference";
    case PlotChannel::JointTorque:
      return "joint torque";
    case PlotChannel::Psi:
      return "psi";
    case PlotChannel::B:
      return "b";
    case PlotChannel::H:
      return "H";
    case PlotChannel::Theta1:
      return "theta1";
    case PlotChannel::Theta2:
      return "theta2";
    case PlotChannel::Theta3:
      return "theta3";
  }
  return "?";
}

bool PlotDataModel::isAngle(PlotChannel channel) noexcept {
  return channel == PlotChannel::RefAngle || channel == PlotChannel::Angle || channel == PlotChannel::Error;
}

const char* PlotDataModel::displayUnit(PlotChannel channel) noexcept {
  switch (channel) {
    case PlotChannel::RefAngle:
    case PlotChannel::Angle:
    case PlotChannel::Error:
      return "deg";
    case PlotChannel::TorqueCmd:
    case PlotChannel::TorqueRef:
    case PlotChannel::JointTorque:
      return "N m";
    case PlotChannel::SpeedLimit:
      return "rad/s";
    case PlotChannel::Psi:
      return "N m s^2/rad";
    case PlotChannel::B:
      return "1/s";
    case PlotChannel::H:
      return "rad/s^2";
    case PlotChannel::Theta1:
      return "1/s^2";
    case PlotChannel::Theta2:
      return "1/s";
    case PlotChannel::Theta3:
      return "1";
  }
  return "";
}

double PlotDataModel::displayScale(PlotChannel channel) noexcept { return isAngle(channel) ? rrf::kDegPerRad : 1.0; }

double PlotDataModel::valueOf(const rrf::AxisSample& axis, PlotChannel channel) noexcept {
  switch (channel) {
    case PlotChannel::RefAngle:
      return axis.ref_angle_rad;
    case PlotChannel::Angle:
      return axis.joint_angle_rad;
    case PlotChannel::Error:
      return axis.error_rad;
    case PlotChannel::TorqueCmd:
      return axis.torque_cmd_Nm;
    case PlotChannel::SpeedLimit:
      return axis.speed_limit_motor_rad_s;
    case PlotChannel::TorqueRef:
      return axis.torque_ref_Nm;
    case PlotChannel::JointTorque:
      return axis.joint_torque_est_Nm;
    case PlotChannel::Psi:
      return axis.estimates.psi;
    case PlotChannel::B:
      return axis.estimates.b;
    case PlotChannel::H:
      return axis.estimates.H;
    case PlotChannel::Theta1:
      return axis.estimates.theta[0];
    case PlotChannel::Theta2:
      return axis.estimates.theta[1];
    case PlotChannel::Theta3:
      return axis.estimates.theta[2];
  }
  return 0.0;
}

}  // namespace rrf::gui
