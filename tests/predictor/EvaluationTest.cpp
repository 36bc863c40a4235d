// ADE/FDE bookkeeping with hand-computed answers: interpolation, horizons, most-likely selection,
// min-over-k, aggregation, determinism over thread counts.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "TestMaps.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Evaluation.hpp"

namespace lhmp::predictor {
namespace {

// A trajectory along +x at `gt_speed` m/s, 1 Hz, n points from t = 1000; the velocity columns say
// `obs_speed` at heading 0 (what the predictor sees).
Trajectory line(int n, double gt_speed, double obs_speed, std::int64_t id = 7) {
  Trajectory tr;
  tr.person_id = id;
  for (int i = 0; i < n; ++i) {
    TrajectoryPoint p;
    p.t_s = 1000.0 + i;
    p.x_m = gt_speed * i;
    p.y_m = 5.0;
    p.speed_mps = obs_speed;
    p.heading_rad = 0.0;
    tr.points.push_back(p);
  }
  return tr;
}

TEST(InterpolatePosition, LinearInTimeWithToleranceAtTheEnds) {
  std::vector<TrajectoryPoint> pts(3);
  pts[0] = {0.0, 0.0, 0.0, 0, 0};
  pts[1] = {1.0, 2.0, 4.0, 0, 0};
  pts[2] = {3.0, 4.0, 0.0, 0, 0};
  auto at = [&](double t, double tol = 0.0) { return interpolatePosition(pts, t, tol); };
  ASSERT_TRUE(at(0.5));
  EXPECT_NEAR(at(0.5)->x(), 1.0, 1e-12);
  EXPECT_NEAR(at(0.5)->y(), 2.0, 1e-12);
  EXPECT_NEAR(at(2.0)->x(), 3.0, 1e-12);  // halfway between t = 1 and t = 3
  EXPECT_NEAR(at(2.0)->y(), 2.0, 1e-12);
  EXPECT_NEAR(at(1.0)->x(), 2.0, 1e-12);  // exactly on a point
  EXPECT_NEAR(at(3.0)->x(), 4.0, 1e-12);
  EXPECT_FALSE(at(3.05));
  ASSERT_TRUE(at(3.05, 0.1));
  EXPECT_NEAR(at(3.05, 0.1)->x(), 4.0, 1e-12);
  EXPECT_FALSE(at(-0.2, 0.1));
  EXPECT_FALSE(interpolatePosition({}, 0.0));
}

TEST(ScorePrediction, ConstantVelocityOnAStraightWalkScoresZero) {
  PredictorOptions po;
  po.horizon_s = 30.0;
  ConstantVelocityPredictor p(po);
  EvaluationOptions eo;
  eo.horizons_s = {10.0, 20.0, 30.0};
  const auto tr = line(4 + 25, 1.3, 1.3);  // 25 future points: t0 + 25 s
  const std::vector<TrajectoryPoint> obs(tr.points.begin(), tr.points.begin() + 4);
  Rng rng(1);
  const auto pred = p.predict(estimateStartState(obs, 1.5), rng);
  const auto res = scorePrediction(pred, tr, eo, po.dt_s);
  ASSERT_EQ(res.horizons.size(), 3u);
  EXPECT_TRUE(res.horizons[0].covered);
  EXPECT_TRUE(res.horizons[1].covered);
  EXPECT_FALSE(res.horizons[2].covered);  // ground truth ends 25 s after the last observed point
  EXPECT_NEAR(res.horizons[1].most_likely_error.ade_m, 0.0, 1e-9);
  EXPECT_NEAR(res.horizons[1].most_likely_error.fde_m, 0.0, 1e-9);
}

TEST(ScorePrediction, HandComputedAdeFde) {
  // The person really walks 1 m/s but the velocity columns say 2 m/s: the error at step i is i m,
  // so ADE over n steps = (n + 1)/2 and FDE = n.
  PredictorOptions po;
  po.horizon_s = 20.0;
  ConstantVelocityPredictor p(po);
  EvaluationOptions eo;
  eo.horizons_s = {10.0, 20.0};
  const auto tr = line(4 + 20, 1.0, 2.0);
  const std::vector<TrajectoryPoint> obs(tr.points.begin(), tr.points.begin() + 4);
  Rng rng(1);
  const auto res = scorePrediction(p.predict(estimateStartState(obs, 1.5), rng), tr, eo, 1.0);
  EXPECT_NEAR(res.horizons[0].most_likely_error.ade_m, 5.5, 1e-9);
  EXPECT_NEAR(res.horizons[0].most_likely_error.fde_m, 10.0, 1e-9);
  EXPECT_TRUE(res.horizons[1].covered);  // exactly 20 s of ground truth
  EXPECT_NEAR(res.horizons[1].most_likely_error.ade_m, 10.5, 1e-9);
  EXPECT_NEAR(res.horizons[1].most_likely_error.fde_m, 20.0, 1e-9);
  EXPECT_NEAR(res.horizons[1].ade_min_k_m, 10.5, 1e-9);  // one rollout: min = the rollout
}

TEST(ScorePrediction, GroundTruthIsInterpolatedAtPredictedTimestamps) {
  // Ground truth sampled every 2 s at 1 m/s; predictions at 1 s steps fall halfway between samples.
  Trajectory tr;
  for (int i = 0; i < 12; ++i) tr.points.push_back({2.0 * i, 2.0 * i, 0.0, 1.0, 0.0});
  PredictorOptions po;
  po.horizon_s = 10.0;
  ConstantVelocityPredictor p(po);
  EvaluationOptions eo;
  eo.observe_points = 2;
  eo.horizons_s = {10.0};
  const std::vector<TrajectoryPoint> obs(tr.points.begin(), tr.points.begin() + 2);
  Rng rng(1);
  const auto res = scorePrediction(p.predict(estimateStartState(obs, 1.5), rng), tr, eo, 1.0);
  ASSERT_TRUE(res.horizons[0].covered);
  EXPECT_NEAR(res.horizons[0].most_likely_error.ade_m, 0.0, 1e-12);
}

TEST(ScorePrediction, TimestampJitterWithinToleranceStillCovers) {
  auto tr = line(4 + 10, 1.0, 1.0);
  tr.points.back().t_s -= 0.04;  // last point 0.04 s early
  tr.points.back().x_m -= 0.04;
  PredictorOptions po;
  po.horizon_s = 10.0;
  ConstantVelocityPredictor p(po);
  EvaluationOptions eo;
  eo.horizons_s = {10.0};
  eo.horizon_tolerance_s = 0.1;
  const std::vector<TrajectoryPoint> obs(tr.points.begin(), tr.points.begin() + 4);
  Rng rng(1);
  const auto pred = p.predict(estimateStartState(obs, 1.5), rng);
  auto res = scorePrediction(pred, tr, eo, 1.0);
  ASSERT_TRUE(res.horizons[0].covered);
  EXPECT_NEAR(res.horizons[0].most_likely_error.fde_m, 0.04, 1e-9);  // held at the last point
  eo.horizon_tolerance_s = 0.0;
  res = scorePrediction(pred, tr, eo, 1.0);
  EXPECT_FALSE(res.horizons[0].covered);
}

Rollout rollout(const std::vector<double>& xs, const std::vector<double>& lds) {
  Rollout r;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    Rollout::Point p;
    p.t_s = 1003.0 + i + 1;
    p.x_m = xs[i];
    p.y_m = 5.0;
    p.log_density = lds[i];
    r.points.push_back(p);
  }
  return r;
}

TEST(MostLikely, ChosenPerHorizonByTheMeanLogDensity) {
  const double nan = std::nan("");
  Prediction pred;
  // Rollout 0: mean −1 over steps 1–2, then −10 (mean over 4 = −5.5).
  pred.rollouts.push_back(rollout({1, 2, 3, 4}, {-1, -1, -10, -10}));
  // Rollout 1: −2 throughout.
  pred.rollouts.push_back(rollout({1, 2, 3, 4}, {-2, -2, -2, -2}));
  // Rollout 2: no sampled step: ranks last.
  pred.rollouts.push_back(rollout({1, 2, 3, 4}, {nan, nan, nan, nan}));
  // Rollout 3: −1.5, −1.5, then no samples (constant velocity): mean −1.5 over its sampled steps.
  pred.rollouts.push_back(rollout({1, 2, 3, 4}, {-1.5, -1.5, nan, nan}));
  EXPECT_EQ(mostLikelyRollout(pred, 2), 0u);
  EXPECT_EQ(mostLikelyRollout(pred, 4), 3u);
  EXPECT_DOUBLE_EQ(meanLogDensity(pred.rollouts[0], 4), -5.5);
  EXPECT_EQ(meanLogDensity(pred.rollouts[2], 4), -INFINITY);
  Prediction none;
  none.rollouts.push_back(rollout({1}, {nan}));
  none.rollouts.push_back(rollout({1}, {nan}));
  EXPECT_EQ(mostLikelyRollout(none, 1), 0u);  // all −∞: the first
  Prediction worse;
  worse.rollouts.push_back(rollout({1}, {nan}));
  worse.rollouts.push_back(rollout({1}, {-27.6}));
  EXPECT_EQ(mostLikelyRollout(worse, 1), 1u);  // any sampled step beats none
}

TEST(ScorePrediction, MinOverKMinimisesAdeAndFdeSeparately) {
  // Ground truth x = 0, 1, 2, ... (t0 = 1003, x0 = 3): future positions 4, 5, 6.
  const auto tr = line(4 + 3, 1.0, 1.0);
  EvaluationOptions eo;
  eo.horizons_s = {3.0};
  Prediction pred;
  pred.start.t_s = 1003.0;
  pred.start.x_m = 3.0;
  pred.start.y_m = 5.0;
  // A: errors 0, 0, 3 → ADE 1, FDE 3. B: errors 2, 2, 0 → ADE 4/3, FDE 0. C is the most likely.
  pred.rollouts.push_back(rollout({4, 5, 9}, {-3, -3, -3}));
  pred.rollouts.push_back(rollout({6, 7, 6}, {-2, -2, -2}));
  pred.rollouts.push_back(rollout({5, 6, 7}, {-1, -1, -1}));  // errors 1, 1, 1
  const auto res = scorePrediction(pred, tr, eo, 1.0);
  ASSERT_TRUE(res.horizons[0].covered);
  EXPECT_EQ(res.horizons[0].most_likely, 2u);
  EXPECT_NEAR(res.horizons[0].most_likely_error.ade_m, 1.0, 1e-12);
  EXPECT_NEAR(res.horizons[0].most_likely_error.fde_m, 1.0, 1e-12);
  EXPECT_NEAR(res.horizons[0].ade_min_k_m, 1.0, 1e-12);  // from A
  EXPECT_NEAR(res.horizons[0].fde_min_k_m, 0.0, 1e-12);  // from B
  EXPECT_NEAR(res.horizons[0].ade_avg_k_m, (1.0 + 4.0 / 3.0 + 1.0) / 3.0, 1e-12);
  EXPECT_NEAR(res.horizons[0].fde_avg_k_m, (3.0 + 0.0 + 1.0) / 3.0, 1e-12);
}

TEST(ScorePrediction, StoppedRolloutHoldsItsLastPosition) {
  const auto tr = line(4 + 4, 1.0, 1.0);  // future x = 4, 5, 6, 7
  EvaluationOptions eo;
  eo.horizons_s = {4.0};
  Prediction pred;
  pred.start = {1003.0, 3.0, 5.0, 1.0, 0.0};
  auto r = rollout({4, 5}, {-1, -1});
  r.stopped = true;
  pred.rollouts.push_back(r);
  const auto res = scorePrediction(pred, tr, eo, 1.0);
  // Errors 0, 0, 1, 2: ADE 0.75, FDE 2.
  EXPECT_NEAR(res.horizons[0].most_likely_error.ade_m, 0.75, 1e-12);
  EXPECT_NEAR(res.horizons[0].most_likely_error.fde_m, 2.0, 1e-12);
  EXPECT_EQ(res.stopped_rollouts, 1u);
  // A rollout stopped before its first step holds the start position: errors 1, 2, 3, 4.
  Prediction empty;
  empty.start = pred.start;
  empty.rollouts.push_back(Rollout{{}, true});
  const auto res2 = scorePrediction(empty, tr, eo, 1.0);
  EXPECT_NEAR(res2.horizons[0].most_likely_error.ade_m, 2.5, 1e-12);
}

TEST(ScorePrediction, TruncateLeavesStoppedRolloutsOutOfLongerHorizons) {
  const auto tr = line(4 + 4, 1.0, 1.0);  // future x = 4, 5, 6, 7
  EvaluationOptions eo;
  eo.horizons_s = {2.0, 4.0};
  eo.stopped_rollouts = StoppedRollouts::kTruncate;
  Prediction pred;
  pred.start = {1003.0, 3.0, 5.0, 1.0, 0.0};
  // Rollout 0 stops after 2 steps with the better density; rollout 1 runs 4 steps, 1 m ahead.
  auto r0 = rollout({4, 5}, {-1, -1});
  r0.stopped = true;
  pred.rollouts.push_back(r0);
  pred.rollouts.push_back(rollout({5, 6, 7, 8}, {-2, -2, -2, -2}));
  const auto res = scorePrediction(pred, tr, eo, 1.0);
  // 2 s: both scored; the stopped one is the most likely (errors 0, 0).
  ASSERT_TRUE(res.horizons[0].covered);
  EXPECT_EQ(res.horizons[0].scored_rollouts, 2u);
  EXPECT_EQ(res.horizons[0].most_likely, 0u);
  EXPECT_NEAR(res.horizons[0].most_likely_error.ade_m, 0.0, 1e-12);
  EXPECT_NEAR(res.horizons[0].ade_avg_k_m, 0.5, 1e-12);
  // 4 s: only rollout 1 (errors 1, 1, 1, 1), although rollout 0 ranks higher.
  ASSERT_TRUE(res.horizons[1].covered);
  EXPECT_EQ(res.horizons[1].scored_rollouts, 1u);
  EXPECT_EQ(res.horizons[1].most_likely, 1u);
  EXPECT_NEAR(res.horizons[1].most_likely_error.ade_m, 1.0, 1e-12);
  EXPECT_NEAR(res.horizons[1].ade_avg_k_m, 1.0, 1e-12);
  EXPECT_NEAR(res.horizons[1].ade_min_k_m, 1.0, 1e-12);
  // Holding instead: rollout 0 (errors 0, 0, 1, 2) stays the most likely at 4 s.
  eo.stopped_rollouts = StoppedRollouts::kHold;
  const auto held = scorePrediction(pred, tr, eo, 1.0);
  EXPECT_EQ(held.horizons[1].most_likely, 0u);
  EXPECT_NEAR(held.horizons[1].most_likely_error.ade_m, 0.75, 1e-12);
  EXPECT_EQ(held.horizons[1].scored_rollouts, 2u);
  // Every rollout stopped before 4 s: the trajectory leaves that horizon and is counted.
  eo.stopped_rollouts = StoppedRollouts::kTruncate;
  Prediction short_only;
  short_only.start = pred.start;
  short_only.rollouts.push_back(r0);
  const auto res2 = scorePrediction(short_only, tr, eo, 1.0);
  EXPECT_TRUE(res2.horizons[0].covered);
  EXPECT_FALSE(res2.horizons[1].covered);
  EXPECT_TRUE(res2.horizons[1].truncated);
  const auto m = aggregate({res, res2}, eo.horizons_s);
  EXPECT_EQ(m[0].n, 2u);
  EXPECT_EQ(m[1].n, 1u);
  EXPECT_EQ(m[1].truncated, 1u);
  EXPECT_EQ(m[0].scored_rollouts, 3u);
  EXPECT_NEAR(m[1].ade_mean, 1.0, 1e-12);
}

TEST(StoppedRollouts, ParsesAndRejectsNamingTheChoices) {
  EXPECT_EQ(parseStoppedRollouts("hold"), StoppedRollouts::kHold);
  EXPECT_EQ(parseStoppedRollouts("truncate"), StoppedRollouts::kTruncate);
  EXPECT_EQ(toString(StoppedRollouts::kTruncate), "truncate");
  try {
    parseStoppedRollouts("drop");
    FAIL() << "accepted 'drop'";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("hold, truncate"));
  }
}

