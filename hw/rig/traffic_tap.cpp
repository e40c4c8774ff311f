#include "rig/traffic_tap.hpp"

#include <chrono>
#include <ctime>
#include <thread>

namespace rrf::hw {

TrafficTap::TrafficTap(CanBus& inner, std::shared_ptr<CycleClock> clock, std::int64_t timestamp_offset_ns,
                       std::string iface)
    : inner_(inner), clock_(std::move(clock)), offset_ns_(timestamp_offset_ns), iface_(std::move(iface)) {}

TrafficTap::~TrafficTap() { (void)stopLog(); }

std::int64_t TrafficTap::now() noexcept {
  if (clock_) return clock_->nowNs();
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void TrafficTap::record(CanFrame& f) noexcept {
  // seq_cst on both sides: a stopper that has detached the logger and then reads in_use_ == 0 knows no
  // push that could still see the old logger is running.
  in_use_.fetch_add(1, std::memory_order_seq_cst);
  if (CanTrafficLogger* l = logger_.load(std::memory_order_seq_cst)) {
    if (f.t_ns == 0) f.t_ns = now();
    (void)l->record(f);
  }
  in_use_.fetch_sub(1, std::memory_order_release);
}

TxResult TrafficTap::send(const CanFrame& frame) noexcept {
  const TxResult r = inner_.send(frame);
  if (r == TxResult::Ok && logger_.load(std::memory_order_relaxed) != nullptr) {
    CanFrame f = frame;
    record(f);
  }
  return r;
}

std::size_t TrafficTap::receive(std::span<CanFrame> out) noexcept {
  const std::size_t n = inner_.receive(out);
  if (logger_.load(std::memory_order_relaxed) != nullptr)
    for (std::size_t i = 0; i < n; ++i) record(out[i]);
  return n;
}

std::optional<std::string> TrafficTap::startLog(const std::string& path) {
  std::lock_guard lock(control_);
  CanTrafficLogger::Options o(path, iface_);
  o.timestamp_offset_ns = offset_ns_;
  auto opened = CanTrafficLogger::open(o);
  if (!opened.logger) return opened.error;
  if (owned_) {  // the previous recording ends where the new one starts
    logger_.store(nullptr, std::memory_order_seq_cst);
    while (in_use_.load(std::memory_order_seq_cst) != 0) std::this_thread::sleep_for(std::chrono::microseconds(50));
    owned_->stop();
  }
  owned_ = std::move(opened.logger);
  logger_.store(owned_.get(), std::memory_order_seq_cst);
  return std::nullopt;
}

std::optional<TrafficTap::LogSummary> TrafficTap::stopLog() {
  std::lock_guard lock(control_);
  if (!owned_) return std::nullopt;
  logger_.store(nullptr, std::memory_order_seq_cst);
  while (in_use_.load(std::memory_order_seq_cst) != 0) std::this_thread::sleep_for(std::chrono::microseconds(50));
  owned_->stop();
  LogSummary s{owned_->path(), owned_->written(), owned_->dropped(), owned_->writeError()};
  owned_.reset();
  return s;
}

std::string TrafficTap::logPath() const {
  std::lock_guard lock(control_);
  return owned_ ? owned_->path() : std::string();
}

}  // namespace rrf::hw
