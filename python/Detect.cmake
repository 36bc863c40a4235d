# Decides whether the Python module is built (included from the top-level CMakeLists.txt).
# LHMP_PYTHON ON (the default) builds it when pybind11 (Debian: pybind11-dev) and a Python 3 with
# its headers and NumPy are found, and says why not otherwise; OFF never builds it.
#
# The interpreter: -DPython3_EXECUTABLE=... or -DPYTHON_EXECUTABLE=... if given, else Debian's
# /usr/bin/python3 when it exists (the python3 first on PATH may be another one without NumPy),
# else whatever find_package(Python3) finds.
option(LHMP_PYTHON "Build the Python module (import lhmp) when pybind11 and Python 3 with NumPy are found" ON)
set(LHMP_PYTHON_BUILD OFF)
if(LHMP_PYTHON AND (LHMP_SANITIZE OR LHMP_TSAN OR LHMP_FUZZ))
  message(STATUS "lhmp: Python module not built: sanitizer builds cannot be loaded by a plain interpreter")
elseif(LHMP_PYTHON)
  if(NOT Python3_EXECUTABLE)
    if(PYTHON_EXECUTABLE)
      set(Python3_EXECUTABLE "${PYTHON_EXECUTABLE}" CACHE FILEPATH "Python interpreter of the lhmp module")
    elseif(EXISTS /usr/bin/python3)
      set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the lhmp module")
    endif()
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  set(lhmp_python_why "")
  if(NOT Python3_Interpreter_FOUND)
    set(lhmp_python_why "no Python 3 interpreter found (set -DPython3_EXECUTABLE=...)")
  elseif(NOT Python3_Development.Module_FOUND)
    set(lhmp_python_why "no Python headers for ${Python3_EXECUTABLE} (Debian: python3-dev)")
  else()
    execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import numpy"
                    RESULT_VARIABLE lhmp_numpy_rc OUTPUT_QUIET ERROR_QUIET)
    if(NOT lhmp_numpy_rc EQUAL 0)
      set(lhmp_python_why "${Python3_EXECUTABLE} cannot import numpy (Debian: python3-numpy)")
    else()
      find_package(pybind11 CONFIG QUIET)
      if(NOT pybind11_FOUND)
        set(lhmp_python_why "pybind11 not found (Debian: pybind11-dev)")
      endif()
    endif()
  endif()
  if(lhmp_python_why)
    message(STATUS "lhmp: Python module not built: ${lhmp_python_why}")
  else()
    message(STATUS "lhmp: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")
    set(LHMP_PYTHON_BUILD ON)
  endif()
endif()