TEST(Aggregate, MeanAndPopulationStdOverCoveringTrajectories) {
  std::vector<TrajectoryResult> rs(3);
  const double ade[3] = {1.0, 3.0, 100.0};
  for (int i = 0; i < 3; ++i) {
    HorizonScore h;
    h.covered = i < 2;  // the third does not reach the horizon
    h.most_likely_error = {ade[i], 2 * ade[i]};
    h.ade_min_k_m = ade[i] / 2;
    h.fde_min_k_m = ade[i];
    rs[i].horizons.push_back(h);
  }
  const auto m = aggregate(rs, {10.0});
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].n, 2u);
  EXPECT_DOUBLE_EQ(m[0].ade_mean, 2.0);
  EXPECT_DOUBLE_EQ(m[0].ade_std, 1.0);
  EXPECT_DOUBLE_EQ(m[0].fde_mean, 4.0);
  EXPECT_DOUBLE_EQ(m[0].fde_std, 2.0);
  EXPECT_DOUBLE_EQ(m[0].ade_min_k, 1.0);
  EXPECT_DOUBLE_EQ(m[0].fde_min_k, 2.0);
}

TEST(EvaluatePredictor, CountsPerHorizonAndSkipsShortTrajectories) {
  std::vector<Trajectory> trs;
  trs.push_back(line(3, 1.0, 1.0, 1));       // too short to observe 4 + predict
  trs.push_back(line(4, 1.0, 1.0, 2));       // 4 points: nothing to predict
  trs.push_back(line(4 + 15, 1.0, 1.0, 3));  // reaches 10 s
  trs.push_back(line(4 + 60, 1.0, 1.0, 4));  // reaches 60 s
  trs.push_back(line(4 + 35, 1.0, 1.0, 5));  // reaches 30 s
  PredictorOptions po;
  ConstantVelocityPredictor p(po);
  EvaluationOptions eo;
  const auto run = evaluatePredictor(p, trs, eo, 42, 2);
  EXPECT_EQ(run.input_trajectories, 5u);
  EXPECT_EQ(run.skipped_short, 2u);
  ASSERT_EQ(run.trajectories.size(), 3u);
  EXPECT_EQ(run.trajectories[0].person_id, 3);
  EXPECT_EQ(run.trajectories[0].trajectory_index, 2u);
  ASSERT_EQ(run.horizons.size(), 6u);
  const std::size_t expect_n[6] = {3, 2, 2, 1, 1, 1};
  for (int h = 0; h < 6; ++h) {
    EXPECT_EQ(run.horizons[h].n, expect_n[h]) << "horizon " << run.horizons[h].horizon_s;
    EXPECT_NEAR(run.horizons[h].ade_mean, 0.0, 1e-9);
  }
  EXPECT_EQ(run.rollouts, 3u);
  EXPECT_EQ(run.rollout_points, 180u);
}

