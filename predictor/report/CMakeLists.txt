# lhmp::predictor_report — what `lhmp predict` writes: the summary JSON (with the effective config),
# the per-rollout and per-trajectory CSVs, the text table, the prediction picture (through
# lhmp::viz) and the horizon curves of predict-plot. Kept apart so that lhmp::predictor needs only
# lhmp::mod.
find_package(nlohmann_json REQUIRED)
add_library(lhmp_predictor_report
  src/Report.cpp)
add_library(lhmp::predictor_report ALIAS lhmp_predictor_report)
set_target_properties(lhmp_predictor_report PROPERTIES EXPORT_NAME predictor_report)
lhmp_target_options(lhmp_predictor_report)
target_include_directories(lhmp_predictor_report PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lhmp_predictor_report
  PUBLIC lhmp::predictor lhmp::predictor_config lhmp::occupancy
  PRIVATE lhmp::io lhmp::viz nlohmann_json::nlohmann_json)
install(TARGETS lhmp_predictor_report EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
