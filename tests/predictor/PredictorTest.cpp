// Unit tests of the MoD-sampling predictor and the constant-velocity floor on analytic worlds with
// hand-computed answers.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "TestMaps.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/MapSequence.hpp"
#include "lhmp/predictor/Predictor.hpp"

namespace lhmp::predictor {
namespace {

using testing::uniformFlow;

using testing::FunctionMap;
using testing::HeadingOnlyMap;
using testing::narrow;

// Narrow components (σ = 1e−6) move a 60-step rollout by at most ~1e−4 m from the noiseless path.
constexpr double kNarrowTol = 1e-3;
constexpr std::uint64_t kSeed = 20261212;

StartState start(double x, double y, double speed, double heading, double t = 100.0) {
  return testing::startState(x, y, speed, heading, t);
}

TEST(MoDPredictor, UniformFlowAlongTheHeadingGivesStraightLinesAtTheObservedSpeed) {
  // The flow says 3 m/s at heading 0.7; the person walks 1.2 m/s at heading 0.7. The published
  // method keeps the observed speed, so every rollout is the straight line at 1.2 m/s.
  PredictorOptions o;
  o.dt_s = 1.0;
  o.horizon_s = 60.0;
  o.num_rollouts = 5;
  MoDPredictor p(uniformFlow(3.0, 0.7), o);
  Rng rng(kSeed);
  const auto pred = p.predict(start(1.0, -2.0, 1.2, 0.7), rng);
  ASSERT_EQ(pred.rollouts.size(), 5u);
  for (const auto& r : pred.rollouts) {
    ASSERT_EQ(r.points.size(), 60u);
    EXPECT_FALSE(r.stopped);
    for (int i = 0; i < 60; ++i) {
      const double tau = (i + 1) * 1.0;
      EXPECT_NEAR(r.points[i].t_s, 100.0 + tau, 1e-9);
      EXPECT_NEAR(r.points[i].x_m, 1.0 + 1.2 * std::cos(0.7) * tau, kNarrowTol);
      EXPECT_NEAR(r.points[i].y_m, -2.0 + 1.2 * std::sin(0.7) * tau, kNarrowTol);
      EXPECT_TRUE(std::isfinite(r.points[i].log_density));
    }
  }
}

TEST(MoDPredictor, HeadingBlendingFollowsTheClosedForm) {
  // Flow heading π/2, person heading 0, β = 1: θ_{n+1} = atan2(λ sin(π/2) + (1−λ) sin θ_n,
  // λ cos(π/2) + (1−λ) cos θ_n), λ = exp(−(π/2 − θ_n)²). Step 1 by hand: λ = exp(−π²/4) =
  // 0.0848, θ_1 = atan2(0.0848, 0.9152) = 0.09240 rad.
  PredictorOptions o;
  o.horizon_s = 10.0;
  o.num_rollouts = 1;
  MoDPredictor p(uniformFlow(1.0, kPi / 2), o);
  Rng rng(kSeed);
  const auto pred = p.predict(start(0.0, 0.0, 2.0, 0.0), rng);
  const auto& pts = pred.rollouts[0].points;
  ASSERT_EQ(pts.size(), 10u);
  const double lambda1 = std::exp(-kPi * kPi / 4.0);
  EXPECT_NEAR(lambda1, 0.084804, 1e-6);
  const double theta1 = std::atan2(lambda1, 1.0 - lambda1);
  EXPECT_NEAR(theta1, 0.092399, 1e-5);
  EXPECT_NEAR(pts[0].x_m, 2.0 * std::cos(theta1), 1e-5);
  EXPECT_NEAR(pts[0].y_m, 2.0 * std::sin(theta1), 1e-5);
  double x = 0, y = 0, th = 0;
  for (int i = 0; i < 10; ++i) {
    const double d = kPi / 2 - th;
    const double l = std::exp(-d * d);
    th = std::atan2(l + (1 - l) * std::sin(th), (1 - l) * std::cos(th));
    x += 2.0 * std::cos(th);
    y += 2.0 * std::sin(th);
    EXPECT_NEAR(pts[i].x_m, x, 1e-4) << "step " << i;
    EXPECT_NEAR(pts[i].y_m, y, 1e-4) << "step " << i;
  }
  // The heading converges to the flow: the last displacement points almost straight up.
  const double last = std::atan2(pts[9].y_m - pts[8].y_m, pts[9].x_m - pts[8].x_m);
  EXPECT_GT(last, 1.4);
}

TEST(MoDPredictor, BetaZeroIgnoresTheMapHeading) {
  PredictorOptions o;
  o.horizon_s = 5.0;
  o.num_rollouts = 2;
  o.beta = 0.0;  // λ = 1: θ_new = θ_s
  MoDPredictor p(uniformFlow(1.0, kPi / 2), o);
  Rng rng(kSeed);
  const auto pred = p.predict(start(0.0, 0.0, 1.0, 0.0), rng);
  // β = 0 gives λ = 1, so the new heading is the sampled one: straight up from the first step.
  EXPECT_NEAR(pred.rollouts[0].points[0].x_m, 0.0, 1e-5);
  EXPECT_NEAR(pred.rollouts[0].points[0].y_m, 1.0, 1e-5);
}

TEST(MoDPredictor, SpeedBlendingUsesTheSameLambda) {
  PredictorOptions o;
  o.horizon_s = 2.0;
  o.num_rollouts = 1;
  o.speed_blending = true;
  // Same heading: Δθ = 0, λ = 1, so the speed jumps to the map's 3 m/s at the first step.
  MoDPredictor p(uniformFlow(3.0, 0.0), o);
  Rng rng(kSeed);
  const auto pred = p.predict(start(0.0, 0.0, 1.0, 0.0), rng);
  EXPECT_NEAR(pred.rollouts[0].points[0].x_m, 3.0, 1e-4);
  EXPECT_NEAR(pred.rollouts[0].points[1].x_m, 6.0, 1e-4);
  // Opposite heading π/2 away: λ = exp(−π²/4); speed = λ·3 + (1 − λ)·1.
  MoDPredictor q(uniformFlow(3.0, kPi / 2), o);
  const auto pq = q.predict(start(0.0, 0.0, 1.0, 0.0), rng);
  const double l = std::exp(-kPi * kPi / 4.0);
  const double speed = l * 3.0 + (1.0 - l) * 1.0;
  const double th = std::atan2(l, 1.0 - l);
  EXPECT_NEAR(pq.rollouts[0].points[0].x_m, speed * std::cos(th), 1e-5);
  EXPECT_NEAR(pq.rollouts[0].points[0].y_m, speed * std::sin(th), 1e-5);
}

TEST(MoDPredictor, RecordsTheLogDensityOfTheSampledVelocity) {
  // A wide component: the recorded log-density must be the mixture's at the sampled (ρ, θ), which
  // differs from the density at the blended heading and the kept speed. Check it is a plausible
  // value of the density: between the floor and the peak.
  MixtureComponent c;
  c.weight = 1.0;
  c.mean << 1.0, 0.0;
  c.covariance << 0.04, 0.0, 0.0, 0.09;
  const Mixture m({c});
  auto map = std::make_shared<FunctionMap>(
      [m](double, double, double) -> std::optional<Mixture> { return m; });
  PredictorOptions o;
  o.horizon_s = 30.0;
  o.num_rollouts = 3;
  MoDPredictor p(map, o);
  Rng rng(kSeed);
  const auto pred = p.predict(start(0, 0, 0.5, 0.0), rng);
  const double peak = m.logPdf(1.0, 0.0);
  double sum = 0;
  int n = 0;
  for (const auto& r : pred.rollouts)
    for (const auto& pt : r.points) {
      EXPECT_LE(pt.log_density, peak + 1e-12);
      EXPECT_GT(pt.log_density, peak - 30.0);
      sum += pt.log_density;
      ++n;
    }
  // E[log p(v)] for v ~ p of a bivariate normal = peak − 1 (half of χ²₂'s mean of 2). 90 draws:
  // the standard error of the mean is 1/√90 ≈ 0.11, so 0.5 is about 4.7 standard errors.
  EXPECT_NEAR(sum / n, peak - 1.0, 0.5);
}

TEST(MoDPredictor, HeadingOnlyBackendKeepsTheObservedSpeed) {
  auto map = std::make_shared<HeadingOnlyMap>(0.0, -1.5);
  PredictorOptions o;
  o.horizon_s = 4.0;
  o.num_rollouts = 2;
  o.speed_blending = true;  // a NaN sampled speed must still leave the speed alone
  MoDPredictor p(map, o);
  Rng rng(kSeed);
  const auto pred = p.predict(start(0, 0, 0.8, 0.0), rng);
  for (const auto& r : pred.rollouts) {
    ASSERT_EQ(r.points.size(), 4u);
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(r.points[i].x_m, 0.8 * (i + 1), 1e-12);
      EXPECT_DOUBLE_EQ(r.points[i].log_density, -1.5);  // scored at a finite (the current) speed
    }
  }
}

// A flow that exists only for x < 2.5 (e.g. the edge of a discrete map).
std::shared_ptr<const MapOfDynamics> flowLeftOfEdge() {
  return std::make_shared<FunctionMap>([](double x, double, double) -> std::optional<Mixture> {
    if (x >= 2.5) return std::nullopt;
    return narrow(1.0, 0.0);
  });
}

TEST(MoDPredictor, StopsWhereTheMapHasNoInformation) {
  PredictorOptions o;
  o.horizon_s = 10.0;
  o.num_rollouts = 2;
  o.no_information = NoInformation::kStop;
  MoDPredictor p(flowLeftOfEdge(), o);
  Rng rng(kSeed);
  const auto pred = p.predict(start(0, 0, 1.0, 0.0), rng);
  for (const auto& r : pred.rollouts) {
    // Queries at x = 0, 1, 2 answer; at x = 3 there is none: three points, then stopped.
    EXPECT_TRUE(r.stopped);
    ASSERT_EQ(r.points.size(), 3u);
    EXPECT_NEAR(r.points.back().x_m, 3.0, kNarrowTol);
  }
}

// Flow along +x everywhere, with an intensity (coverage) of 0.9 left of x = 2.5 and 0.05 right.
class CoveredFlow : public FunctionMap {
 public:
  CoveredFlow()
      : FunctionMap(
            [](double, double, double) -> std::optional<Mixture> { return narrow(1.0, 0.0); }) {}
  bool hasIntensity() const override { return true; }

