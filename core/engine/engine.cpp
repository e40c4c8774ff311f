#include "engine/engine.hpp"

#include "reference/gait_profile.hpp"
#include "reference/ramp_in.hpp"
#include "reference/sine_reference.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <stdexcept>

namespace rrf {
namespace {

std::int64_t steadyNowNs() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::optional<std::string> modeNeeds(ControlMode mode, const EngineConfig& c) {
  for (Joint j : kAllJoints) {
    const AxisConfig& a = c.axes[jointIndex(j)];
    if (!a.enabled) continue;
    if (mode != ControlMode::Position && !a.torque_reference)
      return std::string(modeName(mode)) + " mode needs a torque reference on the " + std::string(jointName(j));
    if (mode == ControlMode::Hybrid && a.reference && !a.reference->hasContactPhases())
      return std::string("hybrid mode switches at the profile's contact flags, and the ") + std::string(jointName(j)) +
             " reference has none";
  }
  return std::nullopt;
}

}  // namespace

const char* commandName(OperatorCommand c) noexcept {
  switch (c) {
    case OperatorCommand::Arm:
      return "arm";
    case OperatorCommand::Start:
      return "start";
    case OperatorCommand::Stop:
      return "stop";
    case OperatorCommand::Reset:
      return "reset";
  }
  return "?";
}

std::optional<std::string> validate(const EngineConfig& c) {
  if (!(std::isfinite(c.rate_hz) && c.rate_hz >= 100.0 && c.rate_hz <= 5000.0))
    return "control rate must be within 100-5000 Hz";
  if (!(std::isfinite(c.blend_s) && c.blend_s >= 0.0 && c.blend_s <= 1.0)) return "blend time must be within 0-1 s";
  if (!(std::isfinite(c.hybrid_reentry_s) && c.hybrid_reentry_s >= 0.0 && c.hybrid_reentry_s <= 1.0))
    return "hybrid re-entry blend must be within 0-1 s";
  if (!(std::isfinite(c.ramp_in_s) && c.ramp_in_s >= 0.0 && c.ramp_in_s <= 60.0))
    return "ramp-in time must be within 0-60 s";
  if (!(std::isfinite(c.supervisor.max_stall_s) && c.supervisor.max_stall_s >= 0.0 && c.supervisor.max_stall_s <= 10.0))
    return "overrun limit (longest stall) must be within 0-10 s (0: never trip on overruns)";
  if (auto e = validate(c.supervisor.chatter)) return *e;
  bool any = false;
  for (Joint j : kAllJoints) {
    const AxisConfig& a = c.axes[jointIndex(j)];
    const std::string name(jointName(j));
    if (auto e = validate(a.pid, c.rate_hz)) return name + ": " + *e;
    if (auto e = validate(a.adaptive, c.rate_hz)) return name + ": " + *e;
    if (auto e = validate(a.torque)) return name + ": " + *e;
    if (auto e = validate(a.friction, c.rate_hz)) return name + ": " + *e;
    if (auto e = validate(a.limits)) return name + ": " + *e;
    if (a.enabled && !a.reference) return name + ": an enabled axis needs a reference";
    any = any || a.enabled;
  }
  if (!any) return "no axis is enabled";
  return modeNeeds(c.mode, c);
}

double referencePeakVelocityRadS(const Reference& r) {
  double period_s = 0.0;
  if (const auto* sine = dynamic_cast<const SineReference*>(&r)) {
    if (sine->params().frequency_hz > 0.0) period_s = 1.0 / sine->params().frequency_hz;
  } else if (const auto* profile = dynamic_cast<const ProfileJointReference*>(&r)) {
    period_s = profile->periodS();
  }
  const bool periodic = std::isfinite(period_s) && period_s > 0.0;
  const std::size_t n = periodic ? 20000 : static_cast<std::size_t>(kUnknownReferenceScanS * 1000.0);
  const double step_s = periodic ? period_s / static_cast<double>(n) : 1e-3;
  double peak = 0.0;
  for (std::size_t k = 0; k <= n; ++k) {
    const double v = std::abs(r.at(static_cast<double>(k) * step_s).velocity_rad_s);
    if (std::isfinite(v)) peak = std::max(peak, v);
  }
  return peak;
}

Engine::Engine(EngineConfig config, std::unique_ptr<RigIo> io, std::unique_ptr<CycleClock> clock)
    : samples_(std::make_unique<SampleQueue>()),
      events_(std::make_unique<EventQueue>()),
      mailbox_(std::make_unique<SpscQueue<ParamChange, kMailboxCapacity>>()),
      shadow_(std::move(config)),
      io_(std::move(io)),
      clock_(std::move(clock)),
      period_s_(1.0 / shadow_.rate_hz),
      period_ns_(std::llround(1e9 / shadow_.rate_hz)),
      ramp_in_s_(shadow_.ramp_in_s),
      hybrid_reentry_s_(shadow_.hybrid_reentry_s),
      mode_(shadow_.mode),
      supervisor_(shadow_.supervisor) {
  if (auto why = validate(shadow_)) throw std::invalid_argument("engine: " + *why);
  if (!io_ || !clock_) throw std::invalid_argument("engine: needs a rig I/O and a clock");
  for (Joint j : kAllJoints) {
    AxisConfig& a = shadow_.axes[jointIndex(j)];
    const double peak = a.reference ? referencePeakVelocityRadS(*a.reference) : 0.0;
    if (auto why = deriveSpeedFloors(j, a, peak)) throw std::invalid_argument("engine: " + *why);
    ref_peak_velocity_rad_s_[jointIndex(j)] = peak;
  }
  const int blend_cycles = std::max(1, static_cast<int>(std::lround(shadow_.blend_s * shadow_.rate_hz)));
  for (Joint j : kAllJoints) {
    const AxisConfig& a = shadow_.axes[jointIndex(j)];
    Axis& ax = axes_[jointIndex(j)];
    ax.enabled = a.enabled;
    ax.law = a.law;
    ax.reference = a.reference.get();
    ax.torque_reference = a.torque_reference.get();
    TorqueGains tg = a.torque;
    tg.transmission_ratio = io_->transmissionRatio(j);
    shadow_.axes[jointIndex(j)].torque = tg;
    ax.control = std::make_unique<AxisController>(a.pid, a.adaptive, tg);
    ax.control->setBlendCycles(blend_cycles);
    ax.control->setFrictionCompensation(a.friction);
    ax.pid_clamp_Nm = a.pid.output_limit_Nm;
    ax.adaptive_clamp_Nm = a.adaptive.output_limit_Nm;
    ax.torque_clamp_Nm = tg.output_limit_Nm;
    supervisor_.setLimits(j, a.limits);
    if (a.reference) keep_alive_.push_back(a.reference);
    if (a.torque_reference) keep_alive_.push_back(a.torque_reference);
  }
  mode_pub_.store(static_cast<std::uint8_t>(mode_));
}

Engine::~Engine() {
  stopThread();
  (void)io_->deactivate();  // a rig left behind is powered down (a CAN rig's drives disabled)
}

// ---------------------------------------------------------------- front end (non-real-time)

std::optional<std::string> Engine::submit(const ParamChange& c) {
  // Called with submit_mutex_ held.
  if (!mailbox_->tryPush(c)) return "the engine is not taking changes (mailbox full): is its loop running?";
  return std::nullopt;
}

std::optional<std::string> Engine::deriveSpeedFloors(Joint j, AxisConfig& a, double peak_velocity_rad_s) const {
  const double ratio = io_->motorTurnsPerJointTurn(j);
  SpeedFloorResult pid = withDerivedFloor(a.pid.speed, peak_velocity_rad_s, ratio);
  SpeedFloorResult adaptive = withDerivedFloor(a.adaptive.speed, peak_velocity_rad_s, ratio);
  SpeedFloorResult torque = withDerivedFloor(a.torque.speed, peak_velocity_rad_s, ratio);
  for (const SpeedFloorResult* r : {&pid, &adaptive, &torque})
    if (r->infeasible) return std::string(jointName(j)) + ": " + *r->infeasible;
  a.pid.speed = pid.gains;
  a.adaptive.speed = adaptive.gains;
  a.torque.speed = torque.gains;
  return std::nullopt;
}

std::optional<std::string> Engine::arm() {
  std::lock_guard lock(submit_mutex_);
  const auto s = static_cast<EngineState>(state_pub_.load(std::memory_order_acquire));
  if (s != EngineState::Idle) return std::string("arm: the engine is ") + stateName(s) + ", not idle";
  if (auto e = modeNeeds(shadow_.mode, shadow_)) return "arm: " + *e;
  if (const RigLifecycle rs = io_->lifecycleState(); rs != RigLifecycle::Active) {
    std::string why = std::string("arm: the rig is ") + rigLifecycleName(rs) + ", not active (bring it up first)";
    if (const std::string detail = io_->notReadyReason(); !detail.empty()) why += ": " + detail;
    return why;
  }
  if (!io_->ready()) return "arm: the rig is not ready: " + io_->notReadyReason();
  return submit(Command{OperatorCommand::Arm});
}

std::optional<std::string> Engine::rigChangeRefusal(const char* what) const {
  const auto s = static_cast<EngineState>(state_pub_.load(std::memory_order_acquire));
  if (s != EngineState::Idle && s != EngineState::Faulted)
    return std::string(what) + ": the engine is " + stateName(s) + "; stop the trial first";
  return std::nullopt;
}

std::optional<std::string> Engine::cycleLifecycle() {
  // A rig that would not power down (a drive stuck enabled after a fault) is inactive all the same, and
  // the bring-up that follows resets its drives: that is the way out, not a reason to stop here.
  (void)io_->deactivate();
  if (!memory_report_ && shadow_.lock_memory && !clock_->isSimulated()) memory_report_ = lockProcessMemory();
  if (auto why = io_->configure()) return why;
  return io_->activate();
}

std::optional<std::string> Engine::bringUpRig() {
  std::lock_guard lock(submit_mutex_);
  if (auto why = rigChangeRefusal("bring-up")) return why;
  const bool threaded = thread_.joinable();
  stopThread();
  auto why = cycleLifecycle();
  paced_ = false;  // the bring-up took its time: the next cycle starts a new schedule
  if (threaded) startThread();
  return why;
}

std::optional<std::string> Engine::replaceRig(std::unique_ptr<RigIo> io, double max_stall_s) {
  if (!io) return std::string("replace the rig: no rig given");
  if (!(std::isfinite(max_stall_s) && max_stall_s >= 0.0 && max_stall_s <= 10.0))
    return "replace the rig: overrun limit " + std::to_string(max_stall_s) + " s is outside [0, 10] s";
  std::lock_guard lock(submit_mutex_);
  if (auto why = rigChangeRefusal("replace the rig")) return why;
  for (Joint j : kAllJoints) {
    const double old_n = io_->transmissionRatio(j), new_n = io->transmissionRatio(j);
    const double old_m = io_->motorTurnsPerJointTurn(j), new_m = io->motorTurnsPerJointTurn(j);
    if (old_n != new_n || old_m != new_m)
      return std::string("replace the rig: the ") + std::string(jointName(j)) + "'s transmission differs (" +
             std::to_string(new_n) + " proximal and " + std::to_string(new_m) + " motor turns per joint turn, not " +
             std::to_string(old_n) + " and " + std::to_string(old_m) + "): start the workbench on that rig";
  }
  const bool threaded = thread_.joinable();
  stopThread();
  (void)io_->deactivate();  // it is going whatever it answers
  io_ = std::move(io);
  supervisor_.setMaxStallS(max_stall_s);
  shadow_.supervisor.max_stall_s = max_stall_s;
  auto why = cycleLifecycle();
  paced_ = false;
  if (threaded) startThread();
  return why;
}

std::optional<std::string> Engine::start() {
  std::lock_guard lock(submit_mutex_);
  const auto s = static_cast<EngineState>(state_pub_.load(std::memory_order_acquire));
  if (s != EngineState::Armed) return std::string("start: the engine is ") + stateName(s) + "; arm it first";
  if (!io_->torqueApplied())
    return "start: the drives do not take torque yet (enabling, mode check): " + io_->notReadyReason();
  return submit(Command{OperatorCommand::Start});
}

std::optional<std::string> Engine::stop() {
  std::lock_guard lock(submit_mutex_);
  const auto s = static_cast<EngineState>(state_pub_.load(std::memory_order_acquire));
  if (s != EngineState::Running && s != EngineState::Armed) return std::string("stop: the engine is ") + stateName(s);
  return submit(Command{OperatorCommand::Stop});
}

std::optional<std::string> Engine::reset() {
  std::lock_guard lock(submit_mutex_);
  const auto s = static_cast<EngineState>(state_pub_.load(std::memory_order_acquire));
  if (s != EngineState::Faulted) return std::string("reset: the engine is ") + stateName(s) + ", not faulted";
  return submit(Command{OperatorCommand::Reset});
}

std::optional<std::string> Engine::setPidGains(Joint j, const PidGains& g) {
  std::lock_guard lock(submit_mutex_);
  if (auto e = validate(g, shadow_.rate_hz)) return std::string(jointName(j)) + ": " + *e;
  // The floor follows the axis's reference, whatever the new gains carried.
  AxisConfig a = shadow_.axes[jointIndex(j)];
  a.pid = g;
  if (auto e = deriveSpeedFloors(j, a, ref_peak_velocity_rad_s_[jointIndex(j)])) return e;
  if (auto e = submit(SetPid{j, a.pid})) return e;
  shadow_.axes[jointIndex(j)].pid = a.pid;
  return std::nullopt;
}

std::optional<std::string> Engine::setAdaptiveGains(Joint j, const AdaptiveGains& g) {
  std::lock_guard lock(submit_mutex_);
  if (auto e = validate(g, shadow_.rate_hz)) return std::string(jointName(j)) + ": " + *e;
  AxisConfig a = shadow_.axes[jointIndex(j)];
  a.adaptive = g;
  if (auto e = deriveSpeedFloors(j, a, ref_peak_velocity_rad_s_[jointIndex(j)])) return e;
  if (auto e = submit(SetAdaptive{j, a.adaptive})) return e;
  shadow_.axes[jointIndex(j)].adaptive = a.adaptive;
  return std::nullopt;
}

std::optional<std::string> Engine::setTorqueGains(Joint j, const TorqueGains& g) {
  std::lock_guard lock(submit_mutex_);
  TorqueGains tg = g;
  tg.transmission_ratio = io_->transmissionRatio(j);  // a property of the rig, not a gain
  if (auto e = validate(tg)) return std::string(jointName(j)) + ": " + *e;
  AxisConfig a = shadow_.axes[jointIndex(j)];
  a.torque = tg;
  if (auto e = deriveSpeedFloors(j, a, ref_peak_velocity_rad_s_[jointIndex(j)])) return e;
  if (auto e = submit(SetTorque{j, a.torque})) return e;
  shadow_.axes[jointIndex(j)].torque = a.torque;
  return std::nullopt;
}

std::optional<std::string> Engine::setFrictionCompensation(Joint j, const FrictionCompensation& c) {
  std::lock_guard lock(submit_mutex_);
  if (auto e = validate(c, shadow_.rate_hz)) return std::string(jointName(j)) + ": " + *e;
  if (auto e = submit(SetFrictionCompensation{j, c})) return e;
  shadow_.axes[jointIndex(j)].friction = c;
  return std::nullopt;
}

std::optional<std::string> Engine::setPositionLaw(Joint j, PositionLaw law) {
  std::lock_guard lock(submit_mutex_);
  if (auto e = submit(SetLaw{j, law})) return e;
  shadow_.axes[jointIndex(j)].law = law;
  return std::nullopt;
}

std::optional<std::string> Engine::setMode(ControlMode mode) {
  std::lock_guard lock(submit_mutex_);
  if (auto e = modeNeeds(mode, shadow_)) return *e;
  if (auto e = submit(SetMode{mode})) return e;
  shadow_.mode = mode;
  return std::nullopt;
}

std::optional<std::string> Engine::setReference(Joint j, std::shared_ptr<const Reference> r) {
  std::lock_guard lock(submit_mutex_);
  if (!r) return std::string(jointName(j)) + ": no reference given";
  const auto s = static_cast<EngineState>(state_pub_.load(std::memory_order_acquire));
  if (s == EngineState::Running || s == EngineState::Stopping)
    return "the reference cannot change during a trial (it would step the set-point); stop first";
  EngineConfig next = shadow_;
  AxisConfig& a = next.axes[jointIndex(j)];
  a.reference = r;
  if (auto e = modeNeeds(next.mode, next)) return *e;
  // Scanning the reference and deriving the floor happen here, never in the loop.
  const double peak = referencePeakVelocityRadS(*r);
  if (auto e = deriveSpeedFloors(j, a, peak)) return e;
  const AxisConfig& old = shadow_.axes[jointIndex(j)];
  const bool floor_changed = a.pid.speed.min_motor_rad_s != old.pid.speed.min_motor_rad_s ||
                             a.adaptive.speed.min_motor_rad_s != old.adaptive.speed.min_motor_rad_s ||
                             a.torque.speed.min_motor_rad_s != old.torque.speed.min_motor_rad_s;
  if (auto e = submit(SetReference{j, r.get()})) return e;
  // Not during a trial (refused above), so the cycle or two in which the loop may hold the new
  // reference with the old floor drives nothing.
  if (floor_changed) {
    if (auto e = submit(SetPid{j, a.pid})) return e;
    if (auto e = submit(SetAdaptive{j, a.adaptive})) return e;
    if (auto e = submit(SetTorque{j, a.torque})) return e;
  }
  keep_alive_.push_back(r);
  ref_peak_velocity_rad_s_[jointIndex(j)] = peak;
  shadow_ = std::move(next);
  return std::nullopt;
}

std::optional<std::string> Engine::setTorqueReference(Joint j, std::shared_ptr<const TorqueReference> r) {
  std::lock_guard lock(submit_mutex_);
  if (!r) return std::string(jointName(j)) + ": no torque reference given";
  const auto s = static_cast<EngineState>(state_pub_.load(std::memory_order_acquire));
  if (s == EngineState::Running || s == EngineState::Stopping)
    return "the torque reference cannot change during a trial; stop first";
  if (auto e = submit(SetTorqueReference{j, r.get()})) return e;
  keep_alive_.push_back(r);
  shadow_.axes[jointIndex(j)].torque_reference = r;
  return std::nullopt;
}

std::optional<std::string> Engine::setLimits(Joint j, const AxisSafetyLimits& l) {
  std::lock_guard lock(submit_mutex_);
  if (auto e = validate(l)) return std::string(jointName(j)) + ": " + *e;
  if (auto e = submit(SetLimits{j, l})) return e;
  shadow_.axes[jointIndex(j)].limits = l;
  return std::nullopt;
}

std::optional<std::string> Engine::setAxisEnabled(Joint j, bool enabled) {
  std::lock_guard lock(submit_mutex_);
  const auto s = static_cast<EngineState>(state_pub_.load(std::memory_order_acquire));
  if (s != EngineState::Idle) return "axes can be enabled or disabled only while idle";
  EngineConfig next = shadow_;
  next.axes[jointIndex(j)].enabled = enabled;
  if (auto e = validate(next)) return *e;
  if (auto e = submit(SetEnabled{j, enabled})) return e;
  shadow_ = std::move(next);
  return std::nullopt;
}

EngineStatus Engine::status() const {
  EngineStatus s;
  s.state = static_cast<EngineState>(state_pub_.load(std::memory_order_acquire));
  s.mode = static_cast<ControlMode>(mode_pub_.load(std::memory_order_acquire));
  s.cycle = cycle_pub_.load(std::memory_order_relaxed);
  s.samples_dropped = samples_dropped_.load(std::memory_order_relaxed);
  s.events_dropped = events_dropped_.load(std::memory_order_relaxed);
  const auto cause = static_cast<TripCause>(trip_cause_.load(std::memory_order_acquire));
  if (cause != TripCause::None)
    s.last_trip = TripRecord{cause,
                             trip_cycle_.load(std::memory_order_relaxed),
                             trip_t_s_.load(std::memory_order_relaxed),
                             static_cast<Joint>(trip_joint_.load(std::memory_order_relaxed)),
                             trip_value_.load(std::memory_order_relaxed),
                             trip_limit_.load(std::memory_order_relaxed)};
  if (s.last_trip) s.last_trip->detail = trip_detail_.load(std::memory_order_relaxed);
  return s;
}

SpeedLimiterCounts Engine::speedLimiterCounts() const noexcept {
  SpeedLimiterCounts c;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    c.running_cycles[i] = running_cycles_[i].load(std::memory_order_relaxed);
    c.limited_cycles[i] = limited_cycles_[i].load(std::memory_order_relaxed);
  }
  return c;
}

