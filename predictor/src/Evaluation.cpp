#include "lhmp/predictor/Evaluation.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <sstream>
#include <string>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/mod/Validate.hpp"
#include "lhmp/predictor/Forecaster.hpp"
#include "lhmp/predictor/OptionRules.hpp"

namespace lhmp::predictor {
namespace {

std::string fmtNum(double v) { return formatNumber(v); }

int horizonSteps(double horizon_s, double dt_s) {
  return static_cast<int>(std::lround(horizon_s / dt_s));
}

}  // namespace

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

std::optional<Eigen::Vector2d> interpolatePosition(const std::vector<TrajectoryPoint>& points,
                                                   double t_s, double tolerance_s) {
  if (points.empty() || !std::isfinite(t_s)) return std::nullopt;
  const auto& first = points.front();
  const auto& last = points.back();
  if (t_s < first.t_s) {
    if (t_s >= first.t_s - tolerance_s) return Eigen::Vector2d(first.x_m, first.y_m);
    return std::nullopt;
  }
  if (t_s >= last.t_s) {
    if (t_s <= last.t_s + tolerance_s) return Eigen::Vector2d(last.x_m, last.y_m);
    return std::nullopt;
  }
  // First point strictly after t; its predecessor is at or before t.
  const auto it = std::upper_bound(points.begin(), points.end(), t_s,
                                   [](double t, const TrajectoryPoint& p) { return t < p.t_s; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double span = b.t_s - a.t_s;
  const double u = span > 0.0 ? (t_s - a.t_s) / span : 1.0;
  return Eigen::Vector2d(a.x_m + u * (b.x_m - a.x_m), a.y_m + u * (b.y_m - a.y_m));
}

std::vector<TrajectoryPoint> observedWindow(const Trajectory& trajectory, std::size_t count) {
  const auto& p = trajectory.points;
  if (count == 0 || count > p.size())
    throw InvalidArgument("observedWindow: " + std::to_string(count) + " observed points of a " +
                          std::to_string(p.size()) + "-point trajectory (person " +
                          std::to_string(trajectory.person_id) + ")");
  std::vector<TrajectoryPoint> obs(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(count));
  if (!trajectory.velocities_from_positions) return obs;
  if (count < 2)
    throw InvalidArgument(
        "evaluation.observe_points = 1: the velocities of this recording are differentiated from "
        "positions, so a start velocity needs at least 2 observed positions (with one, it would "
        "use the first predicted position)");
  // The readers' points are sorted with distinct times, so the backward difference exists.
  const auto [vx, vy] = *observedVelocity(trajectory, count - 1);
  TrajectoryPoint& last = obs.back();
  last.speed_mps = std::hypot(vx, vy);
  last.heading_rad =
      last.speed_mps > 0.0 ? wrapTo2Pi(std::atan2(vy, vx)) : obs[count - 2].heading_rad;
  return obs;
}

std::vector<Trajectory> predictionStarts(const std::vector<Trajectory>& trajectories,
                                         const EvaluationOptions& options) {
  if (!(options.start_stride_s > 0.0) || options.horizons_s.empty()) return trajectories;
  const std::size_t obs = static_cast<std::size_t>(std::max(1, options.observe_points));
  const double first_h = options.horizons_s.front();
  const double last_h = options.horizons_s.back();
  const double stride = options.start_stride_s;
  std::vector<Trajectory> windows;
  for (const auto& traj : trajectories) {
    const auto& p = traj.points;
    if (p.size() < obs + 1) continue;
    const double t_first = p.front().t_s;
    std::size_t k = 0;
    std::size_t end = 0;      // one past the last point a window needs (monotone in k)
    double next_t = t_first;  // the next start time t_first + j·stride
    while (true) {
      // 1e−9 s absorbs the rounding of exact multiples.
      while (k < p.size() && p[k].t_s < next_t - 1e-9) ++k;
      if (k + obs >= p.size()) break;  // fewer than obs + 1 points left
      const double t0 = p[k + obs - 1].t_s;
      if (p.back().t_s < t0 + first_h - options.horizon_tolerance_s) break;  // later ones neither
      // Up to and including the first point at or after the last horizon: enough for the
      // interpolated ground truth there.
      end = std::max(end, k + obs + 1);
      while (end < p.size() && p[end - 1].t_s < t0 + last_h) ++end;
      Trajectory w;
      w.person_id = traj.person_id;
      w.velocities_from_positions = traj.velocities_from_positions;
      w.source = traj.source;
      w.points.assign(p.begin() + static_cast<std::ptrdiff_t>(k),
                      p.begin() + static_cast<std::ptrdiff_t>(end));
      windows.push_back(std::move(w));
      // The next start: the first multiple of the stride after this point (a gap in the
      // trajectory skips the multiples inside it); a point starts one window at most.
      next_t = t_first + (std::floor((p[k].t_s - t_first + 1e-9) / stride) + 1.0) * stride;
      ++k;
    }
  }
  return windows;
}

const std::vector<Trajectory>& evaluatedTrajectories(const EvaluationRun& run,
                                                     const std::vector<Trajectory>& input) {
  return run.windowed ? run.windows : input;
}

bool isIdle(const Trajectory& trajectory, int window_points, double min_distance_m) {
  if (window_points <= 0) return false;
  const auto& p = trajectory.points;
  const double d2 = min_distance_m * min_distance_m;
  for (std::size_t i = 0; i + window_points < p.size(); ++i) {
    const double dx = p[i + window_points].x_m - p[i].x_m;
    const double dy = p[i + window_points].y_m - p[i].y_m;
    if (dx * dx + dy * dy < d2) return true;
  }
  return false;
}

bool isIdleSeconds(const Trajectory& trajectory, double window_s, double min_distance_m) {
  if (!(window_s > 0.0)) return false;
  const auto& p = trajectory.points;
  const double d2 = min_distance_m * min_distance_m;
  std::size_t j = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    // First point at least window_s after point i (1e−9 s absorbs rounding of exact multiples).
    j = std::max(j, i + 1);
    while (j < p.size() && p[j].t_s < p[i].t_s + window_s - 1e-9) ++j;
    if (j >= p.size()) break;
    const double dx = p[j].x_m - p[i].x_m;
    const double dy = p[j].y_m - p[i].y_m;
    if (dx * dx + dy * dy < d2) return true;
  }
  return false;
}

bool isIdle(const Trajectory& trajectory, const EvaluationOptions& options) {
  return isIdle(trajectory, options.idle_window_points, options.idle_min_distance_m) ||
         isIdleSeconds(trajectory, options.idle_window_s, options.idle_min_distance_m);
}

double meanLogDensity(const Rollout& rollout, int n, bool executed) {
  double sum = 0.0;
  int count = 0;
  const int m = std::min<int>(n, static_cast<int>(rollout.points.size()));
  for (int i = 0; i < m; ++i) {
    const double ld =
        executed ? rollout.points[i].executed_log_density : rollout.points[i].log_density;
    if (std::isfinite(ld)) {
      sum += ld;
      ++count;
    }
  }
  return count == 0 ? -INFINITY : sum / count;
}

namespace {
std::vector<std::size_t> allRollouts(const Prediction& prediction) {
  std::vector<std::size_t> all(prediction.rollouts.size());
  for (std::size_t r = 0; r < all.size(); ++r) all[r] = r;
  return all;
}
}  // namespace

std::size_t mostLikelyRollout(const Prediction& prediction, int n, bool executed) {
  if (prediction.rollouts.empty())
    throw InvalidArgument("mostLikelyRollout: the prediction has no rollout");
  return mostLikelyRollout(prediction, n, allRollouts(prediction), executed);
}

std::size_t mostLikelyRollout(const Prediction& prediction, int n,
                              const std::vector<std::size_t>& candidates, bool executed) {
  if (candidates.empty()) throw InvalidArgument("mostLikelyRollout: no candidate rollout");
  std::size_t best = candidates[0];
  double best_ld = -INFINITY;
  bool first = true;
  for (const std::size_t r : candidates) {
    if (r >= prediction.rollouts.size())
      throw InvalidArgument("mostLikelyRollout: candidate " + std::to_string(r) +
                            " is not a rollout of the prediction");
    const double ld = meanLogDensity(prediction.rollouts[r], n, executed);
    if (first || ld > best_ld) {
      best_ld = ld;
      best = r;
      first = false;
    }
  }
  return best;
}

std::vector<Eigen::Vector2d> heldPositions(const Prediction& prediction, std::size_t r, int n) {
  const auto& rp = prediction.rollouts.at(r).points;
  std::vector<Eigen::Vector2d> out;
  out.reserve(std::max(0, n));
  Eigen::Vector2d held(prediction.start.x_m, prediction.start.y_m);
  for (int i = 0; i < n; ++i) {
    if (i < static_cast<int>(rp.size())) held = Eigen::Vector2d(rp[i].x_m, rp[i].y_m);
    out.push_back(held);
  }
  return out;
}

Eigen::Vector2d geometricMedian(const std::vector<Eigen::Vector2d>& points,
                                const std::vector<double>& weights) {
  if (points.empty() || points.size() != weights.size())
    throw InvalidArgument("geometricMedian: needs as many weights as points, at least one");
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  double w_sum = 0.0;
  for (std::size_t j = 0; j < points.size(); ++j) {
    x += weights[j] * points[j];
    w_sum += weights[j];
  }
  if (!(w_sum > 0.0)) throw InvalidArgument("geometricMedian: the weights sum to 0");
  x /= w_sum;
  for (int it = 0; it < 100; ++it) {
    Eigen::Vector2d num = Eigen::Vector2d::Zero();
    double den = 0.0;
    for (std::size_t j = 0; j < points.size(); ++j) {
      if (weights[j] <= 0.0) continue;
      // A point at the estimate would divide by 0; its pull is bounded by the 1e−9 m guard.
      const double d = std::max((points[j] - x).norm(), 1e-9);
      num += (weights[j] / d) * points[j];
      den += weights[j] / d;
    }
    const Eigen::Vector2d next = num / den;
    const double step = (next - x).norm();
    x = next;
    if (step < 1e-6) break;
  }
  return x;
}

PointPath pointPrediction(const Prediction& prediction, int n, PointPrediction which,
                          const std::vector<std::size_t>& candidates, double weight_temperature) {
  if (candidates.empty()) throw InvalidArgument("pointPrediction: no candidate rollout");
  if (which == PointPrediction::kModel) {
    if (!prediction.point.empty()) {  // the predictor's own forecast (held past its end)
      PointPath own;
      for (int i = 0; i < n; ++i)
        own.positions.push_back(
            prediction.point[std::min<std::size_t>(i, prediction.point.size() - 1)]);
      return own;
    }
    which = PointPrediction::kMean;
  }
  for (const std::size_t r : candidates)
    if (r >= prediction.rollouts.size())
      throw InvalidArgument("pointPrediction: candidate " + std::to_string(r) +
                            " is not a rollout of the prediction");
  PointPath out;
  switch (which) {
    case PointPrediction::kSampledDensity:
    case PointPrediction::kExecutedDensity:
      out.rollout =
          mostLikelyRollout(prediction, n, candidates, which == PointPrediction::kExecutedDensity);
      break;
    case PointPrediction::kMean:
    case PointPrediction::kWeightedMean:
    case PointPrediction::kGeometricMedian: {
      std::vector<double> w(candidates.size(), 1.0);
      if (which != PointPrediction::kMean) {
        double best = -INFINITY;
        for (std::size_t c = 0; c < candidates.size(); ++c) {
          w[c] = meanLogDensity(prediction.rollouts[candidates[c]], n, /*executed=*/true);
          best = std::max(best, w[c]);
        }
        // exp(τ (ℓ − max ℓ)); −∞ weighs 0 (also with τ = 0), all −∞: equal weights.
        for (double& v : w)
          v = !std::isfinite(best) ? 1.0
              : !std::isfinite(v)  ? 0.0
                                   : std::exp(weight_temperature * (v - best));
      }
      const bool median = which == PointPrediction::kGeometricMedian;
      Eigen::Vector2d held(prediction.start.x_m, prediction.start.y_m);
      std::vector<Eigen::Vector2d> pts;
      std::vector<double> pw;
      for (int i = 0; i < n; ++i) {
        Eigen::Vector2d sum = Eigen::Vector2d::Zero();
        double weight = 0.0;
        pts.clear();
        pw.clear();
        for (std::size_t c = 0; c < candidates.size(); ++c) {
          const auto& rp = prediction.rollouts[candidates[c]].points;
          if (i < static_cast<int>(rp.size()) && w[c] > 0.0) {
            const Eigen::Vector2d p(rp[i].x_m, rp[i].y_m);
            sum += w[c] * p;
            weight += w[c];
            if (median) {
              pts.push_back(p);
              pw.push_back(w[c]);
            }
          }
        }
        if (weight > 0.0) held = median ? geometricMedian(pts, pw) : Eigen::Vector2d(sum / weight);
        out.positions.push_back(held);
      }
      return out;
    }
    case PointPrediction::kMedoid: {
      std::vector<std::vector<Eigen::Vector2d>> paths;
      for (const std::size_t r : candidates) paths.push_back(heldPositions(prediction, r, n));
      double best = INFINITY;
      for (std::size_t a = 0; a < paths.size(); ++a) {
        double cost = 0.0;
        for (std::size_t b = 0; b < paths.size(); ++b)
          for (int i = 0; i < n && a != b; ++i) cost += (paths[a][i] - paths[b][i]).norm();
        if (cost < best) {
          best = cost;
          out.rollout = candidates[a];
        }
      }
      break;
    }
  }
  out.positions = heldPositions(prediction, *out.rollout, n);
  return out;
}

PointPath pointPrediction(const Prediction& prediction, int n, PointPrediction which,
                          double weight_temperature) {
  return pointPrediction(prediction, n, which, allRollouts(prediction), weight_temperature);
}

PointPath blendWithConstantVelocity(PointPath path, const StartState& start, double dt_s,
                                    double tau_s) {
  if (!(tau_s > 0.0)) return path;
  const Eigen::Vector2d p0(start.x_m, start.y_m);
  const Eigen::Vector2d v0 =
      start.speed_mps * Eigen::Vector2d(std::cos(start.heading_rad), std::sin(start.heading_rad));
  for (std::size_t i = 0; i < path.positions.size(); ++i) {
    const double t = static_cast<double>(i + 1) * dt_s;
    const double w = std::exp(-t / tau_s);
    path.positions[i] = w * (p0 + t * v0) + (1.0 - w) * path.positions[i];
  }
  path.rollout.reset();
  return path;
}

PointPath pointPrediction(const Prediction& prediction, int n, const EvaluationOptions& options,
                          double dt_s) {
  return blendWithConstantVelocity(
      pointPrediction(prediction, n, options.point_prediction, options.weight_temperature),
      prediction.start, dt_s, options.cvm_blend_time_s);
}

namespace {

// The KDE of kdeNll: sample covariance (m − 1; 0 for one sample) and H = m^(−1/3) Σ̂ + floor² I.
struct Kde {
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d h;
  Eigen::Matrix2d h_inv;
  double det = 0.0;
};

Kde kdeOf(const std::vector<Eigen::Vector2d>& samples, double floor_m) {
  if (samples.empty()) throw InvalidArgument("kdeNll: no sample");
  Kde k;
  const double m = static_cast<double>(samples.size());
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : samples) mean += p;
  mean /= m;
  if (samples.size() > 1) {
    for (const auto& p : samples) k.cov += (p - mean) * (p - mean).transpose();
    k.cov /= (m - 1.0);
  }
  k.h = std::pow(m, -1.0 / 3.0) * k.cov + floor_m * floor_m * Eigen::Matrix2d::Identity();
  const Eigen::Matrix2d& h = k.h;
  k.det = h(0, 0) * h(1, 1) - h(0, 1) * h(1, 0);
  k.h_inv << h(1, 1) / k.det, -h(0, 1) / k.det, -h(1, 0) / k.det, h(0, 0) / k.det;
  return k;
}

// −½ dᵀ H⁻¹ d for every sample (d = x − sample) and their maximum.
double exponents(const std::vector<Eigen::Vector2d>& samples, const Kde& k,
                 const Eigen::Vector2d& x, std::vector<double>& e) {
  e.clear();
  e.reserve(samples.size());
  double e_max = -INFINITY;
  for (const auto& p : samples) {
    const Eigen::Vector2d d = x - p;
    e.push_back(-0.5 * d.dot(k.h_inv * d));
    e_max = std::max(e_max, e.back());
  }
  return e_max;
}

double nllOf(const std::vector<Eigen::Vector2d>& samples, const Kde& k, const Eigen::Vector2d& x,
             double max_nll) {
  const double m = static_cast<double>(samples.size());
  const double log_norm = -std::log(2.0 * M_PI) - 0.5 * std::log(k.det) - std::log(m);
  // log Σ_j exp(−½ d_jᵀ H⁻¹ d_j), stably.
  std::vector<double> e;
  const double e_max = exponents(samples, k, x, e);
  double sum = 0.0;
  for (const double v : e) sum += std::exp(v - e_max);
  const double nll = -(log_norm + e_max + std::log(sum));
  return std::isfinite(nll) ? std::min(nll, max_nll) : max_nll;
}

// Unnormalised density Σ_j exp(−½ d_jᵀ H⁻¹ d_j) on the cells of a grid (row-major, ny × nx, cell
// centres x0 + (c + ½) cell, y0 + (r + ½) cell). Along a row the exponent of one sample is a
// concave quadratic in x, so each row starts at the cell nearest its peak and walks outwards by
// ratios (two exp per sample and row, then products), stopping where the terms vanish.
std::vector<double> gridDensity(const std::vector<Eigen::Vector2d>& samples, const Kde& k,
                                double x0, double y0, double cell, int nx, int ny) {
  std::vector<double> d(static_cast<std::size_t>(nx) * ny, 0.0);
  const double a = k.h_inv(0, 0), b = k.h_inv(0, 1), c = k.h_inv(1, 1);
  const double step = cell;
  const double decay = std::exp(-a * step * step);
  for (const auto& s : samples)
    for (int r = 0; r < ny; ++r) {
      const double dy = y0 + (r + 0.5) * cell - s.y();
      // q(dx) = −½ (a dx² + 2 b dx dy + c dy²), largest at dx = −b dy / a.
      const double peak = s.x() - b * dy / a;
      const int c0 = std::clamp(static_cast<int>(std::floor((peak - x0) / cell)), 0, nx - 1);
      const double dx0 = x0 + (c0 + 0.5) * cell - s.x();
      const double q0 = -0.5 * (a * dx0 * dx0 + 2.0 * b * dx0 * dy + c * dy * dy);
      if (q0 < -700.0) continue;  // the whole row underflows
      double* row = d.data() + static_cast<std::size_t>(r) * nx;
      const double e0 = std::exp(q0);
      row[c0] += e0;
      // q(dx ± h) − q(dx) = −½ a (±2 dx h + h²) ∓ b dy h; the ratio shrinks by exp(−a h²) a cell.
      double v = e0, ratio = std::exp(-0.5 * a * (2.0 * dx0 * step + step * step) - b * dy * step);
      for (int cc = c0 + 1; cc < nx; ++cc) {
        v *= ratio;
        if (!(v > 1e-300)) break;
        row[cc] += v;
        ratio *= decay;
      }
      v = e0;
      ratio = std::exp(-0.5 * a * (-2.0 * dx0 * step + step * step) + b * dy * step);
      for (int cc = c0 - 1; cc >= 0; --cc) {
        v *= ratio;
        if (!(v > 1e-300)) break;
        row[cc] += v;
        ratio *= decay;
      }
    }
  return d;
}

}  // namespace

double kdeNll(const std::vector<Eigen::Vector2d>& samples, const Eigen::Vector2d& truth,
              double floor_m, double max_nll) {
  return nllOf(samples, kdeOf(samples, floor_m), truth, max_nll);
}

KdeScore kdeScore(const std::vector<Eigen::Vector2d>& samples, const Eigen::Vector2d& truth,
                  double floor_m, double max_nll) {
  const Kde k = kdeOf(samples, floor_m);
  KdeScore out;
  out.nll = nllOf(samples, k, truth, max_nll);
  const double tr = k.cov.trace();
  const double det_cov = k.cov(0, 0) * k.cov(1, 1) - k.cov(0, 1) * k.cov(1, 0);
  out.degenerate = !(tr > 0.0) || det_cov <= 1e-12 * 0.25 * tr * tr;
  // The grid of viz::kdeContours: the samples ± 4 bandwidths, square cells.
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& s : samples) {
    if (!std::isfinite(s.x()) || !std::isfinite(s.y()))
      throw InvalidArgument("kdeScore: a sample is not finite");
    x0 = std::min(x0, s.x());
    x1 = std::max(x1, s.x());
    y0 = std::min(y0, s.y());
    y1 = std::max(y1, s.y());
  }
  const double bx = 4.0 * std::sqrt(k.h(0, 0)), by = 4.0 * std::sqrt(k.h(1, 1));
  x0 -= bx;
  x1 += bx;
  y0 -= by;
  y1 += by;
  const double cell = std::max(x1 - x0, y1 - y0) / kKdeRegionCells;
  const int nx = std::max(1, static_cast<int>(std::ceil((x1 - x0) / cell - 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::ceil((y1 - y0) / cell - 1e-9)));
  std::vector<double> d = gridDensity(samples, k, x0, y0, cell, nx, ny);
  double total = 0.0;
  for (const double v : d) total += v;
  // Thresholds: the density of the cell at which the cumulated mass, highest cells first, first
  // reaches α. A max-heap pops the cells in that order without sorting the low ones (the same
  // thresholds as a full sort, in O(cells + popped · log cells)).
  const double masses[2] = {0.5, 0.9};
  std::make_heap(d.begin(), d.end());
  double thresholds[2] = {d.front(), d.front()};
  double acc = 0.0;
  int next = 0;
  for (auto end = d.end(); end != d.begin() && next < 2; --end) {
    std::pop_heap(d.begin(), end);
    const double v = *(end - 1);
    acc += v;
    while (next < 2 && acc >= masses[next] * total) thresholds[next++] = v;
  }
  std::vector<double> e;
  exponents(samples, k, truth, e);
  double f = 0.0;
  for (const double v : e) f += std::exp(v);
  // A KDE too narrow for the grid to resolve (every cell underflows) has no region to hold it.
  out.in_50 = total > 0.0 && f >= thresholds[0];
  out.in_90 = total > 0.0 && f >= thresholds[1];
  return out;
}

TrajectoryResult scorePrediction(const Prediction& prediction, const Trajectory& trajectory,
                                 const EvaluationOptions& options, double dt_s) {
  TrajectoryResult res;
  res.person_id = trajectory.person_id;
  res.start = prediction.start;
  const auto& pts = trajectory.points;
  const std::size_t obs = static_cast<std::size_t>(options.observe_points);
  if (pts.size() < obs + 1)
    throw InvalidArgument("scorePrediction: trajectory of person " +
                          std::to_string(trajectory.person_id) + " has " +
                          std::to_string(pts.size()) + " points; needs observe_points + 1");
  if (prediction.rollouts.empty())
    throw InvalidArgument("scorePrediction: the prediction has no rollout");
  // Ground truth from the last observed point on.
  const std::vector<TrajectoryPoint> future(pts.begin() + (obs - 1), pts.end());
  const double t0 = prediction.start.t_s;
  const double t_end = future.back().t_s;
  res.rollouts = prediction.rollouts.size();
  for (const auto& r : prediction.rollouts) {
    res.stopped_rollouts += r.stopped ? 1 : 0;
    res.rollout_points += r.points.size();
    for (const auto& p : r.points) res.unsampled_points += std::isfinite(p.log_density) ? 0 : 1;
  }

  // Ground truth at every predicted timestamp (needed up to the largest covered horizon).
  const int max_steps = horizonSteps(options.horizons_s.back(), dt_s);
  std::vector<Eigen::Vector2d> gt;
  gt.reserve(max_steps);
  for (int i = 1; i <= max_steps; ++i) {
    const auto g = interpolatePosition(future, t0 + i * dt_s, options.horizon_tolerance_s);
    if (!g) break;
    gt.push_back(*g);
  }

  const std::size_t k = prediction.rollouts.size();
  const bool truncate = options.stopped_rollouts == StoppedRollouts::kTruncate;
  for (const double h : options.horizons_s) {
    HorizonScore hs;
    const int n = horizonSteps(h, dt_s);
    const bool gt_covers =
        t_end >= t0 + h - options.horizon_tolerance_s && static_cast<int>(gt.size()) >= n;
    std::vector<std::size_t> scored;
    for (std::size_t r = 0; r < k; ++r)
      if (!truncate || static_cast<int>(prediction.rollouts[r].points.size()) >= n)
        scored.push_back(r);
    hs.covered = gt_covers && !scored.empty();
    hs.truncated = gt_covers && scored.empty();
    if (hs.covered) {
      hs.scored_rollouts = scored.size();
      std::vector<Displacement> err(k);
      auto score = [&](const std::vector<Eigen::Vector2d>& path) {
        double sum = 0.0, last = 0.0;
        for (int i = 0; i < n; ++i) {
          last = (path[i] - gt[i]).norm();
          sum += last;
        }
        return Displacement{sum / n, last};
      };
      std::vector<Eigen::Vector2d> at_horizon;
      for (const std::size_t r : scored) {
        const auto path = heldPositions(prediction, r, n);
        err[r] = score(path);
        at_horizon.push_back(path.back());
      }
      const KdeScore kde =
          kdeScore(at_horizon, gt[n - 1], options.kdeFloorAt(h), options.kde_max_nll);
      hs.kde_nll = kde.nll;
      hs.kde_degenerate = kde.degenerate;
      hs.kde_in_50 = kde.in_50;
      hs.kde_in_90 = kde.in_90;
      if (prediction.nll_at) hs.model_nll = prediction.nll_at(n - 1, gt[n - 1].x(), gt[n - 1].y());
      for (std::size_t j = 0; j < kNumPointPredictions; ++j) {
        const PointPrediction which = allPointPredictions()[j];
        const PointPath pp = blendWithConstantVelocity(
            pointPrediction(prediction, n, which, scored, options.weight_temperature),
            prediction.start, dt_s, options.cvm_blend_time_s);
        hs.by_point[j] = pp.rollout ? err[*pp.rollout] : score(pp.positions);
        if (which == options.point_prediction) {
          hs.most_likely = pp.rollout ? *pp.rollout : kNoRollout;
          hs.most_likely_error = hs.by_point[j];
        }
      }
      hs.ade_min_k_m = INFINITY;
      hs.fde_min_k_m = INFINITY;
      const double m = static_cast<double>(scored.size());
      for (const std::size_t r : scored) {
        hs.ade_min_k_m = std::min(hs.ade_min_k_m, err[r].ade_m);
        hs.fde_min_k_m = std::min(hs.fde_min_k_m, err[r].fde_m);
        hs.ade_avg_k_m += err[r].ade_m / m;
        hs.fde_avg_k_m += err[r].fde_m / m;
      }
    }
    res.horizons.push_back(hs);
  }
  return res;
}

std::vector<HorizonMetrics> aggregate(const std::vector<TrajectoryResult>& results,
                                      const std::vector<double>& horizons_s) {
  std::vector<HorizonMetrics> out;
  for (std::size_t h = 0; h < horizons_s.size(); ++h) {
    HorizonMetrics m;
    m.horizon_s = horizons_s[h];
    double s[5] = {0, 0, 0, 0, 0}, s2[5] = {0, 0, 0, 0, 0}, avg[2] = {0, 0};
    double model_nll = 0.0;  // NaN as soon as one covered trajectory has no model density
    for (const auto& r : results) {
      if (h >= r.horizons.size()) continue;
      m.truncated += r.horizons[h].truncated ? 1 : 0;
      if (!r.horizons[h].covered) continue;
      const auto& hs = r.horizons[h];
      m.scored_rollouts += hs.scored_rollouts;
      const double v[5] = {hs.most_likely_error.ade_m, hs.most_likely_error.fde_m, hs.ade_min_k_m,
                           hs.fde_min_k_m, hs.kde_nll};
      for (int j = 0; j < 5; ++j) {
        s[j] += v[j];
        s2[j] += v[j] * v[j];
      }
      for (std::size_t j = 0; j < kNumPointPredictions; ++j) {
        m.ade_by_point[j] += hs.by_point[j].ade_m;
        m.fde_by_point[j] += hs.by_point[j].fde_m;
      }
      m.kde_degenerate_fraction += hs.kde_degenerate ? 1.0 : 0.0;
      m.kde_coverage_50 += hs.kde_in_50 ? 1.0 : 0.0;
      m.kde_coverage_90 += hs.kde_in_90 ? 1.0 : 0.0;
      avg[0] += hs.ade_avg_k_m;
      avg[1] += hs.fde_avg_k_m;
      model_nll += hs.model_nll;
      ++m.n;
    }
    if (m.n > 0) {
      double mean[5], sd[5];
      for (int j = 0; j < 5; ++j) {
        mean[j] = s[j] / m.n;
        sd[j] = std::sqrt(std::max(0.0, s2[j] / m.n - mean[j] * mean[j]));
      }
      m.ade_mean = mean[0];
      m.ade_std = sd[0];
      m.fde_mean = mean[1];
      m.fde_std = sd[1];
      m.ade_min_k = mean[2];
      m.ade_min_k_std = sd[2];
      m.fde_min_k = mean[3];
      m.fde_min_k_std = sd[3];
      m.ade_avg_k = avg[0] / m.n;
      m.fde_avg_k = avg[1] / m.n;
      m.kde_nll_mean = mean[4];
      m.kde_nll_std = sd[4];
      m.model_nll_mean = model_nll / m.n;
      m.kde_degenerate_fraction /= static_cast<double>(m.n);
      m.kde_coverage_50 /= static_cast<double>(m.n);
      m.kde_coverage_90 /= static_cast<double>(m.n);
      for (std::size_t j = 0; j < kNumPointPredictions; ++j) {
        m.ade_by_point[j] /= m.n;
        m.fde_by_point[j] /= m.n;
      }
    }
    out.push_back(m);
  }
  return out;
}

namespace {

double medianOf(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  const double hi = v[mid];
  if (v.size() % 2) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + mid));
}

