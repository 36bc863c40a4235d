cmake_minimum_required(VERSION 3.20)
project(lhmp VERSION 0.1.0 DESCRIPTION "Long-term human motion prediction on maps of dynamics"
        LANGUAGES CXX)

option(LHMP_BUILD_TESTS "Build the tests" ON)
option(LHMP_BUILD_APPS "Build the command-line apps" ON)
option(LHMP_BUILD_BENCHMARKS "Build the benchmarks under bench/" ON)
option(LHMP_BUILD_EXAMPLES "Build the examples" ON)
option(LHMP_NATIVE "Optimise for the build machine's CPU (-march=native); off for portable builds" ON)
option(LHMP_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(LHMP_TSAN "Build with ThreadSanitizer" OFF)
option(LHMP_FUZZ "Build libFuzzer targets (needs clang)" OFF)
# MPI data-parallel training (lhmp train --distributed; docs/scaling.md): on where MPI is found.
find_package(MPI COMPONENTS CXX QUIET)
option(LHMP_MPI "Build lhmp train --distributed with MPI (OpenMPI)" ${MPI_CXX_FOUND})
if(LHMP_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "LHMP_MPI=ON but MPI was not found (Debian: apt-get install libopenmpi-dev)")
endif()
set(LHMP_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/datasets" CACHE PATH
    "Default data location (recordings, the authors' maps); $LHMP_DATA_DIR overrides it at run time")

# Release by default for a plain configure; never override an explicit choice.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(CompilerOptions)
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
include(python/Detect.cmake)  # LHMP_PYTHON: the Python module when pybind11 and NumPy are found
if(LHMP_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(mod)
add_subdirectory(viz)
add_subdirectory(predictor)
add_subdirectory(planner)
add_subdirectory(people)
if(LHMP_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(LHMP_PYTHON_BUILD)
  add_subdirectory(python)
endif()
if(LHMP_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(LHMP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(LHMP_BUILD_TESTS)
  add_subdirectory(tests)
endif()

include(LhmpInstall)
