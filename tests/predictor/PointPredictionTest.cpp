// Point predictions (sampled / executed density, mean, medoid), the KDE-NLL and the noisy
// constant-velocity predictor, with hand-computed answers.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "TestMaps.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/Predictor.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"

namespace lhmp::predictor {
namespace {

using ::testing::HasSubstr;

// A rollout along y = 5 at the given x positions (t = 1004, 1005, ...), with sampled and executed
// log-densities.
Rollout rollout(const std::vector<double>& xs, const std::vector<double>& sampled = {},
                const std::vector<double>& executed = {}) {
  Rollout r;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    Rollout::Point p;
    p.t_s = 1004.0 + i;
    p.x_m = xs[i];
    p.y_m = 5.0;
    p.log_density = i < sampled.size() ? sampled[i] : -1.0;
    p.executed_log_density = i < executed.size() ? executed[i] : -1.0;
    r.points.push_back(p);
  }
  return r;
}

// Ground truth along +x at 1 m/s from x = 0 (t = 1000), y = 5.
Trajectory line(int n) {
  Trajectory tr;
  tr.person_id = 3;
  for (int i = 0; i < n; ++i) {
    TrajectoryPoint p;
    p.t_s = 1000.0 + i;
    p.x_m = i;
    p.y_m = 5.0;
    p.speed_mps = 1.0;
    p.heading_rad = 0.0;
    tr.points.push_back(p);
  }
  return tr;
}

Prediction prediction(std::vector<Rollout> rs) {
  Prediction p;
  p.start = {1003.0, 3.0, 5.0, 1.0, 0.0};
  p.rollouts = std::move(rs);
  return p;
}

TEST(PointPrediction, ParsesEveryChoiceAndRejectsOthersNamingThem) {
  for (const auto p : allPointPredictions()) EXPECT_EQ(parsePointPrediction(toString(p)), p);
  EXPECT_EQ(toString(PointPrediction::kExecutedDensity), "executed_density");
  try {
    parsePointPrediction("best");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("'best'"));
    EXPECT_THAT(e.what(), HasSubstr("sampled_density, executed_density, mean, medoid"));
  }
}

TEST(PointPrediction, SampledAndExecutedDensityRankDifferently) {
  // Rollout 0 has the better sampled densities, rollout 1 the better executed ones.
  const auto pred =
      prediction({rollout({4, 5}, {-1, -1}, {-5, -5}), rollout({4, 6}, {-2, -2}, {-0.5, -1.5})});
  EXPECT_EQ(*pointPrediction(pred, 2, PointPrediction::kSampledDensity).rollout, 0u);
  EXPECT_EQ(*pointPrediction(pred, 2, PointPrediction::kExecutedDensity).rollout, 1u);
  EXPECT_DOUBLE_EQ(meanLogDensity(pred.rollouts[1], 2, /*executed=*/true), -1.0);
}

TEST(PointPrediction, MeanAveragesTheRolloutsReachingEachStep) {
  // Step 1: (4 + 6 + 8) / 3 = 6; step 2: rollout 2 stopped, (5 + 7) / 2 = 6; step 3: nobody
  // reaches it, the mean holds 6.
  auto stopped = rollout({8});
  stopped.stopped = true;
  const auto pred = prediction({rollout({4, 5}), rollout({6, 7}), stopped});
  const auto m = pointPrediction(pred, 3, PointPrediction::kMean);
  EXPECT_FALSE(m.rollout);
  ASSERT_EQ(m.positions.size(), 3u);
  EXPECT_DOUBLE_EQ(m.positions[0].x(), 6.0);
  EXPECT_DOUBLE_EQ(m.positions[1].x(), 6.0);
  EXPECT_DOUBLE_EQ(m.positions[2].x(), 6.0);
  EXPECT_DOUBLE_EQ(m.positions[2].y(), 5.0);
  // Among rollouts 0 and 2 only.
  const auto m02 = pointPrediction(pred, 1, PointPrediction::kMean, {0, 2});
  EXPECT_DOUBLE_EQ(m02.positions[0].x(), 6.0);
}

