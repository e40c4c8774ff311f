#include "can/can_traffic_log.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>

#include "can/candump_log.hpp"

namespace rrf::hw {

CanTrafficLogger::OpenResult CanTrafficLogger::open(const Options& options) {
  OpenResult r;
  std::FILE* f = std::fopen(options.path.c_str(), "w");
  if (f == nullptr) {
    r.error = "cannot create CAN log '" + options.path + "': " + std::strerror(errno);
    return r;
  }
  r.logger = std::unique_ptr<CanTrafficLogger>(new CanTrafficLogger(f, options));
  if (options.start_writer) r.logger->startWriter();
  return r;
}

CanTrafficLogger::CanTrafficLogger(std::FILE* file, Options options)
    : options_(std::move(options)), file_(file), queue_(std::make_unique<SpscQueue<CanFrame, kQueueCapacity>>()) {}

CanTrafficLogger::~CanTrafficLogger() { stop(); }

bool CanTrafficLogger::record(const CanFrame& frame) noexcept {
  if (!queue_->tryPush(frame)) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  recorded_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

void CanTrafficLogger::startWriter() {
  if (writer_.joinable() || stopped_) return;
  writer_ = std::thread([this] { writerLoop(); });
}

void CanTrafficLogger::drainOnce() {
  CanFrame f;
  std::array<char, kCandumpMaxLine> line{};
  while (queue_->tryPop(f)) {
    const std::size_t n = formatCandumpLine(f, options_.iface, f.t_ns + options_.timestamp_offset_ns, line);
    if (std::fwrite(line.data(), 1, n, file_) != n) {
      write_failures_.fetch_add(1, std::memory_order_relaxed);
      std::lock_guard lock(error_mutex_);
      if (write_error_.empty())
        write_error_ = "writing CAN log '" + options_.path + "' failed: " + std::strerror(errno);
      continue;
    }
    written_.fetch_add(1, std::memory_order_relaxed);
  }
}

void CanTrafficLogger::writerLoop() {
  // Polls rather than waits on a condition variable: the cycle must never have to notify (a syscall,
  // and a mutex inside the condition variable).
  while (!stop_requested_.load(std::memory_order_acquire)) {
    drainOnce();
    std::fflush(file_);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

void CanTrafficLogger::stop() {
  if (stopped_) return;
  stopped_ = true;
  stop_requested_.store(true, std::memory_order_release);
  if (writer_.joinable()) writer_.join();
  // The producer is expected to have stopped feeding; whatever it queued before is written now.
  drainOnce();
  if (std::fflush(file_) != 0 || std::ferror(file_) != 0) {
    std::lock_guard lock(error_mutex_);
    if (write_error_.empty()) write_error_ = "writing CAN log '" + options_.path + "' failed: " + std::strerror(errno);
  }
  if (std::fclose(file_) != 0) {
    std::lock_guard lock(error_mutex_);
    if (write_error_.empty()) write_error_ = "closing CAN log '" + options_.path + "' failed: " + std::strerror(errno);
  }
  file_ = nullptr;
}

std::string CanTrafficLogger::writeError() const {
  std::lock_guard lock(error_mutex_);
  return write_error_;
}

std::int64_t LoggingCanBus::now() noexcept {
  if (clock_ != nullptr) return clock_->nowNs();
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

TxResult LoggingCanBus::send(const CanFrame& frame) noexcept {
  CanFrame f = frame;
  if (f.t_ns == 0) f.t_ns = now();
  const TxResult r = inner_.send(f);
  if (r == TxResult::Ok) logger_.record(f);
  return r;
}

std::size_t LoggingCanBus::receive(std::span<CanFrame> out) noexcept {
  const std::size_t n = inner_.receive(out);
  for (std::size_t i = 0; i < n; ++i) {
    if (out[i].t_ns == 0) out[i].t_ns = now();
    logger_.record(out[i]);
  }
  return n;
}

}  // namespace rrf::hw
