find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

add_executable(lhmp
  lhmp/main.cpp
  lhmp/CommonOptions.cpp
  lhmp/Progress.cpp
  lhmp/EvalNllCommand.cpp
  lhmp/CompareNllCommand.cpp
  lhmp/ConvertCommand.cpp
  lhmp/TrainCommand.cpp
  lhmp/ExportCommand.cpp
  lhmp/PredictCommand.cpp
  lhmp/CvmNoiseCommand.cpp
  lhmp/CalibrateCommand.cpp
  lhmp/BuildCommand.cpp
  lhmp/PlanCommand.cpp
  lhmp/RenderCommand.cpp
  lhmp/UpdateCommand.cpp
  lhmp/ImportTorchCommand.cpp
  lhmp/PackCommand.cpp
  lhmp/ForecasterCommand.cpp
  lhmp/ViewCommand.cpp
  lhmp/Distributed.cpp)
lhmp_target_options(lhmp)
target_link_libraries(lhmp PRIVATE lhmp::mod lhmp::io lhmp::eval CLI11::CLI11 nlohmann_json::nlohmann_json)
target_link_libraries(lhmp PRIVATE lhmp::predictor lhmp::predictor_config lhmp::predictor_report lhmp::occupancy lhmp::viz)
target_link_libraries(lhmp PRIVATE lhmp::nemo)
target_link_libraries(lhmp PRIVATE lhmp::cliff lhmp::stef lhmp::classical)
install(TARGETS lhmp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
target_link_libraries(lhmp PRIVATE lhmp::planner lhmp::people)
target_link_libraries(lhmp PRIVATE lhmp::view)
# import-torch runs scripts/torch_to_lhmp.py (Debian's python3 + python3-torch; docs/import-torch.md):
# from the source tree when run from the build tree, from share/lhmp/ when installed.
target_compile_definitions(lhmp PRIVATE
  LHMP_TORCH_HELPER_SOURCE="${PROJECT_SOURCE_DIR}/scripts/torch_to_lhmp.py"
  # plan --people without --predictor-config: the shipped configs/atc/lhmp.yaml of this tree
  LHMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/torch_to_lhmp.py DESTINATION ${CMAKE_INSTALL_DATADIR}/lhmp)
# lhmp train --distributed (docs/scaling.md): MPI data-parallel training, only where MPI is found.
if(LHMP_MPI AND MPI_CXX_FOUND)
  target_link_libraries(lhmp PRIVATE MPI::MPI_CXX)
  target_compile_definitions(lhmp PRIVATE LHMP_HAVE_MPI=1)
else()
  target_compile_definitions(lhmp PRIVATE LHMP_HAVE_MPI=0)
endif()
