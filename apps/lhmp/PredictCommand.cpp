// lhmp predict: long-term prediction on test trajectories with the MoD-sampling predictor or the
// constant-velocity floor, scored by ADE/FDE per horizon (docs/predictor.md).

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <variant>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "Progress.hpp"
#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/Predictor.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"
#include "lhmp/viz/Canvas.hpp"

namespace lhmp::app {
namespace {

struct PredictArgs {
  std::string predictor = "mod";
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
};

// The effective config echoed into the JSON result: every key of the config's field list.
nlohmann::json configJson(const predictor::PredictConfig& c) {
  nlohmann::json j = nlohmann::json::object();
  predictor::PredictConfig::fields().visit(
      c, [&](const std::vector<std::string>& path, const io::ConfigValue& value) {
        nlohmann::json* slot = &j;
        for (const auto& key : path) slot = &(*slot)[key];
        std::visit([&](const auto& v) { *slot = v; }, value);
      });
  return j;
}

// Per horizon: ADE and FDE of every point prediction (the configured one is ade_mean / fde_mean).
nlohmann::json byPoint(const predictor::HorizonMetrics& h) {
  nlohmann::json o = nlohmann::json::object();
  for (std::size_t j = 0; j < predictor::kNumPointPredictions; ++j)
    o[predictor::toString(predictor::allPointPredictions()[j])] = {{"ade_mean", h.ade_by_point[j]},
                                                                   {"fde_mean", h.fde_by_point[j]}};
  return o;
}

void writeCsv(const std::string& path, const predictor::EvaluationRun& run, int last_horizon,
              predictor::PointPrediction point) {
  std::string csv =
      "person_id,trajectory_index,rollout,step,t_s,x_m,y_m,log_density,executed_log_density,"
      "most_likely\n";
  for (const auto& r : run.trajectories) {
    if (!r.prediction) continue;
    const std::size_t ml = r.horizons.back().covered
                               ? r.horizons.back().most_likely
                               : predictor::pointPrediction(*r.prediction, last_horizon, point)
                                     .rollout.value_or(predictor::kNoRollout);
    const auto& rs = r.prediction->rollouts;
    for (std::size_t k = 0; k < rs.size(); ++k)
      for (std::size_t i = 0; i < rs[k].points.size(); ++i) {
        const auto& p = rs[k].points[i];
        csv += std::to_string(r.person_id) + "," + std::to_string(r.trajectory_index) + "," +
               std::to_string(k) + "," + std::to_string(i + 1) + "," + io::formatDouble(p.t_s) +
               "," + io::formatDouble(p.x_m) + "," + io::formatDouble(p.y_m) + "," +
               (std::isfinite(p.log_density) ? io::formatDouble(p.log_density) : "") + "," +
               (std::isfinite(p.executed_log_density) ? io::formatDouble(p.executed_log_density)
                                                      : "") +
               "," + (k == ml ? "1" : "0") + "\n";
      }
  }
  io::writeFileAtomically(path, csv);
}

void writePerTrajectory(const std::string& path, const predictor::EvaluationRun& run,
                        const std::vector<double>& horizons_s) {
  std::string csv =
      "person_id,trajectory_index,horizon_s,covered,ade,fde,ade_min_k,fde_min_k,most_likely,"
      "kde_nll\n";
  for (const auto& r : run.trajectories)
    for (std::size_t h = 0; h < horizons_s.size(); ++h) {
      const auto& s = r.horizons[h];
      csv += std::to_string(r.person_id) + "," + std::to_string(r.trajectory_index) + "," +
             io::formatDouble(horizons_s[h]) + "," + (s.covered ? "1" : "0") + ",";
      if (s.covered)
        csv += io::formatDouble(s.most_likely_error.ade_m) + "," +
               io::formatDouble(s.most_likely_error.fde_m) + "," + io::formatDouble(s.ade_min_k_m) +
               "," + io::formatDouble(s.fde_min_k_m) + "," +
               (s.most_likely == predictor::kNoRollout ? "" : std::to_string(s.most_likely)) + "," +
               io::formatDouble(s.kde_nll);
      else
        csv += ",,,,,,";
      csv += "\n";
    }
  io::writeFileAtomically(path, csv);
}

void writePng(const PredictArgs& a, const predictor::EvaluationRun& run,
              const std::vector<Trajectory>& trajectories, const predictor::PredictConfig& cfg,
              const occupancy::OccupancyMap* occ) {
  const int obs = cfg.evaluation.observe_points;
  const int last_n =
      static_cast<int>(std::lround(cfg.evaluation.horizons_s.back() / cfg.predictor.dt_s));
  const std::size_t shown =
      std::min<std::size_t>(run.trajectories.size(), static_cast<std::size_t>(a.png_trajectories));
  // Spread the shown trajectories over the list rather than taking the first ones (one hour).
  std::vector<std::size_t> pick;
  for (std::size_t i = 0; i < shown; ++i) pick.push_back(i * run.trajectories.size() / shown);
  viz::CanvasOptions co;
  std::unique_ptr<viz::Canvas> canvas;
  if (occ) {
    canvas = std::make_unique<viz::Canvas>(viz::Canvas::overOccupancy(*occ, co));
  } else {
    viz::WorldRect w{INFINITY, -INFINITY, INFINITY, -INFINITY};
    auto grow = [&](double x, double y) {
      w.x_min = std::min(w.x_min, x);
      w.x_max = std::max(w.x_max, x);
      w.y_min = std::min(w.y_min, y);
      w.y_max = std::max(w.y_max, y);
    };
    for (const std::size_t u : pick) {
      const auto& r = run.trajectories[u];
      for (const auto& p : trajectories[r.trajectory_index].points) grow(p.x_m, p.y_m);
      for (const auto& ro : r.prediction->rollouts)
        for (const auto& p : ro.points) grow(p.x_m, p.y_m);
    }
    if (!(w.x_min < w.x_max)) w = {0, 1, 0, 1};
    w.x_min -= 2;
    w.x_max += 2;
    w.y_min -= 2;
    w.y_max += 2;
    const double longest = std::max(w.x_max - w.x_min, w.y_max - w.y_min);
    co.px_per_m = std::clamp(2000.0 / longest, 1.0, 200.0);
    canvas = std::make_unique<viz::Canvas>(w, co);
  }
  for (const std::size_t u : pick) {
    const auto& r = run.trajectories[u];
    const auto& pts = trajectories[r.trajectory_index].points;
    std::vector<cv::Point2d> observed, truth;
    for (int i = 0; i < obs; ++i) observed.emplace_back(pts[i].x_m, pts[i].y_m);
    for (std::size_t i = obs - 1;
         i < pts.size() && pts[i].t_s <= r.start.t_s + cfg.evaluation.horizons_s.back() + 1e-9; ++i)
      truth.emplace_back(pts[i].x_m, pts[i].y_m);
    const auto point =
        predictor::pointPrediction(*r.prediction, last_n, cfg.evaluation.point_prediction);
    const std::size_t ml = point.rollout.value_or(predictor::kNoRollout);
    const auto& rs = r.prediction->rollouts;
    for (std::size_t k = 0; k < rs.size(); ++k) {
      if (k == ml) continue;
      std::vector<cv::Point2d> line{{r.start.x_m, r.start.y_m}};
      for (const auto& p : rs[k].points) line.emplace_back(p.x_m, p.y_m);
      canvas->polyline(line, viz::Color{150, 190, 230}, 1);
    }
    std::vector<cv::Point2d> best{{r.start.x_m, r.start.y_m}};
    for (const auto& p : point.positions) best.emplace_back(p.x(), p.y());
    canvas->polyline(truth, viz::Color::green(), 2);
    canvas->polyline(best, viz::Color::red(), 2);
    canvas->polyline(observed, viz::Color::black(), 3);
    canvas->marker(r.start.x_m, r.start.y_m, viz::Color::black(), 3);
  }
  canvas->title("lhmp predict (" + a.predictor + "): " + std::to_string(shown) + " of " +
                std::to_string(run.trajectories.size()) + " trajectories, " +
                io::formatDouble(cfg.evaluation.horizons_s.back()) + " s");
  canvas->axes();
  canvas->legend(
      {{"observed", viz::Color::black()},
       {"ground truth", viz::Color::green()},
       {"point prediction (" + predictor::toString(cfg.evaluation.point_prediction) + ")",
        viz::Color::red()},
       {"other rollouts", viz::Color{150, 190, 230}}});
  canvas->savePng(a.png_path);
}

void run(const PredictArgs& a) {
  if (a.predictor != "mod" && a.predictor != "cvm")
    throw InvalidArgument("--predictor = '" + a.predictor + "'; known: mod, cvm");
  if (a.predictor == "mod" && a.map.path.empty())
    throw InvalidArgument("--predictor mod needs --map");
  const auto t0 = std::chrono::steady_clock::now();
  const auto cfg = predictor::loadPredictConfig(a.config_path);
  std::optional<occupancy::OccupancyMap> occ;
  if (!a.occupancy_path.empty()) occ = occupancy::OccupancyMap::load(a.occupancy_path);
  std::shared_ptr<const MapOfDynamics> map;
  std::unique_ptr<predictor::Predictor> pred;
  predictor::FreeSpaceFn is_free;
  if (occ) {
    const occupancy::OccupancyMap* o = &*occ;
    is_free = [o](double x, double y) { return o->isFree(x, y); };
  }
  if (a.predictor == "mod") {
    map = a.map.load();
    pred = std::make_unique<predictor::MoDPredictor>(map, cfg.predictor, is_free);
  } else {
    pred = std::make_unique<predictor::ConstantVelocityPredictor>(cfg.cvm.apply(cfg.predictor),
                                                                  is_free, cfg.cvm);
  }
  const Dataset data = a.data.load();
  const auto t1 = std::chrono::steady_clock::now();
  info() << "predict: " << data.trajectories.size() << " trajectories, predictor " << a.predictor
         << (map ? ", map " + a.map.path + " (" + map->typeName() + ")" : "") << "\n";
  ProgressReporter progress("predict: trajectories", "trajectories");
  const bool keep = !a.csv_path.empty() || !a.png_path.empty();
  const auto res =
      predictor::evaluatePredictor(*pred, data.trajectories, cfg.evaluation, a.run.seed,
                                   a.run.threads, keep, std::ref(progress));

  nlohmann::json j;
  nlohmann::json hs = nlohmann::json::array();
  for (const auto& h : res.horizons)
    hs.push_back({{"horizon_s", h.horizon_s},
                  {"n", h.n},
                  {"ade_mean", h.ade_mean},
                  {"ade_std", h.ade_std},
                  {"fde_mean", h.fde_mean},
                  {"fde_std", h.fde_std},
                  {"ade_min_k", h.ade_min_k},
                  {"fde_min_k", h.fde_min_k},
                  {"ade_min_k_std", h.ade_min_k_std},
                  {"fde_min_k_std", h.fde_min_k_std},
                  {"ade_avg_k", h.ade_avg_k},
                  {"fde_avg_k", h.fde_avg_k},
                  {"kde_nll_mean", h.kde_nll_mean},
                  {"kde_nll_std", h.kde_nll_std},
                  {"by_point_prediction", byPoint(h)},
                  {"truncated", h.truncated},
                  {"scored_rollouts", h.scored_rollouts}});
  j["horizons"] = hs;
  j["point_prediction"] = predictor::toString(cfg.evaluation.point_prediction);
  j["predictor"] = a.predictor;
  j["map"] = map ? nlohmann::json(a.map.path) : nlohmann::json(nullptr);
  j["map_type"] = map ? nlohmann::json(map->typeName()) : nlohmann::json(nullptr);
  j["occupancy"] =
      a.occupancy_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.occupancy_path);
  j["data"] = a.data.files;
  j["persons"] = a.data.persons;
  if (!a.data.bounds.empty()) j["bounds"] = a.data.bounds;
  j["config_file"] = a.config_path;
  j["config"] = configJson(cfg);
  j["seed"] = a.run.seed;
  j["threads"] = resolveThreads(a.run.threads);
  j["trajectories"] = res.input_trajectories;
  j["evaluated"] = res.trajectories.size();
  j["skipped_short"] = res.skipped_short;
  j["skipped_idle"] = res.skipped_idle;
  j["rollouts"] = res.rollouts;
  j["rollout_points"] = res.rollout_points;
  j["stopped_rollouts"] = res.stopped_rollouts;
  j["unsampled_points"] = res.unsampled_points;
  j["load_s"] = std::chrono::duration<double>(t1 - t0).count();
  j["predict_s"] = res.seconds;
  j["rollouts_per_s"] = res.seconds > 0 ? res.rollouts / res.seconds : 0.0;
  j["std_note"] =
      "population std over trajectories; min_k: ADE and FDE each minimised over rollouts";
  writeJson(a.json_path, j.dump(2));
  const int last_n =
      static_cast<int>(std::lround(cfg.evaluation.horizons_s.back() / cfg.predictor.dt_s));
  if (!a.csv_path.empty()) writeCsv(a.csv_path, res, last_n, cfg.evaluation.point_prediction);
  if (!a.per_trajectory_path.empty())
    writePerTrajectory(a.per_trajectory_path, res, cfg.evaluation.horizons_s);
  if (!a.png_path.empty() && !res.trajectories.empty())
    writePng(a, res, data.trajectories, cfg, occ ? &*occ : nullptr);

