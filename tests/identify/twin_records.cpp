#include "twin_records.hpp"

#include <cmath>

#include "common/units.hpp"

namespace rrf::test {

AxisRecord recordOnTwin(const AxisTwinParams& p, const Reference& ref, double duration_s, std::uint64_t seed,
                        const std::string& label) {
  constexpr double kDt = 1e-3;
  constexpr double kK = 103.0, kD = 2.48;  // N m/rad, N m s/rad (the paper's PID in SI)
  AxisTwinParams q = p;
  q.initial_angle_rad = ref.at(0.0).angle_rad;
  AxisTwin twin(q, seed);
  AxisRecord r;
  r.label = label;
  r.period_s = kDt;
  const auto n = static_cast<std::size_t>(std::llround(duration_s / kDt));
  double prev = q.initial_angle_rad, w_hat = 0.0;
  const double a = std::exp(-kDt * 2.0 * M_PI * 50.0);  // 50 Hz first-order velocity filter
  for (std::size_t k = 0; k < n; ++k) {
    const AxisMeasurement m = twin.read();
    const ReferenceSample s = ref.at(static_cast<double>(k) * kDt);
    w_hat = a * w_hat + (1.0 - a) * (m.joint_angle_rad - prev) / kDt;
    prev = m.joint_angle_rad;
    const double u = (kK * (s.angle_rad - m.joint_angle_rad) + kD * (s.velocity_rad_s - w_hat)) / transmissionRatio(q);
    AxisCommand c;
    c.torque_cmd_Nm = u;
    c.speed_limit_motor_rad_s = 300.0;
    r.torque_cmd_Nm.push_back(c.torque_cmd_Nm);
    r.speed_limit_motor_rad_s.push_back(c.speed_limit_motor_rad_s);
    r.joint_angle_rad.push_back(m.joint_angle_rad);
    r.proximal_angle_rad.push_back(m.proximal_angle_rad);
    r.actuator_torque_Nm.push_back(m.actuator_torque_Nm);
    twin.advance(c, kDt);
  }
  return r;
}

AxisRecord chirpOnTwin(const AxisTwinParams& p, double duration_s, std::uint64_t seed) {
  ChirpParams c;
  c.amplitude_rad = degToRad(15.0);
  c.f_start_hz = 0.2;
  c.f_end_hz = 3.0;
  c.sweep_s = duration_s;
  return recordOnTwin(p, ChirpReference(c), duration_s, seed, "chirp seed " + std::to_string(seed));
}

AxisRecord multisineOnTwin(const AxisTwinParams& p, double duration_s, std::uint64_t seed) {
  MultisineParams m;
  m.amplitude_rad = degToRad(15.0);
  m.f_low_hz = 0.2;
  m.f_high_hz = 3.0;
  m.period_s = 10.0;
  return recordOnTwin(p, MultisineReference(m), duration_s, seed, "multisine seed " + std::to_string(seed));
}

}  // namespace rrf::test
