# lhmp::mod — the MoD core: mixtures, the MoD interface, discrete maps, map sequences. Eigen only.
add_library(lhmp_mod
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
install(TARGETS lhmp_mod EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
