#pragma once
// The process's resident memory (VmRSS in /proc/self/status), in kB; -1 when it cannot be read. The
// long-run benchmarks print it over the run to show that memory stays flat.
#include <cstdlib>
#include <fstream>
#include <string>

namespace rrf::bench {

inline long vmRssKb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  return -1;
}

}  // namespace rrf::bench