void Engine::startThread() {
  if (thread_.joinable()) return;
  quit_.store(false, std::memory_order_release);
  std::promise<RealtimeSetupReport> ready;
  auto report = ready.get_future();
  const int prio = shadow_.fifo_priority;
  // Locked once per process: again on every restart of the thread would cost nothing but time.
  const bool lock_memory = shadow_.lock_memory && !clock_->isSimulated() && !memory_report_;
  thread_ = std::thread([this, prio, lock_memory, &ready] {
    ready.set_value(clock_->isSimulated()
                        ? RealtimeSetupReport{false, false, "simulated clock: no real-time scheduling"}
                        : tryEnableRealtime(prio, lock_memory));
    loop();
  });
  rt_report_ = report.get();
  if (memory_report_) {
    rt_report_.memory_locked = memory_report_->memory_locked;
    if (!memory_report_->warning.empty())
      rt_report_.warning += (rt_report_.warning.empty() ? "" : " ") + memory_report_->warning;
  }
}

void Engine::stopThread() {
  if (!thread_.joinable()) return;
  quit_.store(true, std::memory_order_release);
  thread_.join();
}

void Engine::runCycles(std::uint64_t n) {
  if (thread_.joinable()) throw std::logic_error("engine: runCycles while the loop thread runs");
  if (!paced_) {
    next_deadline_ns_ = clock_->nowNs() + period_ns_;
    paced_ = true;
    have_last_wake_ = false;
  }
  for (std::uint64_t i = 0; i < n; ++i) pacedCycle();
}