TEST(PointPrediction, WeightedMeanWeighsByTheExecutedDensity) {
  // Executed mean log-densities 0 and −log 2: weights 1 and ½, so (1·0 + ½·3) / 1.5 = 1. A
  // rollout without any sampled step (−∞) weighs nothing.
  const double nan = std::nan("");
  const auto pred = prediction(
      {rollout({0}, {}, {0.0}), rollout({3}, {}, {-std::log(2.0)}), rollout({100}, {}, {nan})});
  const auto m = pointPrediction(pred, 1, PointPrediction::kWeightedMean);
  EXPECT_FALSE(m.rollout);
  EXPECT_NEAR(m.positions[0].x(), 1.0, 1e-12);
  // All −∞: the plain mean.
  const auto none = prediction({rollout({0}, {}, {nan}), rollout({4}, {}, {nan})});
  EXPECT_DOUBLE_EQ(pointPrediction(none, 1, PointPrediction::kWeightedMean).positions[0].x(), 2.0);
}

TEST(PointPrediction, MedoidIsTheRolloutClosestToTheOthers) {
  // One-step paths at x = 0, 1, 5: summed distances 6, 5, 9 → rollout 1.
  const auto pred = prediction({rollout({0}), rollout({1}), rollout({5})});
  const auto m = pointPrediction(pred, 1, PointPrediction::kMedoid);
  ASSERT_TRUE(m.rollout);
  EXPECT_EQ(*m.rollout, 1u);
  EXPECT_DOUBLE_EQ(m.positions[0].x(), 1.0);
  // Ties go to the lower index.
  const auto tie = prediction({rollout({0}), rollout({2})});
  EXPECT_EQ(*pointPrediction(tie, 1, PointPrediction::kMedoid).rollout, 0u);
}

TEST(PointPrediction, TheStoppedMedoidSearchChoosesTheExhaustiveOne) {
  // Candidates stop once their partial cost reaches the best so far; the choice must be the
  // exhaustive minimum of Σ_b Σ_i |p_a,i − p_b,i| (the lowest index among ties).
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Rollout> rs;
    const int k = 5 + trial * 3, steps = 4;
    for (int r = 0; r < k; ++r) {
      std::vector<double> xs;
      for (int i = 0; i < steps; ++i)
        xs.push_back(i + (trial % 2 ? std::round(n01(rng)) : n01(rng)));
      rs.push_back(rollout(xs));
    }
    const auto pred = prediction(rs);
    std::size_t want = 0;
    double best = INFINITY;
    for (int a = 0; a < k; ++a) {
      double cost = 0.0;
      for (int b = 0; b < k; ++b)
        for (int i = 0; i < steps; ++i) cost += std::abs(rs[a].points[i].x_m - rs[b].points[i].x_m);
      if (cost < best) best = cost, want = static_cast<std::size_t>(a);
    }
    EXPECT_EQ(*pointPrediction(pred, steps, PointPrediction::kMedoid).rollout, want) << trial;
  }
}

TEST(MoDPredictor, ExecutedDensityIsTheMapsDensityOfTheVelocityMovedWith) {
  // Flow 1 m/s at heading π/2 with σ = 0.5; the person walks 1 m/s at heading 0; β = 1 blends.
  // Every step's executed density is the mixture's floored log-density at (step length / Δt,
  // step direction), and differs from the sampled velocity's density.
  const Mixture mix = testing::narrow(1.0, kPi / 2, 0.5);
  auto map = std::make_shared<testing::FunctionMap>(
      [&](double, double, double) -> std::optional<Mixture> { return mix; });
  PredictorOptions o;
  o.horizon_s = 5.0;
  o.num_rollouts = 3;
  MoDPredictor p(map, o);
  Rng rng(11);
  const auto pred = p.predict({0.0, 0.0, 0.0, 1.0, 0.0}, rng);
  for (const auto& r : pred.rollouts) {
    double x = 0.0, y = 0.0;
    for (const auto& pt : r.points) {
      const double dx = pt.x_m - x, dy = pt.y_m - y;
      const double expect = mix.logPdfFloored(std::hypot(dx, dy), wrapTo2Pi(std::atan2(dy, dx)));
      EXPECT_NEAR(pt.executed_log_density, expect, 1e-9);
      EXPECT_NE(pt.executed_log_density, pt.log_density);
      x = pt.x_m;
      y = pt.y_m;
    }
  }
}

