// predictor.component_draw: a step draws its mixture component by weight (published) or by its
// posterior given the rollout's current velocity, checked against hand-computed headings and
// binomial frequencies.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>

#include "TestMaps.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Predictor.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"

namespace lhmp::predictor {
namespace {

using testing::FunctionMap;
using ::testing::HasSubstr;

constexpr std::uint64_t kSeed = 20261223;

StartState start(double speed, double heading) { return testing::startState(0, 0, speed, heading); }

// Everywhere two narrow flows at 1 m/s: east (heading 0) with weight 0.2, west (π) with 0.8.
std::shared_ptr<const MapOfDynamics> twoWayFlow(bool mixtures = true) {
  return std::make_shared<FunctionMap>(
      [](double, double, double) -> std::optional<Mixture> {
        MixtureComponent east, west;
        east.weight = 0.2;
        east.mean << 1.0, 0.0;
        east.covariance = Eigen::Vector2d(1e-12, 1e-12).asDiagonal();  // σ = 1e−6
        west.weight = 0.8;
        west.mean << 1.0, kPi;
        west.covariance = east.covariance;
        return Mixture({east, west});
      },
      mixtures);
}

// The heading after one step toward a draw at heading 0 from θ_c: circular mean with λ.
double blendedToward0(double theta_c, double beta) {
  const double lambda = std::exp(-beta * theta_c * theta_c);
  return std::atan2((1.0 - lambda) * std::sin(theta_c),
                    lambda + (1.0 - lambda) * std::cos(theta_c));
}

TEST(ComponentDraw, CurrentVelocityFollowsTheFlowThePersonWalksWith) {
  // A person at 1 m/s, heading 0.3 (toward the east flow). Given that velocity the east
  // component's posterior is 1 to double precision, so every step draws heading 0 and every
  // rollout turns by the same hand-computed amount: θ_1 = blend(0.3), θ_2 = blend(θ_1).
  PredictorOptions o;
  o.horizon_s = 2.0;
  o.num_rollouts = 50;
  o.beta = 4.0;
  o.component_draw = ComponentDraw::kCurrentVelocity;
  const MoDPredictor p(twoWayFlow(), o);
  Rng rng(kSeed);
  const auto pred = p.predict(start(1.0, 0.3), rng);
  const double t1 = blendedToward0(0.3, 4.0), t2 = blendedToward0(t1, 4.0);
  for (const auto& r : pred.rollouts) {
    ASSERT_EQ(r.points.size(), 2u);
    EXPECT_NEAR(r.points[0].x_m, std::cos(t1), 1e-5);
    EXPECT_NEAR(r.points[0].y_m, std::sin(t1), 1e-5);
    EXPECT_NEAR(r.points[1].x_m - r.points[0].x_m, std::cos(t2), 1e-5);
    EXPECT_NEAR(r.points[1].y_m - r.points[0].y_m, std::sin(t2), 1e-5);
  }
}

TEST(ComponentDraw, WeightsDrawTheOtherFlowAsOftenAsItsWeight) {
  // The same person with the published rule: the west flow (weight 0.8) is drawn on 80 % of the
  // first steps; λ = exp(−4 (π − 0.3)²) ≈ 1e−14 then keeps heading 0.3, the east draws turn the
  // rollout to θ_1. Binomial with n = 4000, p = 0.2: standard error 0.0063.
  PredictorOptions o;
  o.horizon_s = 1.0;
  o.num_rollouts = 4000;
  o.beta = 4.0;
  ASSERT_EQ(o.component_draw, ComponentDraw::kWeights);  // the default
  const MoDPredictor p(twoWayFlow(), o);
  Rng rng(kSeed);
  const auto pred = p.predict(start(1.0, 0.3), rng);
  const double t1 = blendedToward0(0.3, 4.0);
  int turned = 0, kept = 0;
  for (const auto& r : pred.rollouts) {
    const double th = std::atan2(r.points[0].y_m, r.points[0].x_m);
    if (std::abs(th - t1) < 1e-5) ++turned;
    if (std::abs(th - 0.3) < 1e-5) ++kept;
  }
  EXPECT_EQ(turned + kept, 4000);
  EXPECT_NEAR(turned / 4000.0, 0.2, 4 * 0.0063);
}

TEST(ComponentDraw, OneComponentGivesTheSameRolloutsEitherWay) {
  // With one component both rules pick it with one uniform number and then draw from it, so they
  // consume the same random stream.
  PredictorOptions o;
  o.horizon_s = 5.0;
  o.num_rollouts = 8;
  o.beta = 2.0;
  auto map = std::make_shared<FunctionMap>([](double x, double, double) -> std::optional<Mixture> {
    return lhmp::test::flowMixture(1.0 + 0.1 * std::sin(x), 0.8, 0.2, 0.4);
  });
  Rng a(kSeed), b(kSeed);
  const auto pw = MoDPredictor(map, o).predict(start(1.2, 0.2), a);
  o.component_draw = ComponentDraw::kCurrentVelocity;
  const auto pc = MoDPredictor(map, o).predict(start(1.2, 0.2), b);
  for (int r = 0; r < o.num_rollouts; ++r)
    for (std::size_t i = 0; i < pw.rollouts[r].points.size(); ++i) {
      EXPECT_EQ(pw.rollouts[r].points[i].x_m, pc.rollouts[r].points[i].x_m);
      EXPECT_EQ(pw.rollouts[r].points[i].y_m, pc.rollouts[r].points[i].y_m);
    }
}

TEST(ComponentDraw, ConfigKeyAndMapsWithoutMixtures) {
  EXPECT_EQ(parsePredictConfig("", "x.yaml").predictor.component_draw, ComponentDraw::kWeights);
  EXPECT_EQ(parsePredictConfig("predictor:\n  component_draw: current_velocity\n", "x.yaml")
                .predictor.component_draw,
            ComponentDraw::kCurrentVelocity);
  try {
    parsePredictConfig("predictor:\n  component_draw: posterior\n", "x.yaml");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("x.yaml:2"));
    EXPECT_THAT(e.what(), HasSubstr("predictor.component_draw"));
    EXPECT_THAT(e.what(), HasSubstr("current_velocity"));
  }
  PredictorOptions o;
  o.component_draw = ComponentDraw::kCurrentVelocity;
  try {
    MoDPredictor p(twoWayFlow(/*mixtures=*/false), o);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("predictor.component_draw = current_velocity"));
    EXPECT_THAT(e.what(), HasSubstr("test-function"));
  }
  EXPECT_EQ(parseComponentDraw(toString(ComponentDraw::kCurrentVelocity)),
            ComponentDraw::kCurrentVelocity);
  EXPECT_THROW(parseComponentDraw("x"), InvalidArgument);
}

}  // namespace
}  // namespace lhmp::predictor