// ---------------------------------------------------------------- the loop (real-time)

void Engine::loop() {
  next_deadline_ns_ = clock_->nowNs() + period_ns_;
  paced_ = true;
  have_last_wake_ = false;
  while (!quit_.load(std::memory_order_acquire)) pacedCycle();
}

void Engine::pacedCycle() noexcept {
  const std::int64_t wake = clock_->sleepUntilNs(next_deadline_ns_);
  const std::int64_t latency = wake - next_deadline_ns_;
  const std::int64_t stall = have_last_wake_ ? std::max<std::int64_t>(0, wake - last_wake_ns_ - period_ns_) : 0;
  last_wake_ns_ = wake;
  have_last_wake_ = true;
  const std::int64_t c0 = steadyNowNs();
  cycle(latency, stall);
  const std::int64_t compute = steadyNowNs() - c0;
  last_compute_ns_ = compute;
  next_deadline_ns_ += period_ns_;
  // Late: count the deadlines that passed and aim at the first one still ahead (no catch-up burst).
  const std::int64_t now = clock_->nowNs();
  missed_ = 0;
  if (now > next_deadline_ns_) {
    missed_ = static_cast<std::uint64_t>((now - next_deadline_ns_) / period_ns_) + 1;
    next_deadline_ns_ += static_cast<std::int64_t>(missed_) * period_ns_;
  }
  stats_.record(latency, compute, missed_);
}

