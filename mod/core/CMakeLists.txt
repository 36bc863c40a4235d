# lhmp::mod — the MoD core: mixtures, the MoD interface, discrete maps, map sequences. Eigen only.
add_library(lhmp_mod
  src/AtomicFile.cpp
  src/Mixture.cpp
  src/MapOfDynamics.cpp
  src/DiscreteMap.cpp
  src/MapSequence.cpp)
add_library(lhmp::mod ALIAS lhmp_mod)
set_target_properties(lhmp_mod PROPERTIES EXPORT_NAME mod)
lhmp_target_options(lhmp_mod)
target_include_directories(lhmp_mod PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lhmp_mod PUBLIC Eigen3::Eigen Threads::Threads)
# One Eigen memory layout for every translation unit that sees our headers, whatever its -march:
# fixed-size types (Matrix2d in Mixture) 16-byte aligned, heap blocks 64-byte aligned. Without this
# a consumer built without AVX would disagree with the -march=native libraries on struct layouts
# and on how aligned heap blocks are freed.
target_compile_definitions(lhmp_mod PUBLIC EIGEN_MAX_ALIGN_BYTES=64 EIGEN_MAX_STATIC_ALIGN_BYTES=16)
install(TARGETS lhmp_mod EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
