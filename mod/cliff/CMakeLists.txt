# lhmp::cliff — CLiFF-map (batch, mean shift + EM), interval sequences and the Online CLiFF-map.
add_library(lhmp_cliff
  src/CliffFit.cpp
  src/MeanShift.cpp
  src/CliffMap.cpp
  src/CliffConfig.cpp)
add_library(lhmp::cliff ALIAS lhmp_cliff)
set_target_properties(lhmp_cliff PROPERTIES EXPORT_NAME cliff)
lhmp_target_options(lhmp_cliff)
target_include_directories(lhmp_cliff PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lhmp_cliff PUBLIC lhmp::mod lhmp::io)
install(TARGETS lhmp_cliff EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
