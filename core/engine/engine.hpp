#pragma once
// The real-time engine: one thread runs every axis at a fixed rate,
//   wait for the absolute deadline -> apply pending parameter changes -> read inputs -> safety checks
//   -> references -> controllers -> write outputs -> publish one sample,
// while the GUI, the recorder and the CLI watch it and change it without disturbing it:
// - samples leave through a fixed-capacity SPSC queue the loop never blocks on (drops are counted);
// - events (state changes, applied parameters, mode and gait-phase switches, trips) through another;
// - changes enter through a mailbox the loop polls without blocking (an SPSC queue; producers on the
//   non-real-time side serialise among themselves on a mutex the loop never touches). They are
//   validated here before they are queued: a rejected change returns why, and the old value stays.
// - the E-stop is an atomic flag, acted on in the next cycle whatever the mailbox holds.
// Late wake-ups are counted as overruns and never caught up in a burst: the next deadline is the first
// one still in the future.
//
// Time in the loop is nominal (cycle x period) and the twin advances by the nominal period, so a
// simulated clock (runCycles, as fast as possible) and real pacing give bit-identical samples for the
// same seed.
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "control/paper_presets.hpp"
#include "engine/axis_controller.hpp"
#include "engine/cycle_clock.hpp"
#include "engine/cycle_stats.hpp"
#include "engine/engine_types.hpp"
#include "engine/param_change.hpp"
#include "engine/rig_io.hpp"
#include "engine/spsc_queue.hpp"
#include "engine/supervisor.hpp"

namespace rrf {

struct AxisConfig {
  bool enabled = false;
  PositionLaw law = PositionLaw::Pid;
  PidGains pid = pidFromPaper();
  AdaptiveGains adaptive = adaptiveFromPaper();
  TorqueGains torque;
  // The CCM friction feed-forward of the position laws (ccm_friction_observer.hpp); off by default.
  FrictionCompensation friction;
  std::shared_ptr<const Reference> reference;               // required when enabled
  std::shared_ptr<const TorqueReference> torque_reference;  // required for torque and hybrid modes
  AxisSafetyLimits limits;
};

struct EngineConfig {
  double rate_hz = 1000.0;  // 100 Hz - 5 kHz
  ControlMode mode = ControlMode::Position;
  std::array<AxisConfig, kJointCount> axes{};
  SupervisorConfig supervisor;  // its per-axis limits are taken from axes[].limits
  double blend_s = 0.02;        // bumpless handover blend between laws
  // Each trial starts from wherever the joints stand: the references are blended in from the angle
  // measured at the start over this time (C2 quintic blend, ramp_in.hpp). 0: no ramp.
  double ramp_in_s = 1.0;
  // Hybrid mode: at each toe-off the position law takes over a joint that the contact phase left
  // wherever the shoe and the torque law put it (several degrees off the angle reference, and moving).
  // The angle reference starts at the joint's measured angle and velocity and fades onto the profile
  // over this time (offsetFade, ramp_in.hpp: the same quintic as the ramp-in), so the position law
  // starts with no error step and no derivative kick, and the supervisor's tracking-error watchdog sees
  // the error of tracking, not the contact phase's deviation. 0: none. It must end well before the next
  // foot strike (a stride's swing phase is about 0.5 s at a running pace).
  double hybrid_reentry_s = 0.15;
  int fifo_priority = 80;
  bool lock_memory = true;
};

std::optional<std::string> validate(const EngineConfig& c);

// The largest |velocity| a reference asks for, found by sampling it (non-real-time: up to some 60 000
// evaluations): over one period of a periodic reference (the sine, a gait profile) at 20 000 points
// per period, otherwise over kUnknownReferenceScanS at 1 ms. The speed limit's floor is derived from
// it (speed_limit_law.hpp).
inline constexpr double kUnknownReferenceScanS = 60.0;
double referencePeakVelocityRadS(const Reference& r);

// Cycles each axis ran (running, enabled) and in how many of them the drive's speed limiter cut the
// torque, since the engine was made; a display takes differences over its own window.
struct SpeedLimiterCounts {
  std::array<std::uint64_t, kJointCount> running_cycles{};
  std::array<std::uint64_t, kJointCount> limited_cycles{};
};

struct EngineStatus {
  EngineState state = EngineState::Idle;
  ControlMode mode = ControlMode::Position;
  std::uint64_t cycle = 0;
  std::uint64_t samples_dropped = 0;
  std::uint64_t events_dropped = 0;
  std::optional<TripRecord> last_trip;
};

class Engine {
 public:
  static constexpr std::size_t kSampleQueueCapacity = 16384;  // 16 s at 1 kHz
  static constexpr std::size_t kEventQueueCapacity = 1024;
  static constexpr std::size_t kMailboxCapacity = 256;
  using SampleQueue = SpscQueue<EngineSample, kSampleQueueCapacity>;
  using EventQueue = SpscQueue<EngineEvent, kEventQueueCapacity>;

