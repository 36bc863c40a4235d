# Installs the libraries and headers and exports the CMake package `lhmp` (find_package(lhmp)).
include(CMakePackageConfigHelpers)
install(EXPORT lhmpTargets NAMESPACE lhmp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lhmp)
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/lhmpConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/lhmpConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lhmp)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lhmpConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lhmpConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/lhmpConfigVersion.cmake
              ${CMAKE_CURRENT_SOURCE_DIR}/cmake/OmplShim.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lhmp)
