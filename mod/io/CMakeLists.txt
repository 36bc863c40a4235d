# lhmp::io — readers and writers: recordings, published CLiFF-map formats, our formats, manifests.
find_package(ZLIB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(tinyxml2 REQUIRED)

add_library(lhmp_io
  src/TextFile.cpp
  src/DataReaders.cpp
  src/DataCache.cpp
  src/MapIO.cpp
  src/MapFormats.cpp
  src/Manifest.cpp
  src/YamlUtil.cpp
  src/ConfigBinding.cpp
  src/DataDir.cpp)
add_library(lhmp::io ALIAS lhmp_io)
set_target_properties(lhmp_io PROPERTIES EXPORT_NAME io)
lhmp_target_options(lhmp_io)
target_include_directories(lhmp_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Where the larger recordings live unless $LHMP_DATA_DIR says otherwise (docs/data.md).
target_compile_definitions(lhmp_io PRIVATE LHMP_DEFAULT_DATA_DIR="${LHMP_DATA_DIR}")
# fast_float (Debian libfast-float-dev, header-only) parses the recordings' numbers; without it the
# readers fall back to std::from_chars (the same values, slower).
find_path(LHMP_FAST_FLOAT_INCLUDE_DIR fast_float/fast_float.h)
if(LHMP_FAST_FLOAT_INCLUDE_DIR)
  target_include_directories(lhmp_io PRIVATE ${LHMP_FAST_FLOAT_INCLUDE_DIR})
  target_compile_definitions(lhmp_io PRIVATE LHMP_HAVE_FAST_FLOAT=1)
else()
  message(STATUS "fast_float not found (libfast-float-dev): recordings are parsed with std::from_chars")
  target_compile_definitions(lhmp_io PRIVATE LHMP_HAVE_FAST_FLOAT=0)
endif()
target_link_libraries(lhmp_io PUBLIC lhmp_mod yaml-cpp PRIVATE ZLIB::ZLIB tinyxml2::tinyxml2)
install(TARGETS lhmp_io EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