 private:
  std::optional<double> doIntensity(double x, double, double) const override {
    return x < 2.5 ? 0.9 : 0.05;
  }
};

// predictor.min_coverage: where the intensity is below it the step has no information (the flow
// itself answers everywhere); 0 leaves the rollouts as without the option, draw for draw.
TEST(MoDPredictor, LowCoverageIsNoInformation) {
  PredictorOptions o;
  o.horizon_s = 10.0;
  o.num_rollouts = 2;
  o.no_information = NoInformation::kStop;
  const auto map = std::make_shared<CoveredFlow>();
  o.min_coverage = 0.1;
  {
    MoDPredictor p(map, o);
    Rng rng(kSeed);
    const auto pred = p.predict(start(0, 0, 1.0, 0.0), rng);
    for (const auto& r : pred.rollouts) {
      // Steps from x = 0, 1, 2 are covered; at x = 3 the coverage is 0.05 < 0.1: stopped there.
      EXPECT_TRUE(r.stopped);
      ASSERT_EQ(r.points.size(), 3u);
      EXPECT_NEAR(r.points.back().x_m, 3.0, kNarrowTol);
    }
  }
  o.min_coverage = 0.01;  // below 0.05: covered everywhere
  MoDPredictor low(map, o);
  o.min_coverage = 0.0;
  MoDPredictor off(map, o);
  Rng r1(kSeed), r2(kSeed);
  const auto a = low.predict(start(0, 0, 1.0, 0.0), r1);
  const auto b = off.predict(start(0, 0, 1.0, 0.0), r2);
  for (int k = 0; k < 2; ++k) {
    EXPECT_FALSE(a.rollouts[k].stopped);
    ASSERT_EQ(a.rollouts[k].points.size(), 10u);
    ASSERT_EQ(b.rollouts[k].points.size(), 10u);
    for (std::size_t i = 0; i < 10; ++i)
      EXPECT_EQ(a.rollouts[k].points[i].x_m, b.rollouts[k].points[i].x_m);
  }
  o.min_coverage = 1.5;
  EXPECT_THROW(MoDPredictor(map, o), InvalidArgument);
}

// Issue 37: min_coverage > 0 on a map without an intensity (STeF, a NeMo model without coverage,
// a CLiFF-map without p) would silently do nothing: an error naming the key, its value and the
// map instead; 0 stays fine, and a map with an intensity takes any value.
TEST(MoDPredictor, MinCoverageOnAMapWithoutAnIntensityIsAnError) {
  PredictorOptions o;
  o.horizon_s = 10.0;
  o.min_coverage = 0.2;
  const auto flat = std::make_shared<FunctionMap>(
      [](double, double, double) -> std::optional<Mixture> { return narrow(1.0, 0.0); });
  EXPECT_FALSE(flat->hasIntensity());
  try {
    MoDPredictor p(flat, o);
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), ::testing::StartsWith("predictor.min_coverage = 0.2; needs a map with "
                                                "coverage"));
  }
  try {
    checkMinCoverage(*flat, o, "flat.csv");
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(),
                ::testing::HasSubstr("the map flat.csv (" + flat->typeName() + ") has none"));
  }
  EXPECT_NO_THROW(MoDPredictor(std::make_shared<CoveredFlow>(), o));
  o.min_coverage = 0.0;
  EXPECT_NO_THROW(MoDPredictor(flat, o));
  EXPECT_NO_THROW(checkMinCoverage(*flat, o, "flat.csv"));
}

