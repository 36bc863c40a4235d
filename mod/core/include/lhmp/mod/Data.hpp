#pragma once
// Recordings: velocity samples and per-person trajectories in the code's conventions:
// metres in the map frame, speed [m/s] ≥ 0, heading [rad] in [0, 2π), time [s] in the data's base.

#include <cstdint>
#include <string>
#include <vector>

namespace lhmp {

/// One observed velocity of one person.
struct VelocitySample {
  double t_s = 0.0;
  std::int64_t person_id = 0;
  double x_m = 0.0;
  double y_m = 0.0;
  double speed_mps = 0.0;
  double heading_rad = 0.0;
};

/// One point of a trajectory.
struct TrajectoryPoint {
  double t_s = 0.0;
  double x_m = 0.0;
  double y_m = 0.0;
  double speed_mps = 0.0;
  double heading_rad = 0.0;
};

/// All points of one person, sorted by time.
struct Trajectory {
  std::int64_t person_id = 0;
  std::vector<TrajectoryPoint> points;
  /// True when the reader differentiated the velocities from the positions (sgan files, csv files
  /// without speed columns, caches packed from them): central differences, so a point's velocity
  /// uses the next position too. A predictor observing a window must then not take the last
  /// observed point's velocity as it is (it would see the first predicted position).
  bool velocities_from_positions = false;
  /// Which recording it came from where trajectories are per file (sgan scenes: the k-th such file
  /// or cache segment read, from 0); 0 where persons continue across files (ATC, csv). People of
  /// different sources never meet (their times and ids are their own).
  std::uint32_t source = 0;
};

/// Axis-aligned box [m]; contains() includes the edges.
struct Bounds {
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;
  bool contains(double x, double y) const {
    return x >= x_min && x <= x_max && y >= y_min && y <= y_max;
  }
};

/// A person's consecutive points more than this apart [s] belong to two trajectories: an id reused
/// later in the recording (another day, another session), or a track lost for longer than a
/// tracker's dropout, is never one path interpolated across the gap. Velocities differentiated
/// from positions are not taken across it either. (The public recordings' longest gaps inside a
/// track: ATC 2.9 s, THÖR 5.0 s, ETH/UCY 0.4 s.) A recording sampled more slowly than one point
/// per kTrajectoryGapS / kTrajectoryGapSteps takes kTrajectoryGapSteps of its median steps instead.
inline constexpr double kTrajectoryGapS = 30.0;
inline constexpr double kTrajectoryGapSteps = 10.0;

/// A loaded recording: samples in input order (files in the order given, rows in file order) and
/// trajectories grouped per person (per file for sgan scenes), sorted by time, a person's points
/// cut into several trajectories where two consecutive ones are more than trajectory_gap_s apart
/// (the parts in time order, where the person's one trajectory would be). With bounds, only the
/// points inside them: a trajectory is also cut where it leaves the bounds and comes back.
struct Dataset {
  std::vector<VelocitySample> samples;
  std::vector<Trajectory> trajectories;
  std::size_t trajectory_gaps = 0;            ///< cuts at gaps over trajectory_gap_s (extra parts)
  double trajectory_gap_s = kTrajectoryGapS;  ///< the gap it cut at (kTrajectoryGapS; see there)
  std::size_t trajectory_block_cuts = 0;   ///< cuts where a left-out time block lies between points
  std::size_t trajectory_bounds_cuts = 0;  ///< cuts where one leaves the bounds and comes back
  std::size_t excluded_by_bounds = 0;      ///< samples dropped by a bounds filter
  std::size_t excluded_by_persons = 0;     ///< samples dropped by the person selection
  std::size_t excluded_by_time_blocks = 0;  ///< samples dropped by the time-block selection
};

}  // namespace lhmp
