#pragma once
// What an evaluation run reports (docs/predictor.md, "Outputs"): the summary JSON, the CSVs, the
// console table, the prediction picture and the horizon curves. Every file is written atomically
// (temp file + rename); errors name the file.

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "lhmp/mod/Data.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"

namespace lhmp::predictor {

/// Where a run's inputs came from, echoed into the summary JSON.
struct RunContext {
  std::string predictor;       ///< "mod" or "cvm"
  std::string map_path;        ///< "" without a map
  std::string map_type;        ///< the map's typeName(), "" without a map
  std::string occupancy_path;  ///< "" without one
  std::vector<std::string> data_files;
  std::string persons = "all";
  std::vector<double> bounds;  ///< empty or x_min x_max y_min y_max
  std::string config_path;
  std::uint64_t seed = 0;
  int threads = 1;      ///< resolved thread count
  double load_s = 0.0;  ///< time to load the map and the data [s]
};

/// Throws InvalidArgument "no window could be scored: of N trajectories, S are too short (...)
/// and I idle; nothing is written" when the run evaluated nothing (a mean over no window is no
/// score, and read as a perfect 0 before).
void requireScored(const EvaluationRun& run, const PredictConfig& config);

/// The summary JSON (keys in docs/predictor.md; a horizon no window reaches has n = 0 and null
/// metrics): per horizon ADE/FDE of the configured point
/// prediction (ade_mean, fde_mean) and of every point prediction (by_point_prediction), min/avg
/// over k, KDE-NLL; the counts; the effective config (every key of PredictConfig::fields()).
std::string summaryJson(const EvaluationRun& run, const PredictConfig& config,
                        const RunContext& context);

/// The effective config as a JSON object, nested by section.
std::string configJson(const PredictConfig& config);

/// Every rollout point: person_id, trajectory_index, rollout, step, t_s, x_m, y_m, log_density,
/// executed_log_density, most_likely (1 for the rollout the point prediction picks at the last
/// horizon). Needs a run with its predictions kept.
std::string rolloutsCsv(const EvaluationRun& run, const PredictConfig& config);

/// Per trajectory and horizon: person_id, trajectory_index, horizon_s, covered, ade, fde,
/// ade_min_k, fde_min_k, most_likely, kde_nll (empty fields where not covered).
std::string perTrajectoryCsv(const EvaluationRun& run, const PredictConfig& config);

/// The console summary: counts, the point prediction, one line per horizon.
void printSummary(std::ostream& out, const EvaluationRun& run, const PredictConfig& config);

/// The prediction picture of up to `max_shown` trajectories spread over the run (lhmp::viz
/// PredictionFigure): observed window, ground truth, the rollouts' fading fan, the point
/// prediction, KDE regions at the last horizon; over `backdrop` if given. `trajectories` are the
/// ones given to evaluatePredictor (its windows, if it cut any, come from the run). Needs kept
/// predictions. `horizon_s` (one of evaluation.horizons_s; unset: the last) draws the truth, the
/// rollouts, the point prediction and the KDE regions up to that horizon only; `window` (a
/// trajectory_index of the run, as the per-trajectory CSV numbers them) shows that window alone
/// instead of `max_shown` spread over the list. `modes` (`--png-modes`) draws the mixture's modes
/// (Prediction::modes: each mean path, its weight and its 50 % regions at 1/6, 1/2 and all of the
/// horizon) instead of the rollouts and the KDE regions, cropped to the shown windows over the
/// backdrop; throws InvalidArgument if a shown prediction has no modes.
void writePredictionPng(const std::string& png_path, const EvaluationRun& run,
                        const std::vector<Trajectory>& trajectories, const PredictConfig& config,
                        const occupancy::OccupancyMap* backdrop, const std::string& predictor_name,
                        std::size_t max_shown, std::optional<double> horizon_s = std::nullopt,
                        std::optional<std::size_t> window = std::nullopt, bool modes = false);

/// The summary JSON key of a curve metric: ade → ade_mean, fde → fde_mean, min_ade → ade_min_k,
/// min_fde → fde_min_k, kde_nll → kde_nll_mean; throws InvalidArgument naming the choices.
std::string horizonMetricKey(const std::string& metric);

/// One curve of a summary JSON: (0, 0) (not for kde_nll) then (horizon_s, value) per horizon;
/// metric as horizonMetricKey. Throws ParseError naming the file if it is not an lhmp predict
/// summary.
std::vector<std::pair<double, double>> horizonCurve(const std::string& json_path,
                                                    const std::string& metric);

/// A metric over the horizon, one curve per summary JSON (predict-plot).
void writeHorizonPlot(const std::vector<std::string>& json_paths,
                      const std::vector<std::string>& labels, const std::string& metric,
                      const std::string& title, const std::string& png_path);

}  // namespace lhmp::predictor