CvmNoiseHorizon noiseStats(double horizon_s, const std::vector<double>& dtheta,
                           const std::vector<double>& dspeed) {
  CvmNoiseHorizon h;
  h.horizon_s = horizon_s;
  h.n = dspeed.size();
  h.n_heading = dtheta.size();
  double s2 = 0.0;
  std::vector<double> abs_theta;
  for (const double d : dtheta) {
    s2 += d * d;
    abs_theta.push_back(std::abs(d));
  }
  if (!dtheta.empty()) {
    h.heading_rms_rad = std::sqrt(s2 / dtheta.size());
    h.heading_mad_sigma_rad = 1.4826 * medianOf(abs_theta);
  }
  if (!dspeed.empty()) {
    double sum = 0.0, sq = 0.0;
    for (const double d : dspeed) {
      sum += d;
      sq += d * d;
    }
    h.speed_bias_mps = sum / dspeed.size();
    h.speed_rms_mps = std::sqrt(sq / dspeed.size());
    const double med = medianOf(dspeed);
    std::vector<double> dev;
    for (const double d : dspeed) dev.push_back(std::abs(d - med));
    h.speed_mad_sigma_mps = 1.4826 * medianOf(dev);
  }
  return h;
}

}  // namespace

double medianStepS(const std::vector<Trajectory>& trajectories) {
  std::vector<double> steps;
  for (const auto& tr : trajectories)
    for (std::size_t i = 1; i < tr.points.size(); ++i) {
      const double d = tr.points[i].t_s - tr.points[i - 1].t_s;
      if (d > 0.0 && std::isfinite(d)) steps.push_back(d);
    }
  if (steps.empty())
    throw InvalidArgument("the recording has no trajectory with two points at increasing times");
  return medianOf(std::move(steps));
}