TEST(MoDPredictor, ContinuesAtConstantVelocityWithoutInformation) {
  PredictorOptions o;
  o.horizon_s = 10.0;
  o.num_rollouts = 2;
  o.no_information = NoInformation::kConstantVelocity;
  MoDPredictor p(flowLeftOfEdge(), o);
  Rng rng(kSeed);
  const auto pred = p.predict(start(0, 0, 1.0, 0.0), rng);
  for (const auto& r : pred.rollouts) {
    EXPECT_FALSE(r.stopped);
    ASSERT_EQ(r.points.size(), 10u);
    for (int i = 0; i < 10; ++i) {
      EXPECT_NEAR(r.points[i].x_m, i + 1.0, kNarrowTol);
      EXPECT_EQ(std::isfinite(r.points[i].log_density), i < 3) << "step " << i;
    }
  }
}

// Two discrete locations near the origin: the nearer one (0.3 m) says heading 0 with p = 0.1, the
// farther one (0.8 m) heading π/2 with p = 0.9; a third 1.8 m away says π with p = 1.
std::shared_ptr<DiscreteMap> threeLocations(double radius = 1.0) {
  auto loc = [](double x, double y, double heading, double p) {
    MapLocation l;
    l.x_m = x;
    l.y_m = y;
    l.motion_ratio = p;
    RawComponent c;
    c.weight = 1.0;
    c.mean_speed_mps = 1.0;
    c.mean_heading_rad = heading;
    c.covariance << 0.01, 0.0, 0.0, 1e-4;  // det 1e−6: just usable; σ_θ = 0.01 rad
    l.components.push_back(c);
    return l;
  };
  return std::make_shared<DiscreteMap>(
      std::vector<MapLocation>{loc(0.3, 0.0, 0.0, 0.1), loc(0.0, 0.8, kPi / 2, 0.9),
                               loc(-1.8, 0.0, kPi, 1.0)},
      DiscreteMapOptions{radius});
}

