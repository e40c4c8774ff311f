#pragma once
// Helpers for the trial tests: an engine on the twin recorded through a SampleHub, and a sink that keeps
// everything it sees (the reference the recorded trial is compared with).
#include <vector>

#include "engine/sample_hub.hpp"
#include "support/engine_fixture.hpp"
#include "trial/recorder.hpp"

namespace rrf::test {

class CaptureSink final : public SampleSink {
 public:
  void onSamples(const EngineSample* s, std::size_t n) override { samples.insert(samples.end(), s, s + n); }
  void onEvents(const EngineEvent* e, std::size_t n) override { events.insert(events.end(), e, e + n); }
  std::vector<EngineSample> samples;
  std::vector<EngineEvent> events;
};

// Runs n cycles in chunks, pumping the hub after each and holding the (faster than real time) loop back
// when the recorder's ring fills, as rrf-trial does.
inline void runRecorded(Engine& e, SampleHub& hub, TrialRecorder& rec, std::uint64_t n, std::uint64_t chunk = 500) {
  for (std::uint64_t done = 0; done < n;) {
    const std::uint64_t k = std::min(chunk, n - done);
    e.runCycles(k);
    done += k;
    hub.pump();
    rec.waitForRoom();
  }
}

}  // namespace rrf::test