TEST(ScorePrediction, ScoresTheConfiguredPointPredictionAndReportsEveryChoice) {
  // Truth x = 4, 5 at steps 1, 2. Rollouts 0: 4, 7 (errors 0, 2); 1: 6, 5 (errors 2, 0).
  // Mean: 5, 6 (errors 1, 1): ADE 1, FDE 1. Sampled density picks 0 (ADE 1, FDE 2), executed 1.
  const auto pred =
      prediction({rollout({4, 7}, {-1, -1}, {-3, -3}), rollout({6, 5}, {-2, -2}, {-1, -1})});
  EvaluationOptions eo;
  eo.horizons_s = {2.0};
  eo.point_prediction = PointPrediction::kMean;
  const auto res = scorePrediction(pred, line(6), eo, 1.0);
  const auto& h = res.horizons[0];
  ASSERT_TRUE(h.covered);
  EXPECT_EQ(h.most_likely, kNoRollout);
  EXPECT_DOUBLE_EQ(h.most_likely_error.ade_m, 1.0);
  EXPECT_DOUBLE_EQ(h.most_likely_error.fde_m, 1.0);
  EXPECT_DOUBLE_EQ(h.by_point[0].ade_m, 1.0);  // sampled_density → rollout 0
  EXPECT_DOUBLE_EQ(h.by_point[0].fde_m, 2.0);
  EXPECT_DOUBLE_EQ(h.by_point[1].fde_m, 0.0);  // executed_density → rollout 1
  eo.point_prediction = PointPrediction::kExecutedDensity;
  const auto res1 = scorePrediction(pred, line(6), eo, 1.0);
  EXPECT_EQ(res1.horizons[0].most_likely, 1u);
  const auto agg = aggregate({res, res1}, eo.horizons_s);
  EXPECT_DOUBLE_EQ(agg[0].fde_mean, 0.5);  // 1 (mean) and 0 (executed)
  EXPECT_DOUBLE_EQ(agg[0].fde_by_point[2], 1.0);
}

TEST(KdeNll, OneSampleIsTheFloorGaussian) {
  // H = f² I: NLL = log(2π) + log f² + d² / (2 f²).
  const double f = 0.5;
  const double nll = kdeNll({{1.0, 2.0}}, {1.5, 2.0}, f, 1e9);
  EXPECT_NEAR(nll, std::log(2 * kPi) + std::log(f * f) + 0.25 / (2 * f * f), 1e-12);
}

TEST(KdeNll, TwoSamplesUseScottsRuleOnTheSampleCovariance) {
  // Samples (±1, 0): Σ̂ = diag(2, 0), m^(−1/3) = 2^(−1/3), H = diag(2^(2/3) + f², f²). At the
  // origin both kernels give exp(−1 / (2 H₁₁)) / (2π √det H).
  const double f = 0.1;
  const double h11 = std::pow(2.0, 2.0 / 3.0) + f * f, h22 = f * f;
  const double expect = std::log(2 * kPi) + 0.5 * std::log(h11 * h22) + 1.0 / (2 * h11);
  EXPECT_NEAR(kdeNll({{-1.0, 0.0}, {1.0, 0.0}}, {0.0, 0.0}, f, 1e9), expect, 1e-12);
  // Far away: clipped.
  EXPECT_DOUBLE_EQ(kdeNll({{-1.0, 0.0}, {1.0, 0.0}}, {0.0, 100.0}, f, 20.0), 20.0);
  EXPECT_THROW(kdeNll({}, {0.0, 0.0}, f, 20.0), InvalidArgument);
}

