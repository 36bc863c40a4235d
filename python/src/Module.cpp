// The extension module lhmp._lhmp behind `import lhmp` (docs/python.md): exception types, the
// array conversions shared by the bindings, and the module definition.

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

#include "Common.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Validate.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/stef/StefMap.hpp"

namespace lhmp::python {

std::size_t checkRows(const Array& a, py::ssize_t cols, const char* name, const char* what) {
  auto shapeText = [&] {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
  };
  if (a.ndim() == 1 && a.shape(0) == cols) return 1;
  if (a.ndim() != 2 || a.shape(1) != cols)
    throw InvalidArgument(std::string(name) + ": shape (N, " + std::to_string(cols) +
                          ") expected (" + what + "), got " + shapeText());
  return static_cast<std::size_t>(a.shape(0));
}

std::size_t checkPoints(const Array& points) {
  const std::size_t n = checkRows(points, 3, "points", "x, y, t");
  const double* p = points.data();
  static const char* const kCols[] = {"x", "y", "t"};
  for (std::size_t i = 0; i < n; ++i) {
    // As the readers check positions and times (a time of 1e300 s was answered, as noise).
    for (int c = 0; c < 3; ++c) {
      const double v = p[3 * i + c];
      const bool ok = c < 2 ? std::abs(v) <= io::kMaxCoordinateM : std::abs(v) <= io::kMaxTimeS;
      if (!ok)
        throw InvalidArgument("points: row " + std::to_string(i) + ", column " + std::to_string(c) +
                              " (" + kCols[c] + ") = " + validate::show(v) + "; " +
                              (!std::isfinite(v) ? "must be finite"
                               : c < 2           ? "must be within ±1e9 m (positions in metres)"
                                                 : "must be within ±1e11 s (seconds)"));
    }
  }
  return n;
}

std::vector<QueryPoint> toPoints(const Array& points) {
  const std::size_t n = checkPoints(points);
  const double* p = points.data();
  std::vector<QueryPoint> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = {p[3 * i], p[3 * i + 1], p[3 * i + 2]};
  return out;
}

namespace {

// One column of a samples dict as float64 of length n (n = -1: take its length).
Array column(const py::dict& d, const char* key, long long& n, bool required) {
  if (!d.contains(key)) {
    if (required)
      throw InvalidArgument(std::string("samples: missing column '") + key +
                            "' (columns: t, person_id, x, y, speed, heading)");
    return Array();
  }
  Array a = Array::ensure(d[key]);
  if (!a || a.ndim() != 1)
    throw InvalidArgument(std::string("samples['") + key + "']: a 1-D array expected");
  if (n < 0) n = a.shape(0);
  if (a.shape(0) != n)
    throw InvalidArgument(std::string("samples['") + key + "']: " + std::to_string(a.shape(0)) +
                          " values, the other columns have " + std::to_string(n));
  return a;
}

const char* const kSampleColumns[] = {"t", "person_id", "x", "y", "speed", "heading"};

[[noreturn]] void badValue(std::size_t row, int col, double v, const std::string& rule) {
  throw InvalidArgument("samples: row " + std::to_string(row) + ", column " + std::to_string(col) +
                        " (" + kSampleColumns[col] + ") = " + validate::show(v) + "; " + rule);
}

// One sample row as the readers check theirs (mod/io/src/DataReaders.cpp).
VelocitySample checkedSample(std::size_t row, double t, std::int64_t pid, double x, double y,
                             double speed, double heading) {
  const double v[] = {t, 0.0, x, y, speed, heading};
  for (int c = 0; c < 6; ++c)
    if (c != 1 && !std::isfinite(v[c])) badValue(row, c, v[c], "must be finite");
  if (!(std::abs(t) <= io::kMaxTimeS)) badValue(row, 0, t, "must be within ±1e11 s (seconds)");
  for (int c = 2; c < 4; ++c)
    if (!(std::abs(v[c]) <= io::kMaxCoordinateM))
      badValue(row, c, v[c], "must be within ±1e9 m (positions in metres)");
  if (speed < 0.0) badValue(row, 4, speed, "must be >= 0");
  if (speed > io::kMaxSpeedMps) badValue(row, 4, speed, "must be at most 1000 m/s (m/s)");
  if (!(std::abs(heading) <= io::kMaxHeadingRad))
    badValue(row, 5, heading, "must be within ±1e4 rad (radians)");
  return {t, pid, x, y, speed, wrapTo2Pi(heading)};
}

// A person id given as a float: integral and inside the int64 range.
std::int64_t personIdOf(std::size_t row, double v) {
  if (!std::isfinite(v) || v != std::floor(v) || v < -9223372036854775808.0 ||
      v >= 9223372036854775808.0)
    badValue(row, 1, v, "must be an integer in the int64 range");
  return static_cast<std::int64_t>(v);
}

}  // namespace

std::string pathArg(const py::object& o, const char* name) {
  if (o.is_none()) throw InvalidArgument(std::string(name) + " = None; needs a file name");
  if (!py::isinstance<py::str>(o) && !py::hasattr(o, "__fspath__"))
    throw py::type_error(std::string(name) + " = " + py::repr(o).cast<std::string>() +
                         "; a path (str or os.PathLike) expected");
  return py::str(py::module_::import("os").attr("fspath")(o)).cast<std::string>();
}

std::optional<std::string> optionalPathArg(const py::object& o, const char* name) {
  if (o.is_none()) return std::nullopt;
  return pathArg(o, name);
}

void requireInputFile(const std::string& path, const char* name) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw IoError(std::string(name) + " = '" + path + "': does not exist");
  if (std::filesystem::is_directory(path, ec))
    throw IoError(std::string(name) + " = '" + path + "': is a directory, not a file");
}

