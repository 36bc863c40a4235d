// lhmp train-forecaster: trains the learned MLP forecaster (docs/forecaster.md) on recordings and
// writes its model file; `lhmp predict --predictor forecaster --forecaster F` serves it
// (makeForecasterPredictor below, called from PredictCommand.cpp).

#include "ForecasterCommand.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "Progress.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/predictor/Forecaster.hpp"
#include "lhmp/predictor/ForecasterEnsemble.hpp"
#include "lhmp/predictor/PoolPredictor.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"

namespace lhmp::app {
namespace {

struct TrainForecasterArgs {
  std::string kind;  // "": mixture with --map, else refused
  DataArgs data;
  MapArgs map;
  std::vector<std::string> fold_maps;
  int modes = kMixtureDefaultModes;
  std::vector<double> map_times_s;
  const CLI::Option* modes_option = nullptr;      // given: count() > 0
  const CLI::Option* map_times_option = nullptr;  // given: count() > 0
  bool zero_map = false;
  bool no_anchors = false;
  std::string density;                             // "": gaussian
  std::string map_path;                            // "": setMixtureDefaults' (cv)
  std::string frame;                               // "": world
  std::string target;                              // "": last
  std::string position;                            // "": absolute
  bool point_head = false, no_point_head = false;  // the mixture's default: a point head
  std::string config_path;
  std::string out;
  std::string checkpoint_path;
  double checkpoint_every_s = 10.0;
  bool resume = false;
  std::vector<double> scale_bounds;
  int epochs = -1;
  int min_steps = -1;             // -1: the default (0)
  std::string lr_schedule;        // "": constant
  int hidden_layers = -1;         // -1: the default (2)
  double weight_decay = -1;       // -1: the default (0)
  double point_head_weight = -1;  // -1: the default (kPointHeadWeight)
  std::uint64_t seed = 0;
  int threads = 0;
  int stride = 3;
};

std::string clock(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char buf[32];
  const long t = std::lround(s);
  std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
  return buf;
}

void run(const TrainForecasterArgs& a) {
  const std::string kind = a.kind.empty() ? "mixture" : a.kind;
  if (kind != "mlp" && kind != "mixture")
    throw InvalidArgument("--kind = '" + kind + "'; known: mlp, mixture");
  if (kind == "mlp" && (!a.map.path.empty() || !a.fold_maps.empty() || a.zero_map))
    throw InvalidArgument(
        "--kind mlp is the map-free baseline: it takes no --map, --fold-maps or "
        "--zero-map-inputs");
  for (const auto* o : {a.modes_option, a.map_times_option})
    if (kind == "mlp" && o && o->count() > 0)
      throw InvalidArgument(o->get_name() +
                            ": the map-free MLP (--kind mlp) has no modes and asks no map");
  if (kind == "mixture" && a.map.path.empty() && !a.zero_map)
    throw InvalidArgument(
        "the map-conditioned forecaster needs --map M (or --zero-map-inputs for "
        "the ablation; --kind mlp for the map-free baseline)");
  if (!a.density.empty()) {
    predictor::parseForecasterDensity(a.density, "--density");
    if (kind == "mlp")
      throw InvalidArgument("--density: the map-free MLP (--kind mlp) has no mode density");
  }
  if (!a.map_path.empty()) {
    predictor::checkMapPath(a.map_path, "--map-path");
    if (kind == "mlp")
      throw InvalidArgument("--map-path: the map-free MLP (--kind mlp) reads no map");
  }
  if (!a.frame.empty()) predictor::checkForecasterFrame(a.frame, "--frame");
  if (!a.target.empty()) predictor::checkForecasterTarget(a.target, "--target");
  if (!a.position.empty()) predictor::checkForecasterPosition(a.position, "--position");
  if ((a.point_head || a.no_point_head) && kind == "mlp")
    throw InvalidArgument(std::string(a.point_head ? "--point-head" : "--no-point-head") +
                          ": the map-free MLP (--kind mlp) is a point forecaster");
  if (a.point_head && a.no_point_head)
    throw InvalidArgument("--point-head and --no-point-head: give one");
  if (a.zero_map && (!a.map.path.empty() || !a.fold_maps.empty()))
    throw InvalidArgument("--zero-map-inputs reads no map: drop --map and --fold-maps");
  if (!a.fold_maps.empty() && a.fold_maps.size() != 2)
    throw InvalidArgument(
        "--fold-maps: two maps (built without the even-id and without the "
        "odd-id persons); got " +
        std::to_string(a.fold_maps.size()));
  const Dataset data = a.data.load();
  predictor::ForecasterHeader h;
  h.kind = kind;
  if (!a.frame.empty()) h.frame = a.frame;
  if (!a.target.empty()) h.target = a.target;
  if (!a.position.empty()) h.position = a.position;
  // The grid, window and horizon: from the predict config, or derived from the data.
  if (!a.config_path.empty()) {
    const auto cfg = predictor::loadPredictConfig(a.config_path);
    predictor::forecasterGridFromConfig(cfg, h);
  } else {
    // The protocol `lhmp predict` derives without a config (predictor::deriveProtocol), so that
    // the no-config model and the no-config predict agree.
    const double med = predictor::deriveForecasterGrid(
        data.trajectories, h, "--data", " in " + std::to_string(a.data.files.size()) + " file(s)");
    info() << "train-forecaster: no --config; derived from the data: dt_s = "
           << formatNumber(h.dt_s) << " (median step " << formatNumber(med)
           << " s; the protocol of lhmp predict without a config), "
           << "observe_points = " << h.observe_points
           << ", horizon_s = " << formatNumber(h.dt_s * h.horizon_steps) << "\n";
  }
  if (!a.scale_bounds.empty()) {
    if (a.scale_bounds.size() != 4 || !(a.scale_bounds[1] > a.scale_bounds[0]) ||
        !(a.scale_bounds[3] > a.scale_bounds[2]))
      throw InvalidArgument(
          "--scale-bounds: 4 values x_min x_max y_min y_max with x_min < x_max, "
          "y_min < y_max");
    h.bounds = Bounds{a.scale_bounds[0], a.scale_bounds[1], a.scale_bounds[2], a.scale_bounds[3]};
  } else if (!a.data.bounds.empty()) {
    h.bounds = Bounds{a.data.bounds[0], a.data.bounds[1], a.data.bounds[2], a.data.bounds[3]};
  } else {
    const Bounds b = predictor::trajectoryExtent(data.trajectories, "--data", "--scale-bounds");
    h.bounds = b;
    info() << "train-forecaster: position scaling from the data's extent [" << formatNumber(b.x_min)
           << ", " << formatNumber(b.x_max) << "] x [" << formatNumber(b.y_min) << ", "
           << formatNumber(b.y_max) << "]\n";
  }
  predictor::ForecasterMaps maps;
  if (h.mixture()) {
    setMixtureDefaults(h);
    h.modes = a.modes;
    if (!a.map_times_s.empty()) h.map_times_s = a.map_times_s;
    h.map_zero = a.zero_map;
    if (!a.density.empty()) h.density = a.density;
    if (!a.map_path.empty()) h.map_path = a.map_path;
    if (a.no_point_head) h.point_head = false;
    if (!a.zero_map) {
      maps.map = a.map.load();
      h.map_type = maps.map->typeName();
      if (h.map_type == "discrete" || h.map_type == "sequence") h.map_radius_m = a.map.radius_m;
      h.map_hash = predictor::fileContentHash(a.map.path);
      for (int f = 0; f < static_cast<int>(a.fold_maps.size()); ++f) {
        MapArgs fm = a.map;
        fm.path = a.fold_maps[f];
        maps.fold[f] = fm.load();
        // The training windows' features come from the fold maps, the served ones from --map:
        // maps of another kind would teach the network answers it never gets.
        if (maps.fold[f]->typeName() != h.map_type)
          throw InvalidArgument("--fold-maps = " + fm.path + "; must be a " + h.map_type +
                                " map, the kind of --map " + a.map.path + " (it is a " +
                                maps.fold[f]->typeName() + " map)");
      }
    }
    std::string times;
    for (const double t : h.map_times_s) times += (times.empty() ? "" : ", ") + formatNumber(t);
    info() << "train-forecaster: mixture of " << h.modes << " modes"
           << (h.laplace() ? " (Laplace density)" : "")
           << (h.correlated() ? " (correlated density)" : "")
           << (h.point_head ? ", an L1 point head" : "") << "; map "
           << (a.zero_map ? std::string("inputs set to zero (ablation)")
                          : a.map.path + " (" + h.map_type + ")")
           << ", queried at the last position and along "
           << (h.flow_path() ? "the map's flow (map_path flow, with the path's offsets)"
                             : "the constant velocity")
           << " at [" << times << "] s\n";
    if (!a.zero_map)
      info() << "train-forecaster: "
             << (a.fold_maps.empty()
                     ? std::string("no --fold-maps: the training windows' map features are "
                                   "in-sample (the map saw their persons)")
                     : "cross-fitted map features: even ids from " + a.fold_maps[0] +
                           ", odd ids from " + a.fold_maps[1])
             << "\n";
  }
  predictor::ForecasterTraining t;
  if (a.epochs >= 0) t.epochs = a.epochs;
  if (a.min_steps >= 0) t.min_steps = a.min_steps;
  if (!a.lr_schedule.empty()) t.lr_schedule = a.lr_schedule;
  if (a.hidden_layers >= 0) t.hidden_layers = a.hidden_layers;
  if (a.weight_decay >= 0) t.weight_decay = a.weight_decay;
  if (a.point_head_weight >= 0) {
    if (!h.point_head)
      throw InvalidArgument("--point-head-weight: the model has no point head (" +
                            std::string(h.mixture() ? "--no-point-head" : "--kind mlp") + ")");
    t.point_head_weight = a.point_head_weight;
  }
  t.seed = a.seed;
  t.threads = a.threads;
  t.window_stride_steps = a.stride;
  if (a.no_anchors && !h.mixture())
    throw InvalidArgument("--no-mode-anchors: the MLP (--kind mlp) has no modes");
  t.mode_anchors = !a.no_anchors;
  info() << "train-forecaster: " << data.trajectories.size() << " trajectories from "
         << a.data.files.size() << " file(s); " << kind
         << (h.heading_frame() ? " (heading frame)" : "")
         << (h.cv_target() ? " (offsets from the constant velocity)" : "")
         << (h.position_input() ? "" : " (no position input)") << ", MLP " << t.hidden_layers
         << " x " << t.hidden_width << ", " << t.epochs << " epochs"
         << (t.min_steps > 0 ? " (more where fewer give under " + std::to_string(t.min_steps) +
                                   " optimiser steps)"
                             : std::string())
         << ", learning rate " << t.learning_rate
         << (t.lr_schedule == "cosine" ? " (cosine decay)" : "")
         << (t.weight_decay > 0 ? ", weight decay " + formatNumber(t.weight_decay) : std::string())
         << (t.point_head_weight != predictor::kPointHeadWeight
                 ? ", point head weight " + formatNumber(t.point_head_weight)
                 : std::string())
         << ", batch " << t.batch_size << ", seed " << t.seed << ", " << resolveThreads(t.threads)
         << " thread(s)\n";
  predictor::ForecasterCheckpoint ck;
  ck.path = a.checkpoint_path.empty() ? a.out + ".ckpt" : a.checkpoint_path;
  ck.resume = a.resume;
  ck.every_s = a.checkpoint_every_s;
  if (a.resume)
    info() << "train-forecaster: "
           << (std::filesystem::exists(ck.path)
                   ? "resuming from " + ck.path
                   : "--resume: no checkpoint at " + ck.path + "; training from the first epoch")
           << "\n";
  const auto model = predictor::trainForecaster(
      h, data.trajectories, t, ck,
      [&h](int e, int n, double loss, double s) {
        char l[32];
        std::snprintf(l, sizeof l, "%.4f", loss);
        info() << "train-forecaster: epoch " << e << "/" << n << ", loss " << l << " "
               << (h.mixture() ? "nats/step" : "m") << ", " << clock(s) << " elapsed, ETA "
               << clock(s / e * (n - e)) << "\n";
      },
      &maps);
  predictor::saveForecaster(model, a.out);
  std::cout << "wrote " << a.out << "\n";
}

}  // namespace

void setMixtureDefaults(predictor::ForecasterHeader& h) {
  h.kind = "mixture";
  h.modes = kMixtureDefaultModes;
  h.map_times_s = predictor::defaultMapTimes(h);
  h.map_zero = false;
  h.density = "gaussian";
  h.point_head = true;
  h.map_path = "cv";
}

namespace {

// The model file to serve: --forecaster, else the config's forecaster.model (resolved against
// the config's directory); a missing file is refused naming the flag or the key and its line.
std::string servedModelPath(const std::string& flag_path, const predictor::PredictConfig& cfg,
                            const std::string& type) {
  if (!flag_path.empty()) return flag_path;
  const std::string path = cfg.forecasterModelPath();
  if (path.empty()) {
    if (cfg.sets("predictor.type") && predictor::toString(cfg.type) == type) {
      const std::string m = "predictor.type = '" + type +
                            "'; needs forecaster.model (a model file of lhmp train-forecaster) "
                            "or --forecaster F.lhmpf";
      throw InvalidArgument(cfg.where(m) + m);
    }
    throw InvalidArgument("--predictor " + type +
                          " needs --forecaster F.lhmpf (or forecaster.model in --config)");
  }
  if (!std::filesystem::is_regular_file(path)) {
    const std::string m =
        "forecaster.model = '" + cfg.forecaster.model + "'; " +
        (std::filesystem::is_directory(path) ? "a directory, not a model file" : "no such file") +
        (path != cfg.forecaster.model ? " (" + path + ", relative to the config's directory)"
                                      : std::string());
    throw InvalidArgument(cfg.where(m) + m);
  }
  return path;
}

std::shared_ptr<const predictor::ForecasterModel> loadServed(const std::string& path,
                                                             const predictor::PredictConfig& cfg) {
  auto model = std::make_shared<const predictor::ForecasterModel>(predictor::loadForecaster(path));
  const auto& h = model->header;
  try {
    predictor::checkForecasterConfig(h, cfg.predictor.dt_s, cfg.predictor.horizon_s,
                                     cfg.evaluation.observe_points, path);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(cfg.where(e.what()) + e.what());
  }
  return model;
}

// The map a map-conditioned model is served with: forecaster.map_check hash (the map it was
// trained with) or type (any map of its type; a note says when the content differs).
std::shared_ptr<const MapOfDynamics> servedMap(const predictor::ForecasterHeader& h,
                                               const std::string& path,
                                               const predictor::PredictConfig& cfg,
                                               const MapArgs& map_args, const std::string& type) {
  if (map_args.path.empty())
    throw InvalidArgument("--predictor " + type + ": " + path + " was trained with a " +
                          h.map_type + " map (content hash " + h.map_hash + "); give it as --map");
  // A discrete map answers with the lookup radius the model was trained with: taken from the
  // model unless --radius is given, and then it must agree (another radius changes every answer).
  MapArgs args = map_args;
  if (h.map_type == "discrete" || h.map_type == "sequence") {
    if (!map_args.radiusGiven())
      args.radius_m = h.map_radius_m;
    else if (std::abs(map_args.radius_m - h.map_radius_m) > 1e-12 * h.map_radius_m)
      throw InvalidArgument("--radius = " + formatNumber(map_args.radius_m) +
                            "; must be the model's " + formatNumber(h.map_radius_m) +
                            " m, the lookup radius " + path +
                            " was trained with (leave it out to use it)");
  }
  const std::string hash = predictor::fileContentHash(map_args.path);
  if (cfg.forecaster.map_check == predictor::ForecasterMapCheck::kHash) {
    if (hash != h.map_hash)
      throw InvalidArgument("--map = " + map_args.path +
                            "; must be the map the forecaster was "
                            "trained with (content hash " +
                            hash + ", the model's " + h.map_hash + ")");
    return args.load();
  }
  auto map = args.load();
  if (map->typeName() != h.map_type)
    throw InvalidArgument("--map = " + map_args.path + "; must be a " + h.map_type +
                          " map, the type the forecaster " + path + " was trained with (" +
                          "forecaster.map_check = type); it is a " + map->typeName() + " map");
  if (hash != h.map_hash)
    info() << "predict: note: --map " << map_args.path << " is not the map " << path
           << " was trained with (content hash " << hash << ", the model's " << h.map_hash
           << "); forecaster.map_check = type accepts any " << h.map_type << " map\n";
  return map;
}

}  // namespace

std::unique_ptr<predictor::ForecasterPredictor> makeForecasterPredictor(
    std::shared_ptr<const predictor::ForecasterModel> model, predictor::PredictConfig& cfg,
    std::shared_ptr<const MapOfDynamics> map) {
  const auto& h = model->header;
  // The forecaster reads its own window: no group start velocity, no shrinkage toward constant
  // velocity; the mixture's point forecast is its most likely mode unless the config
  // names another rule (forecasterPointPrediction).
  cfg.predictor.group_radius_m = 0.0;
  cfg.evaluation.cvm_blend_time_s = 0.0;
  cfg.evaluation.point_prediction =
      predictor::forecasterPointPrediction(h, cfg.evaluation.point_prediction);
  return std::make_unique<predictor::ForecasterPredictor>(
      std::move(model), std::move(map), cfg.predictor.num_rollouts, cfg.forecaster.spread_scale,
      cfg.forecaster.spread_exponent);
}

std::unique_ptr<predictor::Predictor> makeForecasterPredictor(
    const std::vector<std::string>& flag_paths, predictor::PredictConfig& cfg,
    const MapArgs& map_args, std::shared_ptr<const MapOfDynamics>& map) {
  if (flag_paths.size() > 1) {  // an ensemble: every member served as alone, then combined
    std::vector<std::shared_ptr<const predictor::ForecasterPredictor>> members;
    const predictor::PredictConfig given = cfg;
    for (const std::string& one : flag_paths) {
      auto model = loadServed(one, given);
      const auto& h = model->header;
      const bool needs_map = h.mixture() && !h.map_zero;
      if (needs_map) {  // every member's own checks (and the map loaded once)
        auto m = servedMap(h, one, given, map_args, "forecaster");
        if (!map) map = std::move(m);
      }
      cfg = given;
      members.push_back(makeForecasterPredictor(std::move(model), cfg, needs_map ? map : nullptr));
    }
    if (!map && !map_args.path.empty())
      throw InvalidArgument("--map: no --forecaster of the ensemble reads a map");
    return std::make_unique<predictor::ForecasterEnsemble>(std::move(members));
  }
  const std::string path =
      servedModelPath(flag_paths.empty() ? std::string() : flag_paths.front(), cfg, "forecaster");
  auto model = loadServed(path, cfg);
  const auto& h = model->header;
  const bool needs_map = h.mixture() && !h.map_zero;
  if (!needs_map && !map_args.path.empty())
    throw InvalidArgument("--map: the forecaster " + path + " reads no map (" +
                          (h.mixture() ? "map inputs set to zero" : "the map-free MLP") + ")");
  if (needs_map) map = servedMap(h, path, cfg, map_args, "forecaster");
  return makeForecasterPredictor(std::move(model), cfg, needs_map ? map : nullptr);
}

std::unique_ptr<predictor::Predictor> makePoolPredictor(
    std::shared_ptr<const predictor::ForecasterModel> model, predictor::PredictConfig& cfg,
    std::shared_ptr<const MapOfDynamics> map, const predictor::FreeSpaceFn& is_free) {
  const auto& h = model->header;
  if (!h.mixture())
    throw InvalidArgument(
        "predictor.type = 'pool'; needs the map-conditioned mixture forecaster (the map-free "
        "MLP gives one rollout, no distribution to pool)");
  const int k = cfg.predictor.num_rollouts;
  const int kf = predictor::poolForecasterRollouts(cfg);
  // The point prediction is the forecaster's own unless forecaster.pool_point chooses the rule
  // of evaluation.point_prediction over the pooled rollouts; the sampler keeps every other
  // setting of the config.
  predictor::applyPoolPoint(cfg);
  auto forecaster = std::make_shared<const predictor::ForecasterPredictor>(
      std::move(model), h.map_zero ? nullptr : map, kf, cfg.forecaster.spread_scale,
      cfg.forecaster.spread_exponent);
  predictor::PredictorOptions so = cfg.predictor;
  so.num_rollouts = k - kf;
  predictor::checkMinCoverage(*map, so, "the pool's map");
  auto sampler = std::make_shared<const predictor::MoDPredictor>(map, so, is_free);
  return std::make_unique<predictor::PoolPredictor>(std::move(forecaster), std::move(sampler));
}

std::unique_ptr<predictor::Predictor> makePoolPredictor(const std::vector<std::string>& flag_paths,
                                                        predictor::PredictConfig& cfg,
                                                        const MapArgs& map_args,
                                                        const predictor::FreeSpaceFn& is_free,
                                                        std::shared_ptr<const MapOfDynamics>& map) {
  if (flag_paths.size() > 1)
    throw InvalidArgument("--forecaster given " + std::to_string(flag_paths.size()) +
                          " times; predictor.type = 'pool' serves one forecaster");
  const std::string flag_path = flag_paths.empty() ? std::string() : flag_paths.front();
  if (map_args.path.empty())
    throw InvalidArgument(
        "predictor.type = 'pool' needs --map (the sampler's map, and the forecaster's)");
  const std::string path = servedModelPath(flag_path, cfg, "pool");
  auto model = loadServed(path, cfg);
  const auto& h = model->header;
  if (!h.mixture())
    throw InvalidArgument(
        "predictor.type = 'pool'; needs the map-conditioned mixture forecaster, " + path +
        " is the map-free MLP (one rollout, no distribution to pool)");
  map = h.map_zero ? map_args.load() : servedMap(h, path, cfg, map_args, "pool");
  return makePoolPredictor(std::move(model), cfg, map, is_free);
}

void addForecasterCommand(CLI::App& app) {
  auto args = std::make_shared<TrainForecasterArgs>();
  auto* cmd = app.add_subcommand(
      "train-forecaster",
      "Train a learned forecaster on recordings: map-conditioned (--map) or the map-free MLP");
  cmd->footer(
      "Example:\n  lhmp train-forecaster --kind mlp \\\n"
      "    --data $LHMP_DATA_DIR/atc/trajectories_20121024_1hz/*_train.csv.gz \\\n"
      "    --config configs/atc/lhmp.yaml --scale-bounds -60 80 -40 20 --out out/mlp.lhmpf");
  cmd->add_option("--kind", args->kind,
                  "mixture (default, needs --map): the map-conditioned mixture of modes | mlp: "
                  "the map-free MLP baseline")
      ->each([](const std::string& v) {  // '' too: refused, not read as the default
        if (v != "mlp" && v != "mixture")
          throw InvalidArgument("--kind = '" + v + "'; known: mlp, mixture");
      });
  args->data.add(*cmd);
  args->map.add(*cmd, /*required=*/false);
  cmd->add_option("--fold-maps", args->fold_maps,
                  "Cross-fitting: two maps of the --map's kind, the first built without the "
                  "even-id persons (--persons train --person-modulus 2), the second without the "
                  "odd-id ones (--persons test --person-modulus 2); each answers the training "
                  "windows of the persons it never saw")
      ->expected(2)
      ->check(CLI::ExistingFile);
  args->modes_option = addChecked(
      *cmd, "--modes", args->modes,
      "Mixture: trajectory modes K (default 6; 3 before 2026-12-24, evening)", Rule::closed(1, 64));
  args->map_times_option =
      addChecked(*cmd, "--map-times", args->map_times_s,
                 "Mixture: times τ [s] along the constant velocity where the map is asked "
                 "(default: horizon × 0, 1/12, 1/6, 1/3, 2/3)",
                 Rule::closed(0, 1e6));
  cmd->add_flag("--zero-map-inputs", args->zero_map,
                "Mixture: the map inputs set to zero (the ablation; no map read)");
  cmd->add_flag("--no-mode-anchors", args->no_anchors,
                "Mixture: start the modes from PyTorch's initialisation only, not on k-means "
                "anchors of the training futures (the models before 2026-12-24)");
  cmd->add_option("--density", args->density,
                  "Mixture: the modes' density, gaussian (default) | laplace (two 1-D Laplace "
                  "densities of one scale per step: an L1-like fit, robust to heavy tails) | "
                  "correlated (Gaussian steps plus a learned per-step loading on one latent offset "
                  "shared by a draw's steps: coherent draws; one step's spread sqrt(b^2 + s^2))")
      ->each([](const std::string& v) { predictor::parseForecasterDensity(v, "--density"); });
  cmd->add_option("--map-path", args->map_path,
                  "Mixture: where the map is asked, cv (default: along the constant velocity, "
                  "last + v tau) | flow (along the path the map's own flow leads to, the component "
                  "nearest the current velocity every grid step; adds the path's offsets to the "
                  "input)")
      ->each([](const std::string& v) { predictor::checkMapPath(v, "--map-path"); });
  cmd->add_option("--frame", args->frame,
                  "The frame of the observed steps, the map's velocities and the predicted "
                  "offsets: world (default: the data's axes) | heading (rotated so that the last "
                  "observed step points along +x; the position and the time stay absolute)")
      ->each([](const std::string& v) { predictor::checkForecasterFrame(v, "--frame"); });
  cmd->add_option("--target", args->target,
                  "What the network's offsets are measured from: last (default: the last observed "
                  "position) | cv (the constant-velocity extrapolation of the last observed step: "
                  "the network learns the deviation from it; either kind)")
      ->each([](const std::string& v) { predictor::checkForecasterTarget(v, "--target"); });
  cmd->add_option("--position", args->position,
                  "Whether the last observed position is an input: absolute (default: scaled to "
                  "[-1, 1] by --scale-bounds) | none (held at 0: the network knows the place only "
                  "through the map's answers; either kind)")
      ->each([](const std::string& v) { predictor::checkForecasterPosition(v, "--position"); });
  cmd->add_flag("--point-head", args->point_head,
                "Mixture (the default): an auxiliary point head, H offsets trained by the L1 loss "
                "beside the NLL, served as the point forecast (point_prediction: model)");
  cmd->add_flag("--no-point-head", args->no_point_head,
                "Mixture: no point head; the point forecast is the most likely mode (the models "
                "before 2026-12-24)");
  cmd->add_option("--config", args->config_path,
                  "Predict YAML config whose predictor.dt_s, predictor.horizon_s and "
                  "evaluation.observe_points the model uses (default: derived from the data)")
      ->check(CLI::ExistingFile);
  sidecarOutputs(outputFile(cmd->add_option("--out", args->out, "Model file (.lhmpf)"))->required(),
                 {suffixed("default checkpoint", ".ckpt", "--checkpoint")});
  outputFile(
      cmd->add_option("--checkpoint", args->checkpoint_path,
                      "Checkpoint: after the last epoch and at most every --checkpoint-every "
                      "seconds before it (default: OUT.ckpt)"));
  addChecked(*cmd, "--checkpoint-every", args->checkpoint_every_s,
             "Seconds of training between checkpoints before the last epoch (default 10; 0: "
             "after every epoch). The result does not depend on it",
             Rule::closed(0.0, 1e6));
  cmd->add_flag(
      "--resume", args->resume,
      "Continue from the checkpoint if it exists (same result); without one, train from the "
      "first epoch");
  cmd->add_option("--scale-bounds", args->scale_bounds,
                  "x_min x_max y_min y_max [m] scaled to [-1, 1] (default: --bounds, else the "
                  "data's extent)")
      ->expected(4);
  addChecked(*cmd, "--epochs", args->epochs, "Epochs (default 40)", Rule::closed(1, 1 << 20));
  addChecked(*cmd, "--min-steps", args->min_steps,
             "At least this many optimiser steps (mini-batches): more epochs where --epochs give "
             "fewer, for small recordings (default 0: off)",
             Rule::closed(0, 1 << 24));
  cmd->add_option("--lr-schedule", args->lr_schedule,
                  "The learning rate over the training: constant (default) | cosine (from 1e-3 "
                  "at the first optimiser step down to nearly 0 at the last)")
      ->each([](const std::string& v) { predictor::checkLrSchedule(v, "--lr-schedule"); });
  addChecked(*cmd, "--weight-decay", args->weight_decay,
             "AdamW's decoupled weight decay: every step scales the parameters by 1 - lr * W "
             "before Adam's update (default 0: plain Adam)",
             Rule::closed(0, 1e3));
  addChecked(*cmd, "--point-head-weight", args->point_head_weight,
             "Mixture: the weight of the point head's L1 loss [nats per m] beside the NLL "
             "(default 1)",
             Rule::closed(1e-6, 1e6));
  addChecked(*cmd, "--hidden-layers", args->hidden_layers,
             "Hidden layers of 256 ReLU units (default 2)", Rule::closed(0, 16));
  cmd->add_option("--seed", args->seed, "Seed (default 0)");
  addChecked(*cmd, "--threads", args->threads, "Threads (0: all cores; results depend on it)",
             Rule::closed(0, 1024));
  addChecked(*cmd, "--window-stride", args->stride,
             "A training window every this many grid steps (default 3)", Rule::closed(1, 1 << 20));
  cmd->callback([args] { run(*args); });
}

}  // namespace lhmp::app
