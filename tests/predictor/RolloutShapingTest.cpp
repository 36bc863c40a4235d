// Issue 14, second round: speed relaxation toward the map, the β ramp, per-rollout start noise,
// the weighted geometric median, the temperature of the density weights and the KDE bandwidth
// floor that grows with the horizon, each against a hand-computed answer.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>

#include "TestMaps.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/Predictor.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"

namespace lhmp::predictor {
namespace {

using testing::noInformation;
using testing::uniformFlow;

using testing::FunctionMap;
using ::testing::HasSubstr;
using testing::narrow;

constexpr std::uint64_t kSeed = 20261215;

StartState start(double speed, double heading) { return testing::startState(0, 0, speed, heading); }

TEST(SpeedRelaxation, MovesAFractionOfTheWayToTheMapSpeedEachStep) {
  // Map 3 m/s along the walker's heading, walker 1 m/s, τ = 2 s, Δt = 1 s: α = 1 − e^(−1/2) =
  // 0.393469; ρ_1 = 1 + 2α = 1.786939, ρ_2 = ρ_1 + α (3 − ρ_1) = 2.264241; x = ρ_1, ρ_1 + ρ_2.
  PredictorOptions o;
  o.horizon_s = 3.0;
  o.num_rollouts = 2;
  o.speed_relaxation_time_s = 2.0;
  MoDPredictor p(uniformFlow(3.0, 0.0), o);
  Rng rng(kSeed);
  const auto pred = p.predict(start(1.0, 0.0), rng);
  for (const auto& r : pred.rollouts) {
    EXPECT_NEAR(r.points[0].x_m, 1.786939, 1e-5);
    EXPECT_NEAR(r.points[1].x_m, 1.786939 + 2.264241, 1e-5);
    EXPECT_NEAR(r.points[2].x_m - r.points[1].x_m, 2.264241 + 0.393469 * (3 - 2.264241), 1e-5);
  }
  // Off (0): the speed is kept.
  o.speed_relaxation_time_s = 0.0;
  const auto kept = MoDPredictor(uniformFlow(3.0, 0.0), o).predict(start(1.0, 0.0), rng);
  EXPECT_NEAR(kept.rollouts[0].points[2].x_m, 3.0, 1e-5);
}

TEST(SpeedRelaxation, ExcludesSpeedBlendingAndNegativeTimes) {
  PredictorOptions o;
  o.speed_relaxation_time_s = 5.0;
  o.speed_blending = true;
  try {
    o.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("predictor.speed_relaxation_time_s = 5"));
    EXPECT_THAT(e.what(), HasSubstr("speed_blending"));
  }
  o.speed_blending = false;
  o.speed_relaxation_time_s = -1.0;
  EXPECT_THROW(o.validate(), InvalidArgument);
}

TEST(SpeedDecay, TheSpeedShrinksByTheSameFactorEveryStep) {
  // Walker 2 m/s along the flow, T = 4 s, Δt = 1 s: step i moves 2 e^(−i/4) m, so
  // x_i = 2 Σ_{j=1..i} e^(−j/4) (1.557602, 2.770663, 3.715396).
  PredictorOptions o;
  o.horizon_s = 3.0;
  o.num_rollouts = 2;
  o.speed_decay_time_s = 4.0;
  Rng rng(kSeed);
  const auto pred = MoDPredictor(uniformFlow(2.0, 0.0), o).predict(start(2.0, 0.0), rng);
  for (const auto& r : pred.rollouts) {
    EXPECT_NEAR(r.points[0].x_m, 1.557602, 1e-5);
    EXPECT_NEAR(r.points[1].x_m, 2.770663, 1e-5);
    EXPECT_NEAR(r.points[2].x_m, 3.715396, 1e-5);
    EXPECT_NEAR(r.points[2].y_m, 0.0, 1e-4);  // the narrow mixture's heading spread
  }
  // The decay time scales with the start speed: T = 2 s · (2 m/s / 1 m/s)^1 = 4 s, the same walk;
  // at 1 m/s the same option gives T = 2 s: x_1 = e^(−1/2) = 0.606531.
  o.speed_decay_time_s = 2.0;
  o.speed_decay_exponent = 1.0;
  const auto scaled = MoDPredictor(uniformFlow(2.0, 0.0), o).predict(start(2.0, 0.0), rng);
  EXPECT_NEAR(scaled.rollouts[0].points[2].x_m, 3.715396, 1e-5);
  const auto slow = MoDPredictor(uniformFlow(1.0, 0.0), o).predict(start(1.0, 0.0), rng);
  EXPECT_NEAR(slow.rollouts[0].points[0].x_m, 0.606531, 1e-5);
  o.speed_decay_time_s = 4.0;
  o.speed_decay_exponent = 0.0;
  // Where the map has no information the rollout continues at its decaying speed, too.
  o.no_information = NoInformation::kConstantVelocity;
  const auto cv = MoDPredictor(noInformation(), o).predict(start(2.0, kPi / 2), rng);
  EXPECT_NEAR(cv.rollouts[0].points[2].y_m, 3.715396, 1e-5);
  // Off (0): the speed is kept, bit for bit the same positions as without the option.
  o.speed_decay_time_s = 0.0;
  const auto kept = MoDPredictor(noInformation(), o).predict(start(2.0, kPi / 2), rng);
  EXPECT_NEAR(kept.rollouts[0].points[2].y_m, 6.0, 1e-9);
  o.speed_decay_time_s = -1.0;
  try {
    o.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("predictor.speed_decay_time_s = -1"));
  }
  o.speed_decay_time_s = 4.0;
  o.speed_decay_exponent = 65.0;
  EXPECT_THROW(o.validate(), InvalidArgument);
}