void addInputPaths(std::vector<NamedPath>& inputs, const char* name, const py::object& o) {
  if (o.is_none()) return;
  if (py::isinstance<py::str>(o) || py::hasattr(o, "__fspath__")) {
    inputs.push_back({name, py::str(py::module_::import("os").attr("fspath")(o))});
    return;
  }
  if (py::isinstance<py::list>(o) || py::isinstance<py::tuple>(o))
    for (const auto& e : o)
      if (py::isinstance<py::str>(e) || py::hasattr(e, "__fspath__"))
        inputs.push_back({name, py::str(py::module_::import("os").attr("fspath")(e))});
}

void addOccupancyPaths(std::vector<NamedPath>& inputs, const char* name, const std::string& yaml) {
  if (yaml.empty()) return;
  inputs.push_back({name, yaml});
  try {
    const auto c = occupancy::loadMapServerYaml(yaml);
    if (!c.image.empty()) inputs.push_back({std::string(name) + " (its image)", c.image});
  } catch (const std::exception&) {
    // An unreadable YAML is refused where it is loaded.
  }
}

void checkOutputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto same = io::sameFile;
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [name, path] = outputs[i];
    if (path.empty()) throw InvalidArgument(name + " = ''; needs a file name");
    if (fs::is_directory(path, ec))
      throw InvalidArgument(name + " = '" + path + "'; is a directory, not a file");
    const fs::path dir = fs::path(path).parent_path();
    if (!dir.empty() && !fs::is_directory(dir, ec))
      throw InvalidArgument(name + " = '" + path + "'; its directory '" + dir.string() +
                            (fs::exists(dir, ec) ? "' is not a directory" : "' does not exist"));
    for (const auto& in : inputs) {
      if (in.path.empty() || !fs::is_regular_file(in.path, ec) || !same(path, in.path)) continue;
      throw InvalidArgument(name + " = '" + path + "'; is also " + in.name +
                            ": an output must not overwrite the command's input");
    }
    for (std::size_t j = i + 1; j < outputs.size(); ++j)
      if (!outputs[j].path.empty() && same(path, outputs[j].path))
        throw InvalidArgument(name + " = '" + path + "'; is also " + outputs[j].name +
                              ": two outputs cannot share one file");
  }
}

