# lhmp::people — prediction-aware planning (issue #36): the people present at a planning time T,
# predicted by lhmp::predictor, as the planner's generic space-time cost field (planner/ itself
# never sees the predictor). Used by `lhmp plan --people` and the Python `plan(people=...)`.
add_library(lhmp_people src/People.cpp)
add_library(lhmp::people ALIAS lhmp_people)
set_target_properties(lhmp_people PROPERTIES EXPORT_NAME people)
lhmp_target_options(lhmp_people)
target_include_directories(lhmp_people PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lhmp_people PUBLIC lhmp::planner lhmp::predictor lhmp::mod)
install(TARGETS lhmp_people EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
