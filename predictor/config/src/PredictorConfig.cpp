#include "lhmp/predictor/PredictorConfig.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/io/YamlUtil.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/predictor/OptionRules.hpp"
#include "lhmp/predictor/PoolPredictor.hpp"

namespace lhmp::predictor {
namespace {

// The enum-valued keys' choices, named by the enums' own toString.
template <class E, std::size_t N>
io::Choices<E> named(const std::array<E, N>& values) {
  io::Choices<E> c;
  for (const E v : values) c.emplace_back(toString(v), v);
  return c;
}

// The keys of each section (docs/predictor.md), with the rules of lhmp/predictor/OptionRules.hpp
// that the structs' validate() (lhmp_predictor) applies; cross-field rules live there only.
const io::Fields<PredictorOptions>& predictorFields() {
  using O = PredictorOptions;
  static const auto f =
      io::Fields<O>("predictor")
          .field("dt_s", &O::dt_s, "integration step [s]", rules::dtS())
          .field("horizon_s", &O::horizon_s, "predict this far ahead [s]", rules::horizonS())
          .field("num_rollouts", &O::num_rollouts, "rollouts per prediction (k)",
                 rules::numRollouts())
          .field("beta", &O::beta, "heading blending λ = exp(−β Δθ²)", rules::beta())
          .field("velocity_sigma_steps", &O::velocity_sigma_steps,
                 "Gaussian weights over the observed window [steps]", rules::velocitySigmaSteps())
          .choice("start_velocity", &O::start_velocity,
                  "velocities the window averages: the recording's columns or the displacements",
                  named(std::array{StartVelocity::kColumns, StartVelocity::kDisplacements}))
          .field("speed_blending", &O::speed_blending, "blend the speed with the same λ")
          .choice("no_information", &O::no_information, "a step without MoD information",
                  named(std::array{NoInformation::kStop, NoInformation::kConstantVelocity}))
          .field("stop_at_last_informed", &O::stop_at_last_informed,
                 "stop: end at the last informed step")
          .choice("location_choice", &O::location_choice, "which map location answers",
                  named(std::array{LocationChoice::kNearest, LocationChoice::kLargestMotionRatio,
                                   LocationChoice::kPooled}))
          .field("search_radius_m", &O::search_radius_m, "location search radius [m]",
                 rules::searchRadiusM())
          .field("sqrt_radius", &O::sqrt_radius, "search within sqrt(search_radius_m)")
          .field("max_occupancy_redraws", &O::max_occupancy_redraws,
                 "redraws of a velocity leading into an obstacle", rules::maxOccupancyRedraws())
          .field("min_coverage", &O::min_coverage, "below this map intensity: no information",
                 rules::minCoverage())
          .field("group_radius_m", &O::group_radius_m,
                 "average the start velocity with co-moving people this close [m]",
                 rules::groupRadiusM())
          .field("group_speed_difference_mps", &O::group_speed_difference_mps,
                 "co-moving: velocity differs by less than this [m/s]",
                 rules::groupSpeedDifferenceMps())
          .field("group_weight", &O::group_weight, "weight of the co-moving people's mean velocity",
                 rules::groupWeight())
          .field("group_min_speed_mps", &O::group_min_speed_mps,
                 "slower people neither take nor give a group velocity [m/s]",
                 rules::groupMinSpeedMps())
          .field("speed_relaxation_time_s", &O::speed_relaxation_time_s,
                 "relax the speed toward the sampled one over this time [s]",
                 rules::speedRelaxationTimeS())
          .field("speed_decay_time_s", &O::speed_decay_time_s,
                 "multiply the speed by exp(-dt / T) every step [s]", rules::speedDecayTimeS())
          .field("speed_decay_exponent", &O::speed_decay_exponent,
                 "T = speed_decay_time_s * (start speed / 1 m/s)^a", rules::speedDecayExponent())
          .field("beta_ramp_s", &O::beta_ramp_s, "ramp beta up from 0 over this time [s]",
                 rules::betaRampS())
          .field("start_heading_sigma_rad", &O::start_heading_sigma_rad,
                 "per-rollout start heading noise [rad]", rules::startHeadingSigmaRad())
          .field("start_speed_sigma_mps", &O::start_speed_sigma_mps,
                 "per-rollout start speed noise [m/s]", rules::startSpeedSigmaMps())
          .field("mixture_cvm_share", &O::mixture_cvm_share,
                 "share of the k rollouts drawn as noisy constant velocity",
                 rules::mixtureCvmShare())
          .field("mixture_heading_sigma_rad", &O::mixture_heading_sigma_rad,
                 "their heading noise [rad]", rules::headingSigmaRad())
          .field("mixture_speed_sigma_mps", &O::mixture_speed_sigma_mps, "their speed noise [m/s]",
                 rules::speedSigmaMps())
          .choice("component_draw", &O::component_draw,
                  "mixture component of a step: by weight, or given the current velocity",
                  named(std::array{ComponentDraw::kWeights, ComponentDraw::kCurrentVelocity,
                                   ComponentDraw::kPersistent}))
          .choice("start_noise_sampling", &O::start_noise_sampling,
                  "per-rollout start draws: independent, or a Latin hypercube over the k",
                  named(std::array{NoiseSampling::kRandom, NoiseSampling::kStratified}))
          .field("heading_noise_rad_per_sqrt_s", &O::heading_noise_rad_per_sqrt_s,
                 "heading random walk: sigma * sqrt(dt) * N(0, 1) added every step [rad/sqrt(s)]",
                 rules::headingNoiseRadPerSqrtS())
          .field("stop_rate_per_s", &O::stop_rate_per_s,
                 "each rollout stands still from a time T ~ Exp(rate) on [1/s]",
                 rules::stopRatePerS())
          .field("position_noise_m_per_sqrt_s", &O::position_noise_m_per_sqrt_s,
                 "position random walk: sigma * sqrt(dt) * N(0, 1) added to x and y every step "
                 "[m/sqrt(s)]",
                 rules::positionNoiseMPerSqrtS())
          .field("speed_noise_mps_per_sqrt_s", &O::speed_noise_mps_per_sqrt_s,
                 "speed random walk: sigma * sqrt(dt) * N(0, 1) added every step [m/s/sqrt(s)]",
                 rules::speedNoiseMpsPerSqrtS())
          .field("resample_factor", &O::resample_factor,
                 "importance resampling: roll out this many times k candidates, keep k (1: off)",
                 rules::resampleFactor())
          .field("resample_temperature", &O::resample_temperature,
                 "keep a candidate with probability ~ exp(temperature * its mean executed "
                 "log-density)",
                 rules::resampleTemperature());
  return f;
}

const io::Fields<EvaluationOptions>& evaluationFields() {
  using O = EvaluationOptions;
  static const auto f =
      io::Fields<O>("evaluation")
          .field("observe_points", &O::observe_points, "observed points before the start",
                 rules::observePoints())
          .field("horizons_s", &O::horizons_s, "scored horizons [s]")
          .field("horizon_tolerance_s", &O::horizon_tolerance_s,
                 "ground truth within this of a horizon [s]", rules::horizonToleranceS())
          .field("idle_window_points", &O::idle_window_points, "idle filter window [points]",
                 rules::idleWindowPoints())
          .field("idle_window_s", &O::idle_window_s, "idle filter window [s]", rules::idleWindowS())
          .field("idle_min_distance_m", &O::idle_min_distance_m, "idle below this distance [m]",
                 rules::idleMinDistanceM())
          .field("start_stride_s", &O::start_stride_s,
                 "a prediction window every this many seconds along a trajectory [s]",
                 rules::startStrideS())
          .choice("window_rule", &O::window_rule,
                  "product: the recorded windows; peer: one per trajectory on its exact dt grid",
                  named(std::array{WindowRule::kProduct, WindowRule::kPeer}))
          .field("resample_to_step", &O::resample_to_step,
                 "resample to predictor.dt_s when the recording's median step is >10 % off")
          .choice("stopped_rollouts", &O::stopped_rollouts, "scoring of stopped rollouts",
                  named(std::array{StoppedRollouts::kHold, StoppedRollouts::kTruncate}))
          .choice("point_prediction", &O::point_prediction, "the scored point estimate",
                  named(allPointPredictions()))
          .field("kde_bandwidth_floor_m", &O::kde_bandwidth_floor_m, "KDE-NLL bandwidth floor [m]",
                 rules::kdeBandwidthFloorM())
          .field("kde_bandwidth_growth_mps", &O::kde_bandwidth_growth_mps,
                 "KDE-NLL floor growth with the horizon [m/s]", rules::kdeBandwidthGrowthMps())
          .field("weight_temperature", &O::weight_temperature,
                 "tau of the density weights of the weighted point predictions",
                 rules::weightTemperature())
          .field("cvm_blend_time_s", &O::cvm_blend_time_s,
                 "time constant of the point prediction's shrinkage toward constant velocity [s]",
                 rules::cvmBlendTimeS())
          .field("kde_max_nll", &O::kde_max_nll, "KDE-NLL clip [nats]", rules::kdeMaxNll());
  return f;
}

const io::Fields<CvmOptions>& cvmFields() {
  using O = CvmOptions;
  static const auto f =
      io::Fields<O>("cvm")
          .field("heading_sigma_rad", &O::heading_sigma_rad, "heading noise [rad]",
                 rules::headingSigmaRad())
          .field("speed_sigma_mps", &O::speed_sigma_mps, "speed noise [m/s]",
                 rules::speedSigmaMps())
          .field("rollouts", &O::rollouts, "rollouts of the noisy baseline", rules::cvmRollouts())
          .field("velocity_sigma_steps", &O::velocity_sigma_steps,
                 "its own observed-window weights [steps]", rules::cvmVelocitySigmaSteps())
          .choice("start_velocity", &O::start_velocity,
                  "its own start velocity source (predictor: predictor.start_velocity)",
                  named(std::array{CvmStartVelocity::kPredictor, CvmStartVelocity::kColumns,
                                   CvmStartVelocity::kDisplacements}))
          .field("speed_decay_time_s", &O::speed_decay_time_s,
                 "the predictor's speed decay for the baseline too [s]", rules::speedDecayTimeS())
          .field("speed_decay_exponent", &O::speed_decay_exponent, "its start-speed exponent",
                 rules::speedDecayExponent());
  return f;
}

const io::Choices<PredictorType>& predictorTypes() {
  static const io::Choices<PredictorType> c = named(std::array{
      PredictorType::kMod, PredictorType::kCvm, PredictorType::kForecaster, PredictorType::kPool});
  return c;
}

const io::Fields<ForecasterConfig>& forecasterFields() {
  using O = ForecasterConfig;
  static const auto f =
      io::Fields<O>("forecaster")
          .field("model", &O::model,
                 "model file of lhmp train-forecaster (relative: to the config's directory)")
          .choice("map_check", &O::map_check,
                  "hash: the map it was trained with; type: any map of its map type",
                  named(std::array{ForecasterMapCheck::kHash, ForecasterMapCheck::kType}))
          .field("pool_share", &O::pool_share,
                 "predictor.type pool: the forecaster's share of the k rollouts, in (0, 1)")
          .choice("pool_point", &O::pool_point,
                  "predictor.type pool: the point prediction, the forecaster's own (model) or "
                  "evaluation.point_prediction over the pooled rollouts (rollouts)",
                  named(std::array{PoolPoint::kModel, PoolPoint::kRollouts}))
          .field("spread_scale", &O::spread_scale,
                 "the mixture forecaster's spreads are served multiplied by this factor (its "
                 "draws, per-step NLL and modes alike; 1: as trained)",
                 Rule::openClosed(0, 100))
          .writtenIf([](const O& c) { return c.spread_scale != 1.0; })
          .field("spread_exponent", &O::spread_exponent,
                 "the mixture forecaster's spread of step i is served multiplied by "
                 "spread_scale * (t_i / horizon)^(-spread_exponent): > 0 widens the nearer steps "
                 "(0: one factor for every step)",
                 Rule::closed(-1, 1))
          .writtenIf([](const O& c) { return c.spread_exponent != 0.0; });
  return f;
}

// The `predictor` section: the PredictorOptions fields and `type` (a PredictConfig member).
const io::Fields<PredictConfig>& predictorSection() {
  using O = PredictConfig;
  static const auto f =
      io::Fields<O>("predictor")
          .embed(&O::predictor, predictorFields())
          .choice("type", &O::type,
                  "what lhmp predict serves without --predictor: the sampler, the constant "
                  "velocity, the forecaster (forecaster.model) or a pool of sampler and "
                  "forecaster",
                  predictorTypes())
          .writtenIf([](const O& c) { return c.type != PredictorType::kMod; });
  return f;
}

void readKeyLines(const YAML::Node& root, std::map<std::string, int>& lines) {
  if (!root.IsMap()) return;
  for (const auto& section : root) {
    if (!section.second.IsMap()) continue;
    const std::string name = section.first.as<std::string>();
    for (const auto& key : section.second) {
      const auto m = key.second.Mark();
      if (!m.is_null()) lines[name + "." + key.first.as<std::string>()] = m.line + 1;
    }
  }
}

}  // namespace

std::string toString(PredictorType v) {
  switch (v) {
    case PredictorType::kMod:
      return "mod";
    case PredictorType::kCvm:
      return "cvm";
    case PredictorType::kForecaster:
      return "forecaster";
    case PredictorType::kPool:
      return "pool";
  }
  return "?";
}

std::string toString(PoolPoint v) { return v == PoolPoint::kModel ? "model" : "rollouts"; }

PredictorType parsePredictorType(const std::string& name) {
  return io::parseChoice(predictorTypes(), name, "predictor.type");
}

std::string toString(ForecasterMapCheck v) {
  return v == ForecasterMapCheck::kHash ? "hash" : "type";
}

const io::Fields<PredictConfig>& PredictConfig::fields() {
  using O = PredictConfig;
  static const auto f = io::Fields<O>("")
                            .group(predictorSection())
                            .section(&O::evaluation, evaluationFields())
                            .section(&O::cvm, cvmFields())
                            .section(&O::forecaster, forecasterFields())
                            .writtenIf([](const O& c) {
                              return c.type == PredictorType::kForecaster ||
                                     c.type == PredictorType::kPool || !c.forecaster.model.empty();
                            });
  return f;
}

void PredictConfig::validate() const {
  predictor.validate();
  evaluation.validate(predictor);
  cvm.validate();
  const double s = forecaster.pool_share;
  if (!(s > 0.0 && s < 1.0))
    throw InvalidArgument(
        validate::message("forecaster.pool_share", validate::show(s), "must be in (0, 1)"));
  const double c = forecaster.spread_scale;
  if (!(c > 0.0 && c <= 100.0))  // 1e30 served minADE of 1e29 m
    throw InvalidArgument(
        validate::message("forecaster.spread_scale", validate::show(c), "must be in (0, 100]"));
  const double beta = forecaster.spread_exponent;
  if (!(beta >= -1.0 && beta <= 1.0))
    throw InvalidArgument(validate::message("forecaster.spread_exponent", validate::show(beta),
                                            "must be in [-1, 1]"));
  if (type == PredictorType::kPool) {
    const int k = predictor.num_rollouts;
    const long kf = std::lround(s * k);
    if (kf < 1 || kf > k - 1)
      throw InvalidArgument(validate::message(
          "forecaster.pool_share", validate::show(s),
          "round(pool_share x predictor.num_rollouts = " + std::to_string(k) + ") = " +
              std::to_string(kf) + " forecaster rollouts; a pool needs 1 to k - 1 of them"));
  }
}

std::string PredictConfig::forecasterModelPath() const {
  if (forecaster.model.empty()) return "";
  const std::filesystem::path p(forecaster.model);
  if (p.is_absolute() || source_dir.empty()) return forecaster.model;
  return (std::filesystem::path(source_dir) / p).lexically_normal().string();
}

std::string PredictConfig::where(const std::string& message) const {
  if (source.empty()) return "";
  std::size_t best = 0;
  int line = 0;
  for (const auto& [key, l] : key_lines)
    if (key.size() > best && message.compare(0, key.size(), key) == 0 &&
        message.compare(key.size(), 3, " = ") == 0) {
      best = key.size();
      line = l;
    }
  return best ? source + ":" + std::to_string(line) + ": " : source + ": ";
}

PredictConfig parsePredictConfig(const std::string& yaml_text, const std::string& source) {
  const YAML::Node root = io::loadYamlString(yaml_text, source);  // with the nesting guard
  PredictConfig cfg;
  io::ConfigMarks marks;
  PredictConfig::fields().read(root, source, cfg, &marks);
  io::checkWithMarks([&] { cfg.validate(); }, source, marks);
  cfg.source = source;
  readKeyLines(root, cfg.key_lines);
  return cfg;
}

PredictConfig loadPredictConfig(const std::string& path) {
  // A folder opens and reads as nothing: a config of the defaults (`predict --config /tmp`).
  PredictConfig cfg = parsePredictConfig(io::readYamlFile(path), path);
  const auto dir = std::filesystem::path(path).parent_path();
  cfg.source_dir = dir.empty() ? "." : dir.string();
  return cfg;
}

std::string toYaml(const PredictConfig& c) { return PredictConfig::fields().toYaml(c); }

int poolForecasterRollouts(const PredictConfig& c) {
  const int k = c.predictor.num_rollouts;
  const int kf = poolFirstRollouts(c.forecaster.pool_share, k);
  if (kf < 1 || kf > k - 1)
    throw InvalidArgument("forecaster.pool_share = " + formatNumber(c.forecaster.pool_share) +
                          "; round(pool_share x predictor.num_rollouts = " + std::to_string(k) +
                          ") = " + std::to_string(kf) +
                          " forecaster rollouts; a pool needs 1 to k - 1 of them");
  return kf;
}

void applyPoolPoint(PredictConfig& c) {
  if (c.forecaster.pool_point != PoolPoint::kModel) return;
  c.evaluation.point_prediction = PointPrediction::kModel;
  c.evaluation.cvm_blend_time_s = 0.0;
}

DerivedProtocol deriveProtocol(const std::vector<Trajectory>& trajectories) {
  DerivedProtocol d;
  d.median_step_s = medianStepS(trajectories);
  const double m = d.median_step_s;
  const auto num = [](double v) { return formatNumber(v); };
  // No protocol fits a recording sampled more slowly than every 10 s (1 s steps would be read off
  // straight lines between its points), or faster than 1 kHz: most often a time column in
  // milliseconds, or one that is not time at all.
  if (m > 10.0 || m < 1e-3)
    throw InvalidArgument(
        "median time between points " + num(m) +
        " s: no protocol fits (the 1 Hz and 2.5 Hz protocols read recordings of 1 ms to 10 s "
        "steps); is the time column in seconds? Give a --config with the step to forecast");
  // The nearer protocol by the ratio of the steps: 1 s above √(1 · 0.4) = 0.632 s, 0.4 s below.
  const bool slow = m >= std::sqrt(0.4);
  PredictConfig& c = d.config;
  if (slow) {
    c.predictor.dt_s = 1.0;
    c.predictor.horizon_s = 60.0;
    c.evaluation.observe_points = 4;
    c.evaluation.horizons_s = {10, 20, 30, 40, 50, 60};
  } else {
    c.predictor.dt_s = 0.4;
    c.predictor.horizon_s = 12.0;
    c.evaluation.observe_points = 8;
    c.evaluation.horizons_s = {4.8, 12.0};
  }
  const double dt = c.predictor.dt_s;
  if (std::abs(m / dt - 1.0) > 0.1) d.resample_step_s = dt;
  d.choices.push_back(
      "median time between points " + num(m) + " s (about " + num(1.0 / m) + " Hz): the " +
      (slow ? "1 Hz protocol (ATC)" : "2.5 Hz protocol (ETH/UCY, THÖR)") +
      (d.resample_step_s > 0.0
           ? ", the nearer of the two; the trajectories are resampled to " + num(dt) + " s steps"
           : ""));
  d.choices.push_back("predictor.dt_s = " + num(dt) +
                      ", predictor.horizon_s = " + num(c.predictor.horizon_s));
  std::string hs;
  for (const double h : c.evaluation.horizons_s) hs += (hs.empty() ? "" : ", ") + num(h);
  d.choices.push_back("evaluation.observe_points = " + std::to_string(c.evaluation.observe_points) +
                      " (" + num(std::round((c.evaluation.observe_points - 1) * dt * 1e6) / 1e6) +
                      " s observed), evaluation.horizons_s = [" + hs + "]");
  c.evaluation.resample_to_step = true;
  d.choices.push_back(
      "evaluation.resample_to_step = true (a recording of another rate is resampled to the step)");
  c.evaluation.horizon_tolerance_s = 0.1;
  d.choices.push_back("evaluation.horizon_tolerance_s = 0.1 (timestamp jitter)");
  c.predictor.num_rollouts = 20;
  d.choices.push_back("predictor.num_rollouts = 20 (k of the KDE-NLL and minADE)");
  c.predictor.no_information = NoInformation::kConstantVelocity;
  d.choices.push_back(
      "predictor.no_information = constant_velocity (every method scored at every horizon)");
  c.evaluation.point_prediction = PointPrediction::kGeometricMedian;
  d.choices.push_back("evaluation.point_prediction = geometric_median");
  d.choices.push_back(
      "evaluation.kde_bandwidth_floor_m = " + num(c.evaluation.kde_bandwidth_floor_m) +
      ", kde_bandwidth_growth_mps = 0 (the standard KDE-NLL)");
  d.choices.push_back("cvm: the deterministic constant-velocity floor (no noise, 1 rollout)");
  c.validate();
  return d;
}

void forecasterGridFromConfig(const PredictConfig& config, ForecasterHeader& header) {
  header.dt_s = config.predictor.dt_s;
  header.observe_points = config.evaluation.observe_points;
  try {
    header.horizon_steps =
        forecasterHorizonSteps(config.predictor.dt_s, config.predictor.horizon_s);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(config.where(e.what()) + e.what());
  }
}

double deriveForecasterGrid(const std::vector<Trajectory>& trajectories, ForecasterHeader& h,
                            const std::string& key, const std::string& suffix) {
  const bool any_step = std::any_of(trajectories.begin(), trajectories.end(),
                                    [](const Trajectory& t) { return t.points.size() > 1; });
  if (!any_step) throw InvalidArgument(key + ": no trajectory with two points" + suffix);
  const DerivedProtocol proto = deriveProtocol(trajectories);
  h.dt_s = proto.config.predictor.dt_s;
  h.observe_points = proto.config.evaluation.observe_points;
  h.horizon_steps = proto.config.predictor.numSteps();
  return proto.median_step_s;
}

}  // namespace lhmp::predictor