// Heading after one step with β = 0 (λ = 1) is the sampled heading: tells which location answered.
double firstStepHeading(const MoDPredictor& p) {
  Rng rng(kSeed);
  const auto pred = p.predict(start(0, 0, 1.0, 0.0), rng);
  const auto& q = pred.rollouts[0].points[0];
  return wrapTo2Pi(std::atan2(q.y_m, q.x_m));
}

TEST(MoDPredictor, DiscreteLookupNearestByDefault) {
  PredictorOptions o;
  o.horizon_s = 1.0;
  o.num_rollouts = 1;
  o.beta = 0.0;
  EXPECT_NEAR(firstStepHeading(MoDPredictor(threeLocations(), o)), 0.0, 0.05);
  // The same through the explicit discrete path (sqrt_radius with r_s = 1 changes nothing).
  o.sqrt_radius = true;
  EXPECT_NEAR(firstStepHeading(MoDPredictor(threeLocations(), o)), 0.0, 0.05);
}

// A CLiFF-map has an intensity where its locations carry p; without any p it has none.
TEST(MoDPredictor, ADiscreteMapHasAnIntensityIfItsLocationsHaveMotionRatios) {
  const auto with_p = threeLocations();
  EXPECT_TRUE(with_p->hasIntensity());
  std::vector<MapLocation> locs = with_p->locations();
  for (auto& l : locs) l.motion_ratio = std::nan("");
  const auto without_p = std::make_shared<DiscreteMap>(locs, DiscreteMapOptions{1.0});
  EXPECT_FALSE(without_p->hasIntensity());
  EXPECT_FALSE(without_p->intensity(0.3, 0.0, 0.0).has_value());
  PredictorOptions o;
  o.horizon_s = 1.0;
  o.min_coverage = 0.05;
  EXPECT_NO_THROW(MoDPredictor(with_p, o));
  EXPECT_THROW(MoDPredictor(without_p, o), InvalidArgument);
  const MapSequence both(TimeBase::kHourOfDay, 0.0,
                         std::vector<SequenceEntry>{{0.0, 12.0, with_p}, {12.0, 24.0, with_p}});
  EXPECT_TRUE(both.hasIntensity());
  const MapSequence mixed(TimeBase::kHourOfDay, 0.0,
                          std::vector<SequenceEntry>{{0.0, 12.0, with_p}, {12.0, 24.0, without_p}});
  EXPECT_FALSE(mixed.hasIntensity()) << "half the day without p";
}

TEST(MoDPredictor, LargestMotionRatioWithinTheSearchRadius) {
  PredictorOptions o;
  o.horizon_s = 1.0;
  o.num_rollouts = 1;
  o.beta = 0.0;
  o.location_choice = LocationChoice::kLargestMotionRatio;
  o.search_radius_m = 1.0;
  EXPECT_NEAR(firstStepHeading(MoDPredictor(threeLocations(), o)), kPi / 2, 0.05);
  o.search_radius_m = 2.0;  // now the p = 1 location 1.8 m away is in reach
  EXPECT_NEAR(firstStepHeading(MoDPredictor(threeLocations(), o)), kPi, 0.05);
  o.sqrt_radius = true;  // √2 = 1.41 m: out of reach again
  EXPECT_NEAR(firstStepHeading(MoDPredictor(threeLocations(), o)), kPi / 2, 0.05);
  o.search_radius_m = 4.0;  // √4 = 2 m
  EXPECT_NEAR(firstStepHeading(MoDPredictor(threeLocations(), o)), kPi, 0.05);
}

