add_executable(rrf_app_tests test_trial_cli.cpp test_trial_cli_bus.cpp test_trial_cli_friction.cpp test_trial_cli_identify.cpp
  test_trial_cli_durability.cpp test_trial_cli_integrity.cpp test_trial_cli_mat.cpp)
# SQLite: the integrity tests damage a workspace as another program could; libmatio: the MAT export's
# test reads the file back.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
target_link_libraries(rrf_app_tests PRIVATE rrf_trial_cli GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json
                      SQLite::SQLite3 PkgConfig::MATIO)
target_compile_definitions(rrf_app_tests PRIVATE
  RRF_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources"
  RRF_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
rrf_set_warnings(rrf_app_tests)
gtest_discover_tests(rrf_app_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS app ENVIRONMENT "${RRF_TEST_RIG_ENV}")

# The installed-style smoke run: the binary itself, as a newcomer runs it.
# (a pipe with pipefail: the exit code and the output both count; PASS_REGULAR_EXPRESSION alone would
# ignore a crash after the output.)
add_test(NAME rrf_trial_paper_smoke
         COMMAND bash -c "set -o pipefail; \"$0\" paper --trials 2 --duration 10 --format json | grep '\"rows\"' >/dev/null"
                 $<TARGET_FILE:rrf-trial>)
set_tests_properties(rrf_trial_paper_smoke PROPERTIES LABELS app)
add_test(NAME rrf_trial_bad_argument_fails COMMAND rrf-trial run --controller fuzzy)
set_tests_properties(rrf_trial_bad_argument_fails PROPERTIES LABELS app WILL_FAIL TRUE)