  // Throws std::invalid_argument when the configuration is invalid (with the reason), also when a
  // reference is infeasible: the motor speed it needs (its peak velocity x the rig's motor turns per
  // joint turn x the floor margin) exceeds the speed limit's ceiling, the motor's rated speed.
  //
  // The speed limit's floor (Eq. 10, speed_limit_law.hpp) is the engine's to set: whenever a reference
  // or gains arrive, the front end derives it for the pid, adaptive and torque gains of that axis from
  // the reference's peak velocity and io->motorTurnsPerJointTurn(), replacing whatever floor the gains
  // carried; acceptedConfig() shows the floor with its inputs.
  Engine(EngineConfig config, std::unique_ptr<RigIo> io, std::unique_ptr<CycleClock> clock);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  // Threaded mode: the loop runs on its own thread until stopThread() (or destruction).
  void startThread();
  void stopThread();
  bool threadRunning() const noexcept { return thread_.joinable(); }
  // Synchronous mode (simulated clock; tests and batch trials): n cycles in the caller's thread.
  // Not while the thread runs.
  void runCycles(std::uint64_t n);

  // The rig's lifecycle (rig_io.hpp), outside the cycle: only while the engine is idle or faulted, with
  // the loop thread stopped for the transition and started again if it ran. Both block for the
  // bring-up and return the reason when it failed (the engine then keeps the rig, not active: arm()
  // refuses with that reason until a bring-up succeeds). Not real-time.
  // bringUpRig(): deactivate (if active), configure, activate this rig: the first bring-up, and the
  // recovery after a drive fault or a lost bus.
  std::optional<std::string> bringUpRig();
  // replaceRig(): the engine runs on another rig from now on (the workbench switching from the twin to
  // CAN drives without a restart): the old one is deactivated and destroyed, the new one brought up.
  // Refused (the old rig stays) when the new one's transmission differs, since the gains and speed
  // limits derived from it would no longer hold. max_stall_s: the new rig's overrun limit
  // (SupervisorConfig::max_stall_s).
  std::optional<std::string> replaceRig(std::unique_ptr<RigIo> io, double max_stall_s);

  // Operator commands and parameter changes. Validated now; applied at the next cycle boundary and
  // reported as an event. Return the reason when rejected (the current value stays).
  std::optional<std::string> arm();
  std::optional<std::string> start();
  std::optional<std::string> stop();
  std::optional<std::string> reset();
  void eStop() noexcept { estop_.store(true, std::memory_order_release); }
  std::optional<std::string> setPidGains(Joint j, const PidGains& g);
  std::optional<std::string> setAdaptiveGains(Joint j, const AdaptiveGains& g);
  std::optional<std::string> setTorqueGains(Joint j, const TorqueGains& g);
  // On, off, its gain or its model, during a trial too: the feed-forward ramps over c.blend_s.
  std::optional<std::string> setFrictionCompensation(Joint j, const FrictionCompensation& c);
  std::optional<std::string> setPositionLaw(Joint j, PositionLaw law);
  std::optional<std::string> setMode(ControlMode mode);
  std::optional<std::string> setReference(Joint j, std::shared_ptr<const Reference> r);
  std::optional<std::string> setTorqueReference(Joint j, std::shared_ptr<const TorqueReference> r);
  std::optional<std::string> setLimits(Joint j, const AxisSafetyLimits& l);
  std::optional<std::string> setAxisEnabled(Joint j, bool enabled);

  // Outputs. Each queue has exactly one consumer (a SampleHub fans samples out to several).
  SampleQueue& samples() noexcept { return *samples_; }
  EventQueue& events() noexcept { return *events_; }
  EngineStatus status() const;
  CycleStatsSnapshot cycleStats() const { return stats_.snapshot(); }
  SpeedLimiterCounts speedLimiterCounts() const noexcept;
  const RealtimeSetupReport& realtimeReport() const noexcept { return rt_report_; }
  // The configuration as the front end has accepted it (what the loop has or will have at the next cycle).
  const EngineConfig& acceptedConfig() const noexcept { return shadow_; }
  double periodS() const noexcept { return period_s_; }
  RigIo& io() noexcept { return *io_; }

