// The predictor's options (the enum names, validate(), the step count), the start state from the
// observed window, the standard-normal quantile of the stratified start noise and the
// per-trajectory seed: everything of lhmp/predictor/Predictor.hpp that is not a predictor's
// rollout loop (Predictor.cpp).

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Validate.hpp"
#include "lhmp/predictor/OptionRules.hpp"
#include "lhmp/predictor/Predictor.hpp"

namespace lhmp::predictor {
namespace {

std::string num(double v) { return formatNumber(v); }

}  // namespace
NoInformation parseNoInformation(const std::string& name) {
  if (name == "stop") return NoInformation::kStop;
  if (name == "constant_velocity") return NoInformation::kConstantVelocity;
  throw InvalidArgument("no_information = '" + name + "'; known: stop, constant_velocity");
}

std::string toString(NoInformation v) {
  return v == NoInformation::kStop ? "stop" : "constant_velocity";
}

LocationChoice parseLocationChoice(const std::string& name) {
  if (name == "nearest") return LocationChoice::kNearest;
  if (name == "largest_motion_ratio") return LocationChoice::kLargestMotionRatio;
  if (name == "pooled") return LocationChoice::kPooled;
  throw InvalidArgument("location_choice = '" + name +
                        "'; known: nearest, largest_motion_ratio, pooled");
}

std::string toString(LocationChoice v) {
  switch (v) {
    case LocationChoice::kNearest:
      return "nearest";
    case LocationChoice::kLargestMotionRatio:
      return "largest_motion_ratio";
    case LocationChoice::kPooled:
      return "pooled";
  }
  return "nearest";
}

ComponentDraw parseComponentDraw(const std::string& name) {
  if (name == "weights") return ComponentDraw::kWeights;
  if (name == "current_velocity") return ComponentDraw::kCurrentVelocity;
  if (name == "persistent") return ComponentDraw::kPersistent;
  throw InvalidArgument("component_draw = '" + name +
                        "'; known: weights, current_velocity, persistent");
}

std::string toString(ComponentDraw v) {
  switch (v) {
    case ComponentDraw::kWeights:
      return "weights";
    case ComponentDraw::kCurrentVelocity:
      return "current_velocity";
    case ComponentDraw::kPersistent:
      return "persistent";
  }
  return "weights";
}

StartVelocity parseStartVelocity(const std::string& name) {
  if (name == "columns") return StartVelocity::kColumns;
  if (name == "displacements") return StartVelocity::kDisplacements;
  throw InvalidArgument("start_velocity = '" + name + "'; known: columns, displacements");
}

std::string toString(StartVelocity v) {
  return v == StartVelocity::kColumns ? "columns" : "displacements";
}

NoiseSampling parseNoiseSampling(const std::string& name) {
  if (name == "random") return NoiseSampling::kRandom;
  if (name == "stratified") return NoiseSampling::kStratified;
  throw InvalidArgument("start_noise_sampling = '" + name + "'; known: random, stratified");
}

std::string toString(NoiseSampling v) {
  return v == NoiseSampling::kRandom ? "random" : "stratified";
}

namespace {
// c[0] + c[1] r + ... + c[7] r^7 (Horner).
double poly7(const double (&c)[8], double r) {
  double v = c[7];
  for (int i = 6; i >= 0; --i) v = v * r + c[i];
  return v;
}
}  // namespace

double normalQuantile(double p) {
  // Wichura, M. J. (1988), Algorithm AS 241: The percentage points of the normal distribution
  // (PPND16), Applied Statistics 37, 477-484; coefficients from the lowest power up.
  static constexpr double a[8] = {
      3.387132872796366608,  133.14166789178437745, 1971.5909503065514427, 13731.693765509461125,
      45921.953931549871457, 67265.770927008700853, 33430.575583588128105, 2509.0809287301226727};
  static constexpr double b[8] = {1.0,
                                  42.313330701600911252,
                                  687.1870074920579083,
                                  5394.1960214247511077,
                                  21213.794301586595867,
                                  39307.89580009271061,
                                  28729.085735721942674,
                                  5226.495278852545925};
  static constexpr double c[8] = {1.42343711074968357734,   4.6303378461565452959,
                                  5.7694972214606914055,    3.64784832476320460504,
                                  1.27045825245236838258,   0.24178072517745061177,
                                  0.0227238449892691845833, 7.7454501427834140764e-4};
  static constexpr double d[8] = {1.0,
                                  2.05319162663775882187,
                                  1.6763848301838038494,
                                  0.68976733498510000455,
                                  0.14810397642748007459,
                                  0.0151986665636164571966,
                                  5.475938084995344946e-4,
                                  1.05075007164441684324e-9};
  static constexpr double e[8] = {6.6579046435011037772,     5.4637849111641143699,
                                  1.7848265399172913358,     0.29656057182850489123,
                                  0.026532189526576123093,   0.0012426609473880784386,
                                  2.71155556874348757815e-5, 2.01033439929228813265e-7};
  static constexpr double f[8] = {1.0,
                                  0.59983220655588793769,
                                  0.13692988092273580531,
                                  0.0148753612908506148525,
                                  7.868691311456132591e-4,
                                  1.8463183175100546818e-5,
                                  1.4215117583164458887e-7,
                                  2.04426310338993978564e-15};
  if (std::isnan(p) || p < 0.0 || p > 1.0) return std::numeric_limits<double>::quiet_NaN();
  if (p == 0.0) return -INFINITY;
  if (p == 1.0) return INFINITY;
  const double q = p - 0.5;
  if (std::abs(q) <= 0.425) {
    const double r = 0.180625 - q * q;
    return q * poly7(a, r) / poly7(b, r);
  }
  const double r = std::sqrt(-std::log(q < 0.0 ? p : 1.0 - p));
  const double v =
      r <= 5.0 ? poly7(c, r - 1.6) / poly7(d, r - 1.6) : poly7(e, r - 5.0) / poly7(f, r - 5.0);
  return q < 0.0 ? -v : v;
}

CvmStartVelocity parseCvmStartVelocity(const std::string& name) {
  if (name == "predictor") return CvmStartVelocity::kPredictor;
  if (name == "columns") return CvmStartVelocity::kColumns;
  if (name == "displacements") return CvmStartVelocity::kDisplacements;
  throw InvalidArgument("start_velocity = '" + name +
                        "'; known: predictor, columns, displacements");
}

std::string toString(CvmStartVelocity v) {
  switch (v) {
    case CvmStartVelocity::kPredictor:
      return "predictor";
    case CvmStartVelocity::kColumns:
      return "columns";
    case CvmStartVelocity::kDisplacements:
      return "displacements";
  }
  return "predictor";
}

void PredictorOptions::validate() const {
  validate::check("predictor.dt_s", dt_s, rules::dtS());
  validate::check("predictor.horizon_s", horizon_s, rules::horizonS());
  validate::require(horizon_s / dt_s <= rules::kMaxSteps, "predictor.horizon_s", horizon_s,
                    "must be <= 1e6 steps of predictor.dt_s = " + num(dt_s));
  validate::check("predictor.num_rollouts", num_rollouts, rules::numRollouts());
  validate::check("predictor.beta", beta, rules::beta());
  validate::check("predictor.velocity_sigma_steps", velocity_sigma_steps,
                  rules::velocitySigmaSteps());
  validate::check("predictor.search_radius_m", search_radius_m, rules::searchRadiusM());
  validate::check("predictor.max_occupancy_redraws", max_occupancy_redraws,
                  rules::maxOccupancyRedraws());
  validate::check("predictor.min_coverage", min_coverage, rules::minCoverage());
  validate::check("predictor.group_radius_m", group_radius_m, rules::groupRadiusM());
  validate::check("predictor.group_speed_difference_mps", group_speed_difference_mps,
                  rules::groupSpeedDifferenceMps());
  validate::check("predictor.group_weight", group_weight, rules::groupWeight());
  validate::check("predictor.group_min_speed_mps", group_min_speed_mps, rules::groupMinSpeedMps());
  validate::check("predictor.speed_relaxation_time_s", speed_relaxation_time_s,
                  rules::speedRelaxationTimeS());
  validate::require(!(speed_blending && speed_relaxation_time_s > 0.0),
                    "predictor.speed_relaxation_time_s", speed_relaxation_time_s,
                    "must be 0 with predictor.speed_blending = true (two speed rules)");
  validate::check("predictor.speed_decay_time_s", speed_decay_time_s, rules::speedDecayTimeS());
  validate::check("predictor.speed_decay_exponent", speed_decay_exponent,
                  rules::speedDecayExponent());
  validate::check("predictor.beta_ramp_s", beta_ramp_s, rules::betaRampS());
  validate::check("predictor.start_heading_sigma_rad", start_heading_sigma_rad,
                  rules::startHeadingSigmaRad());
  validate::check("predictor.start_speed_sigma_mps", start_speed_sigma_mps,
                  rules::startSpeedSigmaMps());
  validate::check("predictor.mixture_cvm_share", mixture_cvm_share, rules::mixtureCvmShare());
  validate::check("predictor.heading_noise_rad_per_sqrt_s", heading_noise_rad_per_sqrt_s,
                  rules::headingNoiseRadPerSqrtS());
  validate::check("predictor.stop_rate_per_s", stop_rate_per_s, rules::stopRatePerS());
  validate::check("predictor.position_noise_m_per_sqrt_s", position_noise_m_per_sqrt_s,
                  rules::positionNoiseMPerSqrtS());
  validate::check("predictor.speed_noise_mps_per_sqrt_s", speed_noise_mps_per_sqrt_s,
                  rules::speedNoiseMpsPerSqrtS());
  validate::check("predictor.resample_factor", resample_factor, rules::resampleFactor());
  validate::check("predictor.resample_temperature", resample_temperature,
                  rules::resampleTemperature());
  validate::require(static_cast<double>(resample_factor) * num_rollouts <= 100000.0,
                    "predictor.resample_factor", resample_factor,
                    "resample_factor * num_rollouts must be <= 100000 candidates");
  validate::check("predictor.mixture_heading_sigma_rad", mixture_heading_sigma_rad,
                  rules::headingSigmaRad());
  validate::check("predictor.mixture_speed_sigma_mps", mixture_speed_sigma_mps,
                  rules::speedSigmaMps());
}

int PredictorOptions::mixtureCvmRollouts() const {
  if (!(mixture_cvm_share > 0.0)) return 0;
  const int n = static_cast<int>(std::lround(mixture_cvm_share * num_rollouts));
  return std::clamp(n, 0, std::max(0, num_rollouts - 1));
}

int PredictorOptions::numSteps() const {
  return static_cast<int>(std::ceil(horizon_s / dt_s - 1e-9));
}

StartState estimateStartState(const std::vector<TrajectoryPoint>& observed, double sigma_steps) {
  if (observed.empty()) throw InvalidArgument("estimateStartState: the observed window is empty");
  if (!(std::isfinite(sigma_steps) && sigma_steps > 0.0))
    throw InvalidArgument("estimateStartState: sigma_steps = " + num(sigma_steps) +
                          "; must be finite and > 0");
  const std::size_t n = observed.size();
  double w_sum = 0.0, speed = 0.0, s = 0.0, c = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = static_cast<double>(n - 1 - i);
    const double w = std::exp(-d * d / (2.0 * sigma_steps * sigma_steps));
    const auto& p = observed[i];
    if (!std::isfinite(p.speed_mps) || !std::isfinite(p.heading_rad))
      throw InvalidArgument("estimateStartState: observed point " + std::to_string(i) +
                            " has a non-finite velocity");
    if (!std::isfinite(p.t_s) || !std::isfinite(p.x_m) || !std::isfinite(p.y_m))
      throw InvalidArgument("estimateStartState: observed point " + std::to_string(i) +
                            " has a non-finite time or position (t " + num(p.t_s) + ", x " +
                            num(p.x_m) + ", y " + num(p.y_m) + ")");
    if (p.speed_mps < 0.0)
      throw InvalidArgument("estimateStartState: observed point " + std::to_string(i) +
                            " has speed " + num(p.speed_mps) + "; must be >= 0");
    w_sum += w;
    speed += w * p.speed_mps;
    s += w * std::sin(p.heading_rad);
    c += w * std::cos(p.heading_rad);
  }
  StartState st;
  st.t_s = observed.back().t_s;
  st.x_m = observed.back().x_m;
  st.y_m = observed.back().y_m;
  st.speed_mps = speed / w_sum;
  st.heading_rad =
      (s == 0.0 && c == 0.0) ? wrapTo2Pi(observed.back().heading_rad) : wrapTo2Pi(std::atan2(s, c));
  return st;
}

