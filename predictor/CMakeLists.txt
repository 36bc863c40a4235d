# lhmp::predictor — MoD-sampling long-term predictor (CLiFF-LHMP style), constant velocity, ADE/FDE.
# Depends on lhmp::mod only; occupancy comes in as a callback.
add_library(lhmp_predictor
  src/Predictor.cpp
  src/Evaluation.cpp
  src/Neighbours.cpp)
add_library(lhmp::predictor ALIAS lhmp_predictor)
set_target_properties(lhmp_predictor PROPERTIES EXPORT_NAME predictor)
lhmp_target_options(lhmp_predictor)
target_include_directories(lhmp_predictor PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lhmp_predictor PUBLIC lhmp::mod)
install(TARGETS lhmp_predictor EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

add_subdirectory(config)
add_subdirectory(report)
