// lhmp.load_map, lhmp.Map (query, log_likelihood, sample, intensity), lhmp.read_recordings and
// lhmp.eval_nll (docs/python.md). Every batch call converts its arrays, releases the GIL and
// runs the libraries' own loops (eval::scoreSamples for the NLL, as `lhmp eval-nll`).

#include <algorithm>
#include <cmath>
#include <limits>

#include "Common.hpp"
#include "lhmp/eval/Nll.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/MapSequence.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/mod/Validate.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/stef/StefMap.hpp"

namespace lhmp::python {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Bounding box [x_min, x_max, y_min, y_max] of where the map can answer, or nothing.
std::optional<Bounds> mapBounds(const MapOfDynamics& map) {
  Bounds b{INFINITY, -INFINITY, INFINITY, -INFINITY};
  auto grow = [&](double x, double y) {
    b.x_min = std::min(b.x_min, x), b.x_max = std::max(b.x_max, x);
    b.y_min = std::min(b.y_min, y), b.y_max = std::max(b.y_max, y);
  };
  if (const auto* d = dynamic_cast<const DiscreteMap*>(&map)) {
    for (std::size_t i = 0; i < d->locations().size(); ++i)
      if (d->mixtureAt(i)) grow(d->locations()[i].x_m, d->locations()[i].y_m);
  } else if (const auto* s = dynamic_cast<const MapSequence*>(&map)) {
    for (const auto& e : s->entries())
      if (const auto eb = mapBounds(*e.map)) grow(eb->x_min, eb->y_min), grow(eb->x_max, eb->y_max);
  } else if (const auto* n = dynamic_cast<const nemo::NemoMap*>(&map)) {
    const auto& nz = n->model().normalization;
    return Bounds{nz.x_min, nz.x_max, nz.y_min, nz.y_max};
  } else if (const auto* st = dynamic_cast<const stef::StefMap*>(&map)) {
    for (const auto& c : st->cells()) grow(c.x_m, c.y_m);
  }
  if (!(b.x_min <= b.x_max)) return std::nullopt;
  return b;
}

py::object boundsTuple(const std::optional<Bounds>& b) {
  if (!b) return py::none();
  return py::make_tuple(b->x_min, b->x_max, b->y_min, b->y_max);
}

// Shape checks of a (points, velocities) pair; returns N.
std::size_t checkPairs(const Array& points, const Array& velocities) {
  const std::size_t n = checkPoints(points);
  const std::size_t nv = checkRows(velocities, 2, "velocities", "speed, heading");
  if (nv != n)
    throw InvalidArgument("log_likelihood: " + std::to_string(n) + " points but " +
                          std::to_string(nv) + " velocities; must be equal");
  return n;
}

// eval-nll's loop (eval::scoreEach, as eval::scoreSamples) reading the rows straight from the
// arrays and writing −nll (NaN where not found) straight into the result: no copies.
Array logLikelihood(const MapHandle& h, const Array& points, const Array& velocities, int threads) {
  checkThreads(threads);
  const std::size_t n = checkPairs(points, velocities);
  Array out({static_cast<py::ssize_t>(n)});
  const double* p = points.data();
  const double* v = velocities.data();
  for (std::size_t i = 0; i < n; ++i) {
    // As the readers' speed and heading checks (a negative speed would be scored, not refused).
    for (int c = 0; c < 2; ++c)
      if (!std::isfinite(v[2 * i + c]) || (c == 0 && v[2 * i] < 0.0))
        throw InvalidArgument(
            "velocities: row " + std::to_string(i) + ", column " + std::to_string(c) +
            (c ? " (heading)" : " (speed)") + " = " + validate::show(v[2 * i + c]) +
            (std::isfinite(v[2 * i + c]) ? "; must be >= 0" : "; must be finite"));
  }
  double* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    eval::scoreEach(
        *h.map, n, threads,
        [p, v](std::size_t i, double& x, double& y, double& t, Velocity& vel) {
          x = p[3 * i], y = p[3 * i + 1], t = p[3 * i + 2];
          vel = Velocity{v[2 * i], v[2 * i + 1]};
        },
        [o](std::size_t i, const eval::SampleNll& r) { o[i] = r.found ? -r.nll : kNaN; });
  }
  return out;
}

