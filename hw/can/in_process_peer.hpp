#pragma once
// A node that lives in this process on a virtual bus (the simulated drives) and is serviced on the
// engine's thread, right after the master has sent its cycle's frames (RPDOs, SYNC), so that a trial
// through the CAN path stays deterministic in simulated time and needs no extra thread. A real drive
// does the same work in its own firmware; the master never knows the difference except through this
// hook, which the RigIo that owns both calls.
#include <cstdint>

namespace rrf::hw {

class InProcessPeer {
 public:
  virtual ~InProcessPeer() = default;
  // Real-time safe. Handles every frame received since the last call (at now_ns, the master's clock)
  // and sends the answers.
  virtual void service(std::int64_t now_ns) noexcept = 0;
};

}  // namespace rrf::hw
