# Installation layout and the Debian package (CPack DEB). `cmake --install` and the .deb give the same
# tree under the prefix:
#   bin/rrf-workbench, bin/rrf-trial, bin/rrf-simdrive
#   share/rrf-workbench/resources/...          profiles (with their citations), gain presets, twin parameters
#   share/applications/rrf-workbench.desktop    desktop entry
#   share/icons/hicolor/scalable/apps/rrf-workbench.svg
#   share/doc/rrf-workbench/                    README, user guide, copyright (licences and citations)
#   share/rrf-workbench/rrf-realtime.conf       real-time limits for the group rrf-realtime (postinst)
# The executables find the resources through core/common/resource_paths (<exe>/../share/...).
include(GNUInstallDirs)

foreach(exe IN ITEMS rrf-workbench rrf-trial rrf-simdrive)
  if(TARGET ${exe})
    install(TARGETS ${exe} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
  endif()
endforeach()

install(DIRECTORY ${PROJECT_SOURCE_DIR}/resources/ DESTINATION ${CMAKE_INSTALL_DATADIR}/rrf-workbench/resources
        COMPONENT runtime PATTERN "*.py" EXCLUDE)
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/rrf-workbench.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications
        COMPONENT runtime)
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/rrf-workbench.svg
        DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${CMAKE_CURRENT_SOURCE_DIR}/copyright
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/rrf-workbench COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/rrf-workbench/docs COMPONENT runtime)
# The real-time limits for the group rrf-realtime; the package's postinst creates the group and copies
# the file to /etc/security/limits.d when none is there (cmake --install leaves /etc alone).
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/rrf-realtime.conf DESTINATION ${CMAKE_INSTALL_DATADIR}/rrf-workbench
        COMPONENT runtime)

set(CPACK_PACKAGE_NAME "rrf-workbench")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_VENDOR "RRF Workbench team")
set(CPACK_PACKAGE_CONTACT "RRF Workbench team <rrf-workbench@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION
    "Runs the robotic running foot's two CCM-driven joints (PID and robust adaptive control, torque and\n"
    "hybrid modes) against CiA 402 drives over SocketCAN or against a digital twin, with live plots,\n"
    "live gains, trial recording in an SQLite workspace and Table-3 trial comparison.")
set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_PACKAGE_PRIORITY "optional")
# Runtime dependencies from the binaries' shared libraries (dpkg-shlibdeps), plus what is loaded at run
# time and so invisible to it: the Qt platform plugins (offscreen/xcb) live in libqt5gui5.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libqt5gui5, libqt5svg5")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "can-utils")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst;${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
set(CPACK_STRIP_FILES ON)
include(CPack)
