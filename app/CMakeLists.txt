# Executables. The headless trial runner needs only core; the GUI (rrf-workbench) comes with widgets.
# rrf-trial's command line is parsed by CLI11 (header-only, Debian's libcli11-dev); it is private to
# rrf-trial's library, so nothing else includes it.
find_package(CLI11 CONFIG REQUIRED)
add_library(rrf_trial_cli STATIC
  rrf-trial/trial_cli.cpp
  rrf-trial/trial_options.cpp
  rrf-trial/trial_report.cpp
  rrf-trial/engine_trial.cpp
  rrf-trial/workspace_commands.cpp
  rrf-trial/identify_command.cpp
  rrf-trial/durability_command.cpp
  rrf-trial/ccm_check.cpp
  rrf-trial/lab_commands.cpp)
target_include_directories(rrf_trial_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/rrf-trial)
# libmatio (Debian's libmatio-dev, found through its matio.pc): `rrf-trial export --mat` writes MAT files.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
target_link_libraries(rrf_trial_cli PUBLIC rrf::core rrf::hw rrf::identify
                      PRIVATE nlohmann_json::nlohmann_json CLI11::CLI11 PkgConfig::MATIO)
target_compile_definitions(rrf_trial_cli PRIVATE RRF_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources")
rrf_set_warnings(rrf_trial_cli)

add_executable(rrf-trial rrf-trial/main.cpp)
target_link_libraries(rrf-trial PRIVATE rrf_trial_cli)
rrf_set_warnings(rrf-trial)

# The loop benchmark of the real-time engine: bare absolute-deadline loop vs the engine; with the
# widgets layer also --gui-load, the engine beside the workbench's live plots.
add_executable(rrf-bench-loop rrf-bench-loop/main.cpp)
target_link_libraries(rrf-bench-loop PRIVATE rrf::core nlohmann_json::nlohmann_json)
if(TARGET rrf_widgets)
  target_sources(rrf-bench-loop PRIVATE rrf-bench-loop/gui_load.cpp rrf-bench-loop/thread_knobs.cpp)
  target_link_libraries(rrf-bench-loop PRIVATE rrf::widgets)
  target_compile_definitions(rrf-bench-loop PRIVATE RRF_BENCH_GUI_LOAD)
endif()
rrf_set_warnings(rrf-bench-loop)

# The workbench GUI (needs widgets).
if(TARGET rrf_widgets)
  add_executable(rrf-workbench rrf-workbench/main.cpp)
  target_link_libraries(rrf-workbench PRIVATE rrf::widgets)
  rrf_set_warnings(rrf-workbench)
endif()

# The simulated CiA 402 drive as its own process on a SocketCAN interface.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/rrf-simdrive/CMakeLists.txt)
  add_subdirectory(rrf-simdrive)
endif()
