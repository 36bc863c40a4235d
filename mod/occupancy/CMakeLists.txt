# lhmp::occupancy — occupancy grids from ROS map_server YAML + image (OpenCV), robot-radius inflation.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(yaml-cpp REQUIRED)
add_library(lhmp_occupancy
  src/OccupancyMap.cpp)
add_library(lhmp::occupancy ALIAS lhmp_occupancy)
set_target_properties(lhmp_occupancy PROPERTIES EXPORT_NAME occupancy)
lhmp_target_options(lhmp_occupancy)
target_include_directories(lhmp_occupancy PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lhmp_occupancy PUBLIC lhmp::mod opencv_core PRIVATE opencv_imgproc opencv_imgcodecs yaml-cpp lhmp::io)
install(TARGETS lhmp_occupancy EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
