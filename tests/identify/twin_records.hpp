#pragma once
// Excitation trials recorded on the twin for the identification tests: the twin's own encoders, torque
// sensor and drive lag, closed by a PD law on a chirp or multisine reference. The fit sees only what a
// rig records (commands and sensor readings), never the twin's state.
#include <cstdint>
#include <string>

#include "identify/ccm_identification.hpp"
#include "reference/excitation_reference.hpp"
#include "twin/axis_twin.hpp"

namespace rrf::test {

// The twin without drift: its parameters are then one set of numbers a fit can be judged against.
inline AxisTwinParams withoutDrift(AxisTwinParams p) {
  p.drift.friction_scale_sd = 0.0;
  p.drift.initial_scale_sd = 0.0;
  p.drift.offset_sd_Nm = 0.0;
  return p;
}

// duration_s of reference ref on twin p at 1 kHz, closed by u = K e - D w_hat (the paper's PID gains
// without the integral), with the motor speed limit at 300 rad/s.
AxisRecord recordOnTwin(const AxisTwinParams& p, const Reference& ref, double duration_s, std::uint64_t seed,
                        const std::string& label);

AxisRecord chirpOnTwin(const AxisTwinParams& p, double duration_s, std::uint64_t seed);
AxisRecord multisineOnTwin(const AxisTwinParams& p, double duration_s, std::uint64_t seed);

}  // namespace rrf::test