TEST(MoDPredictor, PooledDrawsEachLocationInProportionToItsMotionRatio) {
  // Within 1 m of the origin: heading 0 (p = 0.1) and heading π/2 (p = 0.9); the p = 1 location
  // 1.8 m away is out of reach. Each rollout's first step (β = 0) takes the sampled heading, so
  // about 10 % of the rollouts go along x and 90 % along y (binomial σ = 0.0067 for 2000).
  PredictorOptions o;
  o.horizon_s = 1.0;
  o.num_rollouts = 2000;
  o.beta = 0.0;
  o.location_choice = LocationChoice::kPooled;
  o.search_radius_m = 1.0;
  const auto map = threeLocations();
  MoDPredictor p(map, o);
  Rng rng(kSeed);
  const auto pred = p.predict(start(0, 0, 1.0, 0.0), rng);
  const auto candidates = map->candidateLocations(0.0, 0.0, 100.0, 1.0);
  ASSERT_EQ(candidates.size(), 2u);
  int along_x = 0, along_y = 0;
  for (const auto& r : pred.rollouts) {
    ASSERT_EQ(r.points.size(), 1u);
    const auto& q = r.points[0];
    const double h = wrapTo2Pi(std::atan2(q.y_m, q.x_m));
    if (std::abs(wrapToPi(h)) < 0.05) ++along_x;
    if (std::abs(h - kPi / 2) < 0.05) ++along_y;
    // The executed velocity (speed 1, heading h) scored under the pooled mixture, by hand:
    // (p_1 N_1 + p_2 N_2) / (p_1 + p_2).
    double num = 0.0, den = 0.0;
    for (const auto& c : candidates) {
      num += c.motion_ratio * std::exp(c.mixture->logPdf(1.0, h));
      den += c.motion_ratio;
    }
    EXPECT_NEAR(q.executed_log_density, std::log(num / den), 1e-6);
  }
  EXPECT_EQ(along_x + along_y, 2000);
  EXPECT_NEAR(along_x / 2000.0, 0.1, 0.03);
  // A radius of 2 m adds the p = 1 location (heading π): shares 0.1 / 0.9 / 1.0 of 2.0.
  o.search_radius_m = 2.0;
  o.num_rollouts = 2000;
  Rng rng2(kSeed);
  int back = 0;
  for (const auto& r : MoDPredictor(map, o).predict(start(0, 0, 1.0, 0.0), rng2).rollouts) {
    const auto& q = r.points[0];
    if (std::abs(wrapTo2Pi(std::atan2(q.y_m, q.x_m)) - kPi) < 0.05) ++back;
  }
  EXPECT_NEAR(back / 2000.0, 0.5, 0.035);
}

TEST(MoDPredictor, PooledWithCurrentVelocityDrawPicksTheLocationWalkedWith) {
  // component_draw = current_velocity also chooses the location by its posterior given the
  // current velocity: walking along x, the heading-0 location (p = 0.1) answers every rollout.
  PredictorOptions o;
  o.horizon_s = 1.0;
  o.num_rollouts = 200;
  o.beta = 0.0;
  o.location_choice = LocationChoice::kPooled;
  o.component_draw = ComponentDraw::kCurrentVelocity;
  MoDPredictor p(threeLocations(), o);
  Rng rng(kSeed);
  for (const auto& r : p.predict(start(0, 0, 1.0, 0.0), rng).rollouts)
    EXPECT_NEAR(wrapToPi(std::atan2(r.points[0].y_m, r.points[0].x_m)), 0.0, 0.05);
}

TEST(MoDPredictor, PooledOnAContinuousMapAnswersAtThePoint) {
  // NeMo-like maps have no discrete locations: pooled is accepted and reads the map at the point.
  PredictorOptions o;
  o.horizon_s = 3.0;
  o.num_rollouts = 2;
  o.location_choice = LocationChoice::kPooled;
  MoDPredictor p(uniformFlow(1.0, 0.7), o);
  Rng rng(kSeed);
  const auto pred = p.predict(start(0, 0, 1.0, 0.7), rng);
  EXPECT_NEAR(pred.rollouts[0].points[2].x_m, 3.0 * std::cos(0.7), kNarrowTol);
}