void Engine::emit(const EngineEvent& e) noexcept {
  if (!events_->tryPush(e)) events_dropped_.fetch_add(1, std::memory_order_relaxed);
}

void Engine::setState(EngineState s) noexcept {
  if (s == state_) return;
  state_ = s;
  state_pub_.store(static_cast<std::uint8_t>(s), std::memory_order_release);
  EngineEvent e;
  e.kind = EventKind::StateChanged;
  e.cycle = cycle_;
  e.a = static_cast<std::uint32_t>(s);
  emit(e);
}

void Engine::trip(const TripRecord& t) noexcept {
  trip_joint_.store(static_cast<std::uint8_t>(t.joint), std::memory_order_relaxed);
  trip_cycle_.store(t.cycle, std::memory_order_relaxed);
  trip_t_s_.store(t.t_s, std::memory_order_relaxed);
  trip_value_.store(t.value, std::memory_order_relaxed);
  trip_limit_.store(t.limit, std::memory_order_relaxed);
  trip_detail_.store(t.detail, std::memory_order_relaxed);
  trip_cause_.store(static_cast<std::uint8_t>(t.cause), std::memory_order_release);
  EngineEvent e;
  e.kind = EventKind::Trip;
  e.cycle = t.cycle;
  e.t_s = t.t_s;
  e.joint = t.joint;
  e.a = t.detail;
  e.trip = t;
  emit(e);
  if (state_ == EngineState::Running || (state_ == EngineState::Stopping && !pending_fault_)) {
    pending_fault_ = t;
    stop_elapsed_s_ = 0.0;
    setState(EngineState::Stopping);
  } else if (state_ != EngineState::Stopping) {
    setState(EngineState::Faulted);  // nothing moves in idle or armed: fault at once
  }
}

