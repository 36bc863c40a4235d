// Issue 35, item 2, second round: the sampler's persistent mode per rollout (component_draw:
// persistent), the speed random walk (speed_noise_mps_per_sqrt_s) and importance resampling of
// candidate rollouts by their path likelihood under the map (resample_factor,
// resample_temperature) — each against an exact or a distributional answer, and "off changes
// nothing" for each of them.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include "TestMaps.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Predictor.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"

namespace lhmp::predictor {
namespace {

using testing::FunctionMap;
using ::testing::HasSubstr;
using testing::noInformation;
using testing::uniformFlow;

constexpr std::uint64_t kSeed = 20261224;

StartState start(double speed, double heading) { return testing::startState(0, 0, speed, heading); }

// Two flows through every place, headings 0 and 0.6 rad (σ_θ 0.3 rad each, equal weights, 1 m/s):
// their posteriors overlap, so a rollout that chooses again at every step mixes them.
std::shared_ptr<const MapOfDynamics> twoFlows() {
  MixtureComponent a, b;
  a.weight = b.weight = 0.5;
  a.mean = Eigen::Vector2d(1.0, 0.0);
  b.mean = Eigen::Vector2d(1.0, 0.6);
  a.covariance = b.covariance = Eigen::Vector2d(1e-6, 0.09).asDiagonal();
  const Mixture m({a, b});
  return std::make_shared<FunctionMap>(
      [m](double, double, double) -> std::optional<Mixture> { return m; });
}

// The heading of step i (0-based) of a rollout that starts at the origin.
double stepHeading(const Rollout& r, int i) {
  const double x0 = i == 0 ? 0.0 : r.points[i - 1].x_m, y0 = i == 0 ? 0.0 : r.points[i - 1].y_m;
  return std::atan2(r.points[i].y_m - y0, r.points[i].x_m - x0);
}

bool sameRollouts(const Prediction& a, const Prediction& b) {
  if (a.rollouts.size() != b.rollouts.size()) return false;
  for (std::size_t r = 0; r < a.rollouts.size(); ++r) {
    const auto &p = a.rollouts[r].points, &q = b.rollouts[r].points;
    if (p.size() != q.size()) return false;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p[i].x_m != q[i].x_m || p[i].y_m != q[i].y_m || p[i].t_s != q[i].t_s) return false;
  }
  return true;
}

TEST(PersistentMode, EachRolloutKeepsTheComponentItStartedWith) {
  // β = 0: every step moves with the drawn heading. Started at 0.3 rad, between the flows, a
  // rollout picks either with probability ½ and then draws every step from it: the mean heading
  // of its 20 steps is the component's within 0.3 / √20 · 4 = 0.27 rad.
  PredictorOptions o;
  o.horizon_s = 20.0;
  o.num_rollouts = 2000;
  o.beta = 0.0;
  o.component_draw = ComponentDraw::kPersistent;
  Rng rng(kSeed);
  const auto pred = MoDPredictor(twoFlows(), o).predict(start(1.0, 0.3), rng);
  int first = 0;
  for (const auto& r : pred.rollouts) {
    double mean = 0.0;
    for (int i = 0; i < 20; ++i) mean += wrapToPi(stepHeading(r, i)) / 20.0;
    const bool a = mean < 0.3;
    first += a;
    EXPECT_LT(std::abs(mean - (a ? 0.0 : 0.6)), 0.27) << mean;
  }
  EXPECT_NEAR(first / 2000.0, 0.5, 0.04);  // binomial standard error 0.011
  // current_velocity chooses again at every step: many rollouts' mean headings lie between the
  // flows (the posterior given 0.3 rad is ½ / ½, and given 0.1 rad still 0.4 for the 0.6 flow).
  o.component_draw = ComponentDraw::kCurrentVelocity;
  const auto mixed = MoDPredictor(twoFlows(), o).predict(start(1.0, 0.3), rng);
  int between = 0;
  for (const auto& r : mixed.rollouts) {
    double mean = 0.0;
    for (int i = 0; i < 20; ++i) mean += wrapToPi(stepHeading(r, i)) / 20.0;
    between += std::abs(mean - 0.3) < 0.15;
  }
  EXPECT_GT(between, 200);
}

TEST(PersistentMode, TheFirstDrawIsThePosteriorGivenTheStartVelocity) {
  // Started at heading 0: the posterior of the 0 flow is 1 / (1 + e^(−(0.6² / (2 · 0.09)))) =
  // 1 / (1 + e^−2) = 0.881.
  // The mean heading of 20 steps tells the component (0.3 rad is 4.5 of its σ 0.067 from both).
  PredictorOptions o;
  o.horizon_s = 20.0;
  o.num_rollouts = 4000;
  o.beta = 0.0;
  o.component_draw = ComponentDraw::kPersistent;
  Rng rng(kSeed);
  const auto pred = MoDPredictor(twoFlows(), o).predict(start(1.0, 0.0), rng);
  int first = 0;
  for (const auto& r : pred.rollouts) {
    double mean = 0.0;
    for (int i = 0; i < 20; ++i) mean += wrapToPi(stepHeading(r, i)) / 20.0;
    first += mean < 0.3;
  }
  EXPECT_NEAR(first / 4000.0, 1.0 / (1.0 + std::exp(-2.0)), 0.02);
}

TEST(PersistentMode, RefusedWhereComponentsAreNumberedPerLocation) {
  PredictorOptions o;
  o.component_draw = ComponentDraw::kPersistent;
  MapLocation l;
  l.x_m = 0.0;
  l.y_m = 0.0;
  RawComponent c;
  c.weight = 1.0;
  c.mean_speed_mps = 1.0;
  c.covariance << 0.01, 0.0, 0.0, 1e-4;
  l.components.push_back(c);
  const auto discrete = std::make_shared<DiscreteMap>(std::vector<MapLocation>{l});
  try {
    MoDPredictor(discrete, o);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("predictor.component_draw = persistent"));
    EXPECT_THAT(e.what(), HasSubstr("current_velocity"));
  }
  // And it needs mixtures at all.
  const auto heading_only = std::make_shared<FunctionMap>(
      [](double, double, double) -> std::optional<Mixture> { return std::nullopt; }, false);
  EXPECT_THROW(MoDPredictor(heading_only, o), InvalidArgument);
}