py::dict query(const MapHandle& h, const Array& points) {
  const auto pts = toPoints(points);
  std::vector<std::optional<Mixture>> mix;
  {
    py::gil_scoped_release release;
    mix = h.map->queryBatch(pts);
  }
  std::size_t j_max = 0;
  for (const auto& m : mix)
    if (m) j_max = std::max(j_max, m->size());
  const auto n = static_cast<py::ssize_t>(pts.size());
  const auto j = static_cast<py::ssize_t>(j_max);
  Array w({n, j}), mean({n, j, py::ssize_t{2}}), cov({n, j, py::ssize_t{2}, py::ssize_t{2}});
  py::array_t<std::int64_t> count({n});
  std::fill_n(w.mutable_data(), n * j, 0.0);
  std::fill_n(mean.mutable_data(), n * j * 2, kNaN);
  std::fill_n(cov.mutable_data(), n * j * 4, kNaN);
  for (py::ssize_t i = 0; i < n; ++i) {
    count.mutable_data()[i] = mix[i] ? static_cast<std::int64_t>(mix[i]->size()) : 0;
    if (!mix[i]) continue;
    const auto& cs = mix[i]->components();
    for (std::size_t k = 0; k < cs.size(); ++k) {
      const py::ssize_t ik = i * j + static_cast<py::ssize_t>(k);
      w.mutable_data()[ik] = cs[k].weight;
      mean.mutable_data()[2 * ik] = cs[k].mean(0);
      mean.mutable_data()[2 * ik + 1] = cs[k].mean(1);
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) cov.mutable_data()[4 * ik + 2 * a + b] = cs[k].covariance(a, b);
    }
  }
  py::dict d;
  d["n_components"] = count;
  d["weights"] = w;
  d["means"] = mean;
  d["covariances"] = cov;
  return d;
}

Array sample(const MapHandle& h, const Array& points, int n, std::uint64_t seed) {
  if (n < 1) throw InvalidArgument("sample: n = " + std::to_string(n) + "; must be >= 1");
  const auto pts = toPoints(points);
  Array out({static_cast<py::ssize_t>(pts.size()), static_cast<py::ssize_t>(n), py::ssize_t{2}});
  double* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    Rng rng(seed);
    for (std::size_t i = 0; i < pts.size(); ++i)
      for (int k = 0; k < n; ++k) {
        const auto v = h.map->sample(pts[i].x_m, pts[i].y_m, pts[i].t_s, rng);
        o[2 * (i * n + k)] = v ? v->speed_mps : kNaN;
        o[2 * (i * n + k) + 1] = v ? v->heading_rad : kNaN;
      }
  }
  return out;
}

Array intensity(const MapHandle& h, const Array& points, int threads) {
  checkThreads(threads);
  const auto pts = toPoints(points);
  Array out({static_cast<py::ssize_t>(pts.size())});
  double* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    parallelChunks(pts.size(), pts.size() < 8192 ? 1 : threads,
                   [&](std::size_t b, std::size_t e, int) {
                     for (std::size_t i = b; i < e; ++i)
                       o[i] = h.map->intensity(pts[i].x_m, pts[i].y_m, pts[i].t_s).value_or(kNaN);
                   });
  }
  return out;
}

io::DataOptions dataOptions(const std::string& format, const std::string& persons,
                            int person_modulus, const py::object& bounds,
                            const std::optional<double>& time_blocks, int block_modulus,
                            const std::optional<std::string>& block_side, int sgan_frame_step,
                            double sgan_step_s) {
  io::DataOptions o;
  o.format = io::parseDataFormat(format);
  o.persons = io::parsePersonSelection(persons);
  o.person_modulus = person_modulus;
  if (time_blocks) {
    if (!block_side)
      throw InvalidArgument("time_blocks needs block_side 'train' or 'test' (the side to keep)");
    o.time_block_s = *time_blocks;
    o.block_side = io::parseBlockSide(*block_side);
  } else if (block_side) {
    throw InvalidArgument("block_side = " + *block_side + "; needs time_blocks");
  }
  o.block_modulus = block_modulus;
  if (!bounds.is_none()) {
    std::vector<double> b;
    try {
      if (py::isinstance<py::str>(bounds)) throw py::cast_error();
      b = bounds.cast<std::vector<double>>();
    } catch (const py::cast_error&) {
      throw py::type_error("bounds = " + py::repr(bounds).cast<std::string>() +
                           "; 4 numbers expected: (xmin, xmax, ymin, ymax)");
    }
    if (b.size() != 4) throw InvalidArgument("bounds takes 4 values: (xmin, xmax, ymin, ymax)");
    o.bounds = Bounds{b[0], b[1], b[2], b[3]};
  }
  o.sgan_frame_step = sgan_frame_step;
  o.sgan_step_s = sgan_step_s;
  o.validate();
  return o;
}

