#pragma once
// The people around a predicted person when its prediction starts, and the group start velocity
// that averages over those walking with it (PredictorOptions::group_*; docs/predictor.md).

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "lhmp/mod/Data.hpp"
#include "lhmp/predictor/Predictor.hpp"

namespace lhmp::predictor {

/// The velocity (vx, vy) [m/s] an observer had at point k of a trajectory: the recorded one, or,
/// where the reader differentiated the positions (Trajectory::velocities_from_positions), the
/// backward difference with point k − 1 (none for k = 0 or a non-increasing time).
std::optional<std::pair<double, double>> observedVelocity(const Trajectory& trajectory,
                                                          std::size_t k);

/// Every person's position and velocity at every point of a recording, for lookups by source, time
/// and place. The velocity is one an observer had at that time: the recorded one, or, where the
/// reader differentiated the positions (Trajectory::velocities_from_positions), the backward
/// difference with the person's previous point (a trajectory's first point then has none and is
/// left out).
class NeighbourIndex {
 public:
  struct Entry {
    std::uint32_t source = 0;
    std::int64_t person_id = 0;
    double t_s = 0.0, x_m = 0.0, y_m = 0.0, vx_mps = 0.0, vy_mps = 0.0;
  };
  explicit NeighbourIndex(const std::vector<Trajectory>& trajectories);
  /// The persons other than `person_id` of the same source (Trajectory::source) with a point in
  /// [t_s − tolerance_s, t_s] (causal: at or before t_s, never after): per person the latest such
  /// point, moved to t_s with its own velocity (so that unsynchronised recordings such as ATC's
  /// compare positions at one time), kept if within radius_m of (x_m, y_m), edges included;
  /// ordered by person id.
  std::vector<Entry> near(std::uint32_t source, std::int64_t person_id, double t_s, double x_m,
                          double y_m, double radius_m, double tolerance_s) const;
  std::size_t size() const { return entries_.size(); }

 private:
  std::vector<Entry> entries_;  // sorted by (source, t_s)
};

/// The group start velocity: with v the start velocity and m the mean velocity of the neighbours
/// walking with the person (near() within options.group_radius_m and tolerance_s, and |v_n − v| <
/// options.group_speed_difference_mps, not slower than options.group_min_speed_mps), the start
/// becomes (1 − w) v + w m with w = options.group_weight; position and time stay. Unchanged with
/// group_radius_m = 0, a start slower than group_min_speed_mps, or without such a neighbour. `used`
/// (optional) receives the number of neighbours averaged.
StartState groupStart(const StartState& start, const Trajectory& who, const NeighbourIndex& index,
                      const PredictorOptions& options, double tolerance_s,
                      std::size_t* used = nullptr);

}  // namespace lhmp::predictor
