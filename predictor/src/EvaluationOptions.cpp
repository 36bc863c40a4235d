#include "lhmp/predictor/Evaluation.hpp"

// The evaluation's options (Evaluation.hpp): the names of the choices and the checks.

#include <string>

#include "EvaluationDetail.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Validate.hpp"
#include "lhmp/predictor/OptionRules.hpp"

namespace lhmp::predictor {

using detail::fmtNum;
using detail::horizonSteps;

std::string toString(StoppedRollouts s) {
  return s == StoppedRollouts::kTruncate ? "truncate" : "hold";
}

StoppedRollouts parseStoppedRollouts(const std::string& s) {
  if (s == "hold") return StoppedRollouts::kHold;
  if (s == "truncate") return StoppedRollouts::kTruncate;
  throw InvalidArgument("stopped_rollouts = '" + s + "'; must be one of: hold, truncate");
}

const std::array<PointPrediction, kNumPointPredictions>& allPointPredictions() {
  static const std::array<PointPrediction, kNumPointPredictions> all = {
      PointPrediction::kSampledDensity, PointPrediction::kExecutedDensity,
      PointPrediction::kMean,           PointPrediction::kMedoid,
      PointPrediction::kWeightedMean,   PointPrediction::kGeometricMedian,
      PointPrediction::kModel};
  return all;
}

std::string toString(PointPrediction p) {
  switch (p) {
    case PointPrediction::kSampledDensity:
      return "sampled_density";
    case PointPrediction::kExecutedDensity:
      return "executed_density";
    case PointPrediction::kMean:
      return "mean";
    case PointPrediction::kMedoid:
      return "medoid";
    case PointPrediction::kWeightedMean:
      return "weighted_mean";
    case PointPrediction::kGeometricMedian:
      return "geometric_median";
    case PointPrediction::kModel:
      return "model";
  }
  return "sampled_density";
}

PointPrediction parsePointPrediction(const std::string& s) {
  for (const auto p : allPointPredictions())
    if (s == toString(p)) return p;
  throw InvalidArgument("point_prediction = '" + s +
                        "'; must be one of: sampled_density, executed_density, mean, medoid, "
                        "weighted_mean, geometric_median, model");
}

void EvaluationOptions::validate(const PredictorOptions& predictor) const {
  predictor.validate();
  validate::check("evaluation.observe_points", observe_points, rules::observePoints());
  validate::check("evaluation.horizon_tolerance_s", horizon_tolerance_s,
                  rules::horizonToleranceS());
  validate::require(horizon_tolerance_s < predictor.dt_s, "evaluation.horizon_tolerance_s",
                    horizon_tolerance_s, "must be < predictor.dt_s = " + fmtNum(predictor.dt_s));
  validate::check("evaluation.idle_window_points", idle_window_points, rules::idleWindowPoints());
  validate::check("evaluation.idle_window_s", idle_window_s, rules::idleWindowS());
  validate::check("evaluation.idle_min_distance_m", idle_min_distance_m, rules::idleMinDistanceM());
  validate::check("evaluation.start_stride_s", start_stride_s, rules::startStrideS());
  validate::require(window_rule != WindowRule::kPeer || !(start_stride_s > 0.0),
                    "evaluation.start_stride_s", start_stride_s,
                    "must be 0 with evaluation.window_rule = peer (one window per trajectory)");
  validate::check("evaluation.kde_bandwidth_floor_m", kde_bandwidth_floor_m,
                  rules::kdeBandwidthFloorM());
  validate::check("evaluation.kde_bandwidth_growth_mps", kde_bandwidth_growth_mps,
                  rules::kdeBandwidthGrowthMps());
  validate::check("evaluation.weight_temperature", weight_temperature, rules::weightTemperature());
  validate::check("evaluation.cvm_blend_time_s", cvm_blend_time_s, rules::cvmBlendTimeS());
  validate::check("evaluation.kde_max_nll", kde_max_nll, rules::kdeMaxNll());
  if (horizons_s.empty())
    throw InvalidArgument("evaluation.horizons_s = []; must hold at least one horizon");
  for (std::size_t i = 0; i < horizons_s.size(); ++i) {
    const double h = horizons_s[i];
    const std::string key = "evaluation.horizons_s[" + std::to_string(i) + "]";
    validate::check(key, h, Rule::positive());
    const int n = horizonSteps(h, predictor.dt_s);
    validate::require(n >= 1 && std::abs(n * predictor.dt_s - h) <= 1e-6 * std::max(1.0, h), key, h,
                      "must be a whole number of predictor.dt_s = " + fmtNum(predictor.dt_s));
    validate::require(n <= predictor.numSteps(), key, h,
                      "must be <= predictor.horizon_s = " + fmtNum(predictor.horizon_s));
    if (i > 0)
      validate::require(h > horizons_s[i - 1], key, h,
                        "must be > evaluation.horizons_s[" + std::to_string(i - 1) +
                            "] = " + fmtNum(horizons_s[i - 1]) + " (horizons increase)");
  }
}

}  // namespace lhmp::predictor
