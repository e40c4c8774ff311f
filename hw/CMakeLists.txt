# rrf::hw: CAN buses, the CANopen master, CiA 402 drives, the simulated drive node and the rig builder.
# Plain C++ over core (it implements core's RigIo); no Qt, no widgets.
#
# One static library per folder, each linking only the folders it may use, in the protocol's layers:
#   can       the bus (SocketCAN, the in-process virtual hub, candump logs)
#   canopen   the generic CANopen master and the protocol's codecs (NMT, SDO, PDO, EMCY, EDS files)
#   cia402    the CiA 402 drive driver on the master, its state machine and scaling, CanRigIo
#   simdrive  the simulated drive (a CANopen slave with a CiA 402 profile): never the master's cia402
#             tables, so that it stays an independent test oracle
#   rig       what builds a rig from the operator's choice, over all of the above
# An #include of another folder's header that the table does not allow fails the configure step, with
# the file and line, so an include cycle between folders cannot creep in.
set(RRF_HW_MODULES can canopen cia402 simdrive rig)
set(RRF_HW_DEPS_can "")
set(RRF_HW_DEPS_canopen can)
set(RRF_HW_DEPS_cia402 canopen can)
set(RRF_HW_DEPS_simdrive canopen can)
set(RRF_HW_DEPS_rig cia402 simdrive canopen can)

foreach(module IN LISTS RRF_HW_MODULES)
  file(GLOB module_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  file(GLOB module_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.hpp)
  foreach(file IN LISTS module_files)
    file(STRINGS ${file} includes REGEX "^[ \t]*#[ \t]*include[ \t]+\"[a-z0-9_]+/")
    foreach(line IN LISTS includes)
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]+\"([a-z0-9_]+)/.*" "\\1" folder "${line}")
      if(folder IN_LIST RRF_HW_MODULES AND NOT folder STREQUAL module AND NOT folder IN_LIST RRF_HW_DEPS_${module})
        file(RELATIVE_PATH shown ${PROJECT_SOURCE_DIR} ${file})
        message(FATAL_ERROR "${shown}: '${line}': hw/${module} may include only its own headers and those of "
                            "'${RRF_HW_DEPS_${module}}' (hw/CMakeLists.txt, the module table)")
      endif()
    endforeach()
  endforeach()
  add_library(rrf_hw_${module} STATIC ${module_sources})
  target_include_directories(rrf_hw_${module} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(rrf_hw_${module} PUBLIC rrf::core)
  foreach(dep IN LISTS RRF_HW_DEPS_${module})
    target_link_libraries(rrf_hw_${module} PUBLIC rrf_hw_${dep})
  endforeach()
  rrf_set_warnings(rrf_hw_${module})
endforeach()
target_link_libraries(rrf_hw_rig PRIVATE nlohmann_json::nlohmann_json)  # the drive configuration file

add_library(rrf_hw INTERFACE)
add_library(rrf::hw ALIAS rrf_hw)
target_link_libraries(rrf_hw INTERFACE rrf_hw_rig)
