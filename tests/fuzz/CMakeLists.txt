# libFuzzer targets: every tests/fuzz/fuzz_<name>.cpp becomes the executable fuzz_<name> (no CMake edit
# needed to add one; re-run the configure step). Each defines LLVMFuzzerTestOneInput and links rrf::hw.
# Seed inputs live in tests/fuzz/corpus/fuzz_<name>/ (scripts/test.sh runs each target briefly on them).
# Configure with the 'fuzz' preset: clang, and the libraries compiled with coverage instrumentation
# (-fsanitize=fuzzer-no-link) plus ASan and UBSan through CMAKE_CXX_FLAGS.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RRF_BUILD_FUZZERS needs clang's libFuzzer; configure with: cmake --preset fuzz")
endif()

file(GLOB RRF_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
add_custom_target(rrf_fuzzers)
foreach(source ${RRF_FUZZ_SOURCES})
  get_filename_component(target ${source} NAME_WE)
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE rrf::hw)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/hw ${PROJECT_SOURCE_DIR}/core)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzzers)
  rrf_set_warnings(${target})
  add_dependencies(rrf_fuzzers ${target})
endforeach()