void checkTrainingOutputs(const py::object& data, const py::object& config,
                          const std::optional<std::string>& out,
                          const std::optional<std::string>& checkpoint,
                          const std::vector<NamedPath>& more_inputs) {
  std::vector<NamedPath> inputs, outputs;
  addInputPaths(inputs, "data", data);
  if (!py::isinstance<py::dict>(config)) addInputPaths(inputs, "config", config);
  inputs.insert(inputs.end(), more_inputs.begin(), more_inputs.end());
  if (out) outputs.push_back({"out", *out});
  if (checkpoint) outputs.push_back({"checkpoint", *checkpoint});
  checkOutputs(outputs, inputs);
}

void checkThreads(long long threads) { validate::check("threads", threads, Rule::closed(0, 1024)); }

std::vector<std::string> fileList(const py::object& files, const char* name) {
  if (py::isinstance<py::str>(files) || py::hasattr(files, "__fspath__"))
    return {pathArg(files, name)};
  if (!py::isinstance<py::list>(files) && !py::isinstance<py::tuple>(files))
    throw py::type_error(std::string(name) + " = " + py::repr(files).cast<std::string>() +
                         "; a path (str or os.PathLike) or a list of paths expected");
  std::vector<std::string> out;
  std::size_t i = 0;
  for (const auto& f : files) {
    const std::string item = std::string(name) + "[" + std::to_string(i++) + "]";
    out.push_back(pathArg(py::reinterpret_borrow<py::object>(f), item.c_str()));
  }
  return out;
}

std::vector<VelocitySample> toSamples(const py::object& samples) {
  std::vector<VelocitySample> out;
  if (py::isinstance<py::dict>(samples)) {
    // A read_recordings result: its samples.
    if (samples.cast<py::dict>().contains("samples"))
      return toSamples(samples.cast<py::dict>()["samples"]);
    const py::dict d = samples.cast<py::dict>();
    long long n = -1;
    const Array t = column(d, "t", n, true), x = column(d, "x", n, true),
                y = column(d, "y", n, true), s = column(d, "speed", n, true),
                h = column(d, "heading", n, true);
    using Ids = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
    Ids pid;
    Array pid_f;  // person ids given as floats: checked integral before the conversion
    bool int_ids = false;
    const bool has_pid = d.contains("person_id");
    if (has_pid) {
      const py::array given = py::array::ensure(d["person_id"]);
      const char kind = given ? given.dtype().kind() : '?';
      int_ids = kind == 'i' || kind == 'u' || kind == 'b';
      if (int_ids)
        pid = Ids::ensure(given);
      else
        pid_f = Array::ensure(d["person_id"]);
      const py::array& ids = int_ids ? static_cast<const py::array&>(pid) : pid_f;
      if (!ids || ids.ndim() != 1 || ids.shape(0) != n)
        throw InvalidArgument("samples['person_id']: a 1-D array of " + std::to_string(n) +
                              " integers expected");
    }
    out.resize(static_cast<std::size_t>(n));
    for (long long i = 0; i < n; ++i) {
      const auto row = static_cast<std::size_t>(i);
      const std::int64_t id =
          !has_pid ? 0 : (int_ids ? pid.data()[i] : personIdOf(row, pid_f.data()[i]));
      out[row] =
          checkedSample(row, t.data()[i], id, x.data()[i], y.data()[i], s.data()[i], h.data()[i]);
    }
    return out;
  }
  const Array a = Array::ensure(samples);
  if (!a) throw InvalidArgument("samples: a dict of columns or an (N, 6) array expected");
  const std::size_t n = checkRows(a, 6, "samples", "t, person_id, x, y, speed, heading");
  const double* p = a.data();
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double* r = p + 6 * i;
    out[i] = checkedSample(i, r[0], personIdOf(i, r[1]), r[2], r[3], r[4], r[5]);
  }
  return out;
}

