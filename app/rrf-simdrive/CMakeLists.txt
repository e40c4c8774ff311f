# rrf-simdrive: one simulated CiA 402 drive (hw/simdrive) on a SocketCAN interface, as its own process.
add_executable(rrf-simdrive main.cpp simdrive_options.cpp)
target_link_libraries(rrf-simdrive PRIVATE rrf::hw)
rrf_set_warnings(rrf-simdrive)