TEST(SpeedDecay, TheConstantVelocityBaselineCanDecayTheSameWay) {
  // cvm.speed_decay_time_s = 4 s at 2 m/s along y: the same walk as above, with and without walls
  // (an open field: every step is free), and exactly constant velocity when off.
  PredictorOptions o;
  o.horizon_s = 3.0;
  CvmOptions c;
  c.speed_decay_time_s = 4.0;
  Rng rng(kSeed);
  const auto free = ConstantVelocityPredictor(o, {}, c).predict(start(2.0, kPi / 2), rng);
  const auto walls = ConstantVelocityPredictor(
                         o, [](double, double) { return true; }, c)
                         .predict(start(2.0, kPi / 2), rng);
  const double want[] = {1.557602, 2.770663, 3.715396};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(free.rollouts[0].points[i].y_m, want[i], 1e-6);
    EXPECT_NEAR(walls.rollouts[0].points[i].y_m, want[i], 1e-6);
  }
  c.speed_decay_exponent = 1.0;  // T = 4 s · 2 = 8 s
  const auto scaled = ConstantVelocityPredictor(o, {}, c).predict(start(2.0, 0.0), rng);
  EXPECT_NEAR(scaled.rollouts[0].points[0].x_m, 2.0 * std::exp(-1.0 / 8.0), 1e-9);
  c.speed_decay_time_s = 0.0;
  const auto off = ConstantVelocityPredictor(o, {}, c).predict(start(2.0, 0.0), rng);
  EXPECT_DOUBLE_EQ(off.rollouts[0].points[2].x_m, 6.0);
  c.speed_decay_exponent = -1.0;
  try {
    c.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("cvm.speed_decay_exponent = -1"));
  }
}