StartState estimateStartState(const std::vector<TrajectoryPoint>& observed,
                              const PredictorOptions& options) {
  if (options.start_velocity == StartVelocity::kColumns || observed.size() < 2)
    return estimateStartState(observed, options.velocity_sigma_steps);
  std::vector<TrajectoryPoint> moved(observed.begin() + 1, observed.end());
  for (std::size_t i = 0; i < moved.size(); ++i) {
    const TrajectoryPoint& a = observed[i];
    TrajectoryPoint& b = moved[i];
    const double dt = b.t_s - a.t_s;
    if (!(dt > 0.0))
      throw InvalidArgument("estimateStartState: observed points " + std::to_string(i) + " and " +
                            std::to_string(i + 1) + " have non-increasing times (" + num(a.t_s) +
                            ", " + num(b.t_s) + " s)");
    const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
    b.speed_mps = std::hypot(dx, dy) / dt;
    b.heading_rad = b.speed_mps > 0.0 ? wrapTo2Pi(std::atan2(dy, dx))
                                      : (i > 0 ? moved[i - 1].heading_rad : a.heading_rad);
  }
  return estimateStartState(moved, options.velocity_sigma_steps);
}

std::uint64_t trajectorySeed(std::uint64_t seed, std::uint64_t index) {
  auto mix = [](std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  return mix(mix(seed) ^ index);
}

}  // namespace lhmp::predictor
