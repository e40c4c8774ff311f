// rrf-bench-recorder-hour: a one-hour trial at 1 kHz (3.6 million samples, both joints, every channel)
// recorded through the engine's SampleHub and a TrialRecorder into a temporary workspace, on the
// simulated clock, as fast as the machine runs the engine. It prints, for every simulated minute, the
// resident memory (VmRSS), the samples recorded and dropped, and at the end the totals: dropped must
// be 0 and the memory flat.
//
//   rrf-bench-recorder-hour [--minutes N] [--wait] [--pace X]
//     --minutes N  trial length (default 60)
//     --wait       hold the engine back when the recorder's ring is a quarter full (rrf-trial does this)
//     --pace X     run the engine at most X times faster than real time (default: as fast as it goes)
//   Without --wait the engine never waits for the recorder, so a drop means the writer could not keep up
//   with the engine at that speed (on the rig the engine runs at 1x).
#include <stdlib.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <thread>

#include "common/units.hpp"
#include "engine/engine.hpp"
#include "engine/sample_hub.hpp"
#include "engine/twin_rig_io.hpp"
#include "reference/sine_reference.hpp"
#include "trial/recorder.hpp"
#include "trial/trial_metadata.hpp"
#include "vm_rss.hpp"

using rrf::bench::vmRssKb;

int main(int argc, char** argv) {
  using namespace rrf;
  int minutes = 60;
  bool wait = false;
  double pace = 0.0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--minutes") == 0 && i + 1 < argc)
      minutes = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--wait") == 0)
      wait = true;
    else if (std::strcmp(argv[i], "--pace") == 0 && i + 1 < argc)
      pace = std::atof(argv[++i]);
    else {
      std::fprintf(stderr, "usage: %s [--minutes N] [--wait] [--pace X]\n", argv[0]);
      return 2;
    }
  }
  if (minutes < 1) minutes = 1;

  std::string pattern = (std::filesystem::temp_directory_path() / "rrf-bench-hour-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) return 1;
  const std::filesystem::path dir = pattern;
  int rc = 0;
  {
    EngineConfig c;
    c.rate_hz = 1000.0;
    c.lock_memory = false;
    c.ramp_in_s = 1.0;
    c.axes[0].enabled = true;
    c.axes[0].law = PositionLaw::Adaptive;
    c.axes[0].reference = std::make_shared<SineReference>(paperSine());
    c.axes[1].enabled = true;
    c.axes[1].law = PositionLaw::Pid;
    c.axes[1].reference = std::make_shared<SineReference>(SineParams{degToRad(15.0), 1.157, degToRad(10.0)});
    Engine engine(c, std::make_unique<TwinRigIo>(RigTwinParams{}, 1, 1e-3), std::make_unique<SimulatedClock>());
    TrialStore store = TrialStore::open(dir / "hour.rrf");
    SampleHub hub(engine);
    TrialRecorder rec(store);
    hub.addSink(&rec);
    TrialContext ctx;
    ctx.profile_name = "bench: paper sine (ankle), 15 deg sine (MTP)";
    ctx.notes = "rrf-bench-recorder-hour";
    rec.begin(buildTrialMeta(c, ctx));
    if (engine.bringUpRig() || engine.arm()) return 1;
    engine.runCycles(1);
    if (engine.start()) return 1;

    const long rss_start = vmRssKb();
    long rss_min = rss_start, rss_max = rss_start;
    std::uint64_t max_pending = 0;
    const auto t0 = std::chrono::steady_clock::now();
    std::printf("minute  VmRSS_kB  recorded   pending  dropped  wall_s\n");
    for (int m = 1; m <= minutes; ++m) {
      for (int s = 0; s < 60; ++s) {
        engine.runCycles(1000);  // one simulated second
        hub.pump();
        max_pending = std::max<std::uint64_t>(max_pending, rec.pending());
        if (wait) rec.waitForRoom();
        if (pace > 0.0) {
          const double sim_s = 60.0 * (m - 1) + (s + 1);
          std::this_thread::sleep_until(t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                 std::chrono::duration<double>(sim_s / pace)));
        }
      }
      const long rss = vmRssKb();
      // The first minute fills SQLite's page cache and the queues' pages: flatness is judged after it.
      if (m > 1) {
        rss_min = std::min(rss_min, rss);
        rss_max = std::max(rss_max, rss);
      } else {
        rss_min = rss_max = rss;
      }
      const RecorderStatus st = rec.status();
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("%6d  %8ld  %8llu  %8llu  %7llu  %6.1f\n", m, rss, static_cast<unsigned long long>(st.recorded),
                  static_cast<unsigned long long>(st.pending), static_cast<unsigned long long>(st.dropped), wall);
      std::fflush(stdout);
      if (st.state == RecorderState::Failed) {
        std::printf("recorder failed: %s\n", st.error.c_str());
        rc = 1;
        break;
      }
    }
    (void)engine.stop();
    engine.runCycles(1500);
    hub.pump();
    const auto t_finish = std::chrono::steady_clock::now();
    const RecorderStatus st = rec.finish();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double finish_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_finish).count();
    const auto bytes = std::filesystem::file_size(dir / "hour.rrf");
    std::printf(
        "\n%d simulated minutes (%s): %llu samples recorded, %llu committed, %llu dropped (engine: %llu), "
        "%llu events\n",
        minutes, wait ? "engine held back when the ring is 1/4 full" : "engine never waits for the recorder",
        static_cast<unsigned long long>(st.recorded), static_cast<unsigned long long>(st.committed),
        static_cast<unsigned long long>(st.dropped), static_cast<unsigned long long>(engine.status().samples_dropped),
        static_cast<unsigned long long>(st.events_recorded));
    std::printf("wall %.1f s (%.1fx real time), finish() %.3f s, max ring fill %llu samples, workspace %.1f MB\n", wall,
                60.0 * minutes / wall, finish_s, static_cast<unsigned long long>(max_pending),
                static_cast<double>(bytes) / 1e6);
    std::printf("VmRSS: start %ld kB, after the first minute min %ld kB, max %ld kB (spread %ld kB)\n", rss_start,
                rss_min, rss_max, rss_max - rss_min);
    if (st.dropped != 0 || st.state != RecorderState::Finished) rc = 1;
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return rc;
}
