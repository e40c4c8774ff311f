# One test executable per layer; gtest_discover_tests makes every TEST its own ctest case.
# The trials tests record get this build's own rig identity file, not the developer's.
set(RRF_TEST_RIG_ENV "RRF_RIG_FILE=${CMAKE_BINARY_DIR}/test-rig/rig.json")
file(GLOB_RECURSE RRF_CORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_executable(rrf_core_tests ${RRF_CORE_TEST_SOURCES})
target_link_libraries(rrf_core_tests PRIVATE rrf::core SQLite::SQLite3 GTest::gtest GTest::gtest_main GTest::gmock)
target_compile_definitions(rrf_core_tests PRIVATE
  RRF_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources"
  RRF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_include_directories(rrf_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/core)
rrf_set_warnings(rrf_core_tests)
gtest_discover_tests(rrf_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core ENVIRONMENT "${RRF_TEST_RIG_ENV}")

# identify: the fit of the twin's parameters (Ceres). Its tests simulate trials on the twin, where the
# truth is known.
file(GLOB_RECURSE RRF_IDENTIFY_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/identify/*.cpp)
if(RRF_IDENTIFY_TEST_SOURCES)
  add_executable(rrf_identify_tests ${RRF_IDENTIFY_TEST_SOURCES})
  target_link_libraries(rrf_identify_tests PRIVATE rrf::identify GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(rrf_identify_tests PRIVATE RRF_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources")
  rrf_set_warnings(rrf_identify_tests)
  gtest_discover_tests(rrf_identify_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS identify)
endif()

# hw: buses, CANopen, CiA 402, simulated drive. Tests that need AF_CAN skip with a reason when it is missing.
file(GLOB_RECURSE RRF_HW_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hw/*.cpp)
if(RRF_HW_TEST_SOURCES)
  add_executable(rrf_hw_tests ${RRF_HW_TEST_SOURCES})
  target_link_libraries(rrf_hw_tests PRIVATE rrf::hw GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(rrf_hw_tests PRIVATE
    RRF_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources"
    RRF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  target_include_directories(rrf_hw_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/hw ${CMAKE_CURRENT_SOURCE_DIR}/core)
  rrf_set_warnings(rrf_hw_tests)
  gtest_discover_tests(rrf_hw_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS hw ENVIRONMENT "${RRF_TEST_RIG_ENV}")
endif()

# labstore: the PostgreSQL lab store against a real server. scripts/pg-test-cluster.sh starts a throwaway
# cluster and exports RRF_TEST_LAB_STORE...; without it the tests skip, or fail when
# RRF_TEST_LAB_STORE_REQUIRED=1 (scripts/test.sh). Each test has a database of its own, so they run in
# parallel; a test whose name contains ServerStop stops the server, so those are discovered apart
# (label labstore-fault, which -L labstore matches too) and run alone (RUN_SERIAL).
file(GLOB_RECURSE RRF_LABSTORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/labstore/*.cpp)
# The store contract (tests/core/trial/store/contract/) runs here on the lab store too (pg_contract.cpp).
file(GLOB RRF_STORE_CONTRACT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/trial/store/contract/*.cpp)
list(APPEND RRF_LABSTORE_TEST_SOURCES ${RRF_STORE_CONTRACT_TEST_SOURCES})
if(RRF_LABSTORE_TEST_SOURCES)
  find_package(PkgConfig REQUIRED)
  if(NOT TARGET PkgConfig::LIBPQ)
    pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
  endif()
  add_executable(rrf_labstore_tests ${RRF_LABSTORE_TEST_SOURCES})
  # SQLite: the tests damage a workspace file below the store; rrf-trial: the sync's fault and
  # concurrency tests run `rrf-trial sync` as the separate process a rig runs.
  target_link_libraries(rrf_labstore_tests PRIVATE rrf::core PkgConfig::LIBPQ SQLite::SQLite3
                        GTest::gtest GTest::gtest_main GTest::gmock)
  if(TARGET rrf-trial)
    target_compile_definitions(rrf_labstore_tests PRIVATE RRF_TRIAL_BIN="$<TARGET_FILE:rrf-trial>")
    add_dependencies(rrf_labstore_tests rrf-trial)
  endif()
  target_include_directories(rrf_labstore_tests PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/labstore ${CMAKE_CURRENT_SOURCE_DIR}/core ${CMAKE_CURRENT_SOURCE_DIR}/core/trial/store
    ${PROJECT_SOURCE_DIR}/core)
  target_compile_definitions(rrf_labstore_tests PRIVATE RRF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  rrf_set_warnings(rrf_labstore_tests)
  gtest_discover_tests(rrf_labstore_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-*ServerStop*"
                       PROPERTIES LABELS labstore TIMEOUT 600 ENVIRONMENT "${RRF_TEST_RIG_ENV}")
  gtest_discover_tests(rrf_labstore_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "*ServerStop*"
                       PROPERTIES LABELS labstore-fault RUN_SERIAL TRUE TIMEOUT 600 ENVIRONMENT "${RRF_TEST_RIG_ENV}")
endif()

if(TARGET rrf-trial)
  add_subdirectory(app)
endif()

if(TARGET rrf_widgets)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Test)
  file(GLOB_RECURSE RRF_WIDGET_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/widgets/*.cpp)
  if(RRF_WIDGET_TEST_SOURCES)
    add_executable(rrf_widget_tests ${RRF_WIDGET_TEST_SOURCES})
    target_link_libraries(rrf_widget_tests PRIVATE rrf::widgets Qt5::Test GTest::gtest GTest::gmock)
    # The lab store UI test makes its scratch database with libpq.
    if(NOT TARGET PkgConfig::LIBPQ)
      find_package(PkgConfig REQUIRED)
      pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
    endif()
    target_link_libraries(rrf_widget_tests PRIVATE PkgConfig::LIBPQ)
    # The one-loop test runs rrf-trial's command line beside the workbench's session.
    if(TARGET rrf_trial_cli)
      target_link_libraries(rrf_widget_tests PRIVATE rrf_trial_cli nlohmann_json::nlohmann_json)
    endif()
    target_include_directories(rrf_widget_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/widgets ${CMAKE_CURRENT_SOURCE_DIR}/core)
    target_compile_definitions(rrf_widget_tests PRIVATE
      RRF_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources" RRF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
    set_target_properties(rrf_widget_tests PROPERTIES AUTOMOC ON)
    rrf_set_warnings(rrf_widget_tests)
    # Offscreen: the tests need no display.
    gtest_discover_tests(rrf_widget_tests DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS widgets ENVIRONMENT "QT_QPA_PLATFORM=offscreen;${RRF_TEST_RIG_ENV}")
  endif()
endif()