TEST(EvaluatePredictor, IdleFilterSkipsTrajectoriesThatPause) {
  auto walker = line(30, 1.0, 1.0, 1);  // 10 rows apart = 10 m apart
  auto pauser = line(30, 1.0, 1.0, 2);
  for (int i = 12; i < 30; ++i) pauser.points[i].x_m = pauser.points[i].x_m - (i - 12) * 0.95;
  // From row 12 on the pauser moves 0.05 m/s: rows 12 and 22 are 0.5 m apart.
  EXPECT_FALSE(isIdle(walker, 10, 1.0));
  EXPECT_TRUE(isIdle(pauser, 10, 1.0));
  EXPECT_FALSE(isIdle(pauser, 0, 1.0));  // off
  PredictorOptions po;
  ConstantVelocityPredictor p(po);
  EvaluationOptions eo;
  eo.idle_window_points = 10;
  const auto run = evaluatePredictor(p, {walker, pauser}, eo, 1, 1);
  EXPECT_EQ(run.skipped_idle, 1u);
  ASSERT_EQ(run.trajectories.size(), 1u);
  EXPECT_EQ(run.trajectories[0].person_id, 1);
}

// Start times of the windows, relative to each window's trajectory, and their point counts.
std::vector<std::pair<double, std::size_t>> windowStarts(const std::vector<Trajectory>& ws) {
  std::vector<std::pair<double, std::size_t>> out;
  for (const auto& w : ws) out.emplace_back(w.points.front().t_s - 1000.0, w.points.size());
  return out;
}