std::vector<Trajectory> resampleTrajectories(const std::vector<Trajectory>& trajectories,
                                             double step_s) {
  if (!(step_s > 0.0) || !std::isfinite(step_s))
    throw InvalidArgument("resampleTrajectories: step_s = " + fmtNum(step_s) + "; must be > 0");
  const double gap = 3.0 * medianStepS(trajectories);
  std::vector<Trajectory> out;
  for (const auto& tr : trajectories) {
    const auto& p = tr.points;
    std::size_t begin = 0;
    while (begin < p.size()) {
      std::size_t end = begin + 1;  // one past the part's last point
      while (end < p.size() && p[end].t_s - p[end - 1].t_s <= gap) ++end;
      Trajectory part;
      part.person_id = tr.person_id;
      part.source = tr.source;
      part.velocities_from_positions = tr.velocities_from_positions;
      const double t0 = p[begin].t_s, t1 = p[end - 1].t_s;
      std::size_t k = begin;
      for (int j = 0;; ++j) {
        const double t = t0 + j * step_s;
        if (t > t1 + 1e-9) break;
        while (k + 2 < end && p[k + 1].t_s <= t) ++k;
        const TrajectoryPoint& a = p[k];
        const TrajectoryPoint& b = p[std::min(k + 1, end - 1)];
        const double span = b.t_s - a.t_s;
        const double u = span > 0.0 ? std::clamp((t - a.t_s) / span, 0.0, 1.0) : 0.0;
        TrajectoryPoint q;
        q.t_s = t;
        q.x_m = a.x_m + u * (b.x_m - a.x_m);
        q.y_m = a.y_m + u * (b.y_m - a.y_m);
        q.speed_mps = a.speed_mps + u * (b.speed_mps - a.speed_mps);
        q.heading_rad = wrapTo2Pi(a.heading_rad + u * wrapToPi(b.heading_rad - a.heading_rad));
        part.points.push_back(q);
      }
      if (part.points.size() >= 2) out.push_back(std::move(part));
      begin = end;
    }
  }
  return out;
}