TEST(SpeedNoise, ARandomWalkOfTheSpeed) {
  // Constant-velocity continuation, Δt = 0.5 s, σ = 0.2 m/s/√s: the speed of step i is ρ_0 plus
  // i perturbations, spread σ √(i Δt): step 1 0.141, step 4 0.283 m/s; the heading is kept.
  PredictorOptions o;
  o.dt_s = 0.5;
  o.horizon_s = 2.0;
  o.num_rollouts = 4000;
  o.no_information = NoInformation::kConstantVelocity;
  o.speed_noise_mps_per_sqrt_s = 0.2;
  Rng rng(kSeed);
  const auto pred = MoDPredictor(noInformation(), o).predict(start(3.0, 0.4), rng);
  double s1 = 0, s4 = 0, m4 = 0;
  for (const auto& r : pred.rollouts) {
    ASSERT_EQ(r.points.size(), 4u);
    const double v1 = std::hypot(r.points[0].x_m, r.points[0].y_m) / 0.5;
    const double v4 =
        std::hypot(r.points[3].x_m - r.points[2].x_m, r.points[3].y_m - r.points[2].y_m) / 0.5;
    s1 += (v1 - 3.0) * (v1 - 3.0);
    s4 += (v4 - 3.0) * (v4 - 3.0);
    m4 += v4 - 3.0;
    EXPECT_NEAR(stepHeading(r, 3), 0.4, 1e-9);
  }
  EXPECT_NEAR(std::sqrt(s1 / 4000), 0.2 * std::sqrt(0.5), 0.006);
  EXPECT_NEAR(std::sqrt(s4 / 4000), 0.2 * std::sqrt(2.0), 0.011);
  EXPECT_NEAR(m4 / 4000, 0.0, 0.015);
  // On the map's steps too (β = 0 on a narrow flow at the start speed: only the noise moves it).
  PredictorOptions f = o;
  f.no_information = NoInformation::kStop;
  f.num_rollouts = 2000;
  const auto flow = MoDPredictor(uniformFlow(3.0, 0.0), f).predict(start(3.0, 0.0), rng);
  double sf = 0;
  for (const auto& r : flow.rollouts) {
    const double v4 = (r.points[3].x_m - r.points[2].x_m) / 0.5;
    sf += (v4 - 3.0) * (v4 - 3.0);
    EXPECT_TRUE(std::isfinite(r.points[3].executed_log_density));
  }
  EXPECT_NEAR(std::sqrt(sf / 2000), 0.2 * std::sqrt(2.0), 0.016);
  // Off: nothing drawn.
  o.speed_noise_mps_per_sqrt_s = 0.0;
  Rng quiet(kSeed);
  const auto plain = MoDPredictor(noInformation(), o).predict(start(3.0, 0.4), quiet);
  EXPECT_EQ(quiet(), Rng(kSeed)());
  EXPECT_DOUBLE_EQ(plain.rollouts[5].points[3].x_m, 6.0 * std::cos(0.4));
}

