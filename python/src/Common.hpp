#pragma once
// Shared pieces of the Python bindings (docs/python.md): the Map handle, NumPy shape checks and
// the conversions between arrays and the libraries' structs.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lhmp/mod/Data.hpp"
#include "lhmp/mod/MapOfDynamics.hpp"

namespace lhmp::predictor {
class Predictor;
struct PredictConfig;
}  // namespace lhmp::predictor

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

/// checkRows for an (N, 3) array of query points (x, y, t), each value checked as the readers
/// check positions and times (finite, within ±1e9 m and ±1e11 s: InvalidArgument naming row and
/// column). Returns N.
std::size_t checkPoints(const Array& points);

/// Rows of an (N, 3) array as query points (checkPoints).
std::vector<QueryPoint> toPoints(const Array& points);

/// A path (str or os.PathLike) or a list or tuple of them → file names; anything else (None, a
/// number, bytes) a TypeError naming the argument `name`.
std::vector<std::string> fileList(const py::object& files, const char* name = "data");

/// An (N, 6) or column dict of samples → VelocitySample rows (t, person_id, x, y, speed, heading),
/// checked as the file readers check theirs: finite values, speed >= 0, heading wrapped to
/// [0, 2*pi), person ids integral in the int64 range (InvalidArgument naming row and column).
std::vector<VelocitySample> toSamples(const py::object& samples);

/// The samples as a dict of NumPy columns: t, person_id, x, y, speed, heading.
py::dict samplesToDict(const std::vector<VelocitySample>& samples);

/// A path argument of a binding (its name) for checkOutputs.
struct NamedPath {
  std::string name;
  std::string path;
};

/// The path of argument `name` (a str or os.PathLike). Throws InvalidArgument
/// "NAME = None; needs a file name" for None, TypeError for anything else that is not a path.
std::string pathArg(const py::object& o, const char* name);

/// An optional path argument: None gives nullopt, a str or os.PathLike its path, anything else a
/// TypeError naming the argument (pathArg).
std::optional<std::string> optionalPathArg(const py::object& o, const char* name);

/// An input file that must exist: lhmp::IoError "NAME = 'PATH': does not exist" (lhmp.FileNotFound)
/// or "...: is a directory, not a file" otherwise.
void requireInputFile(const std::string& path, const char* name);

/// Appends to `inputs` the files named by `o` when it is a path or a list of paths (arrays and
/// dicts name none).
void addInputPaths(std::vector<NamedPath>& inputs, const char* name, const py::object& o);

/// Appends a map_server YAML path and the image it names (when the YAML can be read).
void addOccupancyPaths(std::vector<NamedPath>& inputs, const char* name, const std::string& yaml);

/// As the CLI's output options (apps/lhmp/CommonOptions.cpp), before any work: an output that is
/// '', a folder, or a file in a missing folder is refused, and so is an output that is the same
/// file as an input ("out = 'X'; is also config: an output must not overwrite the command's
/// input") or as another output ("two outputs cannot share one file"). Throws InvalidArgument.
void checkOutputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs);
/// checkOutputs for a training: `out` and `checkpoint` (read back on resume: an output beside out,
/// never the data or the config) against the data files and a config file (not a dict).
/// `more_inputs`: other files the training reads (the forecaster's map and fold maps).
void checkTrainingOutputs(const py::object& data, const py::object& config,
                          const std::optional<std::string>& out,
                          const std::optional<std::string>& checkpoint,
                          const std::vector<NamedPath>& more_inputs = {});

/// For a long call that released the GIL (training): takes the GIL and runs Python's pending
/// signal handlers; a KeyboardInterrupt (Ctrl-C) they raise is thrown as py::error_already_set,
/// which unwinds the C++ work and reaches the caller as the KeyboardInterrupt. Between epochs.
inline void throwIfInterrupted() {
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

/// Throws InvalidArgument "threads = N; must be in [0, 1024]" (the CLI's --threads rule).
void checkThreads(long long threads);

/// A float64 array of the given shape, uninitialised.
Array makeArray(std::vector<py::ssize_t> shape);

/// Trajectories from files (read with the format's defaults and the persons selection), a
/// read_recordings dict, or a list of {person_id, points} dicts or (M, 5) arrays
/// (TaskBindings.cpp).
std::vector<Trajectory> trajectoriesOf(const py::object& data, const std::string& data_format,
                                       const std::string& persons);

/// A predict config from a YAML path, a dict of the same keys, or None (the defaults).
predictor::PredictConfig predictConfigOf(const py::object& config);

/// ForecasterBindings.cpp: the learned forecaster of `forecaster` (a Forecaster handle or a model
/// path) as `lhmp predict --predictor forecaster` makes it: the config checked against the model
/// (the same `key = value; rule` refusals), the map checked against the model's content hash,
/// and in cfg the group start velocity and the shrinkage toward constant velocity turned off
/// (the mixture's point prediction: model). reads_map: whether the forecaster reads the map.
std::unique_ptr<predictor::Predictor> makeForecaster(const py::object& forecaster,
                                                     const std::shared_ptr<MapHandle>& map,
                                                     predictor::PredictConfig& cfg,
                                                     bool& reads_map);

void bindMaps(py::module_& m);
void bindTasks(py::module_& m);
void bindView(py::module_& m);        ///< ViewBindings.cpp: lhmp.view
void bindForecaster(py::module_& m);  ///< ForecasterBindings.cpp: train_forecaster, load_forecaster

}  // namespace lhmp::python
