// Issue #35's pieces of the predictor: the start velocity from displacements, the mixture with the
// noisy constant velocity, the protocol derived from a recording's rate and the resampling it may
// need. Hand-computed answers.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "TestMaps.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"

namespace lhmp::predictor {
namespace {

using testing::uniformFlow;

std::vector<TrajectoryPoint> window(const std::vector<std::array<double, 3>>& txy, double speed,
                                    double heading) {
  std::vector<TrajectoryPoint> out;
  for (const auto& p : txy) out.push_back({p[0], p[1], p[2], speed, heading});
  return out;
}

TEST(StartVelocity, DisplacementsIgnoreTheColumns) {
  // The columns say 5 m/s north; the positions move 1 m east per second, then 2 m north in 1 s.
  const auto obs = window({{{0, 0, 0}}, {{1, 1, 0}}, {{2, 1, 2}}}, 5.0, M_PI / 2);
  PredictorOptions o;
  o.velocity_sigma_steps = 0.3;  // the last displacement (weight of the one before e^-5.6)
  o.start_velocity = StartVelocity::kDisplacements;
  const StartState last = estimateStartState(obs, o);
  const double w = std::exp(-1.0 / (2 * 0.09));
  EXPECT_NEAR(last.speed_mps, (2.0 + w * 1.0) / (1.0 + w), 1e-12);
  EXPECT_NEAR(last.heading_rad, std::atan2(1.0, w), 1e-12);  // circular mean of 90° and 0°
  EXPECT_DOUBLE_EQ(last.x_m, 1.0);
  EXPECT_DOUBLE_EQ(last.y_m, 2.0);
  EXPECT_DOUBLE_EQ(last.t_s, 2.0);
  // Equal weights (large σ): the mean speed 1.5 and the heading 45°.
  o.velocity_sigma_steps = 1e6;
  const StartState both = estimateStartState(obs, o);
  EXPECT_NEAR(both.speed_mps, 1.5, 1e-9);
  EXPECT_NEAR(both.heading_rad, M_PI / 4, 1e-9);
  // The columns: 5 m/s north whatever the positions do.
  o.start_velocity = StartVelocity::kColumns;
  EXPECT_NEAR(estimateStartState(obs, o).speed_mps, 5.0, 1e-12);
  // Unequal time steps divide by their own Δt; a standing point keeps the previous heading.
  const auto jitter = window({{{0, 0, 0}}, {{0.5, 1, 0}}, {{2.5, 1, 0}}}, 5.0, 1.0);
  o.start_velocity = StartVelocity::kDisplacements;
  o.velocity_sigma_steps = 1e6;
  const StartState j = estimateStartState(jitter, o);
  EXPECT_NEAR(j.speed_mps, 1.0, 1e-9);  // (2 m/s + 0) / 2
  EXPECT_NEAR(j.heading_rad, 0.0, 1e-9);
  // Non-increasing times are refused, naming the points.
  const auto bad = window({{{0, 0, 0}}, {{0, 1, 0}}}, 1.0, 0.0);
  EXPECT_THROW(estimateStartState(bad, o), InvalidArgument);
}

TEST(StartVelocity, CvmKeepsItsOwnChoice) {
  PredictorOptions p;
  p.start_velocity = StartVelocity::kColumns;
  CvmOptions c;
  EXPECT_EQ(c.apply(p).start_velocity, StartVelocity::kColumns);
  c.start_velocity = CvmStartVelocity::kDisplacements;
  EXPECT_EQ(c.apply(p).start_velocity, StartVelocity::kDisplacements);
  const auto cfg = parsePredictConfig(
      "predictor:\n  start_velocity: displacements\ncvm:\n  start_velocity: columns\n", "x.yaml");
  EXPECT_EQ(cfg.predictor.start_velocity, StartVelocity::kDisplacements);
  EXPECT_EQ(cfg.cvm.apply(cfg.predictor).start_velocity, StartVelocity::kColumns);
  try {
    parsePredictConfig("predictor:\n  start_velocity: last\n", "x.yaml");
    FAIL() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("start_velocity"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("x.yaml"));
  }
}

TEST(MixtureCvm, SharesRolloutsWithTheNoisyConstantVelocity) {
  // A uniform map along +x; the start heads north. Map rollouts turn east (β large); the
  // constant-velocity share keeps north with heading noise.
  auto map = uniformFlow(1.0, 0.0);
  PredictorOptions o;
  o.num_rollouts = 8;
  o.horizon_s = 5.0;
  o.beta = 50.0;
  o.no_information = NoInformation::kConstantVelocity;
  StartState st;
  st.speed_mps = 1.0;
  st.heading_rad = M_PI / 2;
  Rng rng0(3);
  const Prediction plain = MoDPredictor(map, o).predict(st, rng0);
  o.mixture_cvm_share = 0.25;  // 2 of 8
  o.mixture_heading_sigma_rad = 0.1;
  EXPECT_EQ(o.mixtureCvmRollouts(), 2);
  Rng rng1(3);
  const Prediction mixed = MoDPredictor(map, o).predict(st, rng1);
  ASSERT_EQ(mixed.rollouts.size(), 8u);
  // The map's six come first with the same draws as the first six without the mixture.
  for (int r = 0; r < 6; ++r) {
    EXPECT_DOUBLE_EQ(mixed.rollouts[r].points.back().x_m, plain.rollouts[r].points.back().x_m);
    EXPECT_TRUE(std::isfinite(mixed.rollouts[r].points.back().log_density));
  }
  for (int r = 6; r < 8; ++r) {
    const auto& last = mixed.rollouts[r].points.back();
    EXPECT_TRUE(std::isnan(last.log_density));  // no map density: not the point prediction
    EXPECT_GT(last.y_m, 4.0);                   // still heading north, 5 s at 1 m/s
    EXPECT_LT(std::abs(last.x_m), 2.0);
  }
  // Never all of them.
  o.mixture_cvm_share = 1.0;
  EXPECT_EQ(o.mixtureCvmRollouts(), 7);
  EXPECT_THROW(parsePredictConfig("predictor:\n  mixture_cvm_share: 1.5\n", "x.yaml"),
               std::exception);
}

Trajectory track(std::int64_t id, double dt, int n, double t0 = 0.0) {
  Trajectory tr;
  tr.person_id = id;
  for (int i = 0; i < n; ++i) tr.points.push_back({t0 + i * dt, 1.0 * i * dt, 0.0, 1.0, 0.0});
  return tr;
}

TEST(DeriveProtocol, FollowsThePublishedProtocolsByRate) {
  const auto atc = deriveProtocol({track(1, 1.02, 30), track(2, 0.98, 30)});
  EXPECT_DOUBLE_EQ(atc.config.predictor.dt_s, 1.0);
  EXPECT_EQ(atc.config.evaluation.observe_points, 4);
  EXPECT_EQ(atc.config.evaluation.horizons_s, (std::vector<double>{10, 20, 30, 40, 50, 60}));
  EXPECT_DOUBLE_EQ(atc.resample_step_s, 0.0);
  EXPECT_EQ(atc.config.predictor.num_rollouts, 20);
  EXPECT_DOUBLE_EQ(atc.config.evaluation.kde_bandwidth_floor_m, 0.01);
  EXPECT_FALSE(atc.choices.empty());
  const auto eth = deriveProtocol({track(1, 0.4, 30)});
  EXPECT_DOUBLE_EQ(eth.config.predictor.dt_s, 0.4);
  EXPECT_EQ(eth.config.evaluation.observe_points, 8);
  EXPECT_EQ(eth.config.evaluation.horizons_s, (std::vector<double>{4.8, 12.0}));
  EXPECT_DOUBLE_EQ(eth.resample_step_s, 0.0);
  // 10 Hz: nearer 0.4 s, resampled; 0.5 Hz: nearer 1 s, resampled; 0.7 s: 1 s (above √0.4).
  EXPECT_DOUBLE_EQ(deriveProtocol({track(1, 0.1, 30)}).resample_step_s, 0.4);
  EXPECT_DOUBLE_EQ(deriveProtocol({track(1, 2.0, 30)}).resample_step_s, 1.0);
  EXPECT_DOUBLE_EQ(deriveProtocol({track(1, 0.7, 30)}).config.predictor.dt_s, 1.0);
  EXPECT_DOUBLE_EQ(deriveProtocol({track(1, 0.6, 30)}).config.predictor.dt_s, 0.4);
  EXPECT_THROW(deriveProtocol({track(1, 1.0, 1)}), InvalidArgument);
  // 10 s steps still resample to 1 s; a time column in milliseconds (1 s steps read as 1000 s) is
  // refused, naming the median step.
  EXPECT_DOUBLE_EQ(deriveProtocol({track(1, 10.0, 30)}).resample_step_s, 1.0);
  EXPECT_THAT([] { deriveProtocol({track(1, 1000.0, 30)}); },
              ::testing::ThrowsMessage<InvalidArgument>(
                  ::testing::StartsWith("median time between points 1000 s: no protocol fits")));
  EXPECT_THROW(deriveProtocol({track(1, 1e-4, 30)}), InvalidArgument);
  // The derived config asks `lhmp predict` to resample a recording of another rate as well.
  EXPECT_TRUE(eth.config.evaluation.resample_to_step);
  EXPECT_FALSE(EvaluationOptions{}.resample_to_step);
  const auto back = parsePredictConfig(toYaml(eth.config), "derived.yaml");
  EXPECT_TRUE(back.evaluation.resample_to_step);
  EXPECT_EQ(back.evaluation.horizons_s, eth.config.evaluation.horizons_s);
}

TEST(ResampleTrajectories, InterpolatesAndSplitsAtGaps) {
  // 10 Hz walker at 1 m/s east: resampled to 0.4 s, x = t; a gap of 2 s (20 median steps) splits.
  Trajectory tr = track(5, 0.1, 21);                     // t = 0 .. 2
  for (const auto& p : track(5, 0.1, 11, 4.0).points) {  // t = 4 .. 5
    TrajectoryPoint q = p;
    q.x_m = q.t_s;
    tr.points.push_back(q);
  }
  const auto out = resampleTrajectories({tr}, 0.4);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].person_id, 5);
  ASSERT_EQ(out[0].points.size(), 6u);  // 0, 0.4, ..., 2.0
  for (std::size_t i = 0; i < out[0].points.size(); ++i) {
    EXPECT_NEAR(out[0].points[i].t_s, 0.4 * i, 1e-12);
    EXPECT_NEAR(out[0].points[i].x_m, 0.4 * i, 1e-9);
  }
  ASSERT_EQ(out[1].points.size(), 3u);  // 4.0, 4.4, 4.8
  EXPECT_NEAR(out[1].points[2].x_m, 4.8, 1e-9);
  EXPECT_NEAR(medianStepS(out), 0.4, 1e-12);
}

}  // namespace
}  // namespace lhmp::predictor