TEST(MoDPredictor, SqrtRadiusShrinksTheNearestLookup) {
  PredictorOptions o;
  o.horizon_s = 1.0;
  o.num_rollouts = 1;
  o.beta = 0.0;
  o.no_information = NoInformation::kStop;
  o.sqrt_radius = true;
  o.search_radius_m = 0.04;  // √0.04 = 0.2 m: no location within reach of the origin
  MoDPredictor p(threeLocations(), o);
  Rng rng(kSeed);
  const auto pred = p.predict(start(0, 0, 1.0, 0.0), rng);
  EXPECT_TRUE(pred.rollouts[0].stopped);
  EXPECT_TRUE(pred.rollouts[0].points.empty());
  o.search_radius_m = 0.1;  // √0.1 = 0.316 m reaches the location 0.3 m away (heading 0)
  EXPECT_NEAR(firstStepHeading(MoDPredictor(threeLocations(), o)), 0.0, 0.05);
}

TEST(MoDPredictor, DiscreteLookupWalksMapSequences) {
  // Hours 0–12 UTC: the three-location map; 12–24: a map whose only location says heading π.
  MapLocation l;
  l.motion_ratio = 0.5;
  RawComponent c;
  c.weight = 1.0;
  c.mean_speed_mps = 1.0;
  c.mean_heading_rad = kPi;
  c.covariance << 0.01, 0.0, 0.0, 1e-4;
  l.components.push_back(c);
  auto pm = std::make_shared<DiscreteMap>(std::vector<MapLocation>{l});
  auto seq = std::make_shared<MapSequence>(
      TimeBase::kHourOfDay, 0.0,
      std::vector<SequenceEntry>{{0.0, 12.0, threeLocations()}, {12.0, 24.0, pm}});
  PredictorOptions o;
  o.horizon_s = 1.0;
  o.num_rollouts = 1;
  o.beta = 0.0;
  o.location_choice = LocationChoice::kLargestMotionRatio;
  MoDPredictor p(seq, o);
  Rng rng(kSeed);
  const auto morning = p.predict(start(0, 0, 1.0, 0.0, 3600.0 * 5), rng);
  const auto evening = p.predict(start(0, 0, 1.0, 0.0, 3600.0 * 15), rng);
  EXPECT_NEAR(std::atan2(morning.rollouts[0].points[0].y_m, morning.rollouts[0].points[0].x_m),
              kPi / 2, 0.05);  // p = 0.9 location of the first map
  EXPECT_NEAR(
      wrapTo2Pi(std::atan2(evening.rollouts[0].points[0].y_m, evening.rollouts[0].points[0].x_m)),
      kPi, 0.05);
  // In the morning the nearest location (heading 0) would have answered: check the choice mattered.
  o.location_choice = LocationChoice::kNearest;
  o.sqrt_radius = true;
  const auto near = MoDPredictor(seq, o).predict(start(0, 0, 1.0, 0.0, 3600.0 * 5), rng);
  EXPECT_NEAR(near.rollouts[0].points[0].y_m, 0.0, 0.05);
}

TEST(MoDPredictor, DiscreteOptionsNeedADiscreteMap) {
  PredictorOptions o;
  o.location_choice = LocationChoice::kLargestMotionRatio;
  EXPECT_THROW(MoDPredictor(uniformFlow(1.0, 0.0), o), InvalidArgument);
  o.location_choice = LocationChoice::kNearest;
  EXPECT_NO_THROW(MoDPredictor(uniformFlow(1.0, 0.0), o));
  EXPECT_THROW(MoDPredictor(nullptr, o), InvalidArgument);
}

TEST(MoDPredictor, ObstacleBlocksTheStepAfterBoundedRedraws) {
  // Flow along +x, wall at x > 2.5: steps to x = 1 and 2; the step to 3 would enter the wall (all
  // redraws say the same), so the rollout keeps its heading and stays at x = 2, recording no
  // density for the blocked steps.
  PredictorOptions o;
  o.horizon_s = 6.0;
  o.num_rollouts = 2;
  o.max_occupancy_redraws = 3;
  int calls = 0;
  MoDPredictor p(uniformFlow(1.0, 0.0), o, [&](double x, double) {
    ++calls;
    return x <= 2.5;
  });
  Rng rng(kSeed);
  const auto pred = p.predict(start(0, 0, 1.0, 0.0), rng);
  for (const auto& r : pred.rollouts) {
    ASSERT_EQ(r.points.size(), 6u);
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(r.points[i].x_m, std::min(i + 1.0, 2.0), kNarrowTol) << "step " << i;
      EXPECT_EQ(std::isfinite(r.points[i].log_density), i < 2) << "step " << i;
    }
  }
  EXPECT_GT(calls, 0);
}