TEST(BetaRamp, BetaGrowsLinearlyOverTheRamp) {
  // Flow π/2, walker heading 0 at 2 m/s, β = 1, ramp 4 s, Δt = 1 s: the step ending at τ uses
  // β_τ = min(1, τ / 4), λ = exp(−β_τ Δθ²); the same recursion as the unramped closed form.
  PredictorOptions o;
  o.horizon_s = 8.0;
  o.num_rollouts = 1;
  o.beta_ramp_s = 4.0;
  MoDPredictor p(uniformFlow(1.0, kPi / 2), o);
  Rng rng(kSeed);
  const auto pts = p.predict(start(2.0, 0.0), rng).rollouts[0].points;
  // Step 1 by hand: β = 1/4, λ = exp(−π²/16) = 0.539641, θ_1 = atan2(λ, 1 − λ) = 0.864516 rad.
  EXPECT_NEAR(pts[0].x_m, 2.0 * std::cos(0.864516), 1e-5);
  EXPECT_NEAR(pts[0].y_m, 2.0 * std::sin(0.864516), 1e-5);
  double x = 0, y = 0, th = 0;
  for (int i = 0; i < 8; ++i) {
    const double beta = std::min(1.0, (i + 1) / 4.0);
    const double d = kPi / 2 - th;
    const double l = std::exp(-beta * d * d);
    th = std::atan2(l + (1 - l) * std::sin(th), (1 - l) * std::cos(th));
    x += 2.0 * std::cos(th);
    y += 2.0 * std::sin(th);
    EXPECT_NEAR(pts[i].x_m, x, 1e-4) << "step " << i;
    EXPECT_NEAR(pts[i].y_m, y, 1e-4) << "step " << i;
  }
  // A smaller β first: the first step turns more than without the ramp (θ_1 = 0.0924 rad).
  EXPECT_GT(std::atan2(pts[0].y_m, pts[0].x_m), 0.5);
}

TEST(StartNoise, OffDrawsNothingOnDrawsOneVelocityPerRollout) {
  // No information anywhere and constant-velocity continuation: every rollout moves with its
  // start velocity, so the first step shows the start noise itself.
  PredictorOptions o;
  o.horizon_s = 2.0;
  o.num_rollouts = 4000;
  o.no_information = NoInformation::kConstantVelocity;
  Rng rng(kSeed);
  const auto plain = MoDPredictor(noInformation(), o).predict(start(1.5, 0.3), rng);
  EXPECT_EQ(rng(), Rng(kSeed)());  // nothing drawn
  for (const auto& r : plain.rollouts) {
    EXPECT_DOUBLE_EQ(r.points[0].x_m, 1.5 * std::cos(0.3));
    EXPECT_DOUBLE_EQ(r.points[0].y_m, 1.5 * std::sin(0.3));
  }
  o.start_heading_sigma_rad = 0.2;
  o.start_speed_sigma_mps = 0.1;
  const auto noisy = MoDPredictor(noInformation(), o).predict(start(1.5, 0.3), rng);
  double sh = 0, sh2 = 0, ss = 0, ss2 = 0;
  for (const auto& r : noisy.rollouts) {
    const double h = wrapToPi(std::atan2(r.points[0].y_m, r.points[0].x_m) - 0.3);
    const double s = std::hypot(r.points[0].x_m, r.points[0].y_m) - 1.5;
    sh += h;
    sh2 += h * h;
    ss += s;
    ss2 += s * s;
    // Both steps with the same velocity: a straight line.
    EXPECT_NEAR(r.points[1].x_m, 2 * r.points[0].x_m, 1e-12);
  }
  const double m = noisy.rollouts.size();
  // Standard errors of the mean and σ with 4000 draws: σ/63 and σ/89; 4–5 of them allowed.
  EXPECT_NEAR(sh / m, 0.0, 0.015);
  EXPECT_NEAR(std::sqrt(sh2 / m - (sh / m) * (sh / m)), 0.2, 0.012);
  EXPECT_NEAR(ss / m, 0.0, 0.008);
  EXPECT_NEAR(std::sqrt(ss2 / m - (ss / m) * (ss / m)), 0.1, 0.006);
}