// Candidates with their own start speeds on one flow at 1 m/s (σ_ρ 0.1): a candidate's mean
// executed log-density is higher the nearer its speed is to 1 m/s.
PredictorOptions speedCandidates(int k) {
  PredictorOptions o;
  o.horizon_s = 5.0;
  o.num_rollouts = k;
  o.beta = 0.0;
  o.start_speed_sigma_mps = 0.3;
  return o;
}

std::shared_ptr<const MapOfDynamics> speedFlow() {
  const Mixture m = lhmp::test::flowMixture(1.0, 0.0, 0.1, 1e-3);
  return std::make_shared<FunctionMap>(
      [m](double, double, double) -> std::optional<Mixture> { return m; });
}

double speedOf(const Rollout& r) { return r.points[0].x_m; }  // Δt = 1 s, heading 0

double meanDensity(const Rollout& r) {
  double s = 0.0;
  for (const auto& p : r.points) s += p.executed_log_density;
  return s / static_cast<double>(r.points.size());
}

TEST(ImportanceResampling, KeepsKOfTheCandidatesByTheirPathLikelihood) {
  // resample_factor 5 with k = 10 rolls out exactly the 50 rollouts of k = 50 from the same seed
  // (the same draws in the same order), then keeps 10 of them, all different.
  PredictorOptions cand = speedCandidates(50);
  PredictorOptions o = speedCandidates(10);
  o.resample_factor = 5;
  o.resample_temperature = 1000.0;  // practically the 10 with the highest mean log-density
  // (their keys 1000 ℓ̄ + G differ by far more than the Gumbel noise G unless ℓ̄ is within 0.005)
  for (int trial = 0; trial < 20; ++trial) {
    Rng a(kSeed + trial), b(kSeed + trial);
    const auto all = MoDPredictor(speedFlow(), cand).predict(start(1.0, 0.0), a);
    const auto kept = MoDPredictor(speedFlow(), o).predict(start(1.0, 0.0), b);
    ASSERT_EQ(kept.rollouts.size(), 10u);
    std::vector<double> sorted;  // the candidates' mean executed log-densities, highest first
    for (const auto& r : all.rollouts) sorted.push_back(meanDensity(r));
    std::sort(sorted.rbegin(), sorted.rend());
    std::vector<double> seen;
    for (const auto& r : kept.rollouts) {
      const auto it = std::find_if(all.rollouts.begin(), all.rollouts.end(), [&](const Rollout& c) {
        return c.points.back().x_m == r.points.back().x_m;
      });
      ASSERT_NE(it, all.rollouts.end());  // one of the candidates
      // Among the highest (the Gumbel noise, O(1), swaps neighbours within about 0.005).
      EXPECT_GE(meanDensity(r), sorted[9] - 0.01);
      seen.push_back(speedOf(r));
    }
    std::sort(seen.begin(), seen.end());
    EXPECT_EQ(std::unique(seen.begin(), seen.end()) - seen.begin(), 10);  // without replacement
  }
}

TEST(ImportanceResampling, TemperatureZeroKeepsAUniformSubset) {
  // τ = 0: every candidate is kept with probability 1/5, whatever its density; the kept speeds
  // have the candidates' spread (0.3 m/s), where τ = 1000 keeps the ones near 1 m/s.
  PredictorOptions o = speedCandidates(10);
  o.resample_factor = 5;
  o.resample_temperature = 0.0;
  PredictorOptions sharp = o;
  sharp.resample_temperature = 1000.0;
  Rng rng(kSeed);
  double s2 = 0, sharp2 = 0;
  for (int trial = 0; trial < 200; ++trial) {
    for (const auto& r : MoDPredictor(speedFlow(), o).predict(start(1.0, 0.0), rng).rollouts)
      s2 += (speedOf(r) - 1.0) * (speedOf(r) - 1.0);
    for (const auto& r : MoDPredictor(speedFlow(), sharp).predict(start(1.0, 0.0), rng).rollouts)
      sharp2 += (speedOf(r) - 1.0) * (speedOf(r) - 1.0);
  }
  EXPECT_NEAR(std::sqrt(s2 / 2000), 0.3, 0.015);
  EXPECT_LT(std::sqrt(sharp2 / 2000), 0.1);
}

