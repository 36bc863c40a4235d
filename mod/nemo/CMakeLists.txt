# lhmp::nemo — the neural implicit map of dynamics (docs/nemo.md): network, loss, training, model
# files and the MapOfDynamics backend.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)

add_library(lhmp_nemo
  src/NemoConfig.cpp
  src/NemoYaml.cpp
  src/Network.cpp
  src/FeatureGrid.cpp
  src/TimeEncoder.cpp
  src/FilmMlp.cpp
  src/ModelFile.cpp
  src/NemoMap.cpp
  src/Trainer.cpp
  src/TrainData.cpp
  src/TrainStep.cpp
  src/TrainCheckpoint.cpp
  src/Ema.cpp
  src/GridSmoothness.cpp
  src/Ensemble.cpp
  src/AutoConfig.cpp
  src/Update.cpp
  src/Replay.cpp
  src/Coverage.cpp
  src/TorchImport.cpp)
add_library(lhmp::nemo ALIAS lhmp_nemo)
set_target_properties(lhmp_nemo PROPERTIES EXPORT_NAME nemo)
lhmp_target_options(lhmp_nemo)
target_include_directories(lhmp_nemo PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lhmp_nemo PUBLIC lhmp::mod lhmp::nn lhmp::io Eigen3::Eigen
                      PRIVATE yaml-cpp nlohmann_json::nlohmann_json ZLIB::ZLIB)
install(TARGETS lhmp_nemo EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