void Engine::apply(const ParamChange& c) noexcept {
  EngineEvent e;
  e.kind = EventKind::ParamsApplied;
  e.cycle = cycle_;
  e.a = static_cast<std::uint32_t>(c.index());
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, Command>) {
          e.value = static_cast<double>(v.command);
          switch (v.command) {
            case OperatorCommand::Arm:
              if (state_ != EngineState::Idle) return;
              // Accepted while the rig was up, it may reach the loop after a bring-up that failed.
              if (io_->lifecycleState() != RigLifecycle::Active || !io_->ready()) return;
              supervisor_.rearm();
              for (auto& ax : axes_) ax.control->reset();
              setState(EngineState::Armed);
              break;
            case OperatorCommand::Start:
              if (state_ != EngineState::Armed) return;
              trial_start_cycle_ = cycle_;
              for (std::size_t i = 0; i < kJointCount; ++i) {
                axes_[i].hold_angle_rad = reading_.axes[i].joint_angle_rad;
                axes_[i].reentry_t0_s = -1.0;
                axes_[i].last_contact = false;
              }
              setState(EngineState::Running);
              break;
            case OperatorCommand::Stop:
              if (state_ == EngineState::Armed) {
                setState(EngineState::Idle);
              } else if (state_ == EngineState::Running) {
                pending_fault_.reset();
                stop_elapsed_s_ = 0.0;
                setState(EngineState::Stopping);
              }
              break;
            case OperatorCommand::Reset:
              if (state_ != EngineState::Faulted) return;
              estop_.store(false, std::memory_order_release);
              pending_fault_.reset();
              setState(EngineState::Idle);
              break;
          }
        } else if constexpr (std::is_same_v<T, SetMode>) {
          mode_ = v.mode;
          mode_pub_.store(static_cast<std::uint8_t>(v.mode), std::memory_order_release);
          EngineEvent m;
          m.kind = EventKind::ModeSwitched;
          m.cycle = cycle_;
          m.a = static_cast<std::uint32_t>(v.mode);
          emit(m);
        } else {
          Axis& ax = axes_[jointIndex(v.joint)];
          e.joint = v.joint;
          if constexpr (std::is_same_v<T, SetPid>) {
            ax.control->setPidGains(v.gains);
            ax.pid_clamp_Nm = v.gains.output_limit_Nm;
          } else if constexpr (std::is_same_v<T, SetAdaptive>) {
            ax.control->setAdaptiveGains(v.gains);
            ax.adaptive_clamp_Nm = v.gains.output_limit_Nm;
          } else if constexpr (std::is_same_v<T, SetTorque>) {
            ax.control->setTorqueGains(v.gains);
            ax.torque_clamp_Nm = v.gains.output_limit_Nm;
          } else if constexpr (std::is_same_v<T, SetFrictionCompensation>) {
            ax.control->setFrictionCompensation(v.compensation);
          } else if constexpr (std::is_same_v<T, SetLaw>)
            ax.law = v.law;
          else if constexpr (std::is_same_v<T, SetReference>)
            ax.reference = v.reference;
          else if constexpr (std::is_same_v<T, SetTorqueReference>)
            ax.torque_reference = v.reference;
          else if constexpr (std::is_same_v<T, SetLimits>)
            supervisor_.setLimits(v.joint, v.limits);
          else if constexpr (std::is_same_v<T, SetEnabled>)
            ax.enabled = v.enabled;
        }
      },
      c);
  emit(e);
}