TEST(ScorePrediction, KdeNllAtTheHorizonOverTheRollouts) {
  const auto pred = prediction({rollout({4, 7}), rollout({6, 5})});
  EvaluationOptions eo;
  eo.horizons_s = {2.0};
  eo.kde_bandwidth_floor_m = 0.3;
  const auto res = scorePrediction(pred, line(6), eo, 1.0);
  EXPECT_NEAR(res.horizons[0].kde_nll, kdeNll({{7, 5}, {5, 5}}, {5, 5}, 0.3, 20.0), 1e-12);
}

TEST(ConstantVelocityPredictor, DefaultIsDeterministicAndNoiseDrawsOneVelocityPerRollout) {
  PredictorOptions po;
  po.horizon_s = 10.0;
  const StartState s{0.0, 1.0, 2.0, 1.5, 0.3};
  Rng rng(7);
  ConstantVelocityPredictor plain(po);
  const auto p0 = plain.predict(s, rng);
  ASSERT_EQ(p0.rollouts.size(), 1u);
  EXPECT_DOUBLE_EQ(p0.rollouts[0].points[9].x_m, 1.0 + 1.5 * std::cos(0.3) * 10.0);

  CvmOptions heading_only;
  heading_only.heading_sigma_rad = 0.4;
  heading_only.rollouts = 7;
  ConstantVelocityPredictor noisy(po, {}, heading_only);
  const auto p1 = noisy.predict(s, rng);
  ASSERT_EQ(p1.rollouts.size(), 7u);
  double spread = 0.0;
  for (const auto& r : p1.rollouts) {
    ASSERT_EQ(r.points.size(), 10u);
    // Speed kept: 1.5 m/s along a straight line whose heading differs per rollout.
    const double dx = r.points[9].x_m - 1.0, dy = r.points[9].y_m - 2.0;
    EXPECT_NEAR(std::hypot(dx, dy), 15.0, 1e-9);
    const double dx1 = r.points[0].x_m - 1.0, dy1 = r.points[0].y_m - 2.0;
    EXPECT_NEAR(dx * dy1 - dy * dx1, 0.0, 1e-9);  // collinear with the first step
    spread += std::abs(wrapToPi(std::atan2(dy, dx) - 0.3));
  }
  EXPECT_GT(spread, 0.1);

  CvmOptions speed_only;
  speed_only.speed_sigma_mps = 0.5;
  speed_only.rollouts = 5;
  const auto p2 = ConstantVelocityPredictor(po, {}, speed_only).predict(s, rng);
  for (const auto& r : p2.rollouts)
    EXPECT_NEAR(std::atan2(r.points[9].y_m - 2.0, r.points[9].x_m - 1.0), 0.3, 1e-9);
}

TEST(CvmOptions, OwnVelocityWindowReplacesThePredictorsWhenSet) {
  PredictorOptions po;
  po.velocity_sigma_steps = 3.0;
  CvmOptions c;
  EXPECT_DOUBLE_EQ(c.apply(po).velocity_sigma_steps, 3.0);  // 0: the predictor's
  c.velocity_sigma_steps = 1.5;
  EXPECT_DOUBLE_EQ(c.apply(po).velocity_sigma_steps, 1.5);
  EXPECT_DOUBLE_EQ(
      parsePredictConfig("cvm:\n  velocity_sigma_steps: 1.5\n", "x.yaml").cvm.velocity_sigma_steps,
      1.5);
  c.velocity_sigma_steps = -1.0;
  EXPECT_THROW(c.validate(), InvalidArgument);
}