CvmNoiseEstimate estimateCvmNoise(const std::vector<Trajectory>& trajectories,
                                  const EvaluationOptions& options,
                                  const PredictorOptions& predictor, double min_displacement_m) {
  options.validate(predictor);
  CvmNoiseEstimate out;
  const std::size_t obs = static_cast<std::size_t>(options.observe_points);
  const std::size_t nh = options.horizons_s.size();
  std::vector<std::vector<double>> dth(nh), dsp(nh);
  std::vector<double> all_th, all_sp;
  for (const auto& tr : predictionStarts(trajectories, options)) {
    if (tr.points.size() < obs + 1 || isIdle(tr, options)) continue;
    ++out.trajectories;
    const std::vector<TrajectoryPoint> observed = observedWindow(tr, obs);
    const StartState st = estimateStartState(observed, predictor);
    const std::vector<TrajectoryPoint> future(tr.points.begin() + (obs - 1), tr.points.end());
    for (std::size_t h = 0; h < nh; ++h) {
      const double H = options.horizons_s[h];
      if (future.back().t_s < st.t_s + H - options.horizon_tolerance_s) continue;
      const auto g = interpolatePosition(future, st.t_s + H, options.horizon_tolerance_s);
      if (!g) continue;
      const Eigen::Vector2d d = *g - Eigen::Vector2d(st.x_m, st.y_m);
      const double ds = d.norm() / H - st.speed_mps;
      dsp[h].push_back(ds);
      all_sp.push_back(ds);
      if (d.norm() >= min_displacement_m) {
        const double dt = wrapToPi(std::atan2(d.y(), d.x()) - st.heading_rad);
        dth[h].push_back(dt);
        all_th.push_back(dt);
      }
    }
  }
  for (std::size_t h = 0; h < nh; ++h)
    out.horizons.push_back(noiseStats(options.horizons_s[h], dth[h], dsp[h]));
  out.pooled = noiseStats(0.0, all_th, all_sp);
  return out;
}

