# lhmp::stef — STeF-map with FreMEn: a heading-only map of dynamics and its file format.
add_library(lhmp_stef
  src/StefMap.cpp
  src/StefConfig.cpp)
add_library(lhmp::stef ALIAS lhmp_stef)
set_target_properties(lhmp_stef PROPERTIES EXPORT_NAME stef)
lhmp_target_options(lhmp_stef)
target_include_directories(lhmp_stef PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lhmp_stef PUBLIC lhmp::mod lhmp::io)
install(TARGETS lhmp_stef EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
