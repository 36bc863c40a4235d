# lhmp::predictor — MoD-sampling long-term predictor (CLiFF-LHMP style), constant velocity, the
# learned forecasters, ADE/FDE. Depends on lhmp::mod and lhmp::nn only; occupancy comes in as a
# callback.
find_package(nlohmann_json REQUIRED)
add_library(lhmp_predictor
  src/Predictor.cpp
  src/PredictorOptions.cpp
  src/Evaluation.cpp
  src/EvaluationOptions.cpp
  src/EvaluationWindows.cpp
  src/PointPrediction.cpp
  src/KdeScore.cpp
  src/Scoring.cpp
  src/CvmNoise.cpp
  src/Neighbours.cpp
  src/ForecasterData.cpp
  src/ForecasterTrain.cpp
  src/ForecasterModel.cpp
  src/ForecasterMixture.cpp
  src/PoolPredictor.cpp
  src/ForecasterEnsemble.cpp)
add_library(lhmp::predictor ALIAS lhmp_predictor)
set_target_properties(lhmp_predictor PROPERTIES EXPORT_NAME predictor)
lhmp_target_options(lhmp_predictor)
target_include_directories(lhmp_predictor PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lhmp_predictor PUBLIC lhmp::mod lhmp::nn PRIVATE nlohmann_json::nlohmann_json)
install(TARGETS lhmp_predictor EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

add_subdirectory(config)
add_subdirectory(report)
