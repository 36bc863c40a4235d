// lhmp.train_forecaster, lhmp.load_forecaster and lhmp.Forecaster (docs/python.md): the library
// calls behind `lhmp train-forecaster`, and the forecaster of `lhmp predict --predictor
// forecaster` for lhmp.predict and lhmp.eval_predictor (makeForecaster). The refusals are the
// CLI's, with the Python argument names. Training releases the GIL.

#include <array>
#include <memory>
#include <optional>
#include <sstream>

#include "Common.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Validate.hpp"
#include "lhmp/predictor/Forecaster.hpp"
#include "lhmp/predictor/ForecasterEnsemble.hpp"
#include "lhmp/predictor/Predictor.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"

namespace lhmp::python {
namespace {

/// What a Python `Forecaster` holds: the model (const, shared by every predictor made from it)
/// and the file it was read from or written to ("" for none).
struct ForecasterHandle {
  std::shared_ptr<const predictor::ForecasterModel> model;
  std::string path;
};

std::string reprOf(const ForecasterHandle& f) {
  const auto& h = f.model->header;
  std::ostringstream s;
  s << "<lhmp.Forecaster kind=" << h.kind << " dt=" << formatNumber(h.dt_s)
    << " s observe_points=" << h.observe_points
    << " horizon=" << formatNumber(h.dt_s * h.horizon_steps) << " s (" << h.horizon_steps
    << " steps)";
  if (h.mixture()) {
    s << " modes=" << h.modes;
    if (h.laplace()) s << " density=laplace";
    if (h.correlated()) s << " density=correlated";
    if (h.point_head) s << " point_head";
    if (h.flow_path()) s << " map_path=flow";
    if (h.map_zero)
      s << " map=zero (ablation)";
    else
      s << " map=" << h.map_type << " hash=" << h.map_hash;
  } else {
    s << " map=none";
  }
  if (h.heading_frame()) s << " frame=heading";
  if (h.cv_target()) s << " target=cv";
  if (!h.position_input()) s << " position=none";
  s << " params=" << f.model->params.size();
  if (!f.path.empty()) s << " path='" << f.path << "'";
  s << ">";
  return s.str();
}

std::shared_ptr<ForecasterHandle> loadForecasterFile(const std::string& path, const char* name) {
  requireInputFile(path, name);
  auto f = std::make_shared<ForecasterHandle>();
  f->path = path;
  py::gil_scoped_release release;
  f->model = std::make_shared<const predictor::ForecasterModel>(predictor::loadForecaster(path));
  return f;
}

/// A map argument: a Map (its file is what the model's content hash is of) or a path.
std::shared_ptr<MapHandle> mapOf(const py::object& o, const char* name, double radius) {
  if (o.is_none()) return nullptr;
  if (py::isinstance<MapHandle>(o)) return o.cast<std::shared_ptr<MapHandle>>();
  if (!py::isinstance<py::str>(o) && !py::hasattr(o, "__fspath__"))
    throw InvalidArgument(std::string(name) + ": a Map (lhmp.load_map) or a map path expected");
  auto h = std::make_shared<MapHandle>();
  h->path = pathArg(o, name);
  h->radius_m = radius;
  io::MapLoadOptions lo;
  lo.radius_m = radius;
  py::gil_scoped_release release;
  h->map = io::loadMap(h->path, "", lo);
  return h;
}

/// The file behind a map handle; a map made in memory has none, and the model needs its hash.
const std::string& mapFile(const MapHandle& m, const char* name) {
  if (m.path.empty())
    throw InvalidArgument(std::string(name) +
                          ": a map made in memory has no file; the forecaster stores the content "
                          "hash of its map file (give a map written with out= or loaded with "
                          "lhmp.load_map)");
  return m.path;
}

struct ForecasterTrainOutcome {
  std::shared_ptr<ForecasterHandle> forecaster;
  py::list history;                  // {epoch, loss, seconds} per epoch
  std::vector<std::string> derived;  // the settings derived from the data, as the CLI prints them
};

ForecasterTrainOutcome trainForecaster(
    const py::object& data, const py::object& out_arg, const std::optional<std::string>& kind_arg,
    const py::object& map_arg, const std::optional<std::vector<py::object>>& fold_maps, int modes,
    const std::optional<std::vector<double>>& map_times, bool zero_map, const py::object& config,
    const std::optional<std::vector<double>>& scale_bounds, std::optional<int> epochs,
    std::uint64_t seed, int threads, int window_stride, const py::object& checkpoint_arg,
    bool resume, const std::string& data_format, const std::string& persons, double radius,
    bool mode_anchors, const std::optional<std::string>& density, std::optional<bool> point_head,
    const std::optional<std::string>& map_path, const std::optional<std::string>& frame,
    std::optional<int> min_steps, const std::optional<std::string>& lr_schedule,
    std::optional<int> hidden_layers, std::optional<double> weight_decay,
    std::optional<double> point_head_weight, const std::optional<std::string>& target,
    const std::optional<std::string>& position) {
  // The CLI's checks, in its order and with its messages (the argument names of Python).
  const std::optional<std::string> out = optionalPathArg(out_arg, "out");
  const std::optional<std::string> checkpoint = optionalPathArg(checkpoint_arg, "checkpoint");
  const std::string kind = kind_arg.value_or("mixture");
  if (kind != "mlp" && kind != "mixture")
    throw InvalidArgument("kind = '" + kind + "'; known: mlp, mixture");
  if (density) {
    predictor::parseForecasterDensity(*density, "density");
    if (kind == "mlp")
      throw InvalidArgument("density: the map-free MLP (kind = 'mlp') has no mode density");
  }
  if (map_path) {
    predictor::checkMapPath(*map_path, "map_path");
    if (kind == "mlp")
      throw InvalidArgument("map_path: the map-free MLP (kind = 'mlp') reads no map");
  }
  if (frame) predictor::checkForecasterFrame(*frame, "frame");
  if (target) predictor::checkForecasterTarget(*target, "target");
  if (position) predictor::checkForecasterPosition(*position, "position");
  const bool with_map = !map_arg.is_none();
  if (kind == "mlp" && (with_map || fold_maps || zero_map))
    throw InvalidArgument(
        "kind = 'mlp' is the map-free baseline: it takes no map, fold_maps or zero_map_inputs");
  if (kind == "mixture" && !with_map && !zero_map)
    throw InvalidArgument(
        "the map-conditioned forecaster needs map= (or zero_map_inputs=True for the ablation; "
        "kind='mlp' for the map-free baseline)");
  if (point_head && kind == "mlp")
    throw InvalidArgument("point_head: the map-free MLP (kind = 'mlp') is a point forecaster");
  if (zero_map && (with_map || fold_maps))
    throw InvalidArgument("zero_map_inputs reads no map: drop map and fold_maps");
  if (fold_maps && fold_maps->size() != 2)
    throw InvalidArgument(
        "fold_maps: two maps (built without the even-id and without the odd-id persons); got " +
        std::to_string(fold_maps->size()));
  validate::check("modes", modes, Rule::closed(1, 64));
  if (map_times)
    for (const double t : *map_times) validate::check("map_times", t, Rule::closed(0, 1e6));
  if (epochs) validate::check("epochs", *epochs, Rule::closed(1, 1 << 20));
  if (min_steps) validate::check("min_steps", *min_steps, Rule::closed(0, 1 << 24));
  if (lr_schedule) predictor::checkLrSchedule(*lr_schedule, "lr_schedule");
  if (hidden_layers) validate::check("hidden_layers", *hidden_layers, Rule::closed(0, 16));
  if (weight_decay) validate::check("weight_decay", *weight_decay, Rule::closed(0, 1e3));
  if (point_head_weight)
    validate::check("point_head_weight", *point_head_weight, Rule::closed(1e-6, 1e6));
  validate::check("threads", threads, Rule::closed(0, 1024));
  validate::check("window_stride", window_stride, Rule::closed(1, 1 << 20));
  validate::check("radius", radius, Rule::positive());
  if (resume && !out && !checkpoint)
    throw InvalidArgument("resume: needs checkpoint= (or out=, whose OUT.ckpt it reads)");
  {
    // The map and fold maps are inputs too (out = the map's file replaced it with the model).
    std::vector<NamedPath> maps_read;
    const auto addMap = [&](const py::object& m, const char* name) {
      if (py::isinstance<MapHandle>(m)) {
        const auto h = m.cast<std::shared_ptr<MapHandle>>();
        if (!h->path.empty()) maps_read.push_back({name, h->path});
      } else {
        addInputPaths(maps_read, name, m);
      }
    };
    addMap(map_arg, "map");
    for (std::size_t f = 0; fold_maps && f < fold_maps->size(); ++f)
      addMap((*fold_maps)[f], ("fold_maps[" + std::to_string(f) + "]").c_str());
    checkTrainingOutputs(data, config, out, checkpoint, maps_read);  // before the training
  }
  const std::vector<Trajectory> trajectories = trajectoriesOf(data, data_format, persons);
  ForecasterTrainOutcome o;
  predictor::ForecasterHeader h;
  h.kind = kind;
  if (frame) h.frame = *frame;
  if (target) h.target = *target;
  if (position) h.position = *position;
  if (!config.is_none()) {
    const auto cfg = predictConfigOf(config);
    predictor::forecasterGridFromConfig(cfg, h);
  } else {
    const double med = predictor::deriveForecasterGrid(trajectories, h, "data");
    o.derived.push_back("dt_s = " + formatNumber(h.dt_s) + " (median step " + formatNumber(med) +
                        " s)");
    o.derived.push_back("observe_points = " + std::to_string(h.observe_points));
    o.derived.push_back("horizon_s = " + formatNumber(h.dt_s * h.horizon_steps));
  }
  if (scale_bounds) {
    const auto& b = *scale_bounds;
    if (b.size() != 4 || !(b[1] > b[0]) || !(b[3] > b[2]))
      throw InvalidArgument(
          "scale_bounds: 4 values x_min x_max y_min y_max with x_min < x_max, y_min < y_max");
    h.bounds = Bounds{b[0], b[1], b[2], b[3]};
  } else {
    h.bounds = predictor::trajectoryExtent(trajectories, "data", "scale_bounds");
    o.derived.push_back("position scaling from the data's extent [" + formatNumber(h.bounds.x_min) +
                        ", " + formatNumber(h.bounds.x_max) + "] x [" +
                        formatNumber(h.bounds.y_min) + ", " + formatNumber(h.bounds.y_max) + "]");
  }
  predictor::ForecasterMaps maps;
  if (h.mixture()) {
    h.modes = modes;
    h.map_times_s = map_times ? *map_times : predictor::defaultMapTimes(h);
    h.map_zero = zero_map;
    h.density = density.value_or("gaussian");
    h.point_head = point_head.value_or(true);
    h.map_path = map_path.value_or("cv");
    if (!zero_map) {
      const auto m = mapOf(map_arg, "map", radius);
      maps.map = m->map;
      h.map_type = m->map->typeName();
      h.map_hash = predictor::fileContentHash(mapFile(*m, "map"));
      if (h.map_type == "discrete" || h.map_type == "sequence") h.map_radius_m = m->radius_m;
      for (std::size_t f = 0; fold_maps && f < 2; ++f)
        maps.fold[f] = mapOf((*fold_maps)[f], "fold_maps", radius)->map;
    }
  }
  predictor::ForecasterTraining t;
  if (epochs) t.epochs = *epochs;
  if (min_steps) t.min_steps = *min_steps;
  if (lr_schedule) t.lr_schedule = *lr_schedule;
  if (hidden_layers) t.hidden_layers = *hidden_layers;
  if (weight_decay) t.weight_decay = *weight_decay;
  if (point_head_weight) {
    if (!h.point_head)
      throw InvalidArgument("point_head_weight: the model has no point head (" +
                            std::string(h.mixture() ? "point_head=False" : "kind = 'mlp'") + ")");
    t.point_head_weight = *point_head_weight;
  }
  t.seed = seed;
  t.threads = threads;
  t.window_stride_steps = window_stride;
  if (!mode_anchors && !h.mixture())
    throw InvalidArgument("mode_anchors: the MLP (kind = 'mlp') has no modes");
  t.mode_anchors = mode_anchors;
  predictor::ForecasterCheckpoint ck;
  ck.path = checkpoint ? *checkpoint : (out ? *out + ".ckpt" : "");
  ck.resume = resume;
  std::vector<std::array<double, 3>> epochs_seen;
  predictor::ForecasterModel model;
  {
    py::gil_scoped_release release;
    model = predictor::trainForecaster(
        h, trajectories, t, ck,
        [&epochs_seen](int e, int, double loss, double s) {
          epochs_seen.push_back({static_cast<double>(e), loss, s});
          throwIfInterrupted();  // Ctrl-C stops after this epoch
        },
        &maps);
    if (out) predictor::saveForecaster(model, *out);
  }
  for (const auto& e : epochs_seen) {
    py::dict d;
    d["epoch"] = static_cast<int>(e[0]);
    d["loss"] = e[1];
    d["seconds"] = e[2];
    o.history.append(d);
  }
  o.forecaster = std::make_shared<ForecasterHandle>();
  o.forecaster->model = std::make_shared<const predictor::ForecasterModel>(std::move(model));
  o.forecaster->path = out.value_or("");
  return o;
}

py::dict headerDict(const predictor::ForecasterHeader& h) {
  py::dict d;
  d["kind"] = h.kind;
  d["dt_s"] = h.dt_s;
  d["observe_points"] = h.observe_points;
  d["horizon_steps"] = h.horizon_steps;
  d["bounds"] = std::vector<double>{h.bounds.x_min, h.bounds.x_max, h.bounds.y_min, h.bounds.y_max};
  d["time_mode"] = h.time_mode;
  d["widths"] = h.widths;
  d["map_type"] = h.map_type;
  d["map_hash"] = h.map_hash;
  d["modes"] = h.modes;
  d["map_times_s"] = h.map_times_s;
  d["map_zero"] = h.map_zero;
  d["density"] = h.density;
  d["point_head"] = h.point_head;
  d["map_path"] = h.map_path;
  d["frame"] = h.frame;
  d["target"] = h.target;
  d["position"] = h.position;
  return d;
}

}  // namespace

namespace {

// in_ensemble: a member that reads no map ignores the given map (the ensemble refuses it only when
// no member reads it, as lhmp predict does).
std::unique_ptr<predictor::ForecasterPredictor> makeOneForecaster(
    const py::object& forecaster, const std::shared_ptr<MapHandle>& map,
    predictor::PredictConfig& cfg, bool& reads_map, bool in_ensemble = false) {
  std::shared_ptr<ForecasterHandle> f;
  if (py::isinstance<ForecasterHandle>(forecaster))
    f = forecaster.cast<std::shared_ptr<ForecasterHandle>>();
  else if (py::isinstance<py::str>(forecaster) || py::hasattr(forecaster, "__fspath__"))
    f = loadForecasterFile(pathArg(forecaster, "forecaster"), "forecaster");
  else
    throw InvalidArgument(
        "forecaster: a Forecaster (lhmp.load_forecaster) or a model path expected");
  const auto& h = f->model->header;
  const std::string name = f->path.empty() ? std::string("the forecaster") : f->path;
  try {  // the message names the config file and line, as lhmp predict's
    predictor::checkForecasterConfig(h, cfg.predictor.dt_s, cfg.predictor.horizon_s,
                                     cfg.evaluation.observe_points, name);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(cfg.where(e.what()) + e.what());
  }
  const bool needs_map = h.mixture() && !h.map_zero;
  if (!needs_map && map && !in_ensemble)
    throw InvalidArgument("map: the forecaster " + name + " reads no map (" +
                          (h.mixture() ? "map inputs set to zero" : "the map-free MLP") +
                          "); give map=None");
  std::shared_ptr<const MapOfDynamics> m;
  if (needs_map) {
    if (!map)
      throw InvalidArgument("predictor = 'forecaster': " + name + " was trained with a " +
                            h.map_type + " map (content hash " + h.map_hash + "); give it as map");
    const std::string& file = mapFile(*map, "map");
    // A discrete map answers with its lookup radius: the one the model was trained with.
    if ((h.map_type == "discrete" || h.map_type == "sequence") &&
        std::abs(map->radius_m - h.map_radius_m) > 1e-12 * h.map_radius_m)
      throw InvalidArgument("map: loaded with radius " + formatNumber(map->radius_m) +
                            " m; must be the model's " + formatNumber(h.map_radius_m) +
                            " m, the lookup radius " + name +
                            " was trained with (lhmp.load_map(path, radius=...))");
    const std::string hash = predictor::fileContentHash(file);
    if (cfg.forecaster.map_check == predictor::ForecasterMapCheck::kType) {
      // forecaster.map_check type (a config of lhmp calibrate): any map of the model's type.
      if (map->map->typeName() != h.map_type)
        throw InvalidArgument("map = " + file + "; must be a " + h.map_type +
                              " map, the type the forecaster " + name +
                              " was trained with (forecaster.map_check = type); it is a " +
                              map->map->typeName() + " map");
    } else if (hash != h.map_hash) {
      throw InvalidArgument("map = " + file +
                            "; must be the map the forecaster was trained with (content hash " +
                            hash + ", the model's " + h.map_hash + ")");
    }
    m = map->map;
  }
  reads_map = needs_map;
  // As lhmp predict: no group start velocity, no shrinkage toward constant velocity; the mixture's
  // point forecast is its most likely mode unless the config names
  // another rule (forecasterPointPrediction).
  cfg.predictor.group_radius_m = 0.0;
  cfg.evaluation.cvm_blend_time_s = 0.0;
  cfg.evaluation.point_prediction =
      predictor::forecasterPointPrediction(h, cfg.evaluation.point_prediction);
  return std::make_unique<predictor::ForecasterPredictor>(f->model, m, cfg.predictor.num_rollouts,
                                                          cfg.forecaster.spread_scale,
                                                          cfg.forecaster.spread_exponent);
}

}  // namespace

std::unique_ptr<predictor::Predictor> makeForecaster(const py::object& forecaster,
                                                     const std::shared_ptr<MapHandle>& map,
                                                     predictor::PredictConfig& cfg,
                                                     bool& reads_map) {
  if (!py::isinstance<py::list>(forecaster) && !py::isinstance<py::tuple>(forecaster))
    return makeOneForecaster(forecaster, map, cfg, reads_map);
  // A list: the members' equal-weight ensemble (lhmp predict --forecaster A --forecaster B),
  // each member checked as alone.
  const py::sequence seq = forecaster.cast<py::sequence>();
  if (seq.size() < 2)
    throw InvalidArgument("forecaster: a list needs at least 2 forecasters (an ensemble); got " +
                          std::to_string(seq.size()));
  const predictor::PredictConfig given = cfg;
  std::vector<std::shared_ptr<const predictor::ForecasterPredictor>> members;
  bool any_map = false;
  for (const py::handle item : seq) {
    cfg = given;
    bool one_reads = false;
    members.emplace_back(
        makeOneForecaster(py::reinterpret_borrow<py::object>(item), map, cfg, one_reads, true));
    any_map = any_map || one_reads;
  }
  if (map && !any_map)
    throw InvalidArgument("map: no forecaster of the ensemble reads a map; give map=None");
  reads_map = any_map;
  return std::make_unique<predictor::ForecasterEnsemble>(std::move(members));
}

void bindForecaster(py::module_& m) {
  py::class_<ForecasterHandle, std::shared_ptr<ForecasterHandle>>(
      m, "Forecaster",
      "A learned forecaster (lhmp.train_forecaster, lhmp.load_forecaster): give it to "
      "lhmp.predict or lhmp.eval_predictor as forecaster=")
      .def_property_readonly("kind", [](const ForecasterHandle& f) { return f.model->header.kind; })
      .def_property_readonly("dt", [](const ForecasterHandle& f) { return f.model->header.dt_s; })
      .def_property_readonly(
          "observe_points",
          [](const ForecasterHandle& f) { return f.model->header.observe_points; })
      .def_property_readonly(
          "horizon_steps", [](const ForecasterHandle& f) { return f.model->header.horizon_steps; })
      .def_property_readonly(
          "horizon",
          [](const ForecasterHandle& f) {
            return f.model->header.dt_s * f.model->header.horizon_steps;
          },
          "The horizon [s]")
      .def_property_readonly("map_type",
                             [](const ForecasterHandle& f) { return f.model->header.map_type; })
      .def_property_readonly("map_hash",
                             [](const ForecasterHandle& f) { return f.model->header.map_hash; })
      .def_property_readonly("modes",
                             [](const ForecasterHandle& f) { return f.model->header.modes; })
      .def_property_readonly(
          "path", [](const ForecasterHandle& f) { return f.path; },
          "The model file (\"\" for a model trained without out=)")
      .def_property_readonly(
          "header", [](const ForecasterHandle& f) { return headerDict(f.model->header); },
          "Every field of the model file's header line")
      .def_property_readonly("params",
                             [](const ForecasterHandle& f) { return f.model->params.size(); })
      .def(
          "save",
          [](ForecasterHandle& f, const py::object& path_arg) {
            const std::string path = pathArg(path_arg, "path");
            checkOutputs({{"path", path}}, {});
            {
              py::gil_scoped_release release;
              predictor::saveForecaster(*f.model, path);
            }
            f.path = path;
          },
          py::arg("path"), "Writes the model file (atomically)")
      .def("__repr__", &reprOf);

  py::class_<ForecasterTrainOutcome>(m, "ForecasterTrainResult", "The outcome of train_forecaster")
      .def_readonly("forecaster", &ForecasterTrainOutcome::forecaster)
      .def_readonly("history", &ForecasterTrainOutcome::history,
                    "One dict per epoch: epoch, loss (m for mlp, nats per step for mixture), "
                    "seconds")
      .def_readonly("derived", &ForecasterTrainOutcome::derived,
                    "The settings derived from the data (without config / scale_bounds)");

  m.def("train_forecaster", &trainForecaster, py::arg("data"), py::arg("out") = py::none(),
        py::arg("kind") = py::none(), py::arg("map") = py::none(),
        py::arg("fold_maps") = py::none(), py::arg("modes") = 6, py::arg("map_times") = py::none(),
        py::arg("zero_map_inputs") = false, py::arg("config") = py::none(),
        py::arg("scale_bounds") = py::none(), py::arg("epochs") = py::none(), py::arg("seed") = 0,
        py::arg("threads") = 0, py::arg("window_stride") = 3, py::arg("checkpoint") = py::none(),
        py::arg("resume") = false, py::arg("data_format") = "atc", py::arg("persons") = "all",
        py::arg("radius") = 1.0, py::arg("mode_anchors") = true, py::arg("density") = py::none(),
        py::arg("point_head") = py::none(), py::arg("map_path") = py::none(),
        py::arg("frame") = py::none(), py::arg("min_steps") = py::none(),
        py::arg("lr_schedule") = py::none(), py::arg("hidden_layers") = py::none(),
        py::arg("weight_decay") = py::none(), py::arg("point_head_weight") = py::none(),
        py::arg("target") = py::none(), py::arg("position") = py::none(),
        "Trains a learned forecaster as `lhmp train-forecaster` (the same model for the same "
        "settings, seed and threads). data: recording file(s), a read_recordings dict or a list "
        "of tracks; kind: 'mixture' (default, needs map: a Map loaded from its file, or a path) "
        "or 'mlp'; fold_maps: two maps for cross-fitting; config: a predict config (path or "
        "dict) whose dt, observe_points and horizon the model takes (None: derived from the "
        "data); scale_bounds: (x_min, x_max, y_min, y_max); out: model file (checkpoint: "
        "OUT.ckpt unless given); mode_anchors=False: the mixture's modes from PyTorch's "
        "initialisation only (CLI --no-mode-anchors); density: the mixture's mode density, "
        "'gaussian' (default), 'laplace' or 'correlated' (CLI --density); point_head: the "
        "mixture's auxiliary "
        "L1 point head, served as the point forecast (None: True for the mixture; False: CLI "
        "--no-point-head, the most likely mode, the models before 2026-12-24); map_path: "
        "where the mixture asks the map, 'cv' (None: the default, along the constant velocity) "
        "or 'flow' (along the map's flow, CLI --map-path); frame: 'world' (None: the default, the "
        "data's axes) or 'heading' (the steps, the map's velocities and the offsets rotated so "
        "that the last observed step points along +x, CLI --frame); min_steps: at least this many "
        "optimiser steps, more epochs where `epochs` give fewer (CLI --min-steps; None: 0, off); "
        "lr_schedule: 'constant' (None: the default) or 'cosine' (from 1e-3 down to nearly 0 "
        "by the last step, CLI --lr-schedule); hidden_layers: hidden layers of 256 (None: 2, CLI "
        "--hidden-layers); weight_decay: AdamW's decoupled decay (None: 0, CLI --weight-decay); "
        "point_head_weight: the "
        "point head's L1 weight beside the NLL (None: 1, CLI --point-head-weight); target: what "
        "the offsets are measured from, 'last' (None: the default, the last observed position) "
        "or 'cv' (the constant-velocity extrapolation of the last observed step, CLI --target); "
        "position: 'absolute' (None: the last position an input) or 'none' (held at 0: the place "
        "only through the map, CLI --position). "
        "Returns a "
        "ForecasterTrainResult");
  m.def("trajectory_seed", &predictor::trajectorySeed, py::arg("seed"), py::arg("index"),
        "The seed of trajectory `index` (its position in the window list) in lhmp predict "
        "--seed SEED and eval_predictor: predict(..., seed=trajectory_seed(S, i)) on its "
        "observed window draws its rollouts");
  m.def(
      "load_forecaster",
      [](const py::object& path) { return loadForecasterFile(pathArg(path, "path"), "path"); },
      py::arg("path"), "Reads a model file of lhmp train-forecaster (.lhmpf) as a Forecaster");
}

}  // namespace lhmp::python
