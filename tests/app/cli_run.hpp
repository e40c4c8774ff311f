#pragma once
// rrf-trial's command line run in-process, its exit code and both streams kept, for the CLI tests.
#include <sstream>
#include <string>
#include <vector>

#include "trial_cli.hpp"

namespace rrf::cli {

struct CliRun {
  int code;
  std::string out, err;
};

inline CliRun run(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = runTrialCli(args, out, err);
  return {code, out.str(), err.str()};
}

}  // namespace rrf::cli
