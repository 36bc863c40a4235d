#include "lhmp/predictor/Evaluation.hpp"

// Scores of one prediction against its trajectory, per horizon (Evaluation.hpp), and their
// aggregation over trajectories.

#include <algorithm>
#include <cmath>
#include <string>

#include "EvaluationDetail.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::predictor {

using detail::horizonSteps;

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

}  // namespace lhmp::predictor