TEST(PredictionStarts, OffGivesTheInputAndOnCutsHandCountedWindows) {
  EvaluationOptions eo;
  eo.observe_points = 2;
  eo.horizons_s = {2.0, 3.0};
  const std::vector<Trajectory> one = {line(10, 1.0, 1.0, 3)};  // t = 1000 .. 1009
  const auto off = predictionStarts(one, eo);
  ASSERT_EQ(off.size(), 1u);
  EXPECT_EQ(off[0].points.size(), 10u);
  eo.start_stride_s = 2.0;
  // Window k observes points k, k+1 (t0 = k+1) and needs the truth at t0 + 2 = k+3 <= 9: k <= 6.
  // Each keeps the points up to the first at or after t0 + 3 = k+4 (or the end).
  using P = std::pair<double, std::size_t>;
  const auto ws = predictionStarts(one, eo);
  EXPECT_EQ(windowStarts(ws), (std::vector<P>{{0, 5}, {2, 5}, {4, 5}, {6, 4}}));
  for (const auto& w : ws) EXPECT_EQ(w.person_id, 3);
  eo.start_stride_s = 1.0;
  EXPECT_EQ(predictionStarts(one, eo).size(), 7u);  // k = 0 .. 6
  eo.start_stride_s = 0.4;  // finer than the points: every point starts one window at most
  EXPECT_EQ(predictionStarts(one, eo).size(), 7u);
  eo.start_stride_s = 100.0;
  EXPECT_EQ(windowStarts(predictionStarts(one, eo)), (std::vector<P>{{0, 5}}));
  // Too short for the first horizon (t0 = 1, truth to 2 < 3): no window at all; one more point is
  // enough.
  EXPECT_TRUE(predictionStarts({line(3, 1.0, 1.0)}, eo).empty());
  EXPECT_EQ(predictionStarts({line(4, 1.0, 1.0)}, eo).size(), 1u);
}