TEST(SamplerModeOff, TheDefaultsGiveTheSameRolloutsDrawForDraw) {
  // The shipped ATC config with the new keys written out at their defaults gives the same
  // rollouts as the file without them, and leaves the generator in the same state.
  const auto base = parsePredictConfig(
      "predictor:\n  num_rollouts: 20\n  start_speed_sigma_mps: 0.26\n"
      "  start_noise_sampling: stratified\n  component_draw: current_velocity\n"
      "  stop_rate_per_s: 0.005\n  position_noise_m_per_sqrt_s: 0.15\n"
      "  speed_relaxation_time_s: 30\n  beta: 2\n",
      "a.yaml");
  EXPECT_EQ(base.predictor.resample_factor, 1);
  EXPECT_DOUBLE_EQ(base.predictor.speed_noise_mps_per_sqrt_s, 0.0);
  PredictorOptions off = base.predictor;
  off.resample_factor = 1;
  off.resample_temperature = 7.0;  // ignored when resample_factor is 1
  off.speed_noise_mps_per_sqrt_s = 0.0;
  Rng a(kSeed), b(kSeed);
  const auto pa = MoDPredictor(twoFlows(), base.predictor).predict(start(1.0, 0.2), a);
  const auto pb = MoDPredictor(twoFlows(), off).predict(start(1.0, 0.2), b);
  EXPECT_TRUE(sameRollouts(pa, pb));
  EXPECT_EQ(a(), b());
  // And each of them on changes the rollouts (the comparison can fail).
  for (int which = 0; which < 3; ++which) {
    PredictorOptions on = base.predictor;
    if (which == 0) on.resample_factor = 2;
    if (which == 1) on.speed_noise_mps_per_sqrt_s = 0.1;
    if (which == 2) on.component_draw = ComponentDraw::kPersistent;
    Rng c(kSeed);
    const auto pc = MoDPredictor(twoFlows(), on).predict(start(1.0, 0.2), c);
    EXPECT_FALSE(sameRollouts(pa, pc)) << which;
  }
}

TEST(SamplerModeConfig, KeysReadDefaultsOffAndErrorsNameTheKey) {
  const auto d = parsePredictConfig("", "x.yaml");
  EXPECT_EQ(d.predictor.component_draw, ComponentDraw::kWeights);
  EXPECT_EQ(d.predictor.resample_factor, 1);
  EXPECT_DOUBLE_EQ(d.predictor.resample_temperature, 1.0);
  EXPECT_DOUBLE_EQ(d.predictor.speed_noise_mps_per_sqrt_s, 0.0);
  const auto c = parsePredictConfig(
      "predictor:\n  component_draw: persistent\n  resample_factor: 4\n"
      "  resample_temperature: 2.5\n  speed_noise_mps_per_sqrt_s: 0.03\n",
      "x.yaml");
  EXPECT_EQ(c.predictor.component_draw, ComponentDraw::kPersistent);
  EXPECT_EQ(c.predictor.resample_factor, 4);
  EXPECT_DOUBLE_EQ(c.predictor.resample_temperature, 2.5);
  EXPECT_DOUBLE_EQ(c.predictor.speed_noise_mps_per_sqrt_s, 0.03);
  const auto again = parsePredictConfig(toYaml(c), "y.yaml");
  EXPECT_EQ(again.predictor.component_draw, ComponentDraw::kPersistent);
  EXPECT_EQ(again.predictor.resample_factor, 4);
  EXPECT_DOUBLE_EQ(again.predictor.resample_temperature, 2.5);
  EXPECT_DOUBLE_EQ(again.predictor.speed_noise_mps_per_sqrt_s, 0.03);
  for (const char* bad :
       {"predictor:\n  resample_factor: 0\n", "predictor:\n  resample_factor: 101\n",
        "predictor:\n  resample_temperature: -1\n", "predictor:\n  resample_temperature: .inf\n",
        "predictor:\n  speed_noise_mps_per_sqrt_s: -0.1\n"}) {
    try {
      parsePredictConfig(bad, "x.yaml");
      FAIL() << bad;
    } catch (const InvalidArgument& e) {
      EXPECT_THAT(e.what(), HasSubstr("x.yaml:2"));
      EXPECT_THAT(e.what(), HasSubstr("predictor.")) << bad;
    }
  }
  try {
    parsePredictConfig("predictor:\n  component_draw: sticky\n", "x.yaml");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("component_draw"));
    EXPECT_THAT(e.what(), HasSubstr("persistent"));
  }
  PredictorOptions o;
  o.speed_noise_mps_per_sqrt_s = NAN;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o.speed_noise_mps_per_sqrt_s = 0.0;
  o.num_rollouts = 50000;
  o.resample_factor = 3;  // 150 000 candidates
  EXPECT_THROW(o.validate(), InvalidArgument);
}

}  // namespace
}  // namespace lhmp::predictor