EvaluationRun evaluatePredictor(const Predictor& predictor,
                                const std::vector<Trajectory>& trajectories,
                                const EvaluationOptions& options, std::uint64_t seed, int threads,
                                bool keep_predictions, const ProgressFn& progress,
                                const NeighbourIndex* neighbours) {
  const auto& popt = predictor.options();
  options.validate(popt);
  const bool group = popt.group_radius_m > 0.0;
  if (group && !neighbours)
    throw InvalidArgument("predictor.group_radius_m = " + fmtNum(popt.group_radius_m) +
                          ": the group start velocity needs the other people of the recording "
                          "(evaluatePredictor's neighbours)");
  std::atomic<std::size_t> group_starts{0};
  EvaluationRun run;
  run.input_trajectories = trajectories.size();
  const std::size_t obs = static_cast<std::size_t>(options.observe_points);
  if (options.start_stride_s > 0.0) {
    run.windows = predictionStarts(trajectories, options);
    run.windowed = true;
  } else if (options.window_rule == WindowRule::kPeer) {
    run.windows = peerWindows(trajectories, popt.dt_s);  // Forecaster.hpp
    run.windowed = true;
  }
  const std::vector<Trajectory>& list = evaluatedTrajectories(run, trajectories);
  std::vector<std::size_t> usable;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (list[i].points.size() < obs + 1)
      ++run.skipped_short;
    else if (isIdle(list[i], options))
      ++run.skipped_idle;
    else
      usable.push_back(i);
  }
  run.trajectories.resize(usable.size());
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  const std::size_t every = std::max<std::size_t>(1, usable.size() / 100);

  const auto t_begin = std::chrono::steady_clock::now();
  parallelChunks(usable.size(), threads, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t u = b; u < e; ++u) {
      const std::size_t i = usable[u];
      const auto& traj = list[i];
      const std::vector<TrajectoryPoint> observed = observedWindow(traj, obs);
      StartState start = estimateStartState(observed, popt);
      if (group) {
        std::size_t used = 0;
        // The neighbours' latest points within one step before the start (a person tracked at
        // the step rate always has one), never after it.
        start = groupStart(start, traj, *neighbours, popt, popt.dt_s, &used);
        if (used > 0) ++group_starts;
      }
      // Seeded by the position in the (window) list, so skipping short trajectories or changing the
      // thread count leaves every other trajectory's draws unchanged.
      Rng rng(trajectorySeed(seed, i));
      Prediction pred = predictor.predictObserved(Observation{start, observed}, rng);
      TrajectoryResult res = scorePrediction(pred, traj, options, popt.dt_s);
      res.trajectory_index = i;
      if (keep_predictions) res.prediction = std::move(pred);
      run.trajectories[u] = std::move(res);
      const std::size_t d = ++done;
      if (progress && (d % every == 0 || d == usable.size())) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(d, usable.size());
      }
    }
  });
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  run.group_starts = group_starts;
  for (const auto& r : run.trajectories) {
    run.stopped_rollouts += r.stopped_rollouts;
    run.rollouts += r.rollouts;
    run.rollout_points += r.rollout_points;
    run.unsampled_points += r.unsampled_points;
  }
  run.horizons = aggregate(run.trajectories, options.horizons_s);
  return run;
}

}  // namespace lhmp::predictor
