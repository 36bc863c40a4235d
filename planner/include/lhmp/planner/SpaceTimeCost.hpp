#pragma once
// A generic space-time cost field (x, y, t) → c ≥ 0 for the planner (issue #36, docs/planner.md
// "People"): the planner adds w_p · ∫ c(x(s), y(s), T + s / v_max) ds along a path, s the arc
// length from the start. The planner knows nothing of where a field comes from; the app and the
// Python layer build one from the predictor's rollouts (TrackCost).

#include <cstddef>
#include <vector>

namespace lhmp::planner {

class SpaceTimeCost {
 public:
  virtual ~SpaceTimeCost() = default;
  /// The cost density at (x, y) at time t (the map's time base) [1/m]; ≥ 0 and finite.
  virtual double cost(double x_m, double y_m, double t_s) const = 0;
};

/// Weighted tracks smoothed by a biweight kernel of radius r:
///     c(x, y, t) = Σ_i w_i · (1 − d_i²/r²)²   for d_i = |(x, y) − p_i(t)| < r, else 0,
/// where p_i(t) is track i linearly interpolated in time between its points, held at its last
/// point after its end up to t_end, and absent before its first point and after t_end. With w_i =
/// 1/k for the k rollouts of a person, c is that person's rollout density (a kernel density
/// estimate with the normalised biweight kernel 3/(π r²) (1 − d²/r²)²) times π r²/3: 1 where all
/// rollouts are on the spot, 0 farther than r from all of them.
class TrackCost final : public SpaceTimeCost {
 public:
  struct Point {
    double t_s, x_m, y_m;
  };
  struct Track {
    std::vector<Point> points;  ///< increasing t; at least one point
    double weight = 1.0;        ///< w_i ≥ 0
  };
  /// Tracks are bucketed per time step of step_s on a grid of cells of radius r (queries look at
  /// the 3 × 3 cells around the point). Throws InvalidArgument on radius ≤ 0, step ≤ 0, a
  /// non-finite value, a track without points or with decreasing times, or a negative weight.
  TrackCost(std::vector<Track> tracks, double radius_m, double t_end_s, double step_s = 0.5);

  double cost(double x_m, double y_m, double t_s) const override;

  std::size_t size() const { return tracks_.size(); }
  bool empty() const { return tracks_.empty(); }
  double radius() const { return r_; }
  double endTime() const { return t_end_; }
  /// Position of track i at time t (false if absent then).
  bool position(std::size_t i, double t_s, double& x_m, double& y_m) const;

 private:
  std::vector<Track> tracks_;
  double r_, t_end_, step_;
  double t0_ = 0.0, x0_ = 0.0, y0_ = 0.0;
  int steps_ = 0, cols_ = 0, rows_ = 0;
  // Per time bin and cell: the tracks that may be within r of a point of the cell in that bin.
  std::vector<std::vector<int>> buckets_;  // (bin · rows + row) · cols + col
};

}  // namespace lhmp::planner
