#pragma once
// Where the shipped resources (profiles with their citations, gain presets, twin parameters) are.
// A build tree and an installed package lay them out differently, so the executables ask here
// instead of compiling one path in:
//   1. $RRF_RESOURCES_DIR, when set (tests, unusual installs);
//   2. <executable>/../share/rrf-workbench/resources, when it exists (the .deb and `cmake --install`);
//   3. the source tree's resources/ folder this build was configured from (running from a build tree).
#include <filesystem>

namespace rrf {

std::filesystem::path resourcesDir();
// The installed layout's folder relative to the prefix ("share/rrf-workbench/resources").
const char* installedResourcesSubdir() noexcept;

}  // namespace rrf
