// rrf-bench-durability: a simulated durability run through the whole path an operator's run takes
// (`rrf-trial durability`: the engine on the simulated clock, both joints in hybrid mode on the shipped
// running profiles, the per-cycle figures, trend and maintenance rules online, the raw samples the
// protocol keeps through the recorder, every cycle's figures in the workspace). It prints, every few
// seconds of wall time, the resident memory (VmRSS), and at the end the simulated time, the wall time,
// the speed-up over real time, the cycles stored and the workspace's size.
//
//   rrf-bench-durability [--hours H] [--twin FILE]     (default 8 hours; the durability twin)
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "trial/store/durability_log.hpp"
#include "trial_cli.hpp"
#include "vm_rss.hpp"

using rrf::bench::vmRssKb;

int main(int argc, char** argv) {
  double hours = 8.0;
  std::string twin = std::string(RRF_RESOURCES_DIR) + "/twin/durability-twin.json";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--hours") == 0 && i + 1 < argc)
      hours = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--twin") == 0 && i + 1 < argc)
      twin = argv[++i];
    else {
      std::fprintf(stderr, "usage: %s [--hours H] [--twin FILE]\n", argv[0]);
      return 2;
    }
  }
  const auto dir = std::filesystem::temp_directory_path() / ("rrf-bench-durability-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto ws = dir / "run.rrfw";
  const auto protocol = dir / "protocol.json";
  const std::string res = RRF_RESOURCES_DIR;
  std::ofstream(protocol) << R"({"format": "rrf-durability-protocol", "version": 1, "name": "benchmark",
    "profile": {"file": ")"
                          << res << R"(/profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv",
      "map": "pct=pct_gait_cycle,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms",
      "mtp_file": ")" << res
                          << R"(/profiles/synthetic_mtp_running_3p5ms.csv",
      "mtp_map": "pct=pct_gait_cycle,mtp=mtp_deg,contact=contact", "stride_s": 0.864},
    "controller": "pid", "duration_s": )"
                          << hours * 3600.0 << R"(,
    "pauses": [{"every_cycles": 2000, "prompt": "inspect"}],
    "raw_samples": {"first_cycles": 20, "every_cycles": 500, "last_cycles": 20, "flagged": true}})";

  std::atomic<bool> done{false};
  long rss_first = -1, rss_max = 0, rss_last = 0;
  std::thread watch([&] {
    const auto t0 = std::chrono::steady_clock::now();
    int tick = 0;
    while (!done.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (++tick % 50 != 0) continue;
      const long kb = vmRssKb();
      if (rss_first < 0) rss_first = kb;
      rss_max = std::max(rss_max, kb);
      rss_last = kb;
      std::printf("  %6.0f s wall  VmRSS %ld kB\n",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), kb);
      std::fflush(stdout);
    }
  });
  const auto t0 = std::chrono::steady_clock::now();
  std::ostringstream out, err;
  const int code = rrf::cli::runTrialCli({"durability", "--protocol", protocol.string(), "--workspace", ws.string(),
                                          "--twin", twin, "--through-pauses", "--footwear", "bench-shoe"},
                                         out, err);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  done.store(true);
  watch.join();
  std::printf("%s%s", out.str().c_str(), err.str().c_str());
  if (code != 0) return code;
  std::uint64_t cycles = 0;
  {
    rrf::DurabilityLog log = rrf::DurabilityLog::open(ws);
    cycles = log.cyclesDone(1);
  }
  const double sim_s = static_cast<double>(cycles) * 0.864;
  std::uintmax_t bytes = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) bytes += e.file_size();
  std::printf("simulated %.2f h (%llu cycles, both joints, hybrid, 1 kHz) in %.1f s wall: %.0fx real time\n",
              sim_s / 3600.0, static_cast<unsigned long long>(cycles), wall, sim_s / wall);
  std::printf("VmRSS: first sample %ld kB, max %ld kB, last %ld kB; workspace %.1f MB\n", rss_first, rss_max, rss_last,
              static_cast<double>(bytes) / 1e6);
  std::filesystem::remove_all(dir);
  return 0;
}