TEST(GeometricMedian, FermatPointOfARightTriangleAndAHeavyVertex) {
  // Equal weights on (0,0), (1,0), (0,1): the Fermat point lies on y = x at t with
  // 6t² − 6t + 1 = 0, t = (3 − √3) / 6 = 0.211325 (all angles < 120°).
  const auto x = geometricMedian({{0, 0}, {1, 0}, {0, 1}}, {1, 1, 1});
  EXPECT_NEAR(x.x(), (3 - std::sqrt(3.0)) / 6, 1e-5);
  EXPECT_NEAR(x.y(), (3 - std::sqrt(3.0)) / 6, 1e-5);
  // A point carrying at least half the weight is the median: 3 of 5 at the origin.
  const auto h = geometricMedian({{0, 0}, {1, 0}, {2, 0}}, {3, 1, 1});
  EXPECT_NEAR(h.x(), 0.0, 1e-4);
  EXPECT_NEAR(h.y(), 0.0, 1e-9);
  EXPECT_THROW(geometricMedian({}, {}), InvalidArgument);
  EXPECT_THROW(geometricMedian({{0, 0}}, {0}), InvalidArgument);
}

// Three rollouts along y = 5 with equal executed densities.
Prediction threeRollouts(const std::vector<std::vector<double>>& xs,
                         const std::vector<double>& executed) {
  Prediction pred;
  pred.start = {1003.0, 3.0, 5.0, 1.0, 0.0};
  for (std::size_t r = 0; r < xs.size(); ++r) {
    Rollout ro;
    for (std::size_t i = 0; i < xs[r].size(); ++i) {
      Rollout::Point p;
      p.t_s = 1004.0 + i;
      p.x_m = xs[r][i];
      p.y_m = 5.0;
      p.log_density = -1.0;
      p.executed_log_density = executed[r];
      ro.points.push_back(p);
    }
    pred.rollouts.push_back(ro);
  }
  return pred;
}

TEST(GeometricMedian, PointPredictionIsThePerStepMedian) {
  // x = 4, 5, 9 at step 1 and 5, 6, 12 at step 2: medians 5 and 6 (means 6 and 7.67).
  const auto pred = threeRollouts({{4, 5}, {5, 6}, {9, 12}}, {-1, -1, -1});
  const auto gm = pointPrediction(pred, 2, PointPrediction::kGeometricMedian);
  EXPECT_FALSE(gm.rollout);
  EXPECT_NEAR(gm.positions[0].x(), 5.0, 1e-4);
  EXPECT_NEAR(gm.positions[1].x(), 6.0, 1e-4);
  EXPECT_NEAR(gm.positions[1].y(), 5.0, 1e-9);
  EXPECT_EQ(parsePointPrediction("geometric_median"), PointPrediction::kGeometricMedian);
  EXPECT_EQ(allPointPredictions()[5], PointPrediction::kGeometricMedian);
  // Issue 40 appended `model` (a predictor's own forecast) after it.
  EXPECT_EQ(allPointPredictions().back(), PointPrediction::kModel);
}

TEST(WeightTemperature, TemperesTheDensityWeights) {
  // x = 0 and 3, ℓ = 0 and −ln 2: weights exp(τ ℓ) → τ = 1: 1, ½ → mean 1; τ = 0: 1.5;
  // τ = 2: 1, ¼ → 0.6.
  const auto pred = threeRollouts({{0.0}, {3.0}}, {0.0, -std::log(2.0)});
  EXPECT_NEAR(pointPrediction(pred, 1, PointPrediction::kWeightedMean).positions[0].x(), 1.0,
              1e-12);
  EXPECT_NEAR(pointPrediction(pred, 1, PointPrediction::kWeightedMean, 0.0).positions[0].x(), 1.5,
              1e-12);
  EXPECT_NEAR(pointPrediction(pred, 1, PointPrediction::kWeightedMean, 2.0).positions[0].x(), 0.6,
              1e-12);
  // Weights 1 and ¼ on two points: the median is at the heavier one.
  EXPECT_NEAR(pointPrediction(pred, 1, PointPrediction::kGeometricMedian, 2.0).positions[0].x(),
              0.0, 1e-4);
  const auto c = parsePredictConfig("evaluation:\n  weight_temperature: 0.5\n", "x.yaml");
  EXPECT_DOUBLE_EQ(c.evaluation.weight_temperature, 0.5);
  EXPECT_THROW(parsePredictConfig("evaluation:\n  weight_temperature: -1\n", "x.yaml"),
               InvalidArgument);
}

