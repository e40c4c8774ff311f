#pragma once
// rrf-trial: the headless trial runner. All of it lives here, behind one function, so tests drive it
// exactly as the shell does.
#include <ostream>
#include <string>
#include <vector>

namespace rrf::cli {

// args excludes the program name. Returns the process exit code: 0 success, 1 a run or file error,
// 2 a usage error. Results go to out, messages to err.
int runTrialCli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace rrf::cli
