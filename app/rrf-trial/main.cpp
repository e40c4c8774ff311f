#include <iostream>

#include "trial_cli.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return rrf::cli::runTrialCli(args, std::cout, std::cerr);
}