TEST(CvmBlend, ThePointPredictionShrinksTowardConstantVelocity) {
  // Rollouts at x = 4 and 6 (mean 5) on y = 5 at steps 1 and 2 (Δt = 1 s); the start (3, 5)
  // moves at 1 m/s along +y, so constant velocity is at (3, 6) and (3, 7). With τ = 1 s step i
  // weighs w = e^(−i) on it: (5 − 2w, 5 + i w).
  Prediction pred = threeRollouts({{4, 4}, {6, 6}}, {-1, -1});
  pred.start.heading_rad = kPi / 2;
  const auto mean = pointPrediction(pred, 2, PointPrediction::kMean);
  const auto same = blendWithConstantVelocity(mean, pred.start, 1.0, 0.0);
  EXPECT_EQ(same.positions, mean.positions);
  const auto b = blendWithConstantVelocity(mean, pred.start, 1.0, 1.0);
  ASSERT_EQ(b.positions.size(), 2u);
  for (int i = 1; i <= 2; ++i) {
    const double w = std::exp(-i);
    EXPECT_NEAR(b.positions[i - 1].x(), 5.0 - 2.0 * w, 1e-12);
    EXPECT_NEAR(b.positions[i - 1].y(), 5.0 + i * w, 1e-12);
  }
  // A rollout point prediction becomes a path of its own.
  const auto ml = pointPrediction(pred, 2, PointPrediction::kExecutedDensity);
  ASSERT_TRUE(ml.rollout);
  EXPECT_TRUE(blendWithConstantVelocity(ml, pred.start, 1.0, 0.0).rollout);
  EXPECT_FALSE(blendWithConstantVelocity(ml, pred.start, 1.0, 1.0).rollout);

  // Scoring uses the shrunk path: the truth is the constant-velocity line itself, so the error
  // at step i is (1 − w) times the mean's distance from it, ‖(2, −i)‖.
  Trajectory tr;
  tr.person_id = 1;
  for (int i = 0; i < 6; ++i) {
    TrajectoryPoint q;
    q.t_s = 1000.0 + i;
    q.x_m = 3.0;
    q.y_m = 5.0 + (i - 3);
    tr.points.push_back(q);
  }
  EvaluationOptions eo;
  eo.observe_points = 4;
  eo.horizons_s = {2.0};
  eo.point_prediction = PointPrediction::kMean;
  eo.cvm_blend_time_s = 1.0;
  const auto res = scorePrediction(pred, tr, eo, 1.0);
  const double e1 = (1 - std::exp(-1.0)) * std::hypot(2.0, 1.0);
  const double e2 = (1 - std::exp(-2.0)) * std::hypot(2.0, 2.0);
  EXPECT_NEAR(res.horizons[0].most_likely_error.ade_m, (e1 + e2) / 2, 1e-12);
  EXPECT_NEAR(res.horizons[0].most_likely_error.fde_m, e2, 1e-12);
  EXPECT_EQ(res.horizons[0].most_likely, kNoRollout);
  eo.cvm_blend_time_s = 0.0;
  EXPECT_NEAR(scorePrediction(pred, tr, eo, 1.0).horizons[0].most_likely_error.fde_m,
              std::hypot(2.0, 2.0), 1e-12);

  EXPECT_DOUBLE_EQ(parsePredictConfig("", "x.yaml").evaluation.cvm_blend_time_s, 0.0);
  EXPECT_DOUBLE_EQ(parsePredictConfig("evaluation:\n  cvm_blend_time_s: 2.5\n", "x.yaml")
                       .evaluation.cvm_blend_time_s,
                   2.5);
  try {
    parsePredictConfig("evaluation:\n  cvm_blend_time_s: -1\n", "x.yaml");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("x.yaml:2"));
    EXPECT_THAT(e.what(), HasSubstr("evaluation.cvm_blend_time_s = -1"));
  }
}

