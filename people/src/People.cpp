#include "lhmp/people/People.hpp"

#include <chrono>
#include <cmath>
#include <string>

#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Evaluation.hpp"

namespace lhmp::people {

PeopleAtTime peopleAt(const std::vector<Trajectory>& trajectories, double t, int observe_points) {
  if (observe_points < 1)
    throw InvalidArgument("evaluation.observe_points = " + std::to_string(observe_points) +
                          "; must be >= 1");
  if (!std::isfinite(t)) throw InvalidArgument("--time must be finite");
  PeopleAtTime out;
  for (const auto& tr : trajectories) {
    std::size_t n = 0;  // points at or before T (the readers sort them by time)
    while (n < tr.points.size() && tr.points[n].t_s <= t) ++n;
    if (n < static_cast<std::size_t>(observe_points)) continue;
    if (!(t - tr.points[n - 1].t_s <= kPresentWithinS)) continue;
    Trajectory obs = tr, fut = tr;
    obs.points.assign(tr.points.begin(), tr.points.begin() + static_cast<std::ptrdiff_t>(n));
    fut.points.assign(tr.points.begin() + static_cast<std::ptrdiff_t>(n), tr.points.end());
    out.observed.push_back(std::move(obs));
    out.future.push_back(std::move(fut));
  }
  return out;
}

predictor::PredictorOptions makePredictorOptions(predictor::PredictorOptions o,
                                                 const planner::PeopleOptions& people,
                                                 int rollouts) {
  o.num_rollouts = rollouts;
  o.horizon_s = people.horizon_s;
  o.validate();
  return o;
}

PeoplePrediction predictPeople(const predictor::Predictor& predictor,
                               const std::vector<Trajectory>& observed, double t,
                               const planner::PeopleOptions& options, int observe_points,
                               std::uint64_t seed) {
  const auto t0 = std::chrono::steady_clock::now();
  PeoplePrediction out;
  std::vector<planner::TrackCost::Track> tracks;
  const double t_end = t + options.horizon_s;
  for (std::size_t i = 0; i < observed.size(); ++i) {
    const Trajectory& tr = observed[i];
    const auto count = static_cast<std::size_t>(observe_points);
    if (tr.points.size() < count) continue;
    Trajectory last = tr;
    last.points.assign(tr.points.end() - static_cast<std::ptrdiff_t>(count), tr.points.end());
    const auto window = predictor::observedWindow(last, count);
    const predictor::StartState start =
        predictor::estimateStartState(window, predictor.options().velocity_sigma_steps);
    Rng rng(predictor::trajectorySeed(seed, i));
    predictor::Prediction p = predictor.predict(start, rng);
    const double w = p.rollouts.empty() ? 0.0 : 1.0 / static_cast<double>(p.rollouts.size());
    for (const auto& r : p.rollouts) {
      planner::TrackCost::Track track;
      track.weight = w;
      track.points.push_back({start.t_s, start.x_m, start.y_m});
      for (const auto& q : r.points) {
        if (!(std::isfinite(q.x_m) && std::isfinite(q.y_m))) break;
        if (q.t_s > t_end) break;
        track.points.push_back({q.t_s, q.x_m, q.y_m});
      }
      tracks.push_back(std::move(track));
    }
    out.predictions.push_back(std::move(p));
  }
  if (!tracks.empty())
    out.field =
        std::make_shared<const planner::TrackCost>(std::move(tracks), options.radius_m, t_end);
  out.predict_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace lhmp::people
