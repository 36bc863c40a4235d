// lhmp predict: long-term prediction on test trajectories with the MoD-sampling predictor or the
// constant-velocity floor, scored by ADE/FDE per horizon (docs/predictor.md).

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "ForecasterCommand.hpp"
#include "Progress.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/AtomicFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/Predictor.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"
#include "lhmp/predictor/Report.hpp"

namespace lhmp::app {
namespace {

struct PredictArgs {
  std::optional<std::string> predictor;       // unset: the config's predictor.type (default mod)
  std::vector<std::string> forecaster_paths;  // --predictor forecaster | pool (several: ensemble)
  MapArgs map;
  DataArgs data;
  RunArgs run;
  std::string occupancy_path;
  std::string config_path;
  std::string json_path;
  std::string csv_path;
  std::string per_trajectory_path;
  std::string png_path;
  int png_trajectories = 25;
  std::optional<double> png_horizon_s;     // unset: the last horizon
  std::optional<int> png_window;           // unset: png_trajectories spread over the list
  bool png_modes = false;                  // the mixture's modes instead of draws and regions
  std::optional<double> start_stride_s;    // unset: evaluation.start_stride_s of the config
  std::vector<std::string> context_files;  // more neighbours for the group start velocity
};

void run(const PredictArgs& a) {
  if (a.predictor && *a.predictor != "mod" && *a.predictor != "cvm" &&
      *a.predictor != "forecaster" && *a.predictor != "pool")
    throw InvalidArgument("--predictor = '" + *a.predictor +
                          "'; known: mod, cvm, forecaster, pool");
  if (a.predictor && !a.forecaster_paths.empty() && *a.predictor != "forecaster" &&
      *a.predictor != "pool")
    throw InvalidArgument(
        "--forecaster is read by --predictor forecaster only (or --predictor pool)");
  if (a.predictor && *a.predictor == "mod" && a.map.path.empty())
    throw InvalidArgument("--predictor mod needs --map");
  if (a.png_modes && a.png_path.empty()) throw InvalidArgument("--png-modes needs --png");
  // The picture's other options, and a map for the constant velocity, were ignored silently.
  if (a.png_path.empty() && (a.png_horizon_s || a.png_window || a.png_trajectories != 25))
    throw InvalidArgument(std::string(a.png_horizon_s ? "--png-horizon"
                                      : a.png_window  ? "--png-window"
                                                      : "--png-trajectories") +
                          " shapes the picture of --png, which is not given");
  if (a.predictor && *a.predictor == "cvm" && !a.map.path.empty())
    throw InvalidArgument("--map: --predictor cvm reads no map (the constant velocity)");
  const auto t0 = std::chrono::steady_clock::now();
  Dataset data = a.data.load();
  predictor::PredictConfig cfg;
  if (a.config_path.empty()) {
    // No config: the protocol from the recording's rate (docs/predictor.md, "Without a config").
    const predictor::DerivedProtocol proto = predictor::deriveProtocol(data.trajectories);
    info() << "predict: no --config; derived from the data:\n";
    for (const auto& line : proto.choices) info() << "predict:   " << line << "\n";
    cfg = proto.config;
    // The derived geometric median is the sampler's point rule; the forecaster serves its own
    // point forecast (point_prediction: model), as before configs could name another.
    if (a.predictor == "forecaster")
      cfg.evaluation.point_prediction = predictor::PointPrediction::kModel;
    if (proto.resample_step_s > 0.0)
      data.trajectories = predictor::resampleTrajectories(data.trajectories, proto.resample_step_s);
  } else {
    cfg = predictor::loadPredictConfig(a.config_path);
    if (cfg.evaluation.resample_to_step) {
      const double m = predictor::medianStepS(data.trajectories);
      if (std::abs(m / cfg.predictor.dt_s - 1.0) > 0.1) {
        info() << "predict: the recording's median step " << m
               << " s is more than 10 % off predictor.dt_s = " << cfg.predictor.dt_s
               << " s: resampled to it (evaluation.resample_to_step)\n";
        data.trajectories = predictor::resampleTrajectories(data.trajectories, cfg.predictor.dt_s);
      }
    }
  }
  if (a.start_stride_s) cfg.evaluation.start_stride_s = *a.start_stride_s;
  // --predictor overrides the config's predictor.type.
  const std::string type = a.predictor ? *a.predictor : predictor::toString(cfg.type);
  if (!a.predictor) {
    const std::string why = "predictor.type = '" + type + "'";
    if (!a.forecaster_paths.empty() && type != "forecaster" && type != "pool")
      throw InvalidArgument(
          "--forecaster is read by --predictor forecaster only (or --predictor pool); the config "
          "sets " +
          why);
    if (type == "mod" && a.map.path.empty())
      throw InvalidArgument("--predictor mod needs --map" + (cfg.sets("predictor.type")
                                                                 ? " (" + cfg.where(why) + why + ")"
                                                                 : std::string()));
  }
  if (a.png_modes && type != "forecaster")
    throw InvalidArgument(
        "--png-modes: only --predictor forecaster (a mixture model) gives modes; "
        "the predictor is " +
        type);
  std::optional<occupancy::OccupancyMap> occ;
  if (!a.occupancy_path.empty()) occ = occupancy::OccupancyMap::load(a.occupancy_path);
  std::shared_ptr<const MapOfDynamics> map;
  std::unique_ptr<predictor::Predictor> pred;
  predictor::FreeSpaceFn is_free;
  if (occ) {
    const occupancy::OccupancyMap* o = &*occ;
    is_free = [o](double x, double y) { return o->isFree(x, y); };
  }
  if (type == "forecaster") {
    pred = makeForecasterPredictor(a.forecaster_paths, cfg, a.map, map);  // ForecasterCommand.cpp
  } else if (type == "pool") {
    pred = makePoolPredictor(a.forecaster_paths, cfg, a.map, is_free, map);  // the same file
  } else if (type == "mod") {
    map = a.map.load();
    predictor::checkMinCoverage(*map, cfg.predictor, a.map.path);
    pred = std::make_unique<predictor::MoDPredictor>(map, cfg.predictor, is_free);
  } else {
    pred = std::make_unique<predictor::ConstantVelocityPredictor>(cfg.cvm.apply(cfg.predictor),
                                                                  is_free, cfg.cvm);
  }
  // The group start velocity looks at everyone in the recording, not only the evaluated persons.
  std::optional<predictor::NeighbourIndex> neighbours;
  if (!a.context_files.empty() && !(pred->options().group_radius_m > 0.0))
    throw InvalidArgument(
        "--context-data is only read by the group start velocity (predictor.group_radius_m > 0), " +
        std::string(type == "cvm" ? "which --predictor cvm never uses"
                                  : "which the config " + a.config_path + " leaves off"));
  if (pred->options().group_radius_m > 0.0) {
    if (a.data.persons == "all" && a.context_files.empty()) {
      neighbours.emplace(data.trajectories);  // the evaluated persons are everyone already
    } else {
      DataArgs everyone = a.data;
      everyone.persons = "all";
      everyone.files.insert(everyone.files.end(), a.context_files.begin(), a.context_files.end());
      neighbours.emplace(everyone.load().trajectories);
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  info() << "predict: " << data.trajectories.size() << " trajectories, predictor " << type
         << (map ? ", map " + a.map.path + " (" + map->typeName() + ")" : "") << "\n";
  ProgressReporter progress("predict: trajectories", "trajectories");
  const bool keep = !a.csv_path.empty() || !a.png_path.empty();
  const auto res = predictor::evaluatePredictor(*pred, data.trajectories, cfg.evaluation,
                                                a.run.seed, a.run.threads, keep, std::ref(progress),
                                                neighbours ? &*neighbours : nullptr);
  predictor::requireScored(res, cfg);

  cfg.type = predictor::parsePredictorType(type);  // the echo names what was served
  predictor::RunContext ctx;
  ctx.predictor = type;
  ctx.map_path = map ? a.map.path : "";
  ctx.map_type = map ? map->typeName() : "";
  ctx.occupancy_path = a.occupancy_path;
  ctx.data_files = a.data.files;
  ctx.persons = a.data.persons;
  ctx.bounds = a.data.bounds;
  ctx.config_path = a.config_path.empty() ? "(derived from the data)" : a.config_path;
  ctx.seed = a.run.seed;
  ctx.threads = resolveThreads(a.run.threads);
  ctx.load_s = std::chrono::duration<double>(t1 - t0).count();
  // All outputs or none (a full disk on the CSV must not leave a new JSON beside old CSVs).
  OutputBatch outputs;
  writeJson(a.json_path, predictor::summaryJson(res, cfg, ctx));
  if (!a.csv_path.empty()) io::writeFileAtomically(a.csv_path, predictor::rolloutsCsv(res, cfg));
  if (!a.per_trajectory_path.empty())
    io::writeFileAtomically(a.per_trajectory_path, predictor::perTrajectoryCsv(res, cfg));
  if (!a.png_path.empty() && !res.trajectories.empty())
    predictor::writePredictionPng(
        a.png_path, res, data.trajectories, cfg, occ ? &*occ : nullptr, type,
        static_cast<std::size_t>(a.png_trajectories), a.png_horizon_s,
        a.png_window ? std::optional<std::size_t>(static_cast<std::size_t>(*a.png_window))
                     : std::nullopt,
        a.png_modes);
  outputs.commit();
  predictor::printSummary(std::cout, res, cfg);
  std::cout << "wrote " << a.json_path << "\n";
}

struct PlotArgs {
  std::vector<std::string> json_paths;
  std::vector<std::string> labels;
  std::string metric = "ade";
  std::string png_path;
  std::string title;
};

// Curves of ADE or FDE (most-likely rollout) over the horizon, one per `lhmp predict` JSON.
void plot(const PlotArgs& a) {
  try {
    predictor::horizonMetricKey(a.metric);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("--") + e.what());
  }
  predictor::writeHorizonPlot(a.json_paths, a.labels, a.metric, a.title, a.png_path);
  std::cout << "wrote " << a.png_path << "\n";
}

}  // namespace

void addPredictCommand(CLI::App& app) {
  auto args = std::make_shared<PredictArgs>();
  auto* cmd = app.add_subcommand(
      "predict", "Long-term prediction (MoD sampling or constant velocity), ADE/FDE per horizon");
  cmd->footer(
      "Example:\n  lhmp predict --predictor mod \\\n"
      "    --map $LHMP_DATA_DIR/atc/mods/cliff_map_20121024_full_day.csv \\\n"
      "    --data $LHMP_DATA_DIR/atc/trajectories_20121024_1hz/*_test.csv.gz \\\n"
      "    --config configs/atc/lhmp.yaml --json out/predict_cliff.json --png out/predict.png");
  cmd->add_option("--predictor", args->predictor,
                  "mod: sample the map (the default, unless the config sets predictor.type) | "
                  "cvm | forecaster (--forecaster F.lhmpf) | pool: forecaster.pool_share of the "
                  "rollouts from the forecaster, the rest from the sampler (overrides the "
                  "config's predictor.type)");
  cmd->add_option("--forecaster", args->forecaster_paths,
                  "Model file of lhmp train-forecaster (--predictor forecaster or pool; "
                  "overrides the config's forecaster.model); given several times (forecaster "
                  "only): their equal-weight ensemble, the mean of their point forecasts")
      ->take_all();
  args->map.add(*cmd, /*required=*/false);
  args->data.add(*cmd);
  args->run.add(*cmd);
  cmd->add_option("--occupancy", args->occupancy_path,
                  "ROS map_server YAML: steps into obstacles are redrawn; also the --png backdrop");
  cmd->add_option("--config", args->config_path,
                  "Predictor YAML config (configs/*/lhmp.yaml, or from lhmp calibrate); without "
                  "it the step, observation and horizons follow the recording's median time step "
                  "(about 1 Hz: 4 points, 1 s, 10-60 s; about 2.5 Hz: 8 points, 0.4 s, 4.8 and "
                  "12 s; other rates: the nearer, resampled), each choice printed");
  outputFile(cmd->add_option("--json", args->json_path, "Summary JSON output"))->required();
  outputFile(cmd->add_option(
      "--csv", args->csv_path,
      "Every rollout point: person_id, trajectory_index, rollout, step, t_s, x_m, y_m, "
      "log_density, executed_log_density, most_likely (at the last horizon)"));
  outputFile(cmd->add_option(
      "--per-trajectory", args->per_trajectory_path,
      "Per trajectory and horizon: person_id, trajectory_index, horizon_s, covered, "
      "ade, fde, ade_min_k, fde_min_k, most_likely, kde_nll, kde_degenerate, kde_in_50, "
      "kde_in_90 (for paired comparisons)"));
  outputFile(cmd->add_option(
      "--png", args->png_path,
      "Picture of observed, true and predicted trajectories (on --occupancy if given)"));
  addChecked(*cmd, "--png-trajectories", args->png_trajectories,
             "How many trajectories the picture shows (default 25, spread over the list)",
             Rule::atLeast(1));
  addChecked(*cmd, "--png-horizon", args->png_horizon_s,
             "The picture's horizon [s], one of evaluation.horizons_s (default the last): truth, "
             "rollouts and KDE regions up to it",
             Rule::positive());
  addChecked(*cmd, "--png-window", args->png_window,
             "Show this window alone (its trajectory_index in --per-trajectory) instead of "
             "--png-trajectories spread over the list",
             Rule::nonNegative());
  cmd->add_flag(
      "--png-modes", args->png_modes,
      "The picture shows the mixture forecaster's modes instead of its draws and KDE "
      "regions: each mode's mean path (width by its weight pi, labelled), its 50 % "
      "region (circle of 1.177 sigma; Laplace: |dx|+|dy| = 1.678 b) at 1/6, 1/2 and all "
      "of the horizon, the point forecast, observed window and truth, cropped to the "
      "shown windows (best with --png-window; --predictor forecaster with a mixture model "
      "only)");
  addChecked(*cmd, "--start-stride", args->start_stride_s,
             "Predict a window every S seconds along each trajectory, not once from its start "
             "(overrides evaluation.start_stride_s; 0: once)",
             Rule::nonNegative());
  cmd->add_option("--context-data", args->context_files,
                  "More recordings (same --data-format) whose people count as neighbours of the "
                  "group start velocity only, e.g. the training split of the same hours; sgan "
                  "files are scenes of their own")
      ->check(CLI::ExistingFile);
  cmd->callback([args] { run(*args); });

  auto pargs = std::make_shared<PlotArgs>();
  auto* pc = app.add_subcommand("predict-plot",
                                "Plot ADE or FDE over the horizon from `lhmp predict` JSON files");
  pc->footer(
      "Example:\n  lhmp predict-plot --json out/cvm.json out/cliff.json --labels CVM CLiFF \\\n"
      "    --metric ade --png out/ade_curves.png");
  pc->add_option("--json", pargs->json_paths, "lhmp predict JSON files")->required();
  pc->add_option("--labels", pargs->labels, "One legend label per --json (default: the paths)");
  pc->add_option("--metric", pargs->metric,
                 "ade (default) | fde | min_ade | min_fde | kde_nll | kde_coverage_50 | "
                 "kde_coverage_90 (calibration: the share of truths inside the KDE's 50 / 90 % "
                 "region, with the calibrated level drawn)");
  pc->add_option("--title", pargs->title, "Picture title");
  outputFile(pc->add_option("--png", pargs->png_path, "Output PNG"))->required();
  pc->callback([pargs] { plot(*pargs); });
}

}  // namespace lhmp::app