TEST(PredictionStarts, AGapSkipsTheStartsInsideIt) {
  // t = 0, 1, 2, then 10 .. 14.
  Trajectory tr = line(8, 1.0, 1.0, 5);
  for (std::size_t i = 3; i < tr.points.size(); ++i) tr.points[i].t_s = 1000.0 + 7.0 + i;
  EvaluationOptions eo;
  eo.observe_points = 1;
  eo.horizons_s = {1.0};
  eo.start_stride_s = 5.0;
  // Starts at multiples of 5 s: t = 0, then the first point at or after 5 is t = 10 (it stands for
  // 5 and 10), then 15 lies beyond the end.
  using P = std::pair<double, std::size_t>;
  EXPECT_EQ(windowStarts(predictionStarts({tr}, eo)), (std::vector<P>{{0, 2}, {10, 2}}));
  eo.start_stride_s = 1.0;
  // Every point but the last; the one at t = 2 keeps the point at t = 10 for its truth.
  EXPECT_EQ(windowStarts(predictionStarts({tr}, eo)),
            (std::vector<P>{{0, 2}, {1, 2}, {2, 2}, {10, 2}, {11, 2}, {12, 2}, {13, 2}}));
}

TEST(EvaluatePredictor, WindowsArePredictedFromTheirOwnStarts) {
  PredictorOptions po;
  po.horizon_s = 10.0;
  ConstantVelocityPredictor p(po);
  EvaluationOptions eo;
  eo.horizons_s = {5.0, 10.0};
  eo.start_stride_s = 3.0;
  std::vector<Trajectory> trs = {line(4 + 12, 1.2, 1.2, 1), line(3, 1.0, 1.0, 2),
                                 line(4 + 5, 0.5, 0.5, 9)};
  const auto run = evaluatePredictor(p, trs, eo, 42, 2);
  EXPECT_TRUE(run.windowed);
  EXPECT_EQ(run.input_trajectories, 3u);
  // Person 1: starts at t = 0, 3, 6 have t0 = 3, 6, 9 and truth to 15 >= t0 + 5; t = 9 (t0 = 12)
  // does not reach 17. Person 2 is too short; person 9 only from its first point.
  ASSERT_EQ(run.windows.size(), 4u);
  ASSERT_EQ(run.trajectories.size(), 4u);
  const std::int64_t ids[4] = {1, 1, 1, 9};
  const double t0[4] = {1003, 1006, 1009, 1003};
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& r = run.trajectories[i];
    EXPECT_EQ(r.trajectory_index, i);
    EXPECT_EQ(r.person_id, ids[i]);
    EXPECT_DOUBLE_EQ(r.start.t_s, t0[i]);
    EXPECT_DOUBLE_EQ(r.start.x_m, run.windows[i].points[3].x_m);
    EXPECT_NEAR(r.horizons[0].most_likely_error.ade_m, 0.0, 1e-9);  // a straight walk
  }
  EXPECT_EQ(&evaluatedTrajectories(run, trs), &run.windows);
  // 5 s covered by all four, 10 s by the first window of person 1 only (t0 + 10 <= 15).
  EXPECT_EQ(run.horizons[0].n, 4u);
  EXPECT_EQ(run.horizons[1].n, 1u);
  // Off: the input itself, one prediction per trajectory.
  eo.start_stride_s = 0.0;
  const auto plain = evaluatePredictor(p, trs, eo, 42, 2);
  EXPECT_FALSE(plain.windowed);
  EXPECT_EQ(plain.trajectories.size(), 2u);
  EXPECT_EQ(&evaluatedTrajectories(plain, trs), &trs);
  eo.start_stride_s = -1.0;
  try {
    evaluatePredictor(p, trs, eo, 42, 1);
    FAIL() << "a negative stride was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("evaluation.start_stride_s"));
  }
}