Array makeArray(std::vector<py::ssize_t> shape) { return Array(shape); }

py::dict samplesToDict(const std::vector<VelocitySample>& samples) {
  const auto n = static_cast<py::ssize_t>(samples.size());
  Array t({n}), x({n}), y({n}), s({n}), h({n});
  py::array_t<std::int64_t> pid({n});
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& v = samples[i];
    t.mutable_data()[i] = v.t_s;
    pid.mutable_data()[i] = v.person_id;
    x.mutable_data()[i] = v.x_m;
    y.mutable_data()[i] = v.y_m;
    s.mutable_data()[i] = v.speed_mps;
    h.mutable_data()[i] = v.heading_rad;
  }
  py::dict d;
  d["t"] = t;
  d["person_id"] = pid;
  d["x"] = x;
  d["y"] = y;
  d["speed"] = s;
  d["heading"] = h;
  return d;
}

}  // namespace lhmp::python

namespace py = pybind11;

namespace {

// Python types of the project's exceptions; each is also the built-in type it fits, so that
// `except ValueError` and `except FileNotFoundError` work as usual.
PyObject* g_error = nullptr;
PyObject* g_invalid = nullptr;
PyObject* g_parse = nullptr;
PyObject* g_io = nullptr;
PyObject* g_not_found = nullptr;

PyObject* newException(py::module_& m, const char* name, PyObject* bases, const char* doc) {
  const std::string full = std::string("lhmp.") + name;
  PyObject* t = PyErr_NewExceptionWithDoc(full.c_str(), doc, bases, nullptr);
  if (!t) throw py::error_already_set();
  m.add_object(name, py::handle(t));
  return t;
}

bool endsWith(const std::string& s, const char* tail) {
  const std::size_t n = std::strlen(tail);
  return s.size() >= n && s.compare(s.size() - n, n, tail) == 0;
}

}  // namespace

PYBIND11_MODULE(_lhmp, m) {
  m.doc() = "Long-term human motion prediction on maps of dynamics (C++ core; docs/python.md)";

  g_error = newException(m, "Error", PyExc_RuntimeError, "Base of every error lhmp raises.");
  g_invalid = newException(
      m, "InvalidArgument",
      py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError)).release().ptr(),
      "A value breaks a documented rule (also a ValueError).");
  g_parse = newException(
      m, "ParseError",
      py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError)).release().ptr(),
      "A file or config is malformed; the message names file, line and field (also a "
      "ValueError).");
  g_io = newException(
      m, "IoError", py::make_tuple(py::handle(g_error), py::handle(PyExc_OSError)).release().ptr(),
      "A file cannot be opened or written (also an OSError).");
  g_not_found = newException(
      m, "FileNotFound",
      py::make_tuple(py::handle(g_io), py::handle(PyExc_FileNotFoundError)).release().ptr(),
      "A file does not exist (an IoError and a FileNotFoundError).");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const lhmp::InvalidArgument& e) {
      PyErr_SetString(g_invalid, e.what());
    } catch (const lhmp::ParseError& e) {
      PyErr_SetString(g_parse, e.what());
    } catch (const lhmp::IoError& e) {
      const std::string msg = e.what();
      const bool missing = endsWith(msg, "does not exist") ||
                           msg.find("No such file or directory") != std::string::npos;
      PyErr_SetString(missing ? g_not_found : g_io, e.what());
    } catch (const lhmp::Error& e) {
      PyErr_SetString(g_error, e.what());
    }
  });

  // As `lhmp` main does: the backends in their own targets add their map formats.
  lhmp::nemo::registerMapFormats();
  lhmp::stef::registerMapFormats();

  lhmp::python::bindMaps(m);
  lhmp::python::bindTasks(m);
  lhmp::python::bindForecaster(m);
  lhmp::python::bindView(m);
}
