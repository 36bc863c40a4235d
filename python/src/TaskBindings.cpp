// lhmp.train_nemo, lhmp.build_map, lhmp.predict, lhmp.eval_predictor and lhmp.plan
// (docs/python.md): the library calls behind `lhmp train`, `build`, `predict` and `plan`, with
// arrays in and out. Long work releases the GIL.

#include <ompl/util/Console.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>

#include "Common.hpp"
#include "lhmp/classical/BuildMap.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/mod/Validate.hpp"
#include "lhmp/nemo/AutoConfig.hpp"
#include "lhmp/nemo/Coverage.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/nemo/NemoYaml.hpp"
#include "lhmp/nemo/Trainer.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/people/People.hpp"
#include "lhmp/planner/Planner.hpp"
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/Forecaster.hpp"
#include "lhmp/predictor/PoolPredictor.hpp"
#include "lhmp/predictor/Predictor.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"
#include "lhmp/predictor/Report.hpp"
#include "lhmp/viz/PlanFigure.hpp"

namespace lhmp::python {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool isFileList(const py::object& o) {
  if (py::isinstance<py::str>(o) || py::hasattr(o, "__fspath__")) return true;
  if (py::isinstance<py::list>(o) || py::isinstance<py::tuple>(o)) {
    for (const auto& e : o)
      if (!py::isinstance<py::str>(e) && !py::hasattr(e, "__fspath__")) return false;
    return py::len(o) > 0;
  }
  return false;
}

// Samples from files (read with the format's defaults), a read_recordings dict, a samples dict
// or an (N, 6) array.
std::vector<VelocitySample> samplesOf(const py::object& data, const std::string& data_format) {
  if (isFileList(data)) {
    io::DataOptions o;
    o.format = io::parseDataFormat(data_format);
    const auto files = fileList(data);
    py::gil_scoped_release release;
    return io::loadDataset(files, o).samples;
  }
  if (py::isinstance<py::dict>(data) && data.cast<py::dict>().contains("samples"))
    return toSamples(data.cast<py::dict>()["samples"]);
  return toSamples(data);
}

// A dict config as YAML text: JSON is YAML, so the project's reader sees it with its own rules.
std::string dictAsYaml(const py::dict& d) {
  // NumPy scalars and arrays as Python numbers and lists; anything else refused naming its type.
  const py::cpp_function plain([](const py::object& v) -> py::object {
    if (py::hasattr(v, "dtype") && py::hasattr(v, "tolist")) return v.attr("tolist")();
    throw py::type_error("config: " + py::repr(v).cast<std::string>() + " (" +
                         py::str(py::type::of(v).attr("__name__")).cast<std::string>() +
                         ") is not a number, string, bool, list or dict");
  });
  try {
    return py::module_::import("json")
        .attr("dumps")(d, py::arg("default") = plain)
        .cast<std::string>();
  } catch (py::error_already_set& e) {
    // A dict nested past Python's recursion limit (a config is a few levels deep).
    if (e.matches(PyExc_RecursionError))
      throw InvalidArgument("<config dict>: nested too deeply to be a config");
    throw;
  }
}

std::vector<TrajectoryPoint> toTrack(const py::object& o, const char* name) {
  const Array a = Array::ensure(o);
  if (!a) throw InvalidArgument(std::string(name) + ": an (M, 5) array expected");
  const std::size_t n = checkRows(a, 5, name, "t, x, y, speed, heading");
  std::vector<TrajectoryPoint> out(n);
  const double* p = a.data();
  static const char* const kCols[] = {"t", "x", "y", "speed", "heading"};
  const auto bad = [&](std::size_t row, int col, const std::string& rule) {
    throw InvalidArgument(std::string(name) + ": row " + std::to_string(row) + ", column " +
                          std::to_string(col) + " (" + kCols[col] +
                          ") = " + validate::show(p[5 * row + col]) + "; " + rule);
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 5; ++c)
      if (!std::isfinite(p[5 * i + c])) bad(i, c, "must be finite");
    if (!(std::abs(p[5 * i]) <= io::kMaxTimeS)) bad(i, 0, "must be within ±1e11 s (seconds)");
    for (int c = 1; c < 3; ++c)
      if (!(std::abs(p[5 * i + c]) <= io::kMaxCoordinateM))
        bad(i, c, "must be within ±1e9 m (positions in metres)");
    if (p[5 * i + 3] < 0.0) bad(i, 3, "must be >= 0");
    if (p[5 * i + 3] > io::kMaxSpeedMps) bad(i, 3, "must be at most 1000 m/s (m/s)");
    if (!(std::abs(p[5 * i + 4]) <= io::kMaxHeadingRad))
      bad(i, 4, "must be within ±1e4 rad (radians)");
    if (i > 0 && !(p[5 * i] > p[5 * (i - 1)]))
      bad(i, 0, "must be greater than the previous row's t (times increasing)");
    out[i] = {p[5 * i], p[5 * i + 1], p[5 * i + 2], p[5 * i + 3], wrapTo2Pi(p[5 * i + 4])};
  }
  return out;
}

}  // namespace

