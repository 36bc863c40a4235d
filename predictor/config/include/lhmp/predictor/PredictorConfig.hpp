#pragma once
// YAML configuration of `lhmp predict` (docs/predictor.md): three sections, `predictor` (the
// PredictorOptions fields), `evaluation` (the EvaluationOptions fields) and `cvm` (CvmOptions).
// Every key is optional and defaults to the struct's in-class value; unknown keys are errors.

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

struct PredictConfig {
  PredictorOptions predictor;
  EvaluationOptions evaluation;
  CvmOptions cvm;  ///< section `cvm`: noise of `--predictor cvm`
  /// Validates every section (and the horizons against the predictor).
  void validate() const;
  /// The three sections' keys (lhmp/io/ConfigBinding.hpp): the reader, toYaml and the JSON echo.
  static const io::Fields<PredictConfig>& fields();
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

/// Parses YAML text; `source` names the file in messages. Throws ParseError on malformed YAML, an
/// unknown key (listing the known ones) or a value of the wrong type, InvalidArgument on a value
/// breaking a rule; every message names source, line and key.
PredictConfig parsePredictConfig(const std::string& yaml_text, const std::string& source);

/// Reads and parses a config file. Throws IoError if it cannot be read.
PredictConfig loadPredictConfig(const std::string& path);

/// The effective config as YAML that parsePredictConfig reads back to the same values.
std::string toYaml(const PredictConfig& config);

}  // namespace lhmp::predictor
