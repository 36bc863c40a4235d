# lhmp::classical — the choice of a classical map builder (CLiFF-map, Online CLiFF-map, STeF-map)
# from a type and a config file, shared by `lhmp build` and the Python build_map.
add_library(lhmp_classical
  src/BuildMap.cpp)
add_library(lhmp::classical ALIAS lhmp_classical)
set_target_properties(lhmp_classical PROPERTIES EXPORT_NAME classical)
lhmp_target_options(lhmp_classical)
target_include_directories(lhmp_classical PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lhmp_classical PUBLIC lhmp::mod lhmp::io lhmp::cliff lhmp::stef)
install(TARGETS lhmp_classical EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
