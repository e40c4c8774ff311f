# rrf_core: plain C++20 + Eigen. No Qt, no hw, no widgets: nothing here may link an outer layer.
# Sources are globbed per folder (one purpose per folder, see docs/architecture.md).
file(GLOB_RECURSE RRF_CORE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/reference/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/control/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/twin/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/metrics/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/trial/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/footwear/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/engine/*.cpp)

configure_file(common/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/common/version.hpp @ONLY)

# The PostgreSQL lab store (trial/store/pg_*.cpp, lab_schema.cpp) talks to the server through libpq.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)

add_library(rrf_core STATIC ${RRF_CORE_SOURCES})
add_library(rrf::core ALIAS rrf_core)
target_include_directories(rrf_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(rrf_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE nlohmann_json::nlohmann_json SQLite::SQLite3
                                      PkgConfig::LIBPQ)
target_compile_definitions(rrf_core PUBLIC EIGEN_MPL2_ONLY)
# The source tree's resources, the last place common/resource_paths.cpp looks (running from a build tree).
set_source_files_properties(common/resource_paths.cpp PROPERTIES
  COMPILE_DEFINITIONS RRF_SOURCE_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources")
rrf_set_warnings(rrf_core)

# rrf_identify: fitting the twin's parameters to recorded trials, with Ceres Solver (Debian's
# libceres-dev). Its own library so that only what identifies links the solver; still plain C++.
find_package(Ceres 2.0 REQUIRED)
file(GLOB RRF_IDENTIFY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/identify/*.cpp)
add_library(rrf_identify STATIC ${RRF_IDENTIFY_SOURCES})
add_library(rrf::identify ALIAS rrf_identify)
target_link_libraries(rrf_identify PUBLIC rrf::core PRIVATE Ceres::ceres nlohmann_json::nlohmann_json)
rrf_set_warnings(rrf_identify)