TEST(KdeBandwidthGrowth, TheFloorGrowsWithTheHorizon) {
  // One rollout 0.5 m from the truth at both horizons: the NLL of the floor Gaussian
  // log(2π f²) + d² / (2 f²) with f = 0.1 + 0.05 H.
  Prediction pred = threeRollouts({{4.5, 5.0, 6.5, 7.5}}, {-1});
  Trajectory tr;
  tr.person_id = 1;
  for (int i = 0; i < 10; ++i) {
    TrajectoryPoint p;
    p.t_s = 1000.0 + i;
    p.x_m = i;
    p.y_m = 5.0;
    p.speed_mps = 1.0;
    tr.points.push_back(p);
  }
  EvaluationOptions eo;
  eo.horizons_s = {1.0, 4.0};
  eo.kde_bandwidth_floor_m = 0.1;  // not the standard 0.01: the growth is an option
  eo.kde_bandwidth_growth_mps = 0.05;
  EXPECT_DOUBLE_EQ(eo.kdeFloorAt(4.0), 0.3);
  const auto res = scorePrediction(pred, tr, eo, 1.0);
  auto expect = [](double f, double d) { return std::log(2 * kPi * f * f) + d * d / (2 * f * f); };
  EXPECT_NEAR(res.horizons[0].kde_nll, expect(0.15, 0.5), 1e-12);
  EXPECT_NEAR(res.horizons[1].kde_nll, expect(0.3, 0.5), 1e-12);
  const auto c = parsePredictConfig("evaluation:\n  kde_bandwidth_growth_mps: 0.1\n", "x.yaml");
  EXPECT_DOUBLE_EQ(c.evaluation.kde_bandwidth_growth_mps, 0.1);
  try {
    parsePredictConfig("evaluation:\n  kde_bandwidth_growth_mps: -0.1\n", "x.yaml");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("x.yaml:2"));
    EXPECT_THAT(e.what(), HasSubstr("evaluation.kde_bandwidth_growth_mps = -0.1"));
  }
}

TEST(RolloutShapingConfig, KeysReadAndDefaultsAreOff) {
  const auto d = parsePredictConfig("", "x.yaml");
  EXPECT_DOUBLE_EQ(d.predictor.speed_relaxation_time_s, 0.0);
  EXPECT_DOUBLE_EQ(d.predictor.speed_decay_time_s, 0.0);
  EXPECT_DOUBLE_EQ(d.predictor.beta_ramp_s, 0.0);
  EXPECT_DOUBLE_EQ(d.predictor.start_heading_sigma_rad, 0.0);
  EXPECT_DOUBLE_EQ(d.predictor.start_speed_sigma_mps, 0.0);
  EXPECT_DOUBLE_EQ(d.evaluation.kde_bandwidth_growth_mps, 0.0);
  EXPECT_DOUBLE_EQ(d.evaluation.weight_temperature, 1.0);
  const auto c = parsePredictConfig(
      "predictor:\n  speed_relaxation_time_s: 10\n  beta_ramp_s: 3\n"
      "  start_heading_sigma_rad: 0.1\n  start_speed_sigma_mps: 0.05\n  speed_decay_time_s: 240\n",
      "x.yaml");
  EXPECT_DOUBLE_EQ(c.predictor.speed_relaxation_time_s, 10.0);
  EXPECT_DOUBLE_EQ(c.predictor.speed_decay_time_s, 240.0);
  EXPECT_DOUBLE_EQ(c.predictor.beta_ramp_s, 3.0);
  EXPECT_DOUBLE_EQ(c.predictor.start_heading_sigma_rad, 0.1);
  EXPECT_DOUBLE_EQ(c.predictor.start_speed_sigma_mps, 0.05);
  try {
    parsePredictConfig("predictor:\n  beta_ramp_s: -2\n", "x.yaml");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("x.yaml:2"));
    EXPECT_THAT(e.what(), HasSubstr("predictor.beta_ramp_s = -2"));
  }
}

}  // namespace
}  // namespace lhmp::predictor
