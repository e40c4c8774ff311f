# Google Benchmark executables: performance figures to measure and report, never timed assertions in tests.
add_executable(rrf-bench-core bench_core.cpp)
target_link_libraries(rrf-bench-core PRIVATE rrf::core benchmark::benchmark benchmark::benchmark_main)
rrf_set_warnings(rrf-bench-core)

# Live-plot frame cost (refresh + paint), offscreen; needs the widgets layer.
if(TARGET rrf_widgets)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets)  # imported targets are per directory
  add_executable(rrf-bench-replot bench_replot.cpp)
  target_link_libraries(rrf-bench-replot PRIVATE rrf::widgets benchmark::benchmark Qt5::Widgets)
  rrf_set_warnings(rrf-bench-replot)
endif()

# Trial store: save and load a 60 s, 2-joint, 1 kHz trial in a temporary workspace.
add_executable(rrf-bench-store bench_trial_store.cpp)
target_link_libraries(rrf-bench-store PRIVATE rrf::core benchmark::benchmark benchmark::benchmark_main)
rrf_set_warnings(rrf-bench-store)

# Recorder: a one-hour, 1 kHz trial through the hub and the recorder (simulated clock); prints drops and
# VmRSS per simulated minute.
add_executable(rrf-bench-recorder-hour bench_recorder_hour.cpp)
target_link_libraries(rrf-bench-recorder-hour PRIVATE rrf::core)
rrf_set_warnings(rrf-bench-recorder-hour)

# CAN path vs twin path: per-cycle cost of RigIo read + write (hw/cia402 CanRigIo with simulated drives).
add_executable(rrf-bench-can-path bench_can_path.cpp)
target_link_libraries(rrf-bench-can-path PRIVATE rrf::hw benchmark::benchmark)
rrf_set_warnings(rrf-bench-can-path)

# Identification: the fit of a 60 s, 1 kHz excitation trial on one core (goal: under 30 s).
add_executable(rrf-bench-identify bench_identify.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../identify/twin_records.cpp)
target_include_directories(rrf-bench-identify PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../identify)
target_link_libraries(rrf-bench-identify PRIVATE rrf::identify benchmark::benchmark)
rrf_set_warnings(rrf-bench-identify)

# Durability: a simulated 8-hour footwear run through `rrf-trial durability` (engine, per-cycle figures,
# rules, raw-sample selection, the workspace); prints the speed-up over real time and VmRSS over the run.
add_executable(rrf-bench-durability bench_durability.cpp)
target_link_libraries(rrf-bench-durability PRIVATE rrf_trial_cli)
target_compile_definitions(rrf-bench-durability PRIVATE RRF_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources")
rrf_set_warnings(rrf-bench-durability)
