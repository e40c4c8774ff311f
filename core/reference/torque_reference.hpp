#pragma once
// Joint torque references for torque mode (the contact phase).
//
// No measured joint torque of the rig exists, so the shipped reference is SYNTHETIC: a half-sine
// plantarflexion moment over each contact phase of a gait profile, scaled to the rig (peak_Nm, a few
// N m on the twin; a human ankle peaks at about 3.4 N m/kg, far beyond this rig's CCMs), zero in swing.
// Sign: positive joint torque dorsiflexes, so the plantarflexion moment is negative.
#include <vector>

namespace rrf {

class TorqueReference {
 public:
  virtual ~TorqueReference() = default;
  // Real-time safe.
  virtual double torqueAtNm(double t_s) const noexcept = 0;
};

class ConstantTorque final : public TorqueReference {
 public:
  explicit ConstantTorque(double torque_Nm) noexcept : torque_Nm_(torque_Nm) {}
  double torqueAtNm(double) const noexcept override { return torque_Nm_; }

 private:
  double torque_Nm_;
};

// Contact phases given as [start, end) fractions of a cycle of period_s (from the profile's contact
// flags, see contactPhases()).
class HalfSineContactTorque final : public TorqueReference {
 public:
  struct Phase {
    double start_s, end_s;  // within one cycle
  };
  // Throws std::invalid_argument for a non-positive period or phases outside [0, period].
  HalfSineContactTorque(double period_s, std::vector<Phase> phases, double peak_Nm);
  double torqueAtNm(double t_s) const noexcept override;

 private:
  double period_s_;
  std::vector<Phase> phases_;
  double peak_Nm_;
};

// Contact phases of one cycle from sampled flags (time_s[i], contact[i]), zero-order hold between samples.
std::vector<HalfSineContactTorque::Phase> contactPhases(const std::vector<double>& time_s,
                                                        const std::vector<bool>& contact, double period_s);

}  // namespace rrf
