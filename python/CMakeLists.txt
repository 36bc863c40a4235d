# The Python module `import lhmp` (docs/python.md): pybind11 bindings of the libraries, built into
# ${PROJECT_BINARY_DIR}/python/lhmp/ so that PYTHONPATH=<build>/python finds the package, and
# installed into the chosen Python's site packages by `cmake --install`.
# Included from the top-level CMakeLists.txt only when LHMP_PYTHON is on (Python3 and pybind11
# found there).

find_package(nlohmann_json REQUIRED)
set(LHMP_PYTHON_PACKAGE_DIR "${PROJECT_BINARY_DIR}/python/lhmp")

# NO_EXTRAS: no link-time optimisation (the libraries it links are not LTO objects either, and the
# LTO link takes minutes) and no stripping.
pybind11_add_module(lhmp_python MODULE NO_EXTRAS src/Module.cpp src/MapBindings.cpp src/TaskBindings.cpp
  src/ViewBindings.cpp src/ForecasterBindings.cpp)
lhmp_target_options(lhmp_python)
target_include_directories(lhmp_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lhmp_python PRIVATE lhmp::mod lhmp::io lhmp::eval lhmp::nemo lhmp::cliff
                      lhmp::stef lhmp::classical lhmp::predictor lhmp::predictor_config lhmp::predictor_report lhmp::planner lhmp::people
                      lhmp::occupancy lhmp::viz lhmp::view nlohmann_json::nlohmann_json)
set_target_properties(lhmp_python PROPERTIES
  OUTPUT_NAME _lhmp
  LIBRARY_OUTPUT_DIRECTORY "${LHMP_PYTHON_PACKAGE_DIR}"
  CXX_VISIBILITY_PRESET hidden)

# The pure-Python part of the package, copied next to the extension at build time.
set(LHMP_PYTHON_SOURCES lhmp/__init__.py)
set(copied)
foreach(f ${LHMP_PYTHON_SOURCES})
  add_custom_command(OUTPUT "${PROJECT_BINARY_DIR}/python/${f}"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${CMAKE_CURRENT_SOURCE_DIR}/${f}"
            "${PROJECT_BINARY_DIR}/python/${f}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${f}"
    COMMENT "Copying python/${f}")
  list(APPEND copied "${PROJECT_BINARY_DIR}/python/${f}")
endforeach()
add_custom_target(lhmp_python_files ALL DEPENDS ${copied})
add_dependencies(lhmp_python lhmp_python_files)

# Relative to CMAKE_INSTALL_PREFIX: the default prefix /usr/local gives
# /usr/local/lib/python3.X/dist-packages, which Debian's /usr/bin/python3 searches.
set(LHMP_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the lhmp package (relative to the install prefix, or absolute)")
install(TARGETS lhmp_python LIBRARY DESTINATION "${LHMP_PYTHON_INSTALL_DIR}/lhmp")
install(FILES ${LHMP_PYTHON_SOURCES} DESTINATION "${LHMP_PYTHON_INSTALL_DIR}/lhmp")