TEST(CvmOptions, ValidateNamesKeyValueAndRule) {
  CvmOptions c;
  c.heading_sigma_rad = -0.1;
  try {
    c.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("cvm.heading_sigma_rad = -0.1; must be finite and >= 0"));
  }
  c = {};
  c.rollouts = 0;
  EXPECT_THROW(c.validate(), InvalidArgument);
  c = {};
  c.speed_sigma_mps = NAN;
  EXPECT_THROW(c.validate(), InvalidArgument);
}

TEST(PredictConfig, ReadsPointPredictionKdeAndCvmKeys) {
  const auto c = parsePredictConfig(
      "evaluation:\n  point_prediction: medoid\n  kde_bandwidth_floor_m: 0.2\n"
      "  kde_max_nll: 30\ncvm:\n  heading_sigma_rad: 0.25\n  speed_sigma_mps: 0.3\n"
      "  rollouts: 20\n",
      "x.yaml");
  EXPECT_EQ(c.evaluation.point_prediction, PointPrediction::kMedoid);
  EXPECT_DOUBLE_EQ(c.evaluation.kde_bandwidth_floor_m, 0.2);
  EXPECT_DOUBLE_EQ(c.evaluation.kde_max_nll, 30.0);
  EXPECT_DOUBLE_EQ(c.cvm.heading_sigma_rad, 0.25);
  EXPECT_DOUBLE_EQ(c.cvm.speed_sigma_mps, 0.3);
  EXPECT_EQ(c.cvm.rollouts, 20);
  EXPECT_EQ(toYaml(parsePredictConfig(toYaml(c), "rt")), toYaml(c));
  const auto d = parsePredictConfig("", "empty.yaml");
  EXPECT_EQ(d.evaluation.point_prediction, PointPrediction::kSampledDensity);
  EXPECT_EQ(d.cvm.rollouts, 1);
  try {
    parsePredictConfig("cvm:\n  sigma: 1\n", "x.yaml");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown key 'cvm.sigma'"));
  }
  try {
    parsePredictConfig("evaluation:\n  point_prediction: best\n", "x.yaml");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("x.yaml:2"));
    EXPECT_THAT(e.what(), HasSubstr("evaluation.point_prediction = 'best'"));
  }
  EXPECT_THROW(parsePredictConfig("cvm:\n  rollouts: 0\n", "x.yaml"), InvalidArgument);
  EXPECT_THROW(parsePredictConfig("evaluation:\n  kde_bandwidth_floor_m: 0\n", "x.yaml"),
               InvalidArgument);
}

TEST(EstimateCvmNoise, HandComputedHeadingAndSpeedErrors) {
  // Person A walks along +x at 1 m/s and says so: no error. Person B's velocity columns say
  // 1 m/s at heading 0 but it walks 2 m/s at 45°: heading error π/4, speed error 2 − 1 = 1 at
  // every horizon.
  Trajectory a = line(14), b;
  b.person_id = 4;
  for (int i = 0; i < 14; ++i) {
    TrajectoryPoint p;
    p.t_s = 1000.0 + i;
    p.x_m = 2.0 * i / std::sqrt(2.0);
    p.y_m = 2.0 * i / std::sqrt(2.0);
    p.speed_mps = 1.0;
    p.heading_rad = 0.0;
    b.points.push_back(p);
  }
  PredictorOptions po;
  po.horizon_s = 10.0;
  EvaluationOptions eo;
  eo.horizons_s = {5.0, 10.0};
  const auto est = estimateCvmNoise({a, b, line(3)}, eo, po);
  EXPECT_EQ(est.trajectories, 2u);  // line(3) is too short
  ASSERT_EQ(est.horizons.size(), 2u);
  for (const auto& h : est.horizons) {
    EXPECT_EQ(h.n, 2u);
    EXPECT_NEAR(h.heading_rms_rad, std::sqrt((kPi / 4) * (kPi / 4) / 2), 1e-9);
    EXPECT_NEAR(h.speed_rms_mps, std::sqrt(0.5), 1e-9);
    EXPECT_NEAR(h.speed_bias_mps, 0.5, 1e-9);
  }
  EXPECT_EQ(est.pooled.n, 4u);
  EXPECT_NEAR(est.pooled.speed_rms_mps, std::sqrt(0.5), 1e-9);
}

