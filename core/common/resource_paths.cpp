#include "common/resource_paths.hpp"

#include <cstdlib>
#include <system_error>

#ifndef RRF_SOURCE_RESOURCES_DIR
#error "RRF_SOURCE_RESOURCES_DIR must be defined by the build (core/CMakeLists.txt)"
#endif

namespace rrf {

const char* installedResourcesSubdir() noexcept { return "share/rrf-workbench/resources"; }

std::filesystem::path resourcesDir() {
  if (const char* env = std::getenv("RRF_RESOURCES_DIR"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed = exe.parent_path().parent_path() / installedResourcesSubdir();
    if (std::filesystem::is_directory(installed, ec)) return installed;
  }
  return RRF_SOURCE_RESOURCES_DIR;
}

}  // namespace rrf
