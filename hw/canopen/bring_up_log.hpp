#pragma once
// A node's bring-up log in words: one line per step (reset communication, each SDO read and write of
// its configuration script, each unused PDO disabled, NMT start) with when it began, how long it took, how many tries,
// and how it ended. For the bring-up report of rrf-trial and the reason of a bring-up that failed. Not real-time.
#include <string>

#include "canopen/canopen_master.hpp"

namespace rrf::hw::canopen {

const char* bringUpStepResultName(BringUpStepResult r) noexcept;
// The steps of the latest bring-up of d, oldest first, one line each ending in '\n'; each line starts
// with indent.
std::string formatBringUpLog(const NodeState& d, const std::string& indent = "  ");

}  // namespace rrf::hw::canopen