std::vector<Trajectory> trajectoriesOf(const py::object& data, const std::string& data_format,
                                       const std::string& persons) {
  if (data.is_none() || (!py::isinstance<py::dict>(data) && !py::isinstance<py::list>(data) &&
                         !py::isinstance<py::tuple>(data) && !py::isinstance<py::str>(data) &&
                         !py::hasattr(data, "__fspath__")))
    throw py::type_error("data = " + py::repr(data).cast<std::string>().substr(0, 80) +
                         "; recording file(s) (a path or a list of paths), a read_recordings "
                         "dict or a list of tracks expected");
  if (isFileList(data)) {
    io::DataOptions o;
    o.format = io::parseDataFormat(data_format);
    o.persons = io::parsePersonSelection(persons);
    const auto files = fileList(data);
    py::gil_scoped_release release;
    return io::loadDataset(files, o).trajectories;
  }
  py::object list = data;
  if (py::isinstance<py::dict>(data)) list = data.cast<py::dict>()["trajectories"];
  std::vector<Trajectory> out;
  std::int64_t index = 0;
  for (const auto& e : list) {
    Trajectory t;
    if (py::isinstance<py::dict>(e)) {
      const auto d = e.cast<py::dict>();
      const std::string where = "trajectories[" + std::to_string(index) + "]";
      t.person_id = index;
      if (d.contains("person_id")) {
        try {
          t.person_id = d["person_id"].cast<std::int64_t>();
        } catch (const py::cast_error&) {
          throw py::type_error(where +
                               "['person_id'] = " + py::repr(d["person_id"]).cast<std::string>() +
                               "; an integer in the int64 range expected");
        }
      }
      if (!d.contains("points"))
        throw InvalidArgument(where + ": missing key 'points' (an (M, 5) array)");
      t.points = toTrack(d["points"], (where + "['points']").c_str());
      if (d.contains("velocities_from_positions"))
        t.velocities_from_positions = d["velocities_from_positions"].cast<bool>();
      if (d.contains("source")) t.source = d["source"].cast<std::uint32_t>();
    } else {
      t.person_id = index;
      t.points = toTrack(py::reinterpret_borrow<py::object>(e),
                         ("trajectories[" + std::to_string(index) + "]").c_str());
    }
    out.push_back(std::move(t));
    ++index;
  }
  return out;
}

predictor::PredictConfig predictConfigOf(const py::object& config) {
  if (config.is_none()) {
    predictor::PredictConfig c;
    c.validate();
    return c;
  }
  if (py::isinstance<py::dict>(config))
    return predictor::parsePredictConfig(dictAsYaml(config.cast<py::dict>()), "<config dict>");
  return predictor::loadPredictConfig(pathArg(config, "config"));
}