 private:
  std::optional<std::string> submit(const ParamChange& c);
  // With submit_mutex_ held: why the rig may not be changed now (the engine is not idle or faulted).
  std::optional<std::string> rigChangeRefusal(const char* what) const;
  // With the loop thread stopped (and submit_mutex_ held): the three transitions on io_, after the
  // process memory is locked (when the engine locks it at all), so the loop can start at once after.
  std::optional<std::string> cycleLifecycle();
  // Sets the floor of every speed limit of axis a (joint j) from peak_velocity_rad_s and the rig's
  // ratio; returns why the reference is infeasible (a's gains are then not to be used).
  std::optional<std::string> deriveSpeedFloors(Joint j, AxisConfig& a, double peak_velocity_rad_s) const;
  void loop();
  // Waits for the next absolute deadline, runs one cycle, counts missed deadlines. Real-time safe.
  void pacedCycle() noexcept;
  // One cycle, in the loop thread. Real-time safe.
  // stall_ns: how much later than one period after the previous cycle this one woke (>= 0), the
  // time the rig waited beyond the period for this cycle's commands.
  void cycle(std::int64_t wake_latency_ns, std::int64_t stall_ns) noexcept;
  void applyChanges() noexcept;
  void apply(const ParamChange& c) noexcept;
  void setState(EngineState s) noexcept;
  void trip(const TripRecord& t) noexcept;
  void emit(const EngineEvent& e) noexcept;

  // --- shared with other threads (atomics only) ---
  std::atomic<bool> quit_{false};
  std::atomic<bool> estop_{false};
  std::atomic<std::uint8_t> state_pub_{0};
  std::atomic<std::uint8_t> mode_pub_{0};
  std::atomic<std::uint64_t> cycle_pub_{0};
  std::atomic<std::uint64_t> samples_dropped_{0};
  std::atomic<std::uint64_t> events_dropped_{0};
  std::atomic<std::uint8_t> trip_cause_{0};
  std::atomic<std::uint64_t> trip_cycle_{0};
  std::atomic<std::uint8_t> trip_joint_{0};
  std::atomic<double> trip_t_s_{0.0};
  std::atomic<double> trip_value_{0.0};
  std::atomic<double> trip_limit_{0.0};
  std::atomic<std::uint32_t> trip_detail_{0};
  std::array<std::atomic<std::uint64_t>, kJointCount> running_cycles_{};
  std::array<std::atomic<std::uint64_t>, kJointCount> limited_cycles_{};
  CycleStats stats_;
  std::unique_ptr<SampleQueue> samples_;
  std::unique_ptr<EventQueue> events_;
  std::unique_ptr<SpscQueue<ParamChange, kMailboxCapacity>> mailbox_;

  // --- front end only (non-real-time) ---
  std::mutex submit_mutex_;
  EngineConfig shadow_;
  std::vector<std::shared_ptr<const void>> keep_alive_;        // references the loop may still point at
  std::array<double, kJointCount> ref_peak_velocity_rad_s_{};  // of each axis's accepted reference
  std::thread thread_;
  RealtimeSetupReport rt_report_;
  std::optional<RealtimeSetupReport> memory_report_;  // the process memory lock, done once

  // --- loop only ---
  std::unique_ptr<RigIo> io_;
  std::unique_ptr<CycleClock> clock_;
  double period_s_;
  std::int64_t period_ns_;
  double ramp_in_s_;         // the loop's copy (fixed for the engine's life)
  double hybrid_reentry_s_;  // likewise
  EngineState state_ = EngineState::Idle;
  ControlMode mode_;
  struct Axis {
    bool enabled = false;
    PositionLaw law = PositionLaw::Pid;
    const Reference* reference = nullptr;
    const TorqueReference* torque_reference = nullptr;
    std::unique_ptr<AxisController> control;
    bool last_contact = false;
    double hold_angle_rad = 0.0;      // measured when the trial started, for the ramp-in
    double reentry_t0_s = -1.0;       // hybrid: trial time of the last toe-off (< 0: none yet)
    double reentry_offset_rad = 0.0;  // hybrid: joint - reference at it
    double reentry_rate_rad_s = 0.0;  // hybrid: and its rate
    // Each law's output limit (its clamp), for the supervisor's chattering check; kept in step with
    // the gains the loop applies.
    double pid_clamp_Nm = 0.0;
    double adaptive_clamp_Nm = 0.0;
    double torque_clamp_Nm = 0.0;
    double clampNm(ActiveLaw a) const noexcept {
      return a == ActiveLaw::Torque ? torque_clamp_Nm : a == ActiveLaw::Adaptive ? adaptive_clamp_Nm : pid_clamp_Nm;
    }
  };
  std::array<Axis, kJointCount> axes_;
  SafetySupervisor supervisor_;
  std::uint64_t cycle_ = 0;
  std::uint64_t trial_start_cycle_ = 0;
  double stop_elapsed_s_ = 0.0;
  std::optional<TripRecord> pending_fault_;  // set while Stopping after a trip
  RigReading reading_{};
  RigCommand command_{};
  std::int64_t next_deadline_ns_ = 0;
  bool paced_ = false;
  std::uint64_t missed_ = 0;  // deadlines missed after the previous cycle
  std::int64_t last_wake_ns_ = 0;
  bool have_last_wake_ = false;
  std::int64_t last_compute_ns_ = 0;
};

}  // namespace rrf
