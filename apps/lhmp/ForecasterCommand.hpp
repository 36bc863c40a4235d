#pragma once
// The forecaster's hook in `lhmp predict` (ForecasterCommand.cpp).

#include <memory>
#include <string>

#include "CommonOptions.hpp"
#include "lhmp/predictor/Predictor.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"

namespace lhmp::app {

/// Loads the model file, checks the config against it (predictor.dt_s, predictor.horizon_s,
/// evaluation.observe_points) and turns off what the forecaster does not use (the group start
/// velocity, the shrinkage toward constant velocity) in cfg.
/// The mixture kind needs --map with the model's content hash (map_out is set to it).
std::unique_ptr<predictor::Predictor> makeForecasterPredictor(
    const std::string& path, predictor::PredictConfig& cfg, const MapArgs& map_args,
    std::shared_ptr<const MapOfDynamics>& map_out);

}  // namespace lhmp::app
