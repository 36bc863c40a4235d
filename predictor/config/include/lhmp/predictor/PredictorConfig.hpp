#pragma once
// YAML configuration of `lhmp predict` (docs/predictor.md): four sections, `predictor` (the
// PredictorOptions fields and `type`), `evaluation` (the EvaluationOptions fields), `cvm`
// (CvmOptions) and `forecaster` (ForecasterConfig: the learned forecaster a config serves).
// Every key is optional and defaults to the struct's in-class value; unknown keys are errors.

#include <map>
#include <string>
#include <vector>

#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/Forecaster.hpp"
#include "lhmp/predictor/Predictor.hpp"

namespace lhmp::io {
template <class S>
class Fields;
}

namespace lhmp::predictor {

/// `predictor.type`: what `lhmp predict` serves when no --predictor is given.
enum class PredictorType {
  kMod,         ///< the MoD sampler (the default)
  kCvm,         ///< the constant velocity of section `cvm`
  kForecaster,  ///< the learned forecaster of forecaster.model
  /// A pool: round(forecaster.pool_share · k) of the k = predictor.num_rollouts rollouts are
  /// independent draws of the forecaster, the rest the MoD sampler's (PoolPredictor.hpp).
  kPool,
};
std::string toString(PredictorType v);
/// "mod" | "cvm" | "forecaster" | "pool"; throws InvalidArgument "predictor.type = 'x'; ...".
PredictorType parsePredictorType(const std::string& name);
/// `forecaster.map_check`: which map a map-conditioned forecaster accepts.
enum class ForecasterMapCheck {
  kHash,  ///< the map file it was trained with (the content hash in the model file)
  kType,  ///< any map of its map type (lhmp calibrate trains with its own validation map)
};
std::string toString(ForecasterMapCheck v);
/// `forecaster.pool_point`: the point prediction of a pool.
enum class PoolPoint {
  kModel,     ///< the forecaster's own (its most likely mode; point_prediction model)
  kRollouts,  ///< evaluation.point_prediction over the pooled k rollouts
};
std::string toString(PoolPoint v);

/// Section `forecaster`: the learned forecaster a config serves (predictor.type forecaster or
/// pool).
struct ForecasterConfig {
  /// The model file (`lhmp train-forecaster`); relative paths are relative to the config file's
  /// directory (PredictConfig::forecasterModelPath); `--forecaster` overrides it.
  std::string model;
  ForecasterMapCheck map_check = ForecasterMapCheck::kHash;
  double pool_share = 0.5;  ///< predictor.type pool: the forecaster's share of the k, in (0, 1)
  PoolPoint pool_point = PoolPoint::kModel;  ///< predictor.type pool: its point prediction
  /// The mixture forecaster's served spreads are multiplied by this factor (> 0): its draws, its
  /// per-step NLL and its modes' spreads alike (a temperature on the density it serves; the model
  /// file is unchanged). 1, the default, serves the model as trained; written only when not 1.
  double spread_scale = 1.0;
  /// β: the spread of step i (at τ_i = i Δt of the horizon τ_H) is served multiplied by
  /// spread_scale · (τ_i / τ_H)^(−β), so that spread_scale holds at the horizon and β > 0 widens
  /// the nearer steps (a temperature per horizon; 0, the default, one temperature for all; in
  /// [−1, 1]; written only when not 0).
  double spread_exponent = 0.0;
};

struct PredictConfig {
  PredictorOptions predictor;
  EvaluationOptions evaluation;
  CvmOptions cvm;                            ///< section `cvm`: noise of `--predictor cvm`
  PredictorType type = PredictorType::kMod;  ///< key `predictor.type`
  ForecasterConfig forecaster;               ///< section `forecaster`
  /// Where the config came from (set by parsePredictConfig / loadPredictConfig; not written):
  /// the source named in messages, the directory relative model paths start from ("" for text
  /// that is no file: the working directory), and the line of every key the text sets.
  std::string source;
  std::string source_dir;
  std::map<std::string, int> key_lines;
  /// Validates every section (and the horizons against the predictor).
  void validate() const;
  /// The sections' keys (lhmp/io/ConfigBinding.hpp): the reader, toYaml and the JSON echo.
  static const io::Fields<PredictConfig>& fields();
  /// forecaster.model resolved against source_dir ("" when unset; absolute paths as they are).
  std::string forecasterModelPath() const;
  /// True if the config text set `key` ("section.key").
  bool sets(const std::string& key) const { return key_lines.count(key) > 0; }
  /// "source:line: " of the key a message "key = ..." starts with (as ConfigMarks), "source: "
  /// when the text does not set it, "" for a config that came from no text.
  std::string where(const std::string& message) const;
};

/// The protocol of a recording without a hand-written config (`lhmp predict` without --config,
/// `lhmp calibrate`), from the median time between consecutive points of its trajectories,
/// following the published protocols:
/// - about 1 Hz (ATC): 4 observed points, 1 s steps, horizons 10, 20, ..., 60 s;
/// - about 2.5 Hz (ETH/UCY, THÖR): 8 observed points, 0.4 s steps, horizons 4.8 and 12 s;
/// - other rates: the nearer of the two (by the ratio of the steps; the boundary is √0.4 s), with
///   the trajectories resampled to its step (resampleTrajectories) when the median is more than
///   10 % off it.
/// The rest: k = 20 rollouts, a rollout leaving the map's information continues at constant
/// velocity, the point prediction the geometric median, the standard KDE-NLL, and
/// `cvm` the deterministic constant-velocity floor; every other key keeps its default.
struct DerivedProtocol {
  PredictConfig config;
  double median_step_s = 0.0;    ///< of the recording
  double resample_step_s = 0.0;  ///< 0: used as it is; else the trajectories are resampled to it
  std::vector<std::string> choices;  ///< one line per choice, with its reason
};
/// Throws InvalidArgument if no trajectory has two points.
DerivedProtocol deriveProtocol(const std::vector<Trajectory>& trajectories);
/// `lhmp train-forecaster` (and Python's train_forecaster) without a config: the grid, window and
/// horizon of deriveProtocol, so that the no-config model and the no-config `lhmp predict` agree
/// (1 Hz data: 1 s, 4 points, 60 s; about 2.5 Hz: 0.4 s, 8 points, 12 s, a 0.41 s recording too).
/// Sets header.dt_s, observe_points and horizon_steps and returns the recording's median step [s];
/// throws InvalidArgument "KEY: no trajectory with two points SUFFIX" when none has two.
double deriveForecasterGrid(const std::vector<Trajectory>& trajectories, ForecasterHeader& header,
                            const std::string& key, const std::string& suffix = "");
/// The forecaster's grid, window and horizon from a config (train-forecaster --config, calibrate,
/// Python's train_forecaster): header.dt_s, observe_points and horizon_steps; throws
/// InvalidArgument naming the config's file and line when predictor.horizon_s is not a whole
/// number of predictor.dt_s (forecasterHorizonSteps).
void forecasterGridFromConfig(const PredictConfig& config, ForecasterHeader& header);

/// Parses YAML text; `source` names the file in messages. Throws ParseError on malformed YAML, an
/// unknown key (listing the known ones) or a value of the wrong type, InvalidArgument on a value
/// breaking a rule; every message names source, line and key.
PredictConfig parsePredictConfig(const std::string& yaml_text, const std::string& source);

/// Reads and parses a config file. Throws IoError if it cannot be read.
PredictConfig loadPredictConfig(const std::string& path);

/// The effective config as YAML that parsePredictConfig reads back to the same values.
std::string toYaml(const PredictConfig& config);

/// predictor.type pool: the forecaster's rollouts of the k = predictor.num_rollouts,
/// round(forecaster.pool_share · k) (poolFirstRollouts); throws InvalidArgument
/// "forecaster.pool_share = s; ..." when either part would be empty.
int poolForecasterRollouts(const PredictConfig& config);
/// predictor.type pool with forecaster.pool_point model: the point prediction is the forecaster's
/// own (evaluation.point_prediction model, no shrinkage toward constant velocity); with rollouts
/// the config is left as it is.
void applyPoolPoint(PredictConfig& config);

}  // namespace lhmp::predictor
