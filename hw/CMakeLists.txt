# rrf_hw: CAN buses, the CANopen master, CiA 402 drives and the simulated drive node. Plain C++ over
# core (it implements core's RigIo); no Qt, no widgets. Sources are globbed per folder.
file(GLOB_RECURSE RRF_HW_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/can/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/canopen/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/cia402/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/simdrive/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/rig/*.cpp)

add_library(rrf_hw STATIC ${RRF_HW_SOURCES})
add_library(rrf::hw ALIAS rrf_hw)
target_include_directories(rrf_hw PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rrf_hw PUBLIC rrf::core PRIVATE nlohmann_json::nlohmann_json)  # the drive configuration file (rig/)
rrf_set_warnings(rrf_hw)
