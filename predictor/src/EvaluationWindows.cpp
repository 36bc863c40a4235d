#include "lhmp/predictor/Evaluation.hpp"

// What the evaluation predicts and scores against (Evaluation.hpp): the ground truth between
// recorded points, the observed window, the prediction windows along a trajectory, the idle
// filters, and trajectories resampled to a fixed step.

#include <algorithm>
#include <cmath>
#include <string>

#include "EvaluationDetail.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::predictor {

using detail::fmtNum;
using detail::medianOf;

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

}  // namespace lhmp::predictor