void Engine::applyChanges() noexcept {
  ParamChange c;
  // Bounded: at most the mailbox's capacity per cycle.
  for (std::size_t i = 0; i < kMailboxCapacity && mailbox_->tryPop(c); ++i) apply(c);
}

void Engine::cycle(std::int64_t wake_latency_ns, std::int64_t stall_ns) noexcept {
  applyChanges();
  const double dt = period_s_;
  const bool active = state_ == EngineState::Running || state_ == EngineState::Stopping;
  const double t = active ? static_cast<double>(cycle_ - trial_start_cycle_) * dt : 0.0;

  if (estop_.load(std::memory_order_acquire) && state_ != EngineState::Faulted &&
      !(pending_fault_ && pending_fault_->cause == TripCause::EStop))
    trip(TripRecord{TripCause::EStop, cycle_, t, Joint::Ankle, 0.0, 0.0});

  io_->read(reading_);

  EngineSample s;
  s.cycle = cycle_;
  s.t_s = t;
  s.wake_latency_ns = wake_latency_ns;
  s.mode = mode_;

  // References and the supervisor's view.
  std::array<ReferenceSample, kJointCount> ref{};
  std::array<double, kJointCount> torque_ref{};
  std::array<SupervisedAxis, kJointCount> sup{};
  bool ground_contact = false;
  for (Joint j : kAllJoints) {
    const std::size_t i = jointIndex(j);
    Axis& ax = axes_[i];
    const AxisReading& r = reading_.axes[i];
    if (state_ == EngineState::Running && ax.enabled) {
      ref[i] = rampBlend(ax.reference->at(t), t, ramp_in_s_, ax.hold_angle_rad);
      if (mode_ == ControlMode::Hybrid && hybrid_reentry_s_ > 0.0) {
        if (ax.last_contact && !ref[i].in_contact) {  // toe-off: ax.last_contact is the previous cycle's
          const double n = io_->motorTurnsPerJointTurn(j);
          ax.reentry_t0_s = t;
          ax.reentry_offset_rad = r.joint_angle_rad - ref[i].angle_rad;
          ax.reentry_rate_rad_s = n > 0.0 ? r.motor_velocity_rad_s / n - ref[i].velocity_rad_s : 0.0;
        }
        if (ax.reentry_t0_s >= 0.0 && !ref[i].in_contact)
          ref[i] =
              offsetFade(ref[i], t - ax.reentry_t0_s, hybrid_reentry_s_, ax.reentry_offset_rad, ax.reentry_rate_rad_s);
      }
      torque_ref[i] = ax.torque_reference ? ax.torque_reference->torqueAtNm(t) : 0.0;
      ground_contact =
          ground_contact || mode_ == ControlMode::Torque || (mode_ == ControlMode::Hybrid && ref[i].in_contact);
    }
    sup[i].enabled = ax.enabled;
    sup[i].io_ok = r.ok;
    sup[i].io_fault_detail = r.ok ? 0u : r.fault_detail;
    sup[i].joint_angle_rad = r.joint_angle_rad;
    sup[i].motor_velocity_rad_s = r.motor_velocity_rad_s;
    sup[i].error_rad = state_ == EngineState::Running ? r.joint_angle_rad - ref[i].angle_rad : 0.0;
    sup[i].ref_velocity_rad_s = ref[i].velocity_rad_s;
    sup[i].joint_sample_interval_s = r.joint_sample_interval_s;
    sup[i].position_controlled =
        state_ == EngineState::Running && AxisController::lawFor(mode_, ax.law, ref[i].in_contact) != ActiveLaw::Torque;
  }
  if (state_ == EngineState::Armed || state_ == EngineState::Running)
    if (auto tr = supervisor_.checkInputs(cycle_, t, dt, sup, static_cast<double>(stall_ns) * 1e-9)) trip(*tr);

  // Controllers (only while running: a trip above has already moved the state on).
  for (Joint j : kAllJoints) {
    const std::size_t i = jointIndex(j);
    Axis& ax = axes_[i];
    const AxisReading& r = reading_.axes[i];
    AxisSample& as = s.axes[i];
    const double joint_torque_est_Nm = io_->transmissionRatio(j) * r.actuator_torque_Nm;  // n x torque sensor
    AxisDrive drive{};  // safe command: zero torque, speed limit 0 (the drive brakes to standstill)
    drive.power_enabled = ax.enabled && (state_ == EngineState::Armed || state_ == EngineState::Running ||
                                         state_ == EngineState::Stopping);
    if (state_ == EngineState::Running && ax.enabled) {
      ControlInput in;
      in.joint_angle_rad = r.joint_angle_rad;
      in.proximal_angle_rad = r.proximal_angle_rad;
      in.dt_s = dt;
      in.ref = ref[i];
      in.joint_torque_Nm = joint_torque_est_Nm;
      in.torque_ref_Nm = torque_ref[i];
      const AxisStepResult res = ax.control->step(in, mode_, ax.law);
      if (auto tr = supervisor_.checkCommand(cycle_, t, j, res.out.torque_cmd_Nm, ax.clampNm(res.active), dt)) {
        trip(*tr);
      } else {
        drive.torque_cmd_Nm = res.out.torque_cmd_Nm;
        drive.speed_limit_motor_rad_s = res.out.speed_limit_motor_rad_s;
      }
      as.active = res.active;
      if (mode_ == ControlMode::Hybrid && ref[i].in_contact != ax.last_contact) {
        EngineEvent e;
        e.kind = EventKind::GaitPhaseSwitch;
        e.cycle = cycle_;
        e.t_s = t;
        e.joint = j;
        e.a = ref[i].in_contact ? 1u : 0u;
        emit(e);
      }
      ax.last_contact = ref[i].in_contact;
    }
    command_.axes[i] = drive;
    as.ref_angle_rad = ref[i].angle_rad;
    as.ref_velocity_rad_s = ref[i].velocity_rad_s;
    as.ref_accel_rad_s2 = ref[i].accel_rad_s2;
    as.torque_ref_Nm = torque_ref[i];
    as.in_contact = ref[i].in_contact ? 1 : 0;
    as.joint_angle_rad = r.joint_angle_rad;
    as.proximal_angle_rad = r.proximal_angle_rad;
    as.motor_velocity_rad_s = r.motor_velocity_rad_s;
    as.joint_torque_est_Nm = joint_torque_est_Nm;
    as.torque_cmd_Nm = drive.torque_cmd_Nm;
    as.speed_limit_motor_rad_s = drive.speed_limit_motor_rad_s;
    as.error_rad = sup[i].error_rad;
    as.estimates = ax.control->estimates();
    as.enabled = ax.enabled ? 1 : 0;
    as.io_ok = r.ok ? 1 : 0;
    as.speed_limited = r.ok && r.speed_limited ? 1 : 0;
    if (state_ == EngineState::Running && ax.enabled) {
      // Single writer: a relaxed load and store, no read-modify-write needed.
      running_cycles_[i].store(running_cycles_[i].load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
      if (as.speed_limited)
        limited_cycles_[i].store(limited_cycles_[i].load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    }
  }
  command_.ground_contact = ground_contact;
  io_->write(command_);

  // A stop ends at standstill (controlled stop) or at once (torque off), at the latest after the timeout.
  if (state_ == EngineState::Stopping) {
    stop_elapsed_s_ += dt;
    bool still = true;
    for (Joint j : kAllJoints)
      if (axes_[jointIndex(j)].enabled)
        still = still &&
                std::abs(reading_.axes[jointIndex(j)].motor_velocity_rad_s) < supervisor_.config().standstill_rad_s;
    const bool torque_off = pending_fault_ && !SafetySupervisor::isControlledStop(pending_fault_->cause);
    if (still || torque_off || stop_elapsed_s_ >= supervisor_.config().stop_timeout_s)
      setState(pending_fault_ ? EngineState::Faulted : EngineState::Idle);
  }

  s.state = state_;
  s.compute_ns = last_compute_ns_;  // the previous cycle's: this one's ends after the sample is sent
  if (!samples_->tryPush(s)) samples_dropped_.fetch_add(1, std::memory_order_relaxed);
  ++cycle_;
  cycle_pub_.store(cycle_, std::memory_order_relaxed);
}

}  // namespace rrf
