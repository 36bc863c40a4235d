#pragma once
// Prediction-aware planning (issue #36, docs/planner.md "People"): who is present at the planning
// time T, their predictions by the MoD predictor, and the planner's space-time cost field built
// from the rollouts (lhmp::planner::TrackCost). The planner only ever sees the field.

#include <cstdint>
#include <memory>
#include <vector>

#include "lhmp/mod/Data.hpp"
#include "lhmp/planner/Planner.hpp"
#include "lhmp/planner/SpaceTimeCost.hpp"
#include "lhmp/predictor/Predictor.hpp"

namespace lhmp::people {

/// How long before T a person's last point may be for them to count as present [s].
inline constexpr double kPresentWithinS = 1.0;

/// The people present at T: every trajectory with at least observe_points points at or before T
/// whose last such point is within kPresentWithinS of T. observed[i] holds exactly those points
/// (nothing after T); future[i] the same person's points after T (for pictures and replays only).
struct PeopleAtTime {
  std::vector<Trajectory> observed;
  std::vector<Trajectory> future;
};
/// Throws InvalidArgument if observe_points < 1 or T is not finite.
PeopleAtTime peopleAt(const std::vector<Trajectory>& trajectories, double time_s,
                      int observe_points);

/// The predictions of the people present and the field built from them.
struct PeoplePrediction {
  std::vector<predictor::Prediction> predictions;  ///< one per observed person, same order
  /// Null when nobody is present (the flow-only plan exactly).
  std::shared_ptr<const planner::TrackCost> field;
  double predict_s = 0.0;  ///< wall time of predicting and building the field
};

/// Predicts each observed person from their last observe_points points (estimateStartState with
/// the predictor's velocity_sigma_steps; observedWindow's velocity rules) with a generator seeded
/// by predictor::trajectorySeed(seed, person index), and builds the TrackCost: per person, each of
/// its k rollouts is a track of weight 1/k starting at the last observed point, points up to
/// T + options.horizon_s, kernel radius options.radius_m, ending at T + options.horizon_s.
/// The predictor's horizon should cover options.horizon_s (makePredictorOptions).
PeoplePrediction predictPeople(const predictor::Predictor& predictor,
                               const std::vector<Trajectory>& observed, double time_s,
                               const planner::PeopleOptions& options, int observe_points,
                               std::uint64_t seed = 42);

/// The predictor options for planning: the config's, with num_rollouts = k (20 by default) and
/// horizon_s = people.horizon_s (not predicted farther than the field reaches).
predictor::PredictorOptions makePredictorOptions(predictor::PredictorOptions options,
                                                 const planner::PeopleOptions& people,
                                                 int rollouts = 20);

}  // namespace lhmp::people
