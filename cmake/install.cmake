# Installation: headers, libraries with an exported package (find_package(cdpr)), the programs,
# robot files, the lcm-spy launcher and types jar, the systemd unit for winch-controller; and the
# Debian package (cpack -G DEB). A system layout: configure with -DCMAKE_INSTALL_PREFIX=/usr (as
# tools/scripts/setup.sh and the .deb do) for /etc/cdpr and /lib/systemd/system.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(cdpr_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/cdpr)

install(DIRECTORY lib/include/cdpr DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
install(TARGETS cdpr_core EXPORT cdprTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
if(CDPR_BUILD_HOST)
  install(DIRECTORY host/include/cdpr DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
  install(FILES ${CDPR_LCM_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cdpr COMPONENT dev)
  install(TARGETS ${CDPR_HOST_LIBRARIES} ${CDPR_HOST_ALIASES} cdpr_host cdpr_lcm_types EXPORT cdprTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
  install(TARGETS winch-controller cdpr-sim cdpr-drives RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY targets/robots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cdpr/robots)
  if(CDPR_BUILD_JAVA)
    install(FILES ${CDPR_LCM_JAR} DESTINATION ${CMAKE_INSTALL_DATADIR}/cdpr)
  endif()
  install(PROGRAMS tools/lcm/lcm-spy.sh DESTINATION ${CMAKE_INSTALL_BINDIR} RENAME cdpr-lcm-spy)
  # The winch-controller service: its robot file and options in /etc/cdpr.
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    set(CDPR_SYSTEMD_DIR /lib/systemd/system CACHE PATH "systemd unit directory")
  else()
    set(CDPR_SYSTEMD_DIR ${CMAKE_INSTALL_PREFIX}/lib/systemd/system CACHE PATH "systemd unit directory")
  endif()
  set(CDPR_BINDIR ${CMAKE_INSTALL_FULL_BINDIR})
  set(CDPR_CONFDIR ${CMAKE_INSTALL_FULL_SYSCONFDIR}/cdpr)
  configure_file(packaging/cdpr-winch-controller.service.in ${CMAKE_BINARY_DIR}/packaging/cdpr-winch-controller.service @ONLY)
  install(FILES ${CMAKE_BINARY_DIR}/packaging/cdpr-winch-controller.service DESTINATION ${CDPR_SYSTEMD_DIR})
  install(FILES packaging/winch-controller.conf DESTINATION ${CDPR_CONFDIR})
  install(FILES targets/robots/unibo-4cable.yaml DESTINATION ${CDPR_CONFDIR} RENAME robot.yaml)
endif()
if(CDPR_BUILD_TOOLS)
  install(TARGETS cdpr cdpr-command RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

install(EXPORT cdprTargets NAMESPACE cdpr:: DESTINATION ${cdpr_cmake_dir} COMPONENT dev)
configure_package_config_file(cmake/cdprConfig.cmake.in ${CMAKE_BINARY_DIR}/cdprConfig.cmake
                              INSTALL_DESTINATION ${cdpr_cmake_dir} PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cdprConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cdprConfig.cmake ${CMAKE_BINARY_DIR}/cdprConfigVersion.cmake
        DESTINATION ${cdpr_cmake_dir} COMPONENT dev)
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples COMPONENT dev)

# The Debian package.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME cdpr-uacdpr)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "cdpr-uacdpr developers <cdpr-uacdpr@users.noreply.github.com>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_SET_DESTDIR ON)  # /etc/cdpr and /lib/systemd/system are absolute
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# What find_package(cdpr) needs besides the run-time libraries dpkg-shlibdeps finds.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libeigen3-dev (>= 3.4), libyaml-cpp-dev, libfmt-dev, nlohmann-json3-dev, libceres-dev (>= 2.1), liblcm-dev, libsodium-dev, libcli11-dev, libinih-dev, pkg-config, adduser")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "liblcm-java, libjchart2d-java, default-jre-headless, can-utils")
configure_file(packaging/conffiles.in ${CMAKE_BINARY_DIR}/packaging/conffiles @ONLY)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${CMAKE_BINARY_DIR}/packaging/conffiles;${PROJECT_SOURCE_DIR}/packaging/postinst")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
