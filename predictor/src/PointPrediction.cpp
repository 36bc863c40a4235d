#include "lhmp/predictor/Evaluation.hpp"

// Point predictions of a set of rollouts (Evaluation.hpp): the most likely rollout, the mean,
// the medoid, the weighted mean and geometric median, and the shrinkage toward constant
// velocity.

#include <algorithm>
#include <cmath>
#include <string>

#include "lhmp/mod/Error.hpp"

namespace lhmp::predictor {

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
        // O(k² n): a candidate stops as soon as its partial cost reaches the best so far (the
        // cost only grows, and a tie keeps the earlier one), so the choice is the exhaustive one.
        double cost = 0.0;
        for (std::size_t b = 0; b < paths.size() && cost < best; ++b)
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

}  // namespace lhmp::predictor
