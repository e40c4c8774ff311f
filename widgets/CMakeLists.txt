# rrf_widgets: Qt 5 widgets and Qwt plots over core (engine, trials, identification) and hw (drive states, bus
# load). No app wiring.
find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets Svg)
find_path(QWT_INCLUDE_DIR qwt_plot.h PATHS /usr/include/qwt REQUIRED)
find_library(QWT_LIBRARY NAMES qwt-qt5 REQUIRED)

set(CMAKE_AUTOMOC ON)
file(GLOB_RECURSE RRF_WIDGETS_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/plot/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/plot/*.hpp
     ${CMAKE_CURRENT_SOURCE_DIR}/panels/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/panels/*.hpp
     ${CMAKE_CURRENT_SOURCE_DIR}/trials/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/trials/*.hpp
     ${CMAKE_CURRENT_SOURCE_DIR}/window/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/window/*.hpp
     ${CMAKE_CURRENT_SOURCE_DIR}/durability/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/durability/*.hpp)
add_library(rrf_widgets STATIC ${RRF_WIDGETS_SOURCES})
add_library(rrf::widgets ALIAS rrf_widgets)
target_include_directories(rrf_widgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(rrf_widgets SYSTEM PUBLIC ${QWT_INCLUDE_DIR})
target_link_libraries(rrf_widgets PUBLIC rrf::core rrf::identify rrf::hw Qt5::Widgets Qt5::Svg ${QWT_LIBRARY} PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(rrf_widgets PUBLIC QT_DISABLE_DEPRECATED_BEFORE=0x050F00 QT_NO_KEYWORDS)
rrf_set_warnings(rrf_widgets)