// Velocities as the sgan reader derives them: central differences (one-sided at the ends).
Trajectory differentiated(const std::vector<std::array<double, 3>>& txy, std::int64_t id = 3) {
  Trajectory tr;
  tr.person_id = id;
  tr.velocities_from_positions = true;
  const std::size_t n = txy.size();
  for (std::size_t k = 0; k < n; ++k) {
    const auto& a = txy[k == 0 ? 0 : k - 1];
    const auto& b = txy[k + 1 == n ? k : k + 1];
    const double vx = (b[1] - a[1]) / (b[0] - a[0]), vy = (b[2] - a[2]) / (b[0] - a[0]);
    const double sp = std::hypot(vx, vy);
    tr.points.push_back({txy[k][0], txy[k][1], txy[k][2], sp,
                         sp > 0.0 ? std::fmod(std::atan2(vy, vx) + 2.0 * M_PI, 2.0 * M_PI) : 0.0});
  }
  return tr;
}

TEST(ObservedWindow, DerivedVelocitiesEndWithTheBackwardDifference) {
  // Observed: (0,0) (1,0) (2,0) at 1 Hz; the next position (2,1) turns left. The reader's central
  // difference at (2,0) is ((2,1) - (1,0)) / 2 s = (0.5, 0.5): it sees the turn.
  const auto tr = differentiated({{{0, 0, 0}}, {{1, 1, 0}}, {{2, 2, 0}}, {{3, 2, 1}}, {{4, 2, 2}}});
  EXPECT_NEAR(tr.points[2].speed_mps, std::sqrt(0.5), 1e-12);
  const auto obs = observedWindow(tr, 3);
  ASSERT_EQ(obs.size(), 3u);
  EXPECT_NEAR(obs[2].speed_mps, 1.0, 1e-12);  // (2,0) - (1,0) over 1 s
  EXPECT_NEAR(obs[2].heading_rad, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(obs[1].speed_mps, tr.points[1].speed_mps);  // inside the window: unchanged
  EXPECT_DOUBLE_EQ(obs[2].x_m, 2.0);
  // Recorded velocities (ATC's tracker columns) are the data's own: kept as they are.
  Trajectory rec = tr;
  rec.velocities_from_positions = false;
  EXPECT_DOUBLE_EQ(observedWindow(rec, 3)[2].speed_mps, tr.points[2].speed_mps);
  // No displacement: speed 0, the previous point's heading (not an arbitrary 0).
  const auto stop = differentiated({{{0, 0, 0}}, {{1, 0, 1}}, {{2, 0, 1}}, {{3, 0, 2}}});
  const auto so = observedWindow(stop, 3);
  EXPECT_DOUBLE_EQ(so[2].speed_mps, 0.0);
  EXPECT_NEAR(so[2].heading_rad, M_PI / 2, 1e-12);
  // One observed position of a differentiated recording: no velocity without the future.
  try {
    observedWindow(tr, 1);
    FAIL() << "one derived observed point was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("evaluation.observe_points = 1"));
  }
  EXPECT_THROW(observedWindow(tr, 6), InvalidArgument);
  EXPECT_THROW(observedWindow(tr, 0), InvalidArgument);
}

TEST(EvaluatePredictor, PredictionsDoNotDependOnThePositionsAfterTheObservedWindow) {
  // Two people with the same 4 observed positions; one walks straight on, the other turns at the
  // first predicted step. With the reader's central differences as they are, the second's last
  // observed velocity would already point into the turn.
  std::vector<std::array<double, 3>> a, b;
  for (int i = 0; i < 4 + 12; ++i) {
    a.push_back({{1000.0 + i, 1.0 * i, 0.0}});
    b.push_back({{1000.0 + i, i < 4 ? 1.0 * i : 3.0, i < 4 ? 0.0 : 1.0 * (i - 3)}});
  }
  const std::vector<Trajectory> trs = {differentiated(a, 1), differentiated(b, 2)};
  PredictorOptions po;
  po.horizon_s = 10.0;
  po.velocity_sigma_steps = 0.5;
  ConstantVelocityPredictor p(po);
  EvaluationOptions eo;
  eo.horizons_s = {10.0};
  for (const double stride : {0.0, 1.0}) {
    eo.start_stride_s = stride;
    const auto run = evaluatePredictor(p, trs, eo, 42, 1, /*keep_predictions=*/true);
    ASSERT_GE(run.trajectories.size(), 2u);
    const auto& ra = run.trajectories.front();
    const auto it = std::find_if(run.trajectories.begin(), run.trajectories.end(),
                                 [](const TrajectoryResult& r) { return r.person_id == 2; });
    ASSERT_NE(it, run.trajectories.end());
    EXPECT_DOUBLE_EQ(ra.start.speed_mps, it->start.speed_mps) << "stride " << stride;
    EXPECT_DOUBLE_EQ(ra.start.heading_rad, it->start.heading_rad) << "stride " << stride;
    EXPECT_NEAR(ra.start.speed_mps, 1.0, 1e-12);
    EXPECT_NEAR(ra.horizons[0].most_likely_error.ade_m, 0.0, 1e-9);  // the straight walker
  }
}

TEST(EvaluatePredictor, SameResultsForAnyThreadCount) {
  MixtureComponent c;
  c.weight = 1.0;
  c.mean << 1.0, 0.4;
  c.covariance << 0.04, 0.0, 0.0, 0.6;
  const Mixture m({c});
  auto map = std::make_shared<testing::FunctionMap>(
      [m](double, double, double) -> std::optional<Mixture> { return m; });
  PredictorOptions po;
  po.horizon_s = 20.0;
  MoDPredictor p(map, po);
  EvaluationOptions eo;
  eo.horizons_s = {10.0, 20.0};
  std::vector<Trajectory> trs;
  for (int i = 0; i < 9; ++i) trs.push_back(line(4 + 10 + 3 * i, 1.0, 1.0, i));
  const auto a = evaluatePredictor(p, trs, eo, 5, 1, true);
  const auto b = evaluatePredictor(p, trs, eo, 5, 2, true);
  const auto c3 = evaluatePredictor(p, trs, eo, 5, 3, true);
  ASSERT_EQ(a.trajectories.size(), b.trajectories.size());
  for (std::size_t i = 0; i < a.trajectories.size(); ++i) {
    const auto& ra = a.trajectories[i].prediction->rollouts;
    const auto& rb = b.trajectories[i].prediction->rollouts;
    const auto& rc = c3.trajectories[i].prediction->rollouts;
    for (std::size_t r = 0; r < ra.size(); ++r)
      for (std::size_t k = 0; k < ra[r].points.size(); ++k) {
        EXPECT_EQ(ra[r].points[k].x_m, rb[r].points[k].x_m);
        EXPECT_EQ(ra[r].points[k].x_m, rc[r].points[k].x_m);
      }
  }
  for (std::size_t h = 0; h < 2; ++h) {
    EXPECT_EQ(a.horizons[h].ade_mean, b.horizons[h].ade_mean);
    EXPECT_EQ(a.horizons[h].fde_min_k, c3.horizons[h].fde_min_k);
  }
  // The map matters: a wide heading spread gives non-zero errors on a straight walk.
  EXPECT_GT(a.horizons[1].ade_mean, 0.1);
  // min-over-k can never exceed the most likely one.
  EXPECT_LE(a.horizons[1].ade_min_k, a.horizons[1].ade_mean);
  EXPECT_LE(a.horizons[1].fde_min_k, a.horizons[1].fde_mean);
}

TEST(EvaluationOptions, RejectsBadHorizons) {
  PredictorOptions po;
  EvaluationOptions eo;
  eo.horizons_s = {70.0};
  EXPECT_THROW(eo.validate(po), InvalidArgument);  // beyond predictor.horizon_s
  eo.horizons_s = {10.5};
  EXPECT_THROW(eo.validate(po), InvalidArgument);  // not a whole number of steps
  eo.horizons_s = {20.0, 10.0};
  EXPECT_THROW(eo.validate(po), InvalidArgument);  // not increasing
  eo.horizons_s = {};
  EXPECT_THROW(eo.validate(po), InvalidArgument);
  eo = {};
  eo.observe_points = 0;
  EXPECT_THROW(eo.validate(po), InvalidArgument);
  po.dt_s = 0.4;
  po.horizon_s = 12.0;
  eo = {};
  eo.observe_points = 8;
  eo.horizons_s = {4.8, 12.0};
  EXPECT_NO_THROW(eo.validate(po));
}

}  // namespace
}  // namespace lhmp::predictor