TEST(MoDPredictor, ObstacleRedrawFindsTheFreeComponent) {
  // Two components, +x and +y, equally likely; the half-plane x > 0.5 is a wall. Every step that
  // draws +x is redrawn until it draws +y (β = 0, so the heading is the sampled one): the rollout
  // never enters the wall and ends 5 m up. A step fails only if all 21 draws say +x: 2^−21.
  MixtureComponent a, b;
  a.weight = b.weight = 0.5;
  a.mean << 1.0, 0.0;
  b.mean << 1.0, kPi / 2;
  a.covariance = b.covariance = Eigen::Matrix2d::Identity() * 1e-12;
  const Mixture m({a, b});
  auto map = std::make_shared<FunctionMap>(
      [m](double, double, double) -> std::optional<Mixture> { return m; });
  PredictorOptions o;
  o.horizon_s = 5.0;
  o.num_rollouts = 4;
  o.beta = 0.0;
  o.max_occupancy_redraws = 20;
  MoDPredictor p(map, o, [](double x, double) { return x <= 0.5; });
  Rng rng(kSeed);
  const auto pred = p.predict(start(0, 0, 1.0, 0.0), rng);
  for (const auto& r : pred.rollouts) {
    ASSERT_EQ(r.points.size(), 5u);
    EXPECT_NEAR(r.points.back().x_m, 0.0, 1e-5);
    EXPECT_NEAR(r.points.back().y_m, 5.0, 1e-5);
  }
}

TEST(MoDPredictor, SameSeedSameRollouts) {
  MixtureComponent c;
  c.weight = 1.0;
  c.mean << 1.0, 0.3;
  c.covariance << 0.04, 0.0, 0.0, 0.5;
  const Mixture m({c});
  auto map = std::make_shared<FunctionMap>(
      [m](double, double, double) -> std::optional<Mixture> { return m; });
  PredictorOptions o;
  MoDPredictor p(map, o);
  Rng a(kSeed), b(kSeed), c2(kSeed + 1);
  const auto pa = p.predict(start(0, 0, 1, 0), a);
  const auto pb = p.predict(start(0, 0, 1, 0), b);
  const auto pc = p.predict(start(0, 0, 1, 0), c2);
  ASSERT_EQ(pa.rollouts.size(), pb.rollouts.size());
  bool differs = false;
  for (std::size_t r = 0; r < pa.rollouts.size(); ++r)
    for (std::size_t i = 0; i < pa.rollouts[r].points.size(); ++i) {
      EXPECT_EQ(pa.rollouts[r].points[i].x_m, pb.rollouts[r].points[i].x_m);
      EXPECT_EQ(pa.rollouts[r].points[i].y_m, pb.rollouts[r].points[i].y_m);
      differs |= pa.rollouts[r].points[i].x_m != pc.rollouts[r].points[i].x_m;
    }
  EXPECT_TRUE(differs) << "another seed must give other rollouts";
}

TEST(ConstantVelocityPredictor, IsExact) {
  PredictorOptions o;
  o.dt_s = 0.4;
  o.horizon_s = 12.0;
  ConstantVelocityPredictor p(o);
  Rng rng(kSeed);
  const auto pred = p.predict(start(1.0, 2.0, 1.5, 0.3, 10.0), rng);
  ASSERT_EQ(pred.rollouts.size(), 1u);
  ASSERT_EQ(pred.rollouts[0].points.size(), 30u);  // 12 / 0.4
  for (int i = 0; i < 30; ++i) {
    const double tau = 0.4 * (i + 1);
    const auto& q = pred.rollouts[0].points[i];
    EXPECT_NEAR(q.t_s, 10.0 + tau, 1e-12);
    EXPECT_NEAR(q.x_m, 1.0 + 1.5 * std::cos(0.3) * tau, 1e-12);
    EXPECT_NEAR(q.y_m, 2.0 + 1.5 * std::sin(0.3) * tau, 1e-12);
    EXPECT_TRUE(std::isnan(q.log_density));
  }
}

// A start state filled by hand with NaN, inf or a negative speed is refused naming the start
// (the CVM rolled NaN out as points; the sampler named a map query of its next step); so are such
// points in estimateStartState's window (a NaN position became the start).
TEST(ConstantVelocityPredictor, RefusesANonFiniteStartState) {
  PredictorOptions o;
  o.dt_s = 0.4;
  o.horizon_s = 4.0;
  ConstantVelocityPredictor p(o);
  Rng rng(kSeed);
  for (const StartState& bad :
       {start(NAN, 2.0, 1.5, 0.3, 10.0), start(1.0, INFINITY, 1.5, 0.3, 10.0),
        start(1.0, 2.0, NAN, 0.3, 10.0), start(1.0, 2.0, -2.0, 0.3, 10.0),
        start(1.0, 2.0, 1.5, NAN, 10.0)}) {
    try {
      p.predict(bad, rng);
      ADD_FAILURE() << "predicted from x " << bad.x_m << ", speed " << bad.speed_mps;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("ConstantVelocityPredictor::predict: start state"),
                std::string::npos)
          << e.what();
    }
  }
  const std::vector<TrajectoryPoint> window{{0.0, 0.0, 0.0, 1.0, 0.0}, {1.0, NAN, 0.0, 1.0, 0.0}};
  EXPECT_THROW(estimateStartState(window, 1.5), InvalidArgument);
  const std::vector<TrajectoryPoint> backwards{{0.0, 0.0, 0.0, -2.0, 0.0}};
  EXPECT_THROW(estimateStartState(backwards, 1.5), InvalidArgument);
}