TEST(IdleFilter, WindowInSecondsFindsThePointThatFarAhead) {
  // 2.5 Hz; walks 1 m/s, stands still for 3.2 s (8 steps) from t = 4 s, walks on: from t = 3.6 s
  // to 7.6 s the person moves 0.8 m < 1 m, so a 4 s window (the CLiFF-LHMP code's 10 rows at
  // 2.5 Hz) finds the pause; a person who never stops moves 4 m in any 4 s.
  auto walker = [](bool pause) {
    Trajectory tr;
    double x = 0.0;
    for (int i = 0; i < 40; ++i) {
      const double t = 0.4 * i;
      TrajectoryPoint p;
      p.t_s = 100.0 + t;
      const bool standing = pause && t >= 4.0 - 1e-9 && t < 7.2 - 1e-9;
      if (i > 0 && !standing) x += 0.4;
      p.x_m = x;
      tr.points.push_back(p);
    }
    return tr;
  };
  EXPECT_TRUE(isIdleSeconds(walker(true), 4.0, 1.0));
  EXPECT_FALSE(isIdleSeconds(walker(false), 4.0, 1.0));  // 4 m in 4 s
  EXPECT_FALSE(isIdleSeconds(walker(true), 0.0, 1.0));   // off
  // 10 rows at 2.5 Hz are the same 4 s.
  EXPECT_EQ(isIdle(walker(true), 10, 1.0), isIdleSeconds(walker(true), 4.0, 1.0));
  // A 20 s window finds no point that far ahead in a 15.6 s track: not idle.
  EXPECT_FALSE(isIdleSeconds(walker(true), 20.0, 1.0));
  EvaluationOptions eo;
  eo.idle_window_s = 4.0;
  EXPECT_TRUE(isIdle(walker(true), eo));
  eo.idle_window_s = -1.0;
  EXPECT_THROW(eo.validate(PredictorOptions{}), InvalidArgument);
  EXPECT_EQ(
      parsePredictConfig("evaluation:\n  idle_window_s: 4\n", "x.yaml").evaluation.idle_window_s,
      4.0);
}

TEST(MoDPredictor, StopAtLastInformedDropsTheStepThatLeftTheMap) {
  // Information for x < 2.5 only; 1 m/s along +x from 0: steps land at 1, 2, 3; the query at 3
  // has none. Kept: 1, 2, 3 (the earlier behaviour); with stop_at_last_informed: 1, 2.
  auto map = std::make_shared<testing::FunctionMap>(
      [](double x, double, double) -> std::optional<Mixture> {
        if (x < 2.5) return testing::narrow(1.0, 0.0);
        return std::nullopt;
      });
  PredictorOptions o;
  o.horizon_s = 10.0;
  o.num_rollouts = 1;
  o.no_information = NoInformation::kStop;
  Rng rng(3);
  const auto kept = MoDPredictor(map, o).predict({0.0, 0.0, 0.0, 1.0, 0.0}, rng);
  ASSERT_EQ(kept.rollouts[0].points.size(), 3u);
  EXPECT_TRUE(kept.rollouts[0].stopped);
  o.stop_at_last_informed = true;
  const auto dropped = MoDPredictor(map, o).predict({0.0, 0.0, 0.0, 1.0, 0.0}, rng);
  ASSERT_EQ(dropped.rollouts[0].points.size(), 2u);
  EXPECT_NEAR(dropped.rollouts[0].points.back().x_m, 2.0, 1e-3);
  EXPECT_TRUE(dropped.rollouts[0].stopped);
  EXPECT_TRUE(parsePredictConfig("predictor:\n  stop_at_last_informed: true\n", "x.yaml")
                  .predictor.stop_at_last_informed);
}

}  // namespace
}  // namespace lhmp::predictor
