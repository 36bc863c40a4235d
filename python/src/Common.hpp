#pragma once
// Shared pieces of the Python bindings (docs/python.md): the Map handle, NumPy shape checks and
// the conversions between arrays and the libraries' structs.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

#include "lhmp/mod/Data.hpp"
#include "lhmp/mod/MapOfDynamics.hpp"

namespace lhmp::python {

namespace py = pybind11;

/// A C-contiguous float64 array (NumPy converts other dtypes and layouts on the way in).
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// What a Python `Map` holds: the loaded map (const, so thread-safe to query) and where it came
/// from.
struct MapHandle {
  std::shared_ptr<const MapOfDynamics> map;
  std::string path;       ///< file it was loaded from ("" for a map made in memory)
  double radius_m = 1.0;  ///< lookup radius of discrete maps
};

/// Throws InvalidArgument "NAME: shape (N, COLS) expected (WHAT), got (...)" unless `a` is 2-D with
/// `cols` columns (a 1-D array of `cols` values is taken as one row). Returns N.
std::size_t checkRows(const Array& a, py::ssize_t cols, const char* name, const char* what);

/// Rows of an (N, 3) array as query points.
std::vector<QueryPoint> toPoints(const Array& points);

/// A path (str or os.PathLike) or an iterable of them → file names.
std::vector<std::string> fileList(const py::object& files);

/// An (N, 6) or column dict of samples → VelocitySample rows (t, person_id, x, y, speed, heading).
std::vector<VelocitySample> toSamples(const py::object& samples);

/// The samples as a dict of NumPy columns: t, person_id, x, y, speed, heading.
py::dict samplesToDict(const std::vector<VelocitySample>& samples);

/// A float64 array of the given shape, uninitialised.
Array makeArray(std::vector<py::ssize_t> shape);

void bindMaps(py::module_& m);
void bindTasks(py::module_& m);
void bindView(py::module_& m);  ///< ViewBindings.cpp: lhmp.view

}  // namespace lhmp::python
