#pragma once
// The forecaster's hook in `lhmp predict` (ForecasterCommand.cpp).

#include <memory>
#include <string>

#include "CommonOptions.hpp"
#include "lhmp/predictor/Forecaster.hpp"
#include "lhmp/predictor/Predictor.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"

namespace lhmp::app {

/// lhmp train-forecaster's defaults for the map-conditioned mixture, the one place that sets them
/// (lhmp calibrate's step 7 trains the same): kind mixture, 6 modes (3 before 2026-12-24,
/// evening; experiments/forecaster_tune_modes.py), the map queried at
/// predictor::defaultMapTimes, the map read (not zeroed), the Gaussian density and the L1 point
/// head (served as point_prediction: model). header.dt_s and horizon_steps must be set first.
void setMixtureDefaults(predictor::ForecasterHeader& header);
inline constexpr int kMixtureDefaultModes = 6;

/// Loads the model file (`path` is --forecaster; empty: the config's forecaster.model, resolved
/// against the config's directory), checks the config against it (predictor.dt_s,
/// predictor.horizon_s, evaluation.observe_points) and turns off what the forecaster does not use
/// (the group start velocity, the shrinkage toward constant velocity) in cfg.
/// The mixture kind needs --map: with the model's content hash (forecaster.map_check hash), or of
/// its map type (map_check type); map_out is set to it.
/// Several paths: their equal-weight ensemble (predictor::ForecasterEnsemble), each member
/// checked as alone (the same config rules, its own map check against --map).
std::unique_ptr<predictor::Predictor> makeForecasterPredictor(
    const std::vector<std::string>& paths, predictor::PredictConfig& cfg, const MapArgs& map_args,
    std::shared_ptr<const MapOfDynamics>& map_out);
/// The same for a loaded model and map (lhmp calibrate): the config's adjustments and the
/// predictor with predictor.num_rollouts rollouts.
std::unique_ptr<predictor::ForecasterPredictor> makeForecasterPredictor(
    std::shared_ptr<const predictor::ForecasterModel> model, predictor::PredictConfig& cfg,
    std::shared_ptr<const MapOfDynamics> map);

/// predictor.type pool (PoolPredictor.hpp): round(forecaster.pool_share · k) draws of the mixture
/// forecaster, then k minus those of the MoD sampler with the config's predictor settings, both on
/// --map. The point prediction is the forecaster's own (point_prediction model; with
/// forecaster.pool_point rollouts: evaluation.point_prediction over the pooled rollouts).
/// Refuses the map-free MLP and a missing --map.
std::unique_ptr<predictor::Predictor> makePoolPredictor(
    const std::vector<std::string>& paths, predictor::PredictConfig& cfg, const MapArgs& map_args,
    const predictor::FreeSpaceFn& is_free, std::shared_ptr<const MapOfDynamics>& map_out);
std::unique_ptr<predictor::Predictor> makePoolPredictor(
    std::shared_ptr<const predictor::ForecasterModel> model, predictor::PredictConfig& cfg,
    std::shared_ptr<const MapOfDynamics> map, const predictor::FreeSpaceFn& is_free = {});

}  // namespace lhmp::app