py::dict datasetToDict(const Dataset& d) {
  py::list trajectories;
  for (const auto& t : d.trajectories) {
    Array pts({static_cast<py::ssize_t>(t.points.size()), py::ssize_t{5}});
    double* p = pts.mutable_data();
    for (std::size_t i = 0; i < t.points.size(); ++i) {
      const auto& q = t.points[i];
      p[5 * i] = q.t_s, p[5 * i + 1] = q.x_m, p[5 * i + 2] = q.y_m;
      p[5 * i + 3] = q.speed_mps, p[5 * i + 4] = q.heading_rad;
    }
    py::dict tj;
    tj["person_id"] = t.person_id;
    tj["points"] = pts;
    tj["velocities_from_positions"] = t.velocities_from_positions;
    tj["source"] = t.source;
    trajectories.append(tj);
  }
  py::dict out;
  out["samples"] = samplesToDict(d.samples);
  out["trajectories"] = trajectories;
  out["excluded_by_bounds"] = d.excluded_by_bounds;
  out["trajectory_bounds_cuts"] = d.trajectory_bounds_cuts;
  out["excluded_by_persons"] = d.excluded_by_persons;
  out["excluded_by_time_blocks"] = d.excluded_by_time_blocks;
  return out;
}

}  // namespace

void bindMaps(py::module_& m) {
  py::class_<MapHandle, std::shared_ptr<MapHandle>>(
      m, "Map",
      "A loaded map of dynamics (any backend). Const and thread-safe: batch calls release the "
      "GIL.")
      .def_property_readonly(
          "kind", [](const MapHandle& h) { return h.map->typeName(); },
          "Backend type name: discrete, sequence, nemo, stef")
      .def_property_readonly(
          "path", [](const MapHandle& h) { return h.path; }, "File it was loaded from")
      .def_property_readonly(
          "radius", [](const MapHandle& h) { return h.radius_m; },
          "Lookup radius of discrete maps [m]")
      .def_property_readonly(
          "has_mixtures", [](const MapHandle& h) { return h.map->hasMixtures(); },
          "False for heading-only backends (STeF): query() finds nothing there")
      .def_property_readonly(
          "bounds", [](const MapHandle& h) { return boundsTuple(mapBounds(*h.map)); },
          "(x_min, x_max, y_min, y_max) [m] of where the map answers (discrete: its valid "
          "locations; NeMo: the normalisation bounds; STeF: its cells), or None")
      .def("query", &query, py::arg("points"),
           "Mixtures at points (N, 3: x, y, t). Returns a dict: n_components (N,) int (0 = no "
           "information), weights (N, J), means (N, J, 2: speed, heading), covariances (N, J, 2, "
           "2) in (speed, heading) order; J is the largest mixture, padded with weight 0 and NaN")
      .def("log_likelihood", &logLikelihood, py::arg("points"), py::arg("velocities"),
           py::arg("threads") = 0,
           "log max(p(v | x, y, t), 1e-12) per row, exactly as `lhmp eval-nll` scores it (its "
           "nll is the negative), NaN where the map has no information. points (N, 3: x, y, t), "
           "velocities (N, 2: speed, heading); threads 0 = all cores")
      .def("sample", &sample, py::arg("points"), py::arg("n") = 1, py::arg("seed") = 42,
           "n velocities per point: (N, n, 2) speed, heading; NaN where no information (speed "
           "NaN on heading-only maps). One generator seeded with `seed`, points in order")
      .def("intensity", &intensity, py::arg("points"), py::arg("threads") = 0,
           "Observed-motion intensity per point (CLiFF motion ratio, NeMo coverage), NaN where "
           "none")
      .def("__repr__", [](const MapHandle& h) {
        return "<lhmp.Map " + h.map->typeName() + (h.path.empty() ? "" : " '" + h.path + "'") + ">";
      });

  m.def(
      "load_map",
      [](const py::object& path, const std::optional<std::string>& format, double radius) {
        io::MapLoadOptions opt;
        opt.radius_m = radius;
        validate::check("radius", radius, Rule::positive());
        auto h = std::make_shared<MapHandle>();
        h->path = pathArg(path, "path");
        h->radius_m = radius;
        const std::string fmt = format.value_or("");
        {
          py::gil_scoped_release release;
          h->map = io::loadMap(h->path, fmt, opt);
        }
        return h;
      },
      py::arg("path"), py::arg("format") = py::none(), py::arg("radius") = 1.0,
      "Loads any map `lhmp --map` loads. format: a --map-format name (None = detect); radius: "
      "lookup radius of discrete maps [m], as --radius");
  m.def("map_formats", &io::mapFormatNames, "The names load_map's format takes");

  m.def(
      "read_recordings",
      [](const py::object& files, const std::string& format, const std::string& persons,
         int person_modulus, const py::object& bounds, std::optional<double> time_blocks,
         int block_modulus, std::optional<std::string> block_side, int sgan_frame_step,
         double sgan_step_s) {
        const auto f = fileList(files);
        const auto o = dataOptions(format, persons, person_modulus, bounds, time_blocks,
                                   block_modulus, block_side, sgan_frame_step, sgan_step_s);
        Dataset d;
        {
          py::gil_scoped_release release;
          d = io::loadDataset(f, o);
        }
        return datasetToDict(d);
      },
      py::arg("files"), py::arg("format") = "atc", py::arg("persons") = "all",
      py::arg("person_modulus") = 10, py::arg("bounds") = py::none(),
      py::arg("time_blocks") = py::none(), py::arg("block_modulus") = 5,
      py::arg("block_side") = py::none(), py::arg("sgan_frame_step") = 10,
      py::arg("sgan_step_s") = 0.4,
      "Reads recordings as the CLI's --data options do. Returns a dict: samples (columns t, "
      "person_id, x, y, speed, heading as arrays), trajectories (list of {person_id, points (M, "
      "5: t, x, y, speed, heading), velocities_from_positions (True where the reader "
      "differentiated them: sgan, csv without speed; eval_predictor then starts from the "
      "backward difference of the last two observed positions), source (the file, for sgan's "
      "per-file scenes; 0 otherwise)}), excluded_by_bounds, "
      "excluded_by_persons, "
      "excluded_by_time_blocks, trajectory_bounds_cuts (times a trajectory left the bounds and "
      "came back: cut into two)");

  m.def(
      "eval_nll",
      [](const MapHandle& h, const py::object& samples, int threads) {
        checkThreads(threads);
        const auto s = toSamples(samples);
        if (s.empty()) throw InvalidArgument("eval-nll: no sample to score");
        std::vector<eval::SampleNll> scores;
        {
          py::gil_scoped_release release;
          scores = eval::scoreSamples(*h.map, s, threads);
        }
        const auto sum = eval::summarise(scores);
        Array nll({static_cast<py::ssize_t>(scores.size())});
        py::array_t<bool> found({static_cast<py::ssize_t>(scores.size())});
        for (std::size_t i = 0; i < scores.size(); ++i) {
          nll.mutable_data()[i] = scores[i].nll;
          found.mutable_data()[i] = scores[i].found;
        }
        py::dict d;
        d["n"] = sum.n;
        d["nll_mean"] = sum.nll_mean;
        d["nll_std"] = sum.nll_std;
        d["not_found"] = sum.not_found;
        d["time_fallback"] = sum.time_fallback;
        d["nll"] = nll;
        d["found"] = found;
        return d;
      },
      py::arg("map"), py::arg("samples"), py::arg("threads") = 0,
      "The `lhmp eval-nll` summary of a map on samples (a read_recordings samples dict or an "
      "(N, 6) array t, person_id, x, y, speed, heading): n, nll_mean, nll_std, not_found, "
      "time_fallback, plus per-sample nll (27.631 where not found, as the CLI's --per-sample) "
      "and found");
}

}  // namespace lhmp::python
