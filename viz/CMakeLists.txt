# lhmp::viz — small OpenCV drawing helpers: a canvas in metres (blank or over an occupancy map),
# axes, title, legend, polylines, heading-coloured arrows; PNGs written atomically (docs/viz.md).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(lhmp_viz
  src/Canvas.cpp
  src/FlowField.cpp
  src/PlanFigure.cpp
  src/PredictionFigure.cpp
  src/LinePlot.cpp)
add_library(lhmp::viz ALIAS lhmp_viz)
set_target_properties(lhmp_viz PROPERTIES EXPORT_NAME viz)
lhmp_target_options(lhmp_viz)
target_include_directories(lhmp_viz PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lhmp_viz PUBLIC lhmp::occupancy opencv_core PRIVATE opencv_imgproc opencv_imgcodecs)
install(TARGETS lhmp_viz EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
