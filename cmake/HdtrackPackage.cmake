# Installing and packaging: the binary (component runtime), the libraries, public
# headers and the CMake package hdtrack (component dev), the same package for the
# build tree (-Dhdtrack_DIR=<build dir>), and Debian packages through CPack
# (`cpack -G DEB` in the build dir: hdtrack and hdtrack-dev).
include(CMakePackageConfigHelpers)

set(HDTRACK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/hdtrack)
get_property(hdtrack_libraries GLOBAL PROPERTY HDTRACK_EXPORTED_LIBRARIES)
install(TARGETS ${hdtrack_libraries} EXPORT hdtrackTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(TARGETS hdtrack RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(FILES ${PROJECT_BINARY_DIR}/generated/include/hdtrack/core/util/version.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hdtrack/core/util COMPONENT dev)
install(EXPORT hdtrackTargets NAMESPACE hdtrack:: DESTINATION ${HDTRACK_CMAKE_DIR} COMPONENT dev)
export(EXPORT hdtrackTargets NAMESPACE hdtrack:: FILE ${PROJECT_BINARY_DIR}/hdtrackTargets.cmake)

configure_package_config_file(cmake/hdtrackConfig.cmake.in ${PROJECT_BINARY_DIR}/hdtrackConfig.cmake
  INSTALL_DESTINATION ${HDTRACK_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hdtrackConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hdtrackConfig.cmake ${PROJECT_BINARY_DIR}/hdtrackConfigVersion.cmake
  DESTINATION ${HDTRACK_CMAKE_DIR} COMPONENT dev)

if(PROJECT_IS_TOP_LEVEL)
  set(CPACK_PACKAGE_NAME hdtrack)
  set(CPACK_PACKAGE_VENDOR hdtrack)
  set(CPACK_PACKAGE_CONTACT "hdtrack maintainers <hdtrack@localhost>")
  set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Markerless monocular 3D tracking of walking people")
  set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
  set(CPACK_DEB_COMPONENT_INSTALL ON)
  set(CPACK_COMPONENTS_ALL runtime dev)
  set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
  set(CPACK_DEBIAN_PACKAGE_SECTION science)
  set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME hdtrack)
  set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)  # Depends from the binary's shared libraries
  set(CPACK_DEBIAN_DEV_PACKAGE_NAME hdtrack-dev)
  set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "hdtrack (= ${PROJECT_VERSION}), libeigen3-dev, libopencv-dev, libosmesa6-dev, nlohmann-json3-dev, pkg-config")
  set(CPACK_COMPONENT_RUNTIME_DESCRIPTION "hdtrack: track a walking person in 3D from one calibrated camera")
  set(CPACK_COMPONENT_DEV_DESCRIPTION "hdtrack libraries, headers and CMake package (find_package(hdtrack))")
  include(CPack)
endif()
