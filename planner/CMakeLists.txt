# lhmp::planner — flow-aware planning: an OMPL optimization objective over a map of dynamics,
# RRT* / InformedRRT* on Reeds–Shepp SE(2) or R², occupancy from lhmp::occupancy (docs/planner.md).
include(OmplShim)
find_package(yaml-cpp REQUIRED)
add_library(lhmp_planner
  src/CostGrid.cpp
  src/FlowCost.cpp
  src/FlowObjective.cpp
  src/Planner.cpp
  src/GuidePath.cpp
  src/RefinePath.cpp
  src/SpaceTimeCost.cpp
  src/PlannerOptions.cpp)
add_library(lhmp::planner ALIAS lhmp_planner)
set_target_properties(lhmp_planner PROPERTIES EXPORT_NAME planner)
lhmp_target_options(lhmp_planner)
target_include_directories(lhmp_planner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lhmp_planner PUBLIC lhmp::mod lhmp::occupancy ompl::ompl PRIVATE yaml-cpp lhmp::io)
install(TARGETS lhmp_planner EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