  std::cout << std::fixed << std::setprecision(3);
  std::cout << "evaluated " << res.trajectories.size() << " of " << res.input_trajectories
            << " trajectories (" << res.skipped_short << " too short, " << res.skipped_idle
            << " idle), " << res.rollouts << " rollouts in " << res.seconds << " s\n";
  std::cout << "point prediction: " << predictor::toString(cfg.evaluation.point_prediction) << "\n";
  std::cout << "horizon_s      n   ADE              FDE              minADE   minFDE   "
               "avgADE   avgFDE   KDE-NLL\n";
  for (const auto& h : res.horizons)
    std::cout << std::setw(9) << h.horizon_s << std::setw(7) << h.n << "   " << h.ade_mean << " ± "
              << h.ade_std << "   " << h.fde_mean << " ± " << h.fde_std << "   " << h.ade_min_k
              << "   " << h.fde_min_k << "   " << h.ade_avg_k << "   " << h.fde_avg_k << "   "
              << h.kde_nll_mean << "\n";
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
  if (a.metric != "ade" && a.metric != "fde")
    throw InvalidArgument("--metric = '" + a.metric + "'; known: ade, fde");
  if (!a.labels.empty() && a.labels.size() != a.json_paths.size())
    throw InvalidArgument("--labels: " + std::to_string(a.labels.size()) + " labels for " +
                          std::to_string(a.json_paths.size()) + " --json files");
  struct Curve {
    std::string label;
    std::vector<cv::Point2d> points;
  };
  std::vector<Curve> curves;
  double x_max = 0.0, y_max = 0.0;
  const std::string key = a.metric + "_mean";
  for (std::size_t i = 0; i < a.json_paths.size(); ++i) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(io::readWholeFile(a.json_paths[i]));
    } catch (const nlohmann::json::exception& e) {
      throw ParseError(a.json_paths[i] + ": " + e.what());
    }
    if (!j.contains("horizons") || !j["horizons"].is_array())
      throw ParseError(a.json_paths[i] + ": no \"horizons\" array (not an lhmp predict JSON)");
    Curve c;
    c.label = a.labels.empty() ? a.json_paths[i] : a.labels[i];
    c.points.emplace_back(0.0, 0.0);
    for (const auto& h : j["horizons"]) {
      if (!h.contains("horizon_s") || !h.contains(key))
        throw ParseError(a.json_paths[i] + ": a horizon lacks horizon_s or " + key);
      const double x = h["horizon_s"].get<double>(), y = h[key].get<double>();
      c.points.emplace_back(x, y);
      x_max = std::max(x_max, x);
      y_max = std::max(y_max, y);
    }
    curves.push_back(std::move(c));
  }
  if (curves.empty()) throw InvalidArgument("predict-plot needs at least one --json");
  // Room on the right for the legend, so it does not hide the long-horizon end of the curves.
  viz::WorldRect w{0.0, x_max * 1.45, 0.0, std::max(1.0, y_max * 1.1)};
  viz::CanvasOptions co;
  co.px_per_m = 900.0 / (w.x_max - w.x_min);  // "metres" here are seconds and metres of error
  co.margin_right_px = 40;
  viz::Canvas canvas(w, co);
  std::vector<viz::LegendEntry> legend;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    const auto color = viz::paletteColor(i);
    canvas.polyline(curves[i].points, color, 2);
    for (std::size_t p = 1; p < curves[i].points.size(); ++p)
      canvas.marker(curves[i].points[p].x, curves[i].points[p].y, color, 3);
    legend.push_back({curves[i].label, color});
  }
  canvas.title(a.title.empty() ? (a.metric == "ade" ? "ADE" : "FDE") +
                                     std::string(" of the most likely rollout over the horizon")
                               : a.title);
  canvas.axes(0.0, "horizon [s]", a.metric == "ade" ? "ADE [m]" : "FDE [m]");
  canvas.legend(legend);
  canvas.savePng(a.png_path);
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
  cmd->add_option("--predictor", args->predictor, "mod (default): sample the map | cvm");
  args->map.add(*cmd, /*required=*/false);
  args->data.add(*cmd);
  args->run.add(*cmd);
  cmd->add_option("--occupancy", args->occupancy_path,
                  "ROS map_server YAML: steps into obstacles are redrawn; also the --png backdrop");
  cmd->add_option("--config", args->config_path, "Predictor YAML config (configs/*/lhmp.yaml)")
      ->required();
  cmd->add_option("--json", args->json_path, "Summary JSON output")->required();
  cmd->add_option("--csv", args->csv_path,
                  "Every rollout point: person_id, trajectory_index, rollout, step, t_s, x_m, y_m, "
                  "log_density, most_likely (at the last horizon)");
  cmd->add_option("--per-trajectory", args->per_trajectory_path,
                  "Per trajectory and horizon: person_id, trajectory_index, horizon_s, covered, "
                  "ade, fde, ade_min_k, fde_min_k, most_likely (for paired comparisons)");
  cmd->add_option("--png", args->png_path,
                  "Picture of observed, true and predicted trajectories (on --occupancy if given)");
  addChecked(*cmd, "--png-trajectories", args->png_trajectories,
             "How many trajectories the picture shows (default 25, spread over the list)",
             Rule::atLeast(1));
  cmd->callback([args] { run(*args); });

  auto pargs = std::make_shared<PlotArgs>();
  auto* pc = app.add_subcommand("predict-plot",
                                "Plot ADE or FDE over the horizon from `lhmp predict` JSON files");
  pc->footer(
      "Example:\n  lhmp predict-plot --json out/cvm.json out/cliff.json --labels CVM CLiFF \\\n"
      "    --metric ade --png out/ade_curves.png");
  pc->add_option("--json", pargs->json_paths, "lhmp predict JSON files")->required();
  pc->add_option("--labels", pargs->labels, "One legend label per --json (default: the paths)");
  pc->add_option("--metric", pargs->metric, "ade (default) | fde");
  pc->add_option("--title", pargs->title, "Picture title");
  pc->add_option("--png", pargs->png_path, "Output PNG")->required();
  pc->callback([pargs] { plot(*pargs); });
}

}  // namespace lhmp::app
