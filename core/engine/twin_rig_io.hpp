#pragma once
// The digital twin as the engine's rig: two AxisTwins, the shoe under each joint (ShoeModel, from each
// axis's AxisTwinParams::shoe, as the simulated drives build theirs), and fault injection for tests
// (armed from any thread through atomics, acted on in the cycle).
#include <atomic>
#include <cstdint>
#include <memory>

#include "engine/rig_io.hpp"
#include "twin/axis_twin.hpp"
#include "twin/shoe_model.hpp"

namespace rrf {

enum class InjectedFault : std::uint32_t {
  None = 0,
  EncoderJump = 1,  // the joint encoder reading jumps by 0.5 rad once
  StuckSensor = 2,  // the joint encoder repeats its last reading
  IoFailure = 3,    // reads report failure
};

class TwinRigIo final : public RigIo {
 public:
  TwinRigIo(const RigTwinParams& params, std::uint64_t seed, double period_s);

  void read(RigReading& out) noexcept override;
  void write(const RigCommand& cmd) noexcept override;
  double transmissionRatio(Joint j) const noexcept override;
  double motorTurnsPerJointTurn(Joint j) const noexcept override;
  const char* describe() const noexcept override { return "digital twin (in-process)"; }

  // From any thread; takes effect in the next read of that axis.
  void inject(Joint j, InjectedFault f) noexcept { fault_[jointIndex(j)].store(static_cast<std::uint32_t>(f)); }
  // The twin's true state (only for tests and offline metrics; not thread-safe against a running loop).
  const AxisTwin& axis(Joint j) const noexcept { return *axes_[jointIndex(j)]; }
  double lastLoadTorqueNm(Joint j) const noexcept { return last_load_Nm_[jointIndex(j)]; }
  // The shoe's state (touchdowns counted, current softening factor); the CCM wear is axis(j).wearScale()
  // and axis(j).proximalTravelRad(). A resumed run passes these back as ShoeParams::initial_cycles and
  // CcmWearParams::initial_travel_rad. Same thread rules as axis().
  const ShoeModel& shoe(Joint j) const noexcept { return shoe_[jointIndex(j)]; }

 private:
  std::array<std::unique_ptr<AxisTwin>, kJointCount> axes_;
  std::array<ShoeModel, kJointCount> shoe_;
  std::array<double, kJointCount> ratio_{};
  std::array<double, kJointCount> motor_per_joint_{};
  std::array<double, kJointCount> last_load_Nm_{};
  std::array<double, kJointCount> stuck_angle_rad_{};
  std::array<std::atomic<std::uint32_t>, kJointCount> fault_{};
  double period_s_;
};

}  // namespace rrf
