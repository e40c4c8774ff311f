#include "can/virtual_can_bus.hpp"

#include <cstdio>
#include <stdexcept>

#include "can/can_error_frame.hpp"

namespace rrf::hw {
namespace {

bool validForSend(const CanFrame& f) noexcept {
  if (f.len > 8 || f.isError()) return false;
  const std::uint32_t mask = f.isExtended() ? CanFrame::kEffMask : CanFrame::kSffMask;
  return (f.id & ~mask) == 0;
}

}  // namespace

// --- endpoint ---

VirtualCanEndpoint::VirtualCanEndpoint(VirtualCanHub& hub, std::size_t index, std::size_t rx_capacity)
    : hub_(hub), index_(index), ring_(rx_capacity) {
  std::snprintf(name_.data(), name_.size(), "virtual endpoint %zu", index);
}

TxResult VirtualCanEndpoint::send(const CanFrame& frame) noexcept { return hub_.sendFrom(*this, frame); }

std::size_t VirtualCanEndpoint::receive(std::span<CanFrame> out) noexcept {
  std::lock_guard lock(hub_.mutex_);
  std::size_t n = 0;
  while (n < out.size() && count_ > 0) {
    out[n] = ring_[head_];
    if (out[n].isError())
      ++counters_.error_frames;
    else
      ++counters_.rx_frames;
    head_ = head_ + 1 == ring_.size() ? 0 : head_ + 1;
    --count_;
    ++n;
  }
  return n;
}

BusState VirtualCanEndpoint::state() const noexcept {
  std::lock_guard lock(hub_.mutex_);
  return severed_ ? BusState::Down : hub_.state_;
}

BusCounters VirtualCanEndpoint::counters() const noexcept {
  std::lock_guard lock(hub_.mutex_);
  return counters_;
}

std::size_t VirtualCanEndpoint::pending() const noexcept {
  std::lock_guard lock(hub_.mutex_);
  return count_;
}

bool VirtualCanEndpoint::pushLocked(const CanFrame& f) noexcept {
  if (count_ == ring_.size()) {
    ++counters_.rx_overflow;
    return false;
  }
  std::size_t slot = head_ + count_;
  if (slot >= ring_.size()) slot -= ring_.size();
  ring_[slot] = f;
  ++count_;
  return true;
}

// --- hub ---

VirtualCanHub::VirtualCanHub(const VirtualCanHubConfig& config) : config_(config) {
  if (config_.endpoints == 0) throw std::invalid_argument("VirtualCanHub: at least one endpoint is needed");
  if (config_.rx_capacity == 0) throw std::invalid_argument("VirtualCanHub: rx_capacity must be at least 1");
  if (config_.bitrate_bps <= 0.0) throw std::invalid_argument("VirtualCanHub: bitrate_bps must be positive");
  endpoints_.reserve(config_.endpoints);
  for (std::size_t i = 0; i < config_.endpoints; ++i)
    endpoints_.push_back(std::unique_ptr<VirtualCanEndpoint>(new VirtualCanEndpoint(*this, i, config_.rx_capacity)));
  delayed_.reserve(config_.delay_capacity);
}

void VirtualCanHub::setOwnEcho(std::size_t endpoint, bool on) {
  VirtualCanEndpoint& ep = *endpoints_.at(endpoint);
  std::lock_guard lock(mutex_);
  ep.own_echo_ = on;
}

TxResult VirtualCanHub::sendFrom(VirtualCanEndpoint& from, const CanFrame& frame) noexcept {
  std::lock_guard lock(mutex_);
  if (!validForSend(frame)) {
    ++from.counters_.tx_failed;
    return TxResult::Error;
  }
  if (from.severed_) {
    if (from.sever_fails_sends_) {
      ++from.counters_.tx_failed;
      return TxResult::Down;
    }
    ++from.counters_.tx_frames;  // the node believes it sent it; nobody hears it
    return TxResult::Ok;
  }
  if (state_ == BusState::BusOff) {
    ++from.counters_.tx_failed;
    return TxResult::Down;
  }
  if (from.busy_sends_left_ > 0) {
    if (from.busy_sends_left_ != kForever) --from.busy_sends_left_;
    ++from.counters_.tx_busy;
    return TxResult::Busy;
  }

  ++from.counters_.tx_frames;
  ++hub_counters_.frames_on_wire;
  const FrameBits bits = frameBits(frame);
  ++occupancy_.frames;
  occupancy_.nominal_bits += bits.nominal;
  occupancy_.worst_bits += bits.worst;

  CanFrame f = frame;
  for (Rule& r : rules_) {
    if (!r.active || !r.rule.match.matches(f)) continue;
    ++r.seen;
    if (r.rule.nth != 0 && r.seen != r.rule.nth) continue;
    ++r.hits;
    switch (r.rule.kind) {
      case FaultKind::Drop:
        ++hub_counters_.dropped;
        return TxResult::Ok;  // it left the sender; it is lost on the way
      case FaultKind::Corrupt:
        for (std::size_t i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(f.data[i] ^ r.rule.xor_data[i]);
        if (r.rule.force_len >= 0) f.len = static_cast<std::uint8_t>(r.rule.force_len > 8 ? 8 : r.rule.force_len);
        ++hub_counters_.corrupted;
        break;
      case FaultKind::Delay:
        if (delayed_.size() == delayed_.capacity()) {
          ++hub_counters_.delay_overflow;
          return TxResult::Ok;
        }
        delayed_.push_back(Delayed{f, from.index_, ticks_ + (r.rule.delay_ticks == 0 ? 1u : r.rule.delay_ticks)});
        ++hub_counters_.delayed;
        return TxResult::Ok;
    }
  }
  deliverLocked(from.index_, f);
  return TxResult::Ok;
}

void VirtualCanHub::deliverLocked(std::size_t sender, CanFrame frame) noexcept {
  frame.t_ns = static_cast<std::int64_t>(ticks_) * config_.tick_period_ns;
  for (auto& ep : endpoints_) {
    if (ep->severed_) continue;
    if (ep->index_ == sender && !ep->own_echo_) continue;
    ep->pushLocked(frame);
  }
}

void VirtualCanHub::broadcastErrorLocked(const CanFrame& err) noexcept {
  CanFrame f = err;
  f.t_ns = static_cast<std::int64_t>(ticks_) * config_.tick_period_ns;
  ++hub_counters_.error_frames;
  for (auto& ep : endpoints_)
    if (!ep->severed_) ep->pushLocked(f);
}

void VirtualCanHub::tick(std::uint32_t n) noexcept {
  std::lock_guard lock(mutex_);
  for (std::uint32_t k = 0; k < n; ++k) {
    ++ticks_;
    // Deliver what is due in send order and compact the rest in place (no allocation).
    std::size_t keep = 0;
    for (std::size_t i = 0; i < delayed_.size(); ++i) {
      if (delayed_[i].due_tick <= ticks_)
        deliverLocked(delayed_[i].sender, delayed_[i].frame);
      else
        delayed_[keep++] = delayed_[i];
    }
    delayed_.resize(keep);  // shrinking never allocates
  }
}

std::uint64_t VirtualCanHub::ticks() const noexcept {
  std::lock_guard lock(mutex_);
  return ticks_;
}

std::int64_t VirtualCanHub::nowNs() const noexcept {
  std::lock_guard lock(mutex_);
  return static_cast<std::int64_t>(ticks_) * config_.tick_period_ns;
}

int VirtualCanHub::addFaultLocked(const FaultRule& rule) noexcept {
  for (std::size_t i = 0; i < rules_.size(); ++i) {
    if (rules_[i].active) continue;
    rules_[i] = Rule{rule, true, 0, 0};
    return static_cast<int>(i);
  }
  return -1;
}

int VirtualCanHub::addFault(const FaultRule& rule) noexcept {
  std::lock_guard lock(mutex_);
  return addFaultLocked(rule);
}

void VirtualCanHub::removeFault(int handle) noexcept {
  std::lock_guard lock(mutex_);
  if (handle >= 0 && static_cast<std::size_t>(handle) < rules_.size())
    rules_[static_cast<std::size_t>(handle)].active = false;
}

void VirtualCanHub::clearFaults() noexcept {
  std::lock_guard lock(mutex_);
  for (Rule& r : rules_) r.active = false;
}

std::uint64_t VirtualCanHub::faultHits(int handle) const noexcept {
  std::lock_guard lock(mutex_);
  if (handle < 0 || static_cast<std::size_t>(handle) >= rules_.size()) return 0;
  return rules_[static_cast<std::size_t>(handle)].hits;
}

int VirtualCanHub::dropFrames(FrameMatch match, std::uint64_t nth) noexcept {
  FaultRule r;
  r.kind = FaultKind::Drop;
  r.match = match;
  r.nth = nth;
  return addFault(r);
}

int VirtualCanHub::corruptFrames(FrameMatch match, std::array<std::uint8_t, 8> xor_data, std::int8_t force_len,
                                 std::uint64_t nth) noexcept {
  FaultRule r;
  r.kind = FaultKind::Corrupt;
  r.match = match;
  r.nth = nth;
  r.xor_data = xor_data;
  r.force_len = force_len;
  return addFault(r);
}

int VirtualCanHub::delayFrames(FrameMatch match, std::uint32_t ticks, std::uint64_t nth) noexcept {
  FaultRule r;
  r.kind = FaultKind::Delay;
  r.match = match;
  r.nth = nth;
  r.delay_ticks = ticks;
  return addFault(r);
}

void VirtualCanHub::forceBusy(std::size_t endpoint, std::uint64_t sends) {
  VirtualCanEndpoint& ep = *endpoints_.at(endpoint);
  std::lock_guard lock(mutex_);
  ep.busy_sends_left_ = sends;
}

void VirtualCanHub::setStateLocked(BusState s) noexcept {
  if (s == BusState::BusOff && state_ != BusState::BusOff)
    for (auto& ep : endpoints_) ++ep->counters_.bus_off_events;
  state_ = s;
}

void VirtualCanHub::setBusState(BusState s) noexcept {
  std::lock_guard lock(mutex_);
  if (s == BusState::Down || s == state_) return;
  CanFrame err;
  switch (s) {
    case BusState::Warning:
      err = makeErrorFrame(can_err::kCrtl, can_err::kCrtlTxWarning | can_err::kCrtlRxWarning);
      break;
    case BusState::Passive:
      err = makeErrorFrame(can_err::kCrtl, can_err::kCrtlTxPassive | can_err::kCrtlRxPassive);
      break;
    case BusState::BusOff:
      err = makeErrorFrame(can_err::kBusOff);
      break;
    case BusState::Active:
      // A controller leaves bus-off only through a restart; from warning/passive it reports "active".
      err = state_ == BusState::BusOff ? makeErrorFrame(can_err::kRestarted)
                                       : makeErrorFrame(can_err::kCrtl, can_err::kCrtlActive);
      break;
    case BusState::Down:
      return;
  }
  setStateLocked(s);
  broadcastErrorLocked(err);
}

void VirtualCanHub::restart() noexcept {
  std::lock_guard lock(mutex_);
  setStateLocked(BusState::Active);
  broadcastErrorLocked(makeErrorFrame(can_err::kRestarted));
}

BusState VirtualCanHub::busState() const noexcept {
  std::lock_guard lock(mutex_);
  return state_;
}

void VirtualCanHub::injectErrorFrame(const CanFrame& err) noexcept {
  if (!err.isError()) return;
  std::lock_guard lock(mutex_);
  setStateLocked(busStateAfter(state_, err));
  broadcastErrorLocked(err);
}

void VirtualCanHub::sever(std::size_t endpoint, SeverMode mode) {
  VirtualCanEndpoint& ep = *endpoints_.at(endpoint);
  std::lock_guard lock(mutex_);
  ep.severed_ = true;
  ep.sever_fails_sends_ = mode == SeverMode::FailSends;
  ep.head_ = 0;
  ep.count_ = 0;
}

void VirtualCanHub::reconnect(std::size_t endpoint) {
  VirtualCanEndpoint& ep = *endpoints_.at(endpoint);
  std::lock_guard lock(mutex_);
  ep.severed_ = false;
}

bool VirtualCanHub::isSevered(std::size_t endpoint) const {
  const VirtualCanEndpoint& ep = *endpoints_.at(endpoint);
  std::lock_guard lock(mutex_);
  return ep.severed_;
}

HubCounters VirtualCanHub::hubCounters() const noexcept {
  std::lock_guard lock(mutex_);
  return hub_counters_;
}

BusOccupancy VirtualCanHub::occupancy() const noexcept {
  std::lock_guard lock(mutex_);
  BusOccupancy o = occupancy_;
  o.nominal_s = static_cast<double>(o.nominal_bits) / config_.bitrate_bps;
  o.worst_s = static_cast<double>(o.worst_bits) / config_.bitrate_bps;
  return o;
}

void VirtualCanHub::resetOccupancy() noexcept {
  std::lock_guard lock(mutex_);
  occupancy_ = BusOccupancy{};
}

}  // namespace rrf::hw
