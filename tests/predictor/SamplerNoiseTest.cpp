// Issue 35, item 2: the sampler's spread — stratified start noise (a Latin hypercube over the k
// rollouts), the heading random walk, the stop process and the position noise — each against an
// exact or a distributional answer, with "off draws nothing" for every one of them.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include "TestMaps.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Predictor.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"

namespace lhmp::predictor {
namespace {

using testing::noInformation;
using testing::uniformFlow;

using testing::FunctionMap;
using ::testing::HasSubstr;
using testing::narrow;

constexpr std::uint64_t kSeed = 20261224;

StartState start(double speed, double heading) { return testing::startState(0, 0, speed, heading); }

// The standard normal CDF.
double phi(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

TEST(NormalQuantile, KnownValuesSymmetryAndEdges) {
  EXPECT_DOUBLE_EQ(normalQuantile(0.5), 0.0);
  EXPECT_NEAR(normalQuantile(0.975), 1.959963984540054, 1e-14);
  EXPECT_NEAR(normalQuantile(0.001), -3.090232306167813, 1e-13);
  EXPECT_NEAR(normalQuantile(1e-10), -6.361340902404056, 1e-11);  // the tail branch (r > 5)
  EXPECT_NEAR(normalQuantile(0.3), -normalQuantile(0.7), 1e-15);
  for (const double p : {1e-6, 0.01, 0.2, 0.4, 0.6, 0.9, 0.999})
    EXPECT_NEAR(phi(normalQuantile(p)), p, 1e-12 * std::max(1.0, p / (1 - p))) << p;
  EXPECT_EQ(normalQuantile(0.0), -INFINITY);
  EXPECT_EQ(normalQuantile(1.0), INFINITY);
  EXPECT_TRUE(std::isnan(normalQuantile(-0.1)));
  EXPECT_TRUE(std::isnan(normalQuantile(1.5)));
}

// With no information anywhere and constant-velocity continuation, the first step of every rollout
// is its start velocity itself.
PredictorOptions straightOptions(int k) {
  PredictorOptions o;
  o.horizon_s = 2.0;
  o.num_rollouts = k;
  o.no_information = NoInformation::kConstantVelocity;
  return o;
}

TEST(StratifiedStartNoise, OneDrawInEachStratumOfEachQuantity) {
  PredictorOptions o = straightOptions(20);
  o.start_noise_sampling = NoiseSampling::kStratified;
  o.start_heading_sigma_rad = 0.2;
  o.start_speed_sigma_mps = 0.1;
  const MoDPredictor p(noInformation(), o);
  Rng rng(kSeed);
  for (int trial = 0; trial < 5; ++trial) {
    const auto pred = p.predict(start(3.0, 0.3), rng);  // 3 m/s: no speed is clamped at 0
    std::vector<int> heading_strata, speed_strata;
    for (const auto& r : pred.rollouts) {
      const double h = wrapToPi(std::atan2(r.points[0].y_m, r.points[0].x_m) - 0.3) / 0.2;
      const double s = (std::hypot(r.points[0].x_m, r.points[0].y_m) - 3.0) / 0.1;
      heading_strata.push_back(static_cast<int>(std::floor(phi(h) * 20)));
      speed_strata.push_back(static_cast<int>(std::floor(phi(s) * 20)));
    }
    std::sort(heading_strata.begin(), heading_strata.end());
    std::sort(speed_strata.begin(), speed_strata.end());
    for (int i = 0; i < 20; ++i) {
      EXPECT_EQ(heading_strata[i], i);
      EXPECT_EQ(speed_strata[i], i);
    }
  }
  // Random sampling leaves some strata empty (20 independent draws fill all 20 with probability
  // 20! / 20^20 = 2e-8).
  o.start_noise_sampling = NoiseSampling::kRandom;
  const auto plain = MoDPredictor(noInformation(), o).predict(start(3.0, 0.3), rng);
  std::vector<int> strata;
  for (const auto& r : plain.rollouts)
    strata.push_back(static_cast<int>(
        std::floor(phi(wrapToPi(std::atan2(r.points[0].y_m, r.points[0].x_m) - 0.3) / 0.2) * 20)));
  std::sort(strata.begin(), strata.end());
  EXPECT_LT(std::unique(strata.begin(), strata.end()) - strata.begin(), 20);
}

TEST(StratifiedStartNoise, EachDrawHasTheConfiguredDistribution) {
  // 1000 predictions of 4 rollouts: the pooled draws have mean 0 and the configured σ; the first
  // rollout alone (any one of the four strata, at random) too.
  PredictorOptions o = straightOptions(4);
  o.start_noise_sampling = NoiseSampling::kStratified;
  o.start_heading_sigma_rad = 0.2;
  const MoDPredictor p(noInformation(), o);
  Rng rng(kSeed);
  double s = 0, s2 = 0, f = 0, f2 = 0;
  const int n = 1000;
  for (int i = 0; i < n; ++i) {
    const auto pred = p.predict(start(1.0, 0.0), rng);
    for (std::size_t r = 0; r < pred.rollouts.size(); ++r) {
      const auto& q = pred.rollouts[r].points[0];
      const double h = wrapToPi(std::atan2(q.y_m, q.x_m));
      s += h;
      s2 += h * h;
      if (r == 0) {
        f += h;
        f2 += h * h;
      }
      EXPECT_NEAR(std::hypot(q.x_m, q.y_m), 1.0, 1e-12);  // no speed noise configured
    }
  }
  EXPECT_NEAR(s / (4 * n), 0.0, 0.005);
  EXPECT_NEAR(std::sqrt(s2 / (4 * n)), 0.2, 0.006);
  EXPECT_NEAR(f / n, 0.0, 0.02);
  EXPECT_NEAR(std::sqrt(f2 / n), 0.2, 0.015);
}

TEST(StratifiedStartNoise, WithoutNoiseNothingIsDrawn) {
  PredictorOptions o = straightOptions(8);
  o.start_noise_sampling = NoiseSampling::kStratified;
  Rng rng(kSeed);
  const auto pred = MoDPredictor(noInformation(), o).predict(start(1.5, 0.3), rng);
  EXPECT_EQ(rng(), Rng(kSeed)());
  for (const auto& r : pred.rollouts) EXPECT_DOUBLE_EQ(r.points[0].x_m, 1.5 * std::cos(0.3));
}

TEST(HeadingNoise, ARandomWalkWhereTheMapHasNoInformation) {
  // Constant-velocity continuation: the heading of step i is θ_0 + Σ of i perturbations, so its
  // spread is σ √(i Δt). Δt = 0.5 s, σ = 0.1 rad/√s: step 1 0.0707, step 4 0.1414 rad.
  PredictorOptions o = straightOptions(4000);
  o.dt_s = 0.5;
  o.horizon_s = 2.0;
  o.heading_noise_rad_per_sqrt_s = 0.1;
  Rng rng(kSeed);
  const auto pred = MoDPredictor(noInformation(), o).predict(start(1.0, 0.0), rng);
  double a1 = 0, a4 = 0;
  for (const auto& r : pred.rollouts) {
    ASSERT_EQ(r.points.size(), 4u);
    const double h1 = std::atan2(r.points[0].y_m, r.points[0].x_m);
    const double h4 =
        std::atan2(r.points[3].y_m - r.points[2].y_m, r.points[3].x_m - r.points[2].x_m);
    a1 += h1 * h1;
    a4 += h4 * h4;
    // Every step moves speed · Δt = 0.5 m.
    EXPECT_NEAR(std::hypot(r.points[3].x_m - r.points[2].x_m, r.points[3].y_m - r.points[2].y_m),
                0.5, 1e-12);
  }
  // 4000 draws: the σ estimate's standard error is σ / 89.
  EXPECT_NEAR(std::sqrt(a1 / 4000), 0.1 * std::sqrt(0.5), 0.004);
  EXPECT_NEAR(std::sqrt(a4 / 4000), 0.1 * std::sqrt(2.0), 0.008);
  // Off: nothing drawn, straight lines.
  o.heading_noise_rad_per_sqrt_s = 0.0;
  Rng quiet(kSeed);
  const auto plain = MoDPredictor(noInformation(), o).predict(start(1.0, 0.0), quiet);
  EXPECT_EQ(quiet(), Rng(kSeed)());
  EXPECT_DOUBLE_EQ(plain.rollouts[0].points[3].y_m, 0.0);
}

TEST(HeadingNoise, TheMapsFlowPullsItBack) {
  // β = 0: every step takes the map's (narrow) heading, so the perturbation does not accumulate:
  // the heading of every step has spread σ √Δt around the flow's.
  PredictorOptions o;
  o.horizon_s = 6.0;
  o.num_rollouts = 4000;
  o.beta = 0.0;
  o.heading_noise_rad_per_sqrt_s = 0.2;
  Rng rng(kSeed);
  const auto pred = MoDPredictor(uniformFlow(1.0, 0.0), o).predict(start(1.0, 0.0), rng);
  double a = 0;
  for (const auto& r : pred.rollouts) {
    const double h =
        std::atan2(r.points[5].y_m - r.points[4].y_m, r.points[5].x_m - r.points[4].x_m);
    a += h * h;
    EXPECT_TRUE(std::isfinite(r.points[5].executed_log_density));
  }
  EXPECT_NEAR(std::sqrt(a / 4000), 0.2, 0.008);  // not 0.2 √6 = 0.49
}

TEST(StopProcess, RolloutsStandFromAnExponentialTimeOn) {
  // A rollout with stop time T moves on the steps that begin before T: ceil(T) of them (Δt = 1 s),
  // so it ends at x = min(10, ceil(T)) · 1 m. The share that moved fewer than j steps is
  // P(T ≤ j − 1) = 1 − exp(−0.1 (j − 1)).
  PredictorOptions o;
  o.horizon_s = 10.0;
  o.num_rollouts = 4000;
  o.stop_rate_per_s = 0.1;
  Rng rng(kSeed);
  const auto pred = MoDPredictor(uniformFlow(1.0, 0.0), o).predict(start(1.0, 0.0), rng);
  std::vector<int> moved(11, 0);
  for (const auto& r : pred.rollouts) {
    ASSERT_EQ(r.points.size(), 10u);  // a standing rollout still has every point
    EXPECT_FALSE(r.stopped);          // it did not leave the map
    const int steps = static_cast<int>(std::lround(r.points.back().x_m));
    ASSERT_GE(steps, 1);
    ++moved[steps];
    for (int i = steps; i < 10; ++i) {
      EXPECT_DOUBLE_EQ(r.points[i].x_m, r.points[steps - 1].x_m);  // held where it stopped
      EXPECT_TRUE(std::isnan(r.points[i].log_density));            // no map sample
      EXPECT_TRUE(std::isnan(r.points[i].executed_log_density));
    }
    for (int i = 0; i < steps; ++i) EXPECT_TRUE(std::isfinite(r.points[i].log_density));
  }
  int fewer = 0;
  for (int j = 1; j <= 10; ++j) {
    // moved fewer than j steps ⇔ T ≤ j − 1; the binomial standard error is at most 0.008.
    EXPECT_NEAR(static_cast<double>(fewer) / 4000, 1.0 - std::exp(-0.1 * (j - 1)), 0.03) << j;
    fewer += moved[j];
  }
  // Off: nothing drawn, every rollout walks the whole way.
  o.stop_rate_per_s = 0.0;
  Rng quiet(kSeed);
  const auto plain = MoDPredictor(uniformFlow(1.0, 0.0), o).predict(start(1.0, 0.0), quiet);
  EXPECT_NEAR(plain.rollouts[7].points.back().x_m, 10.0, 1e-4);
}

TEST(StopProcess, StratifiedStopTimesFollowTheSurvivalCurveWithinOne) {
  // With the Latin hypercube the k stop times hold one of each k-quantile of Exp(rate): the count
  // still walking at time t is k e^(−rate t) within one.
  PredictorOptions o;
  o.horizon_s = 30.0;
  o.num_rollouts = 50;
  o.stop_rate_per_s = 0.05;
  o.start_noise_sampling = NoiseSampling::kStratified;
  Rng rng(kSeed);
  const auto pred = MoDPredictor(uniformFlow(1.0, 0.0), o).predict(start(1.0, 0.0), rng);
  for (int j = 1; j <= 30; ++j) {
    // walking on the step that begins at j − 1 ⇔ T > j − 1 ⇔ the rollout moved at least j steps.
    int walking = 0;
    for (const auto& r : pred.rollouts)
      if (r.points.back().x_m > j - 0.5) ++walking;
    EXPECT_NEAR(walking, 50 * std::exp(-0.05 * (j - 1)), 1.0 + 1e-9) << j;
  }
}

TEST(PositionNoise, SpreadsEvenStandingRollouts) {
  // β = 0 on a narrow flow along x: y is a sum of i perturbations, spread σ √(i Δt); the rollouts
  // that stand (a stop at once) spread the same way around the start.
  PredictorOptions o;
  o.horizon_s = 4.0;
  o.num_rollouts = 4000;
  o.beta = 0.0;
  o.position_noise_m_per_sqrt_s = 0.3;
  Rng rng(kSeed);
  const auto pred = MoDPredictor(uniformFlow(1.0, 0.0), o).predict(start(1.0, 0.0), rng);
  double y4 = 0, x4 = 0, x4sq = 0;
  for (const auto& r : pred.rollouts) {
    y4 += r.points[3].y_m * r.points[3].y_m;
    x4 += r.points[3].x_m;
    x4sq += (r.points[3].x_m - 4.0) * (r.points[3].x_m - 4.0);
  }
  EXPECT_NEAR(std::sqrt(y4 / 4000), 0.6, 0.02);  // 0.3 √4
  EXPECT_NEAR(x4 / 4000, 4.0, 0.03);             // the flow still carries it 1 m per step
  EXPECT_NEAR(std::sqrt(x4sq / 4000), 0.6, 0.02);
  o.stop_rate_per_s = 1e9;  // every rollout stands after its first step (T ≈ 1 ns)
  const auto standing = MoDPredictor(uniformFlow(1.0, 0.0), o).predict(start(1.0, 0.0), rng);
  double sx = 0, sx2 = 0;
  for (const auto& r : standing.rollouts) {
    EXPECT_TRUE(std::isnan(r.points[1].log_density));  // standing from the second step on
    sx += r.points[3].x_m;
    sx2 += r.points[3].x_m * r.points[3].x_m;
  }
  EXPECT_NEAR(sx / 4000, 1.0, 0.03);  // one step of 1 m, then it stands
  EXPECT_NEAR(std::sqrt(sx2 / 4000 - (sx / 4000) * (sx / 4000)), 0.6, 0.02);
  // Off: the narrow flow alone (σ 1e-6 rad); with no information nothing is drawn at all.
  o.position_noise_m_per_sqrt_s = 0.0;
  o.stop_rate_per_s = 0.0;
  const auto plain = MoDPredictor(uniformFlow(1.0, 0.0), o).predict(start(1.0, 0.0), rng);
  EXPECT_NEAR(plain.rollouts[0].points[3].y_m, 0.0, 1e-4);
  PredictorOptions c = straightOptions(4);
  Rng quiet(kSeed);
  MoDPredictor(noInformation(), c).predict(start(1.0, 0.0), quiet);
  EXPECT_EQ(quiet(), Rng(kSeed)());
}

TEST(SamplerNoiseConfig, KeysReadDefaultsOffAndErrorsNameTheKey) {
  const auto d = parsePredictConfig("", "x.yaml");
  EXPECT_EQ(d.predictor.start_noise_sampling, NoiseSampling::kRandom);
  EXPECT_DOUBLE_EQ(d.predictor.heading_noise_rad_per_sqrt_s, 0.0);
  EXPECT_DOUBLE_EQ(d.predictor.stop_rate_per_s, 0.0);
  EXPECT_DOUBLE_EQ(d.predictor.position_noise_m_per_sqrt_s, 0.0);
  const auto c = parsePredictConfig(
      "predictor:\n  start_noise_sampling: stratified\n  heading_noise_rad_per_sqrt_s: 0.05\n"
      "  stop_rate_per_s: 0.005\n  position_noise_m_per_sqrt_s: 0.1\n",
      "x.yaml");
  EXPECT_EQ(c.predictor.start_noise_sampling, NoiseSampling::kStratified);
  EXPECT_DOUBLE_EQ(c.predictor.heading_noise_rad_per_sqrt_s, 0.05);
  EXPECT_DOUBLE_EQ(c.predictor.stop_rate_per_s, 0.005);
  EXPECT_DOUBLE_EQ(c.predictor.position_noise_m_per_sqrt_s, 0.1);
  // The effective config names them (and reads back the same).
  const auto again = parsePredictConfig(toYaml(c), "y.yaml");
  EXPECT_EQ(again.predictor.start_noise_sampling, NoiseSampling::kStratified);
  EXPECT_DOUBLE_EQ(again.predictor.stop_rate_per_s, 0.005);
  for (const char* bad :
       {"predictor:\n  stop_rate_per_s: -1\n", "predictor:\n  heading_noise_rad_per_sqrt_s: -0.1\n",
        "predictor:\n  position_noise_m_per_sqrt_s: -2\n"}) {
    try {
      parsePredictConfig(bad, "x.yaml");
      FAIL() << bad;
    } catch (const InvalidArgument& e) {
      EXPECT_THAT(e.what(), HasSubstr("x.yaml:2"));
      EXPECT_THAT(e.what(), HasSubstr("predictor."));
    }
  }
  try {
    parsePredictConfig("predictor:\n  start_noise_sampling: latin\n", "x.yaml");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("start_noise_sampling"));
    EXPECT_THAT(e.what(), HasSubstr("stratified"));
  }
  PredictorOptions o;
  o.stop_rate_per_s = NAN;
  EXPECT_THROW(o.validate(), InvalidArgument);
}

}  // namespace
}  // namespace lhmp::predictor