namespace {

py::object parseJson(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

// The occupancy map of a map_server YAML path, or of an 8-bit image (row 0 at the top) with its
// resolution and lower-left origin, classified with the map_server defaults.
std::shared_ptr<const occupancy::OccupancyMap> occupancyOf(const py::object& occ, double resolution,
                                                           const std::vector<double>& origin) {
  if (occ.is_none()) return nullptr;
  if (py::isinstance<py::str>(occ) || py::hasattr(occ, "__fspath__")) {
    const std::string path = pathArg(occ, "occupancy");
    requireInputFile(path, "occupancy");
    return std::make_shared<occupancy::OccupancyMap>(occupancy::OccupancyMap::load(path));
  }
  auto img = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(occ);
  if (!img || img.ndim() != 2)
    throw InvalidArgument("occupancy: a map_server YAML path or a 2-D uint8 image expected");
  if (origin.size() != 2) throw InvalidArgument("origin takes 2 values: (x, y) [m]");
  occupancy::MapServerConfig cfg;
  cfg.resolution_m = resolution;
  cfg.origin_x_m = origin[0];
  cfg.origin_y_m = origin[1];
  cfg.validate();
  const cv::Mat view(static_cast<int>(img.shape(0)), static_cast<int>(img.shape(1)), CV_8UC1,
                     const_cast<std::uint8_t*>(img.data()));
  return std::make_shared<occupancy::OccupancyMap>(
      occupancy::OccupancyMap::fromImage(view.clone(), cfg));
}

struct TrainOutcome {
  std::shared_ptr<MapHandle> map;
  std::string status, message;
  int epochs_completed = 0, best_epoch = 0;
  double best_validation_nll = kNaN, seconds = 0.0;
  std::size_t train_samples = 0, validation_samples = 0;
  py::list history;
  std::vector<std::string> derived;  // autoConfig's choices when no config was given
  std::string config_yaml;
};

TrainOutcome trainNemo(const py::object& data, const py::object& config, const py::object& out_arg,
                       std::optional<int> epochs, std::optional<std::uint64_t> seed,
                       std::optional<int> threads, const py::object& checkpoint_arg, bool resume,
                       const std::string& data_format) {
  const std::optional<std::string> out = optionalPathArg(out_arg, "out");
  const std::optional<std::string> checkpoint = optionalPathArg(checkpoint_arg, "checkpoint");
  if (threads) checkThreads(*threads);
  if (resume && !checkpoint)
    throw InvalidArgument("resume: needs checkpoint= (the file it resumes from)");
  checkTrainingOutputs(data, config, out, checkpoint);
  const auto samples = samplesOf(data, data_format);
  TrainOutcome o;
  nemo::NemoConfig cfg;
  if (config.is_none()) {
    // As `lhmp train` without --config: every setting derived from the data.
    const nemo::AutoConfig ac = nemo::autoConfig(samples);
    cfg = ac.config;
    o.derived = ac.choices;
  } else if (py::isinstance<py::dict>(config)) {
    cfg = nemo::parseNemoConfig(dictAsYaml(config.cast<py::dict>()), "<config dict>");
  } else {
    cfg = nemo::loadNemoConfig(pathArg(config, "config"));
  }
  if (epochs) {
    validate::check("epochs", *epochs, Rule::atLeast(1));
    cfg.training.epochs = *epochs;
  }
  if (seed) cfg.training.seed = *seed;
  if (threads) cfg.training.threads = *threads;
  cfg.validate();
  nemo::TrainRunOptions ro;
  if (checkpoint) ro.checkpoint_path = *checkpoint;
  ro.resume = resume;
  ro.on_epoch = [](const nemo::EpochRecord&, double) { throwIfInterrupted(); };  // Ctrl-C
  nemo::TrainResult r;
  {
    py::gil_scoped_release release;
    r = nemo::train(cfg, samples, ro);
    // As `lhmp train`: the coverage of every sample given to training (intensity()).
    r.model.coverage = nemo::countCoverage(r.model.network, r.model.normalization, samples);
    if (out) nemo::saveModel(*out, r.model);
  }
  o.status = r.status == nemo::TrainResult::Status::kCompleted ? "completed" : "nothing_to_do";
  o.message = r.message;
  o.epochs_completed = r.epochs_completed;
  o.best_epoch = r.best_epoch;
  o.best_validation_nll = r.best_validation_nll;
  o.seconds = r.seconds;
  o.train_samples = r.train_samples;
  o.validation_samples = r.validation_samples;
  for (const auto& e : r.history) {
    py::dict d;
    d["epoch"] = e.epoch;
    d["train_nll"] = e.train_nll;
    d["validation_nll"] = e.validation_nll;
    d["seconds"] = e.seconds;
    d["best"] = e.best;
    o.history.append(d);
  }
  o.config_yaml = nemo::toYaml(cfg);
  o.map = std::make_shared<MapHandle>();
  o.map->path = out.value_or("");
  o.map->map = std::make_shared<nemo::NemoMap>(std::move(r.model), cfg.training.threads);
  return o;
}

std::shared_ptr<MapHandle> buildMap(const std::string& type, const py::object& data,
                                    const py::object& out_arg, const py::object& config_arg,
                                    int threads, const std::string& data_format, double radius) {
  // The same choice of builder as `lhmp build` (lhmp::classical), without its summary files.
  const std::string out = pathArg(out_arg, "out");
  const std::optional<std::string> config = optionalPathArg(config_arg, "config");
  checkThreads(threads);
  validate::check("radius", radius, Rule::positive());  // before the map is written
  {
    std::vector<NamedPath> inputs;
    addInputPaths(inputs, "data", data);
    if (config) inputs.push_back({"config", *config});
    // Missing folders of out are made (as before); a file in the way is refused by name.
    namespace fs = std::filesystem;
    std::error_code ec;
    if (const auto parent = fs::path(out).parent_path(); !out.empty() && !parent.empty()) {
      for (fs::path p = parent; !p.empty(); p = p.parent_path()) {
        if (fs::exists(p, ec) && !fs::is_directory(p, ec))
          throw InvalidArgument("out = '" + out + "'; '" + p.string() +
                                "' is a file, not a directory");
        if (p == p.parent_path()) break;
      }
      fs::create_directories(parent, ec);
      if (ec)
        throw IoError("out = '" + out + "'; cannot create its directory '" + parent.string() +
                      "': " + ec.message());
    }
    checkOutputs({{"out", out}}, inputs);
  }
  const classical::BuildSpec spec = classical::chooseBuild(type, config, {"type", "config"});
  const auto samples = samplesOf(data, data_format);
  if (samples.empty()) throw InvalidArgument("build: the data hold no sample");
  {
    py::gil_scoped_release release;
    classical::writeBuiltMap(out, spec, classical::buildMap(spec, samples, threads));
  }
  auto h = std::make_shared<MapHandle>();
  h->path = out;
  h->radius_m = radius;
  io::MapLoadOptions lo;
  lo.radius_m = radius;
  h->map = io::loadMap(out, "", lo);
  return h;
}

std::unique_ptr<predictor::Predictor> makePredictor(
    const std::string& kind, const std::shared_ptr<MapHandle>& map,
    const predictor::PredictConfig& cfg,
    const std::shared_ptr<const occupancy::OccupancyMap>& occ) {
  predictor::FreeSpaceFn is_free;
  if (occ) is_free = [occ](double x, double y) { return occ->isFree(x, y); };
  if (kind == "mod") {
    if (!map) throw InvalidArgument("predictor 'mod' needs a map");
    return std::make_unique<predictor::MoDPredictor>(map->map, cfg.predictor, is_free);
  }
  if (kind == "cvm")
    return std::make_unique<predictor::ConstantVelocityPredictor>(cfg.cvm.apply(cfg.predictor),
                                                                  is_free, cfg.cvm);
  throw InvalidArgument("predictor = '" + kind + "'; known: mod, cvm");
}

// The predictor kind: `predictor`, else "forecaster" with a forecaster, else the config's
// predictor.type (default "mod"); the forecaster is read by predictor "forecaster" or "pool" only
// (as lhmp predict's --forecaster).
std::string predictorKind(const std::optional<std::string>& kind, const py::object& forecaster,
                          const predictor::PredictConfig& cfg) {
  const std::string k = kind.value_or(forecaster.is_none() ? predictor::toString(cfg.type)
                                                           : std::string("forecaster"));
  if (!forecaster.is_none() && k != "forecaster" && k != "pool")
    throw InvalidArgument(
        "forecaster is read by predictor = 'forecaster' only (or 'pool'; "
        "predictor = '" +
        k + "')");
  return k;
}

// forecaster=, else the config's forecaster.model (relative to the config file's directory).
py::object forecasterOf(const py::object& forecaster, const predictor::PredictConfig& cfg) {
  if (!forecaster.is_none() || cfg.forecaster.model.empty()) return forecaster;
  return py::str(cfg.forecasterModelPath());
}

std::unique_ptr<predictor::Predictor> makeAny(
    const std::string& kind, const std::shared_ptr<MapHandle>& map, predictor::PredictConfig& cfg,
    const std::shared_ptr<const occupancy::OccupancyMap>& occ, const py::object& forecaster_arg,
    bool& reads_map) {
  if (kind != "forecaster" && kind != "pool") return makePredictor(kind, map, cfg, occ);
  const py::object forecaster = forecasterOf(forecaster_arg, cfg);
  if (forecaster.is_none())
    throw InvalidArgument("predictor = '" + kind +
                          "' needs forecaster= (lhmp.load_forecaster) or forecaster.model in the "
                          "config");
  if (kind == "forecaster")
    return makeForecaster(forecaster, map, cfg, reads_map);  // ForecasterBindings.cpp
  // A pool (lhmp predict's predictor.type pool): round(forecaster.pool_share · k) forecaster
  // draws, then the sampler's rollouts with the config's predictor settings, both on `map`.
  if (!map)
    throw InvalidArgument("predictor 'pool' needs a map (the sampler's and the forecaster's)");
  const int k = cfg.predictor.num_rollouts;
  const int kf = predictor::poolForecasterRollouts(cfg);
  predictor::PredictConfig fc = cfg;
  fc.predictor.num_rollouts = kf;
  std::shared_ptr<const predictor::Predictor> first =
      makeForecaster(forecaster, map, fc, reads_map);
  const auto* fp = dynamic_cast<const predictor::ForecasterPredictor*>(first.get());
  if (!fp)  // an ensemble (a list of forecasters)
    throw InvalidArgument(
        "predictor = 'pool' serves one forecaster; got an ensemble (as lhmp predict's "
        "predictor.type pool)");
  if (!fp->model().header.mixture())
    throw InvalidArgument(
        "predictor = 'pool'; needs the map-conditioned mixture forecaster (the map-free MLP "
        "gives one rollout, no distribution to pool)");
  predictor::applyPoolPoint(cfg);
  predictor::PredictConfig sc = cfg;
  sc.predictor.num_rollouts = k - kf;
  std::shared_ptr<const predictor::Predictor> second = makePredictor("mod", map, sc, occ);
  reads_map = true;
  return std::make_unique<predictor::PoolPredictor>(std::move(first), std::move(second));
}

py::dict predict(const std::shared_ptr<MapHandle>& map, const py::object& observed,
                 const py::object& config, std::uint64_t seed,
                 const std::optional<std::string>& predictor_kind, const py::object& occupancy,
                 const py::object& forecaster) {
  auto cfg = predictConfigOf(config);
  const std::string kind = predictorKind(predictor_kind, forecaster, cfg);
  auto track = toTrack(observed, "observed");
  const auto occ = occupancyOf(occupancy, 0.05, {0.0, 0.0});
  bool reads_map = false;
  const auto pred = makeAny(kind, map, cfg, occ, forecaster, reads_map);
  const auto window = static_cast<std::size_t>(cfg.evaluation.observe_points);
  if (kind == "forecaster" || kind == "pool") {
    // The forecaster reads the last evaluation.observe_points points (its window).
    if (track.size() < window)
      throw InvalidArgument(
          "observed: " + std::to_string(track.size()) +
          " points; the forecaster needs evaluation.observe_points = " + std::to_string(window));
    track.erase(track.begin(), track.end() - static_cast<std::ptrdiff_t>(window));
  }
  predictor::Prediction p;
  const int steps = cfg.predictor.numSteps();
  std::size_t best = 0;
  predictor::PointPath point;
  {
    py::gil_scoped_release release;
    // The predictor's own window and start velocity (columns or displacements), as lhmp predict
    // and eval_predictor take them: cvm.* replaces predictor.velocity_sigma_steps and
    // predictor.start_velocity for the constant-velocity predictor (CvmOptions::apply).
    const auto start = predictor::estimateStartState(track, pred->options());
    Rng rng(seed);
    if (kind == "forecaster" || kind == "pool")
      p = pred->predictObserved(predictor::Observation{start, track}, rng);
    else
      p = pred->predict(start, rng);
    best = predictor::mostLikelyRollout(p, steps);
    point = predictor::pointPrediction(p, steps, cfg.evaluation, cfg.predictor.dt_s);
  }
  const auto k = static_cast<py::ssize_t>(p.rollouts.size());
  const auto s = static_cast<py::ssize_t>(steps);
  Array xy({k, s, py::ssize_t{2}}), logd({k, s}), t({s}), pt({s, py::ssize_t{2}});
  py::array_t<std::int64_t> len({k});
  py::array_t<bool> stopped({k});
  std::fill_n(xy.mutable_data(), k * s * 2, kNaN);
  std::fill_n(logd.mutable_data(), k * s, kNaN);
  for (py::ssize_t i = 0; i < s; ++i)
    t.mutable_data()[i] = p.start.t_s + static_cast<double>(i + 1) * cfg.predictor.dt_s;
  for (py::ssize_t r = 0; r < k; ++r) {
    const auto& ro = p.rollouts[r];
    len.mutable_data()[r] = static_cast<std::int64_t>(ro.points.size());
    stopped.mutable_data()[r] = ro.stopped;
    for (std::size_t i = 0; i < ro.points.size() && static_cast<py::ssize_t>(i) < s; ++i) {
      xy.mutable_data()[2 * (r * s + i)] = ro.points[i].x_m;
      xy.mutable_data()[2 * (r * s + i) + 1] = ro.points[i].y_m;
      logd.mutable_data()[r * s + i] = ro.points[i].log_density;
    }
  }
  for (py::ssize_t i = 0; i < s; ++i) {
    pt.mutable_data()[2 * i] = point.positions[i].x();
    pt.mutable_data()[2 * i + 1] = point.positions[i].y();
  }
  py::dict start;
  start["t"] = p.start.t_s;
  start["x"] = p.start.x_m;
  start["y"] = p.start.y_m;
  start["speed"] = p.start.speed_mps;
  start["heading"] = p.start.heading_rad;
  py::dict d;
  d["start"] = start;
  d["times"] = t;
  d["rollouts"] = xy;
  d["log_density"] = logd;
  d["lengths"] = len;
  d["stopped"] = stopped;
  d["most_likely"] = best;
  d["point"] = pt;
  d["point_prediction"] = predictor::toString(cfg.evaluation.point_prediction);
  return d;
}

py::object evalPredictor(const std::shared_ptr<MapHandle>& map, const py::object& data,
                         const py::object& config, const std::optional<std::string>& predictor_kind,
                         std::uint64_t seed, int threads, const py::object& occupancy,
                         const std::string& data_format, const std::string& persons,
                         const py::object& forecaster) {
  validate::check("threads", threads, Rule::closed(0, 1024));  // as lhmp predict's --threads
  auto cfg = predictConfigOf(config);
  const std::string kind = predictorKind(predictor_kind, forecaster, cfg);
  const auto occ = occupancyOf(occupancy, 0.05, {0.0, 0.0});
  bool reads_map = false;
  const auto pred = makeAny(kind, map, cfg, occ, forecaster, reads_map);
  cfg.type = predictor::parsePredictorType(kind);  // the echo names what was served
  const auto trajectories = trajectoriesOf(data, data_format, persons);
  // The group start velocity's neighbours: everyone in the files, or the trajectories given.
  std::optional<predictor::NeighbourIndex> neighbours;
  if (pred->options().group_radius_m > 0.0)
    neighbours.emplace(isFileList(data) && persons != "all"
                           ? trajectoriesOf(data, data_format, "all")
                           : trajectories);
  predictor::RunContext ctx;
  ctx.predictor = kind;
  // As lhmp predict: the map of the mod predictor, or the one a mixture forecaster reads.
  reads_map = reads_map || kind == "mod";
  ctx.map_path = map && reads_map ? map->path : "";
  ctx.map_type = map && reads_map ? map->map->typeName() : "";
  if (!occupancy.is_none() &&
      (py::isinstance<py::str>(occupancy) || py::hasattr(occupancy, "__fspath__")))
    ctx.occupancy_path = pathArg(occupancy, "occupancy");
  if (isFileList(data)) ctx.data_files = fileList(data);
  ctx.persons = persons;
  ctx.config_path = config.is_none()                   ? ""
                    : py::isinstance<py::dict>(config) ? "<config dict>"
                                                       : pathArg(config, "config");
  ctx.seed = seed;
  ctx.threads = resolveThreads(threads);
  std::string json;
  {
    py::gil_scoped_release release;
    const auto res =
        predictor::evaluatePredictor(*pred, trajectories, cfg.evaluation, seed, threads, false, {},
                                     neighbours ? &*neighbours : nullptr);
    predictor::requireScored(res, cfg);
    json = predictor::summaryJson(res, cfg, ctx);
  }
  return parseJson(json);
}

std::vector<viz::PathPiece> pieces(const planner::PlanResult& r) {
  std::vector<viz::PathPiece> out;
  for (const auto& p : r.pieces) out.push_back({p.x0, p.y0, p.x1, p.y1, p.against});
  if (out.empty())
    for (std::size_t i = 0; i + 1 < r.path.size(); ++i)
      out.push_back({r.path[i].x_m, r.path[i].y_m, r.path[i + 1].x_m, r.path[i + 1].y_m, -1});
  return out;
}

planner::Pose2 pose(const std::vector<double>& v, const char* name) {
  if (v.size() != 2 && v.size() != 3)
    throw InvalidArgument(std::string(name) + " takes (x, y) or (x, y, yaw)");
  return {v[0], v[1], v.size() == 3 ? v[2] : 0.0};
}

py::dict plan(const std::shared_ptr<MapHandle>& map, const py::object& occupancy,
              const std::vector<double>& start, const std::vector<double>& goal, double time_s,
              const py::object& config_arg, std::optional<double> w_c,
              std::optional<std::uint32_t> seed, std::optional<unsigned> iterations,
              std::optional<int> threads, double resolution, const std::vector<double>& origin,
              const py::object& png_arg, const py::object& people_data,
              const std::string& data_format, const std::string& people_persons,
              const py::object& predictor_config_arg) {
  const std::optional<std::string> config = optionalPathArg(config_arg, "config");
  const std::optional<std::string> png = optionalPathArg(png_arg, "png");
  std::optional<std::string> predictor_config =
      optionalPathArg(predictor_config_arg, "predictor_config");
  if (config) requireInputFile(*config, "config");
  if (predictor_config) requireInputFile(*predictor_config, "predictor_config");
  if (png) {
    std::vector<NamedPath> inputs;
    if (map && !map->path.empty()) inputs.push_back({"map", map->path});
    if (py::isinstance<py::str>(occupancy) || py::hasattr(occupancy, "__fspath__"))
      addOccupancyPaths(inputs, "occupancy", pathArg(occupancy, "occupancy"));
    if (config) inputs.push_back({"config", *config});
    if (predictor_config) inputs.push_back({"predictor_config", *predictor_config});
    addInputPaths(inputs, "people", people_data);
    checkOutputs({{"png", *png}}, inputs);
  }
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  planner::PlannerOptions opt =
      config ? planner::loadPlannerOptions(*config) : planner::PlannerOptions{};
  if (w_c) opt.w_c = *w_c;
  if (seed) opt.seed = *seed;
  if (iterations) opt.iterations = *iterations;
  if (threads) checkThreads(*threads);
  if (threads) opt.threads = *threads;
  opt.validate();
  const auto occ = occupancyOf(occupancy, resolution, origin);
  if (!occ) throw InvalidArgument("plan needs an occupancy map");
  planner::PlanRequest req;
  req.start = pose(start, "start");
  req.goal = pose(goal, "goal");
  req.time_s = time_s;
  // People (issue #36): the same selection, prediction and field as `lhmp plan --people`.
  std::vector<Trajectory> people_tracks;
  const bool with_people = !people_data.is_none();
  if (with_people) {
    if (!map) throw InvalidArgument("plan: people needs a map (the predictor uses the same map)");
    people_tracks = trajectoriesOf(people_data, data_format, people_persons);
    if (!predictor_config) {
      // As lhmp plan --people: the default predictor config is read from the current folder.
      const std::string fallback = "configs/atc/lhmp.yaml";
      std::error_code ec;
      if (!std::filesystem::is_regular_file(fallback, ec))
        throw IoError("people without predictor_config reads the default " + fallback +
                      " in the current folder, which is not there: does not exist (give "
                      "predictor_config)");
      predictor_config = fallback;
    }
  }
  planner::PlanResult r;
  people::PeopleAtTime present;
  people::PeoplePrediction prediction;
  {
    py::gil_scoped_release release;
    const planner::FlowPlanner fp(*occ, map ? map->map : nullptr, opt);
    if (with_people) {
      const auto cfg = predictor::loadPredictConfig(*predictor_config);
      const occupancy::OccupancyMap* raw = occ.get();
      const predictor::MoDPredictor pred(map->map,
                                         people::makePredictorOptions(cfg.predictor, opt.people),
                                         [raw](double x, double y) { return raw->isFree(x, y); });
      present = people::peopleAt(people_tracks, time_s, cfg.evaluation.observe_points);
      prediction = people::predictPeople(pred, present.observed, time_s, opt.people,
                                         cfg.evaluation.observe_points);
      req.people = prediction.field;
    }
    r = fp.plan(req);
    if (png) {
      viz::PlanFigure f;
      f.occupancy = occ.get();
      f.map = fp.flowCost() ? &fp.flowCost()->map() : nullptr;
      f.time_s = req.time_s;
      f.paths = {viz::awarePathStyle("w_c=" + std::to_string(opt.effectiveWc()), pieces(r))};
      f.start_x_m = req.start.x_m, f.start_y_m = req.start.y_m;
      f.goal_x_m = req.goal.x_m, f.goal_y_m = req.goal.y_m;
      f.title = "lhmp.plan";
      viz::drawPlanFigure(f, *png);
    }
  }
  Array path({static_cast<py::ssize_t>(r.path.size()), py::ssize_t{3}});
  for (std::size_t i = 0; i < r.path.size(); ++i) {
    path.mutable_data()[3 * i] = r.path[i].x_m;
    path.mutable_data()[3 * i + 1] = r.path[i].y_m;
    path.mutable_data()[3 * i + 2] = r.path[i].yaw_rad;
  }
  py::dict d;
  d["path"] = path;
  d["solved"] = r.solved;
  d["status"] = r.status;
  d["length_m"] = r.length_m;
  d["mod_cost"] = r.mod_cost;
  d["total_cost"] = r.total_cost;
  d["against_flow_fraction"] = r.against_flow_fraction;
  d["all_states_free"] = r.all_states_free;
  d["iterations"] = r.iterations;
  d["time_s"] = r.time_s;
  d["people_cost"] = r.people_cost;
  if (with_people) {
    std::vector<std::int64_t> ids;
    for (const auto& tr : present.observed) ids.push_back(tr.person_id);
    d["people_present"] = ids;
    d["predict_s"] = prediction.predict_s;
  }
  return d;
}

}  // namespace

void bindTasks(py::module_& m) {
  py::class_<TrainOutcome>(m, "TrainResult", "The outcome of train_nemo")
      .def_readonly("map", &TrainOutcome::map, "The trained map (best-validation parameters)")
      .def_readonly("status", &TrainOutcome::status)
      .def_readonly("message", &TrainOutcome::message)
      .def_readonly("epochs_completed", &TrainOutcome::epochs_completed)
      .def_readonly("best_epoch", &TrainOutcome::best_epoch)
      .def_readonly("best_validation_nll", &TrainOutcome::best_validation_nll)
      .def_readonly("seconds", &TrainOutcome::seconds)
      .def_readonly("train_samples", &TrainOutcome::train_samples)
      .def_readonly("validation_samples", &TrainOutcome::validation_samples)
      .def_readonly("history", &TrainOutcome::history, "One dict per epoch")
      .def_readonly("derived", &TrainOutcome::derived,
                    "Without a config: the settings derived from the data")
      .def_readonly("config_yaml", &TrainOutcome::config_yaml, "The effective config");

  m.def("train_nemo", &trainNemo, py::arg("data"), py::arg("config") = py::none(),
        py::arg("out") = py::none(), py::arg("epochs") = py::none(), py::arg("seed") = py::none(),
        py::arg("threads") = py::none(), py::arg("checkpoint") = py::none(),
        py::arg("resume") = false, py::arg("data_format") = "atc",
        "Trains a NeMo map as `lhmp train`. data: recording file(s), a read_recordings dict, a "
        "samples dict or an (N, 6) array; config: a NeMo YAML path, a dict of the same keys, or "
        "None (derived from the data); out: model file to write. Returns a TrainResult");
  m.def("build_map", &buildMap, py::arg("type"), py::arg("data"), py::arg("out"),
        py::arg("config") = py::none(), py::arg("threads") = 0, py::arg("data_format") = "atc",
        py::arg("radius") = 1.0,
        "Builds a classical map as `lhmp build` (type cliff, online-cliff or stef; config None: "
        "one static CLiFF-map with the defaults), writes it to out and returns it loaded");
  m.def("predict", &predict, py::arg("map"), py::arg("observed"), py::arg("config") = py::none(),
        py::arg("seed") = 42, py::arg("predictor") = py::none(), py::arg("occupancy") = py::none(),
        py::arg("forecaster") = py::none(),
        "Predicts from an observed track (M, 5: t, x, y, speed, heading). predictor: mod "
        "(default), cvm, forecaster (the default with forecaster=: a Forecaster or a model "
        "path; it reads the last evaluation.observe_points points, and a mixture needs the map it "
        "was trained with) or pool; without it the config's predictor.type, and without "
        "forecaster= the config's forecaster.model. Returns a dict: start, times (S,), rollouts "
        "(k, S, 2; NaN after a "
        "stop), log_density (k, S), lengths, stopped, most_likely, point (S, 2: the configured "
        "point prediction)");
  m.def("eval_predictor", &evalPredictor, py::arg("map"), py::arg("data"),
        py::arg("config") = py::none(), py::arg("predictor") = py::none(), py::arg("seed") = 42,
        py::arg("threads") = 0, py::arg("occupancy") = py::none(), py::arg("data_format") = "atc",
        py::arg("persons") = "all", py::arg("forecaster") = py::none(),
        "ADE/FDE per horizon as `lhmp predict`: returns its summary JSON as a dict. predictor: "
        "mod (default), cvm, forecaster (the default with forecaster=, as `lhmp predict "
        "--predictor forecaster --forecaster F`) or pool; without it the config's "
        "predictor.type, and without forecaster= the config's forecaster.model. With "
        "predictor.group_radius_m > 0 the "
        "neighbours are everyone in the files (any persons), or the trajectories given as they "
        "are");
  m.def("plan", &plan, py::arg("map"), py::arg("occupancy"), py::arg("start"), py::arg("goal"),
        py::arg("time") = 0.0, py::arg("config") = py::none(), py::arg("w_c") = py::none(),
        py::arg("seed") = py::none(), py::arg("iterations") = py::none(),
        py::arg("threads") = py::none(), py::arg("resolution") = 0.05,
        py::arg("origin") = std::vector<double>{0.0, 0.0}, py::arg("png") = py::none(),
        py::arg("people") = py::none(), py::arg("data_format") = "atc",
        py::arg("people_persons") = "all", py::arg("predictor_config") = py::none(),
        "Flow-aware planning as `lhmp plan`. occupancy: a map_server YAML path or a uint8 image "
        "(row 0 at the top; map_server thresholds) with resolution [m/px] and origin (x, y) of "
        "its lower-left corner. people: recordings (files, a read_recordings dict or a list of "
        "tracks) of the people around, predicted at `time` as `lhmp plan --people` "
        "(predictor_config: default configs/atc/lhmp.yaml). Returns a dict with path (P, 3: x, "
        "y, yaw) and the metrics (people_cost, people_present, predict_s with people)");
}

}  // namespace lhmp::python
