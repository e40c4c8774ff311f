#include <gtest/gtest.h>

#include "identify/ccm_identification.hpp"
#include "reference/excitation_reference.hpp"
#include "twin/axis_twin.hpp"
#include "twin_records.hpp"

namespace rrf {
namespace {

// The fit's open-loop simulation is the twin: started from the twin's true state and driven by the
// commands the twin received, it reproduces the twin's true trajectory to rounding. Anything else
// would be a model error the fit absorbs into wrong parameters.
TEST(OpenLoopSimulation, ReproducesTheTwinFromItsState) {
  AxisTwinParams p = test::withoutDrift(defaultAnkleTwin());
  p.encoder.joint_noise_rad = 0.0;
  p.encoder.proximal_noise_rad = 0.0;
  ChirpParams cp;
  cp.amplitude_rad = 0.25;
  cp.f_start_hz = 0.5;
  cp.f_end_hz = 3.0;
  cp.sweep_s = 4.0;
  const ChirpReference ref(cp);
  // Record the commands and the true states by running the same generator twice (it is deterministic).
  const AxisRecord rec = test::recordOnTwin(p, ref, 4.0, 7, "open loop");
  AxisTwinParams q = p;
  q.initial_angle_rad = ref.at(0.0).angle_rad;
  AxisTwin twin(q, 7);
  std::vector<PlantState> truth;
  for (std::size_t k = 0; k < rec.size(); ++k) {
    truth.push_back(twin.truth());
    (void)twin.read();
    AxisCommand c;
    c.torque_cmd_Nm = rec.torque_cmd_Nm[k];
    c.speed_limit_motor_rad_s = rec.speed_limit_motor_rad_s[k];
    twin.advance(c, rec.period_s);
  }
  for (const std::size_t begin : {std::size_t{0}, std::size_t{1500}}) {
    const SimulatedChannels sim = simulateOpenLoop(rec, p, begin, begin + 1000, truth[begin]);
    for (std::size_t i = 0; i < 1000; ++i) {
      ASSERT_NEAR(sim.joint_angle_rad[i], truth[begin + i].joint_angle_rad, 1e-12) << "sample " << begin + i;
      ASSERT_NEAR(sim.proximal_angle_rad[i], truth[begin + i].proximal_angle_rad, 1e-12) << "sample " << begin + i;
      ASSERT_NEAR(sim.actuator_torque_Nm[i], truth[begin + i].actuator_torque_Nm, 1e-12) << "sample " << begin + i;
    }
  }
}

}  // namespace
}  // namespace rrf
