#include "lhmp/predictor/Report.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <variant>

#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/viz/LinePlot.hpp"
#include "lhmp/viz/PredictionFigure.hpp"

namespace lhmp::predictor {
namespace {

using Json = nlohmann::json;

Json configObject(const PredictConfig& c) {
  Json j = Json::object();
  PredictConfig::fields().visit(
      c, [&](const std::vector<std::string>& path, const io::ConfigValue& value) {
        Json* slot = &j;
        for (const auto& key : path) slot = &(*slot)[key];
        std::visit([&](const auto& v) { *slot = v; }, value);
      });
  return j;
}

// Per horizon: ADE and FDE of every point prediction (the configured one is ade_mean / fde_mean).
// A horizon no window reaches (n = 0) has no mean: null, never a 0 that reads as a perfect score.
Json mean(const HorizonMetrics& h, double v) { return h.n > 0 ? Json(v) : Json(nullptr); }

Json byPoint(const HorizonMetrics& h) {
  Json o = Json::object();
  for (std::size_t j = 0; j < kNumPointPredictions; ++j)
    o[toString(allPointPredictions()[j])] = {{"ade_mean", mean(h, h.ade_by_point[j])},
                                             {"fde_mean", mean(h, h.fde_by_point[j])}};
  return o;
}

int lastHorizonSteps(const PredictConfig& c) {
  return static_cast<int>(std::lround(c.evaluation.horizons_s.back() / c.predictor.dt_s));
}

const Prediction& keptPrediction(const TrajectoryResult& r) {
  if (!r.prediction)
    throw InvalidArgument("the run kept no predictions (evaluatePredictor keep_predictions)");
  return *r.prediction;
}

std::string number(double v) { return io::formatDouble(v); }

}  // namespace

void requireScored(const EvaluationRun& run, const PredictConfig& config) {
  if (!run.trajectories.empty()) return;
  throw InvalidArgument(
      "no window could be scored: of " + std::to_string(run.input_trajectories) +
      " trajectories, " + std::to_string(run.skipped_short) + " are too short (a window needs " +
      "evaluation.observe_points = " + std::to_string(config.evaluation.observe_points) +
      " observed points and a truth reaching the first horizon, " +
      number(config.evaluation.horizons_s.front()) + " s) and " + std::to_string(run.skipped_idle) +
      " idle; nothing is written");
}

std::string configJson(const PredictConfig& config) {
  return configObject(config).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string summaryJson(const EvaluationRun& run, const PredictConfig& config,
                        const RunContext& ctx) {
  Json hs = Json::array();
  for (const auto& h : run.horizons) {
    hs.push_back({{"horizon_s", h.horizon_s},
                  {"n", h.n},
                  {"ade_mean", mean(h, h.ade_mean)},
                  {"ade_std", mean(h, h.ade_std)},
                  {"fde_mean", mean(h, h.fde_mean)},
                  {"fde_std", mean(h, h.fde_std)},
                  {"ade_min_k", mean(h, h.ade_min_k)},
                  {"fde_min_k", mean(h, h.fde_min_k)},
                  {"ade_min_k_std", mean(h, h.ade_min_k_std)},
                  {"fde_min_k_std", mean(h, h.fde_min_k_std)},
                  {"ade_avg_k", mean(h, h.ade_avg_k)},
                  {"fde_avg_k", mean(h, h.fde_avg_k)},
                  {"kde_nll_mean", mean(h, h.kde_nll_mean)},
                  {"kde_nll_std", mean(h, h.kde_nll_std)},
                  {"kde_degenerate_fraction", mean(h, h.kde_degenerate_fraction)},
                  {"kde_coverage_50", mean(h, h.kde_coverage_50)},
                  {"kde_coverage_90", mean(h, h.kde_coverage_90)},
                  {"by_point_prediction", byPoint(h)},
                  {"truncated", h.truncated},
                  {"scored_rollouts", h.scored_rollouts}});
    // The forecaster's exact NLL (issue 40), only where the predictor has a density.
    if (std::isfinite(h.model_nll_mean)) hs.back()["model_nll_mean"] = h.model_nll_mean;
  }
  const auto orNull = [](const std::string& s) { return s.empty() ? Json(nullptr) : Json(s); };
  Json j;
  j["horizons"] = hs;
  j["point_prediction"] = toString(config.evaluation.point_prediction);
  j["cvm_blend_time_s"] = config.evaluation.cvm_blend_time_s;
  j["predictor"] = ctx.predictor;
  j["map"] = orNull(ctx.map_path);
  j["map_type"] = ctx.map_path.empty() ? Json(nullptr) : Json(ctx.map_type);
  j["occupancy"] = orNull(ctx.occupancy_path);
  j["data"] = ctx.data_files;
  j["persons"] = ctx.persons;
  if (!ctx.bounds.empty()) j["bounds"] = ctx.bounds;
  j["config_file"] = ctx.config_path;
  j["config"] = configObject(config);
  j["seed"] = ctx.seed;
  j["threads"] = ctx.threads;
  j["trajectories"] = run.input_trajectories;
  if (run.windowed) j["windows"] = run.windows.size();
  j["evaluated"] = run.trajectories.size();
  j["skipped_short"] = run.skipped_short;
  j["skipped_idle"] = run.skipped_idle;
  j["rollouts"] = run.rollouts;
  j["rollout_points"] = run.rollout_points;
  j["stopped_rollouts"] = run.stopped_rollouts;
  j["unsampled_points"] = run.unsampled_points;
  j["group_starts"] = run.group_starts;
  j["load_s"] = ctx.load_s;
  j["predict_s"] = run.seconds;
  j["rollouts_per_s"] = run.seconds > 0 ? run.rollouts / run.seconds : 0.0;
  j["std_note"] =
      "population std over trajectories; min_k: ADE and FDE each minimised over rollouts";
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string rolloutsCsv(const EvaluationRun& run, const PredictConfig& config) {
  const int last_n = lastHorizonSteps(config);
  std::string csv =
      "person_id,trajectory_index,rollout,step,t_s,x_m,y_m,log_density,executed_log_density,"
      "most_likely\n";
  for (const auto& r : run.trajectories) {
    if (!r.prediction) continue;
    const std::size_t ml =
        r.horizons.back().covered
            ? r.horizons.back().most_likely
            : pointPrediction(*r.prediction, last_n, config.evaluation, config.predictor.dt_s)
                  .rollout.value_or(kNoRollout);
    const auto& rs = r.prediction->rollouts;
    for (std::size_t k = 0; k < rs.size(); ++k)
      for (std::size_t i = 0; i < rs[k].points.size(); ++i) {
        const auto& p = rs[k].points[i];
        csv += std::to_string(r.person_id) + "," + std::to_string(r.trajectory_index) + "," +
               std::to_string(k) + "," + std::to_string(i + 1) + "," + number(p.t_s) + "," +
               number(p.x_m) + "," + number(p.y_m) + "," +
               (std::isfinite(p.log_density) ? number(p.log_density) : "") + "," +
               (std::isfinite(p.executed_log_density) ? number(p.executed_log_density) : "") + "," +
               (k == ml ? "1" : "0") + "\n";
      }
  }
  return csv;
}

std::string perTrajectoryCsv(const EvaluationRun& run, const PredictConfig& config) {
  const auto& horizons_s = config.evaluation.horizons_s;
  std::string csv =
      "person_id,trajectory_index,horizon_s,covered,ade,fde,ade_min_k,fde_min_k,most_likely,"
      "kde_nll,kde_degenerate,kde_in_50,kde_in_90\n";
  for (const auto& r : run.trajectories)
    for (std::size_t h = 0; h < horizons_s.size() && h < r.horizons.size(); ++h) {
      const auto& s = r.horizons[h];
      csv += std::to_string(r.person_id) + "," + std::to_string(r.trajectory_index) + "," +
             number(horizons_s[h]) + "," + (s.covered ? "1" : "0") + ",";
      if (s.covered)
        csv += number(s.most_likely_error.ade_m) + "," + number(s.most_likely_error.fde_m) + "," +
               number(s.ade_min_k_m) + "," + number(s.fde_min_k_m) + "," +
               (s.most_likely == kNoRollout ? "" : std::to_string(s.most_likely)) + "," +
               number(s.kde_nll) + "," + (s.kde_degenerate ? "1" : "0") + "," +
               (s.kde_in_50 ? "1" : "0") + "," + (s.kde_in_90 ? "1" : "0");
      else
        csv += ",,,,,,,,,";
      csv += "\n";
    }
  return csv;
}

void printSummary(std::ostream& out, const EvaluationRun& run, const PredictConfig& config) {
  const auto flags = out.flags();
  const auto precision = out.precision();
  out << std::fixed << std::setprecision(3);
  out << "evaluated " << run.trajectories.size() << " of ";
  if (run.windowed)
    out << run.windows.size() << " windows of " << run.input_trajectories << " trajectories (";
  else
    out << run.input_trajectories << " trajectories (";
  out << run.skipped_short << " too short, " << run.skipped_idle << " idle), " << run.rollouts
      << " rollouts in " << run.seconds << " s\n";
  out << "point prediction: " << toString(config.evaluation.point_prediction);
  if (config.evaluation.cvm_blend_time_s > 0.0)
    out << ", shrunk toward constant velocity (tau " << config.evaluation.cvm_blend_time_s << " s)";
  out << "\n";
  out << "horizon_s      n   ADE              FDE              minADE   minFDE   "
         "avgADE   avgFDE   KDE-NLL   in50%   in90%\n";
  for (const auto& h : run.horizons)
    if (h.n == 0)
      out << std::setw(9) << h.horizon_s << std::setw(7) << 0
          << "   (no window's truth reaches this horizon)\n";
    else
      out << std::setw(9) << h.horizon_s << std::setw(7) << h.n << "   " << h.ade_mean << " ± "
          << h.ade_std << "   " << h.fde_mean << " ± " << h.fde_std << "   " << h.ade_min_k << "   "
          << h.fde_min_k << "   " << h.ade_avg_k << "   " << h.fde_avg_k << "   " << h.kde_nll_mean
          << "   " << h.kde_coverage_50 << "   " << h.kde_coverage_90 << "\n";
  out.flags(flags);
  out.precision(precision);
}

void writePredictionPng(const std::string& png_path, const EvaluationRun& run,
                        const std::vector<Trajectory>& trajectories, const PredictConfig& config,
                        const occupancy::OccupancyMap* backdrop, const std::string& predictor_name,
                        std::size_t max_shown, std::optional<double> horizon_s,
                        std::optional<std::size_t> window, bool modes) {
  if (run.trajectories.empty()) throw InvalidArgument(png_path + ": no evaluated trajectories");
  const auto& horizons = config.evaluation.horizons_s;
  double last_s = horizons.back();
  if (horizon_s) {
    const auto it = std::find_if(horizons.begin(), horizons.end(),
                                 [&](double h) { return std::abs(h - *horizon_s) < 1e-9; });
    if (it == horizons.end()) {
      std::string known;
      for (double h : horizons) known += (known.empty() ? "" : ", ") + number(h);
      throw InvalidArgument("--png-horizon = " + number(*horizon_s) +
                            "; must be one of evaluation.horizons_s (" + known + ")");
    }
    last_s = *it;
  }
  const int obs = config.evaluation.observe_points;
  const int last_n = static_cast<int>(std::lround(last_s / config.predictor.dt_s));
  const bool hold = config.evaluation.stopped_rollouts == StoppedRollouts::kHold;
  const std::vector<Trajectory>& list = evaluatedTrajectories(run, trajectories);
  std::vector<const TrajectoryResult*> picked;
  if (window) {
    for (const auto& r : run.trajectories)
      if (r.trajectory_index == *window) picked.push_back(&r);
    if (picked.empty())
      throw InvalidArgument("--png-window = " + std::to_string(*window) +
                            ": no evaluated window has that trajectory_index (the run has " +
                            std::to_string(run.trajectories.size()) + ")");
  } else {
    const std::size_t shown =
        std::min(run.trajectories.size(), std::max<std::size_t>(1, max_shown));
    // Spread the shown trajectories over the list rather than taking the first ones (one hour).
    for (std::size_t i = 0; i < shown; ++i)
      picked.push_back(&run.trajectories[i * run.trajectories.size() / shown]);
  }
  // The steps whose mode regions are drawn: 1/6, 1/2 and all of the horizon (10, 30, 60 s).
  std::vector<int> region_steps;
  for (const int n : {last_n / 6, last_n / 2, last_n})
    if (n >= 1 && (region_steps.empty() || region_steps.back() != n)) region_steps.push_back(n);
  bool laplace = false;
  std::vector<double> weights;  // of the one shown window
  std::vector<viz::PredictedCase> cases;
  for (const TrajectoryResult* rp : picked) {
    const auto& r = *rp;
    const Prediction& pred = keptPrediction(r);
    if (r.trajectory_index >= list.size())
      throw InvalidArgument("writePredictionPng: trajectory index " +
                            std::to_string(r.trajectory_index) + " outside the " +
                            std::to_string(list.size()) + " trajectories given");
    const auto& pts = list[r.trajectory_index].points;
    viz::PredictedCase c;
    for (int k = 0; k < obs && k < static_cast<int>(pts.size()); ++k)
      c.observed.emplace_back(pts[k].x_m, pts[k].y_m);
    for (std::size_t k = static_cast<std::size_t>(std::max(0, obs - 1));
         k < pts.size() && pts[k].t_s <= r.start.t_s + last_s + 1e-9; ++k)
      c.truth.emplace_back(pts[k].x_m, pts[k].y_m);
    if (modes) {
      if (!pred.modes)
        throw InvalidArgument("--png-modes: the " + predictor_name +
                              " predictor's prediction of window " +
                              std::to_string(r.trajectory_index) +
                              " has no modes (only the mixture forecaster gives them)");
      const MixtureModes& m = *pred.modes;
      laplace = m.laplace;
      weights = m.weights;
      // 50 % of an isotropic Gaussian lies within sqrt(2 ln 2) σ; of two independent Laplace
      // axes with scale b within |dx| + |dy| ≤ c b, c the median of a Gamma(2, 1) draw.
      const double gauss_50 = std::sqrt(2.0 * std::log(2.0)), laplace_50 = 1.678347;
      for (std::size_t k = 0; k < m.means.size(); ++k) {
        viz::DrawnMode d;
        d.weight = m.weights[k];
        d.mean.emplace_back(r.start.x_m, r.start.y_m);
        for (int i = 0; i < last_n && i < static_cast<int>(m.means[k].size()); ++i)
          d.mean.emplace_back(m.means[k][i].x(), m.means[k][i].y());
        for (const int n : region_steps) {
          if (n > static_cast<int>(m.means[k].size())) continue;
          const Eigen::Vector2d& mu = m.means[k][n - 1];
          const double s = m.spreads[k][n - 1];
          std::vector<cv::Point2d> ring;
          if (m.laplace) {
            const double a = laplace_50 * s;
            ring = {{mu.x() + a, mu.y()},
                    {mu.x(), mu.y() + a},
                    {mu.x() - a, mu.y()},
                    {mu.x(), mu.y() - a},
                    {mu.x() + a, mu.y()}};
          } else {
            constexpr int kSides = 72;
            for (int j = 0; j <= kSides; ++j) {
              const double t = 2.0 * M_PI * j / kSides;
              ring.emplace_back(mu.x() + gauss_50 * s * std::cos(t),
                                mu.y() + gauss_50 * s * std::sin(t));
            }
          }
          d.regions.push_back(std::move(ring));
        }
        c.modes.push_back(std::move(d));
      }
    }
    for (const auto& ro : pred.rollouts) {
      if (modes) break;  // the modes instead of the draws
      std::vector<cv::Point2d> line{{r.start.x_m, r.start.y_m}};
      for (std::size_t k = 0; k < ro.points.size() && static_cast<int>(k) < last_n; ++k)
        line.emplace_back(ro.points[k].x_m, ro.points[k].y_m);
      c.rollouts.push_back(std::move(line));
      if (static_cast<int>(ro.points.size()) >= last_n)
        c.final_positions.emplace_back(ro.points[last_n - 1].x_m, ro.points[last_n - 1].y_m);
      else if (hold && !ro.points.empty())
        c.final_positions.emplace_back(ro.points.back().x_m, ro.points.back().y_m);
    }
    const auto point = pointPrediction(pred, last_n, config.evaluation, config.predictor.dt_s);
    c.point_prediction.emplace_back(r.start.x_m, r.start.y_m);
    for (std::size_t k = 0; k < point.positions.size() && static_cast<int>(k) < last_n; ++k)
      c.point_prediction.emplace_back(point.positions[k].x(), point.positions[k].y());
    cases.push_back(std::move(c));
  }
  viz::PredictionFigureOptions o;
  o.title = "lhmp predict (" + predictor_name + "): " +
            (window ? "window " + std::to_string(*window)
                    : std::to_string(picked.size()) + " of " +
                          std::to_string(run.trajectories.size()) + " trajectories") +
            ", " + number(last_s) + " s";
  o.point_label = "point prediction (" + toString(config.evaluation.point_prediction) + ")";
  o.kde_floor_m = config.evaluation.kdeFloorAt(last_s);
  o.kde_level_cells = kKdeRegionCells;  // the drawn regions are those kde_coverage_50/90 count
  if (modes) {
    o.title += ", modes";
    o.crop_to_cases = true;
    o.margin_m = 5.0;
    o.longest_side_px = 900.0;
    o.modes_legend = true;
    if (picked.size() == 1) o.mode_weights = weights;
    std::string at;
    for (std::size_t j = 0; j < region_steps.size(); ++j)
      at += (j ? (j + 1 == region_steps.size() ? " and " : ", ") : "") +
            number(region_steps[j] * config.predictor.dt_s);
    o.mode_region_label =
        std::string(laplace ? "50 % squares |dx|+|dy| = 1.678 b" : "50 % circles r = 1.177 sigma") +
        " at " + at + " s";
  }
  viz::savePredictionFigure(cases, backdrop, o, png_path);
}

std::string horizonMetricKey(const std::string& metric) {
  if (metric == "ade" || metric == "fde") return metric + "_mean";
  if (metric == "min_ade") return "ade_min_k";
  if (metric == "min_fde") return "fde_min_k";
  if (metric == "kde_nll") return "kde_nll_mean";
  if (metric == "kde_coverage_50" || metric == "kde_coverage_90") return metric;
  throw InvalidArgument("metric = '" + metric +
                        "'; must be one of ade, fde, min_ade, min_fde, kde_nll, kde_coverage_50, "
                        "kde_coverage_90");
}

std::vector<std::pair<double, double>> horizonCurve(const std::string& json_path,
                                                    const std::string& metric) {
  const std::string key = horizonMetricKey(metric);
  Json j;
  try {
    j = Json::parse(io::readWholeFile(json_path));
  } catch (const Json::exception& e) {
    throw ParseError(json_path + ": not JSON (" + std::string(e.what()) + ")");
  }
  if (!j.is_object() || !j.contains("horizons") || !j["horizons"].is_array())
    throw ParseError(json_path + ": no \"horizons\" array (not an lhmp predict JSON)");
  // The errors are 0 at the start; a KDE-NLL has no value there.
  std::vector<std::pair<double, double>> curve;
  const bool coverage = metric == "kde_coverage_50" || metric == "kde_coverage_90";
  if (metric != "kde_nll" && !coverage) curve.emplace_back(0.0, 0.0);
  for (const auto& h : j["horizons"]) {
    // A horizon no window reached (n = 0) has null metrics: no point on the curve.
    if (h.is_object() && h.contains("n") && h["n"] == 0 && h.contains(key) && h[key].is_null())
      continue;
    if (!h.is_object() || !h.contains("horizon_s") || !h.contains(key) ||
        !h["horizon_s"].is_number() || !h[key].is_number())
      throw ParseError(json_path + ": a horizon lacks a number horizon_s or " + key);
    const double hs = h["horizon_s"].get<double>(), v = h[key].get<double>();
    // What lhmp predict writes: a finite horizon > 0, finite metrics, shares in [0, 1] (a share of
    // 7 was drawn as 700 %).
    if (!(std::isfinite(hs) && hs > 0.0) || !std::isfinite(v) ||
        (coverage && !(v >= 0.0 && v <= 1.0)))
      throw ParseError(json_path + ": horizon_s = " + formatNumber(hs) + ", " + key + " = " +
                       formatNumber(v) + "; not what lhmp predict writes (horizons > 0" +
                       (coverage ? ", shares in [0, 1])" : ", finite metrics)"));
    curve.emplace_back(hs, v);
  }
  // Drawn in horizon order (unsorted horizons were joined as a zigzag); one horizon once.
  std::sort(curve.begin(), curve.end());
  for (std::size_t i = 1; i < curve.size(); ++i)
    if (curve[i].first == curve[i - 1].first)
      throw ParseError(json_path + ": horizon_s = " + formatNumber(curve[i].first) +
                       " appears twice");
  if (curve.size() < (metric != "kde_nll" && !coverage ? 2u : 1u))
    throw ParseError(json_path + ": no horizon with a " + key +
                     " to draw (every horizon empty, or \"horizons\" is [])");
  return curve;
}

void writeHorizonPlot(const std::vector<std::string>& json_paths,
                      const std::vector<std::string>& labels, const std::string& metric,
                      const std::string& title, const std::string& png_path) {
  if (json_paths.empty()) throw InvalidArgument("predict-plot needs at least one --json");
  if (!labels.empty() && labels.size() != json_paths.size())
    throw InvalidArgument("--labels: " + std::to_string(labels.size()) + " labels for " +
                          std::to_string(json_paths.size()) + " --json files");
  std::vector<viz::PlotSeries> series;
  double h_min = INFINITY, h_max = -INFINITY;
  const bool coverage = metric == "kde_coverage_50" || metric == "kde_coverage_90";
  // Shares are drawn in percent: the plot's axes keep the data's aspect, and 0..1 would be flat.
  const double y_scale = coverage ? 100.0 : 1.0;
  for (std::size_t i = 0; i < json_paths.size(); ++i) {
    viz::PlotSeries s;
    s.label = labels.empty() ? json_paths[i] : labels[i];
    for (const auto& [x, y] : horizonCurve(json_paths[i], metric)) {
      s.points.emplace_back(x, y_scale * y);
      h_min = std::min(h_min, x);
      h_max = std::max(h_max, x);
    }
    series.push_back(std::move(s));
  }
  if (coverage && h_min <= h_max) {
    // The calibration target: a calibrated distribution holds the truth in 50 % / 90 % of windows.
    const double target = metric == "kde_coverage_50" ? 50.0 : 90.0;
    viz::PlotSeries t;
    t.label = "calibrated (" + formatNumber(target) + " %)";
    t.points = {{h_min, target}, {h_max, target}};
    series.push_back(std::move(t));
  }
  viz::LinePlotOptions o;
  const std::string what = metric == "ade"               ? "ADE"
                           : metric == "fde"             ? "FDE"
                           : metric == "min_ade"         ? "minADE"
                           : metric == "min_fde"         ? "minFDE"
                           : metric == "kde_coverage_50" ? "share of truths inside the 50 % region"
                           : metric == "kde_coverage_90" ? "share of truths inside the 90 % region"
                                                         : "KDE-NLL";
  o.title = title.empty() ? what + (metric == "ade" || metric == "fde"
                                        ? std::string(" of the point prediction over the horizon")
                                        : std::string(" of the rollouts over the horizon"))
                          : title;
  o.x_label = "horizon [s]";
  o.y_label = what + (metric == "kde_nll" ? " [nats]" : coverage ? " [%]" : " [m]");
  viz::saveLinePlot(series, o, png_path);
}

}  // namespace lhmp::predictor