TEST(ConstantVelocityPredictor, StopsAtWalls) {
  PredictorOptions o;
  o.horizon_s = 5.0;
  ConstantVelocityPredictor p(o, [](double x, double) { return x <= 2.5; });
  Rng rng(kSeed);
  const auto pred = p.predict(start(0.0, 0.0, 1.0, 0.0), rng);
  const double expect[5] = {1, 2, 2, 2, 2};  // the step to x = 3 would enter the wall
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(pred.rollouts[0].points[i].x_m, expect[i], 1e-12);
  // Starting inside an obstacle, nothing blocks (a step cannot enter what it is already in).
  const auto inside = p.predict(start(3.0, 0.0, 1.0, 0.0), rng);
  EXPECT_NEAR(inside.rollouts[0].points[4].x_m, 8.0, 1e-12);
}

TEST(EstimateStartState, GaussianWeightsFavourTheMostRecentPoint) {
  // σ = 1.5 steps: weights exp(−d²/4.5) for d = 3, 2, 1, 0.
  std::vector<TrajectoryPoint> obs(4);
  const double speeds[4] = {1.0, 2.0, 3.0, 4.0};
  for (int i = 0; i < 4; ++i) {
    obs[i].t_s = 10.0 + i;
    obs[i].x_m = i;
    obs[i].y_m = -i;
    obs[i].speed_mps = speeds[i];
    obs[i].heading_rad = 0.5;
  }
  const double w[4] = {std::exp(-9 / 4.5), std::exp(-4 / 4.5), std::exp(-1 / 4.5), 1.0};
  const double expect = (w[0] * 1 + w[1] * 2 + w[2] * 3 + w[3] * 4) / (w[0] + w[1] + w[2] + w[3]);
  // By hand: w = 0.13534, 0.41111, 0.80074, 1 (sum 2.34719); (0.13534 + 0.82222 + 2.40222 + 4) /
  // 2.34719 = 3.13557.
  EXPECT_NEAR(expect, 3.13557, 1e-4);
  const auto s = estimateStartState(obs, 1.5);
  EXPECT_NEAR(s.speed_mps, expect, 1e-12);
  EXPECT_NEAR(s.heading_rad, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(s.t_s, 13.0);
  EXPECT_DOUBLE_EQ(s.x_m, 3.0);
  EXPECT_DOUBLE_EQ(s.y_m, -3.0);
}

TEST(EstimateStartState, CircularMeanAcrossZero) {
  std::vector<TrajectoryPoint> obs(2);
  obs[0].heading_rad = kTwoPi - 0.1;
  obs[1].heading_rad = 0.1;
  obs[0].speed_mps = obs[1].speed_mps = 1.0;
  // Weights exp(−1/4.5) = 0.8007 and 1: mean heading = atan2(0.1987·(1 − 0.8007), ...) > 0, small.
  const auto s = estimateStartState(obs, 1.5);
  const double w0 = std::exp(-1 / 4.5);
  const double expect = std::atan2((1 - w0) * std::sin(0.1), (1 + w0) * std::cos(0.1));
  EXPECT_NEAR(s.heading_rad, expect, 1e-12);
  EXPECT_LT(s.heading_rad, 0.02);
  EXPECT_THROW(estimateStartState({}, 1.5), InvalidArgument);
  EXPECT_THROW(estimateStartState(obs, 0.0), InvalidArgument);
}

TEST(PredictorOptions, ValidateNamesTheField) {
  PredictorOptions o;
  o.dt_s = -0.1;
  try {
    o.validate();
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("predictor.dt_s = -0.1"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("must be finite and > 0"));
  }
  o = {};
  o.num_rollouts = 0;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = {};
  o.beta = -1;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = {};
  EXPECT_EQ(o.numSteps(), 60);
  o.dt_s = 0.4;
  o.horizon_s = 4.8;
  EXPECT_EQ(o.numSteps(), 12);
  EXPECT_THROW(parseNoInformation("halt"), InvalidArgument);
  EXPECT_THROW(parseLocationChoice("best"), InvalidArgument);
}

TEST(TrajectorySeed, DependsOnSeedAndIndex) {
  EXPECT_NE(trajectorySeed(1, 0), trajectorySeed(1, 1));
  EXPECT_NE(trajectorySeed(1, 0), trajectorySeed(2, 0));
  EXPECT_EQ(trajectorySeed(7, 3), trajectorySeed(7, 3));
}

}  // namespace
}  // namespace lhmp::predictor
