# lhmp::viz — small OpenCV drawing helpers: a canvas in metres (blank or over an occupancy map),
# axes, title, legend, polylines, heading-coloured arrows; PNGs written atomically (docs/viz.md).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(lhmp_viz
  src/Canvas.cpp
  src/FlowField.cpp
  src/PlanFigure.cpp
  src/PredictionFigure.cpp
  src/KdeRegion.cpp
  src/LinePlot.cpp)
add_library(lhmp::viz ALIAS lhmp_viz)
set_target_properties(lhmp_viz PROPERTIES EXPORT_NAME viz)
lhmp_target_options(lhmp_viz)
target_include_directories(lhmp_viz PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lhmp_viz PUBLIC lhmp::occupancy opencv_core PRIVATE opencv_imgproc opencv_imgcodecs)
install(TARGETS lhmp_viz EXPORT lhmpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# lhmp_view: the `lhmp view` page writer (lhmp/viz/HtmlView.hpp; docs/viz.md, "Interactive view").
# Its own target because it reads every backend's map type (NeMo, STeF) and writes JSON; used by
# the app and the Python module, not installed. The page's script, style and body (src/view/) are
# embedded at build time; Leaflet is read from Debian's libjs-leaflet when a page is written.
find_package(nlohmann_json REQUIRED)
set(LHMP_VIEW_ASSETS ${CMAKE_CURRENT_SOURCE_DIR}/src/view/view.js
    ${CMAKE_CURRENT_SOURCE_DIR}/src/view/view.css ${CMAKE_CURRENT_SOURCE_DIR}/src/view/body.html)
set(LHMP_VIEW_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated/ViewAssets.hpp)
add_custom_command(OUTPUT ${LHMP_VIEW_GENERATED}
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/src/view -DOUT=${LHMP_VIEW_GENERATED}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/EmbedAssets.cmake
  DEPENDS ${LHMP_VIEW_ASSETS} ${CMAKE_CURRENT_SOURCE_DIR}/EmbedAssets.cmake
  COMMENT "Embedding the lhmp view page assets")
add_library(lhmp_view src/HtmlView.cpp src/ViewSampling.cpp src/ViewLayers.cpp ${LHMP_VIEW_GENERATED})
add_library(lhmp::view ALIAS lhmp_view)
lhmp_target_options(lhmp_view)
target_include_directories(lhmp_view PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(lhmp_view PUBLIC lhmp_viz lhmp::mod lhmp::occupancy
  PRIVATE lhmp::io lhmp::nemo lhmp::stef nlohmann_json::nlohmann_json opencv_imgcodecs)
