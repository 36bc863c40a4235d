# lhmp::nn — the small neural-network toolkit shared by NeMo's trainer and the learned forecaster
# (docs/forecaster.md): Linear and ReLU on one flat parameter buffer, a multilayer perceptron,
# Adam, and the persistent worker pool. Eigen only.
add_library(lhmp_nn
  src/Mlp.cpp)
add_library(lhmp::nn ALIAS lhmp_nn)
set_target_properties(lhmp_nn PROPERTIES EXPORT_NAME nn)
lhmp_target_options(lhmp_nn)
target_include_directories(lhmp_nn PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lhmp_nn PUBLIC lhmp::mod Eigen3::Eigen Threads::Threads)
install(TARGETS lhmp_nn EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
