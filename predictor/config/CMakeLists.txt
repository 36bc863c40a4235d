# lhmp::predictor_config — YAML configs of the predictor and its evaluation (yaml-cpp), kept apart
# so that lhmp::predictor itself needs only lhmp::mod.
find_package(yaml-cpp REQUIRED)
add_library(lhmp_predictor_config
  src/PredictorConfig.cpp)
add_library(lhmp::predictor_config ALIAS lhmp_predictor_config)
set_target_properties(lhmp_predictor_config PROPERTIES EXPORT_NAME predictor_config)
lhmp_target_options(lhmp_predictor_config)
target_include_directories(lhmp_predictor_config PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lhmp_predictor_config PUBLIC lhmp::predictor PRIVATE yaml-cpp lhmp::io)
install(TARGETS lhmp_predictor_config EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
