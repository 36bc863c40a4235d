# lhmp::eval — the NLL evaluation protocol (docs/math.md) and paired statistics (Boost.Math).
find_package(Boost REQUIRED)
add_library(lhmp_eval src/Nll.cpp)
add_library(lhmp::eval ALIAS lhmp_eval)
set_target_properties(lhmp_eval PROPERTIES EXPORT_NAME eval)
lhmp_target_options(lhmp_eval)
target_include_directories(lhmp_eval PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lhmp_eval PUBLIC lhmp_mod PRIVATE Boost::headers)
install(TARGETS lhmp_eval EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
