#include "lhmp/predictor/Evaluation.hpp"

// The evaluation run (Evaluation.hpp): predict and score every usable trajectory (or window) in
// parallel, then aggregate. Its parts: EvaluationOptions.cpp, EvaluationWindows.cpp,
// PointPrediction.cpp, KdeScore.cpp, Scoring.cpp and CvmNoise.cpp.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

#include "EvaluationDetail.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/predictor/Forecaster.hpp"

namespace lhmp::predictor {

using detail::fmtNum;

const std::vector<Trajectory>& evaluatedTrajectories(const EvaluationRun& run,
                                                     const std::vector<Trajectory>& input) {
  return run.windowed ? run.windows : input;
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
