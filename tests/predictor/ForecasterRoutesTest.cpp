// The map-conditioned mixture on a synthetic world of two known routes (issue 40): about half its
// weight on each route, one mode on each, with the modes started on k-means anchors of the
// training futures (ForecasterTraining::mode_anchors), and the collapse onto one wide mode
// without them; the same with Laplace and with correlated modes.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "ForecasterTestUtil.hpp"
#include "lhmp/predictor/Forecaster.hpp"

namespace lhmp::predictor {
namespace {

// Two known routes: everyone walks 10 s along +x, then half turn to +y and half to −y, with the
// same observed start. The mixture must put about half its weight on each branch, with one mode on
// each route. Before the modes started on k-means anchors of the training futures
// (ForecasterTraining::mode_anchors), the mixture collapsed here onto one wide mode (about 90 of
// 400 draws on each branch, the point forecast in the corridor): started alike, both modes take
// half of every window, the spreads grow to cover both branches and the modes stay merged;
// TwoRoutesCollapseWithoutAnchors keeps that measured.
std::vector<Trajectory> twoRoutes() {
  std::vector<Trajectory> data;
  for (int i = 0; i < 40; ++i) {
    Trajectory t;
    t.person_id = i;
    const double sign = i % 2 ? 1.0 : -1.0;
    for (int k = 0; k < 25; ++k) {
      TrajectoryPoint p;
      p.t_s = 5000.0 + k;  // everyone at the same time of day: nothing tells the branch
      p.x_m = k <= 13 ? k : 13.0;
      p.y_m = (k <= 13 ? 0.0 : sign * (k - 13)) + 0.02 * (i % 5);
      t.points.push_back(p);
    }
    data.push_back(t);
  }
  return data;
}

struct TwoRouteFit {
  MixtureForecast forecast;
  Prediction prediction;
};

TwoRouteFit fitTwoRoutes(bool anchors, const std::string& density = "gaussian") {
  const std::vector<Trajectory> data = twoRoutes();
  ForecasterHeader h;
  h.kind = "mixture";
  h.modes = 2;
  h.observe_points = 4;
  h.horizon_steps = 20;
  h.map_times_s = {0.0, 5.0};
  h.map_zero = true;  // the routes are in the data, not in a map
  h.bounds = Bounds{-5, 30, -20, 20};
  h.density = density;
  ForecasterTraining tr;
  tr.hidden_width = 32;
  tr.epochs = 1500;
  tr.batch_size = 40;
  tr.window_stride_steps = 100;  // one window per person: the first 4 points
  tr.learning_rate = 3e-3;
  tr.threads = 1;
  tr.mode_anchors = anchors;
  const auto model = std::make_shared<ForecasterModel>(trainForecaster(h, data, tr));
  ForecasterPredictor pred(model, nullptr, 400);
  Observation o;
  o.observed.assign(data[0].points.begin(), data[0].points.begin() + 4);
  o.start.t_s = o.observed[3].t_s;
  const Eigen::MatrixXf y = testing::rawForecast(*model, o);
  TwoRouteFit f{decodeMixture(y.data(), h.modes, h.horizon_steps,
                              parseForecasterDensity(h.density, "density"), h.loadings_offset()),
                {}};
  Rng rng(3);
  f.prediction = pred.predictObserved(o, rng);
  return f;
}

void expectTwoRoutes(const TwoRouteFit& f) {
  const MixtureForecast& m = f.forecast;
  ASSERT_EQ(m.weights.size(), 2u);
  for (int k = 0; k < 2; ++k)
    std::printf("      mode %d: weight %.3f, step 20 at (%.2f, %.2f), spread %.2f m\n", k,
                m.weights[k], m.means[k][19].x(), m.means[k][19].y(), m.marginalSpread(k, 19));
  // About half the weight on each mode, and one mode on each route: at step 20 (t 23) the routes
  // are at (13, ±10) (the observed offset from the last point (3, 0) is (10, ±10)).
  for (const double w : m.weights) {
    EXPECT_GE(w, 0.3) << m.weights[0] << " / " << m.weights[1];
    EXPECT_LE(w, 0.7) << m.weights[0] << " / " << m.weights[1];
  }
  const int up = m.means[0][19].y() > m.means[1][19].y() ? 0 : 1;
  for (const int k : {up, 1 - up}) {
    const double sign = k == up ? 1.0 : -1.0;
    EXPECT_NEAR(m.means[k][19].x(), 10.0, 1.0) << "mode " << k;
    EXPECT_NEAR(m.means[k][19].y(), 10.0 * sign, 1.0) << "mode " << k;
    EXPECT_NEAR(m.means[k][9].x(), 10.0, 1.0) << "mode " << k;  // t 13: the corner
    EXPECT_LT(m.marginalSpread(k, 19), 2.0) << "mode " << k;
  }
  const Prediction& p = f.prediction;
  ASSERT_EQ(p.rollouts.size(), 400u);
  ASSERT_EQ(p.point.size(), 20u);
  int on_up = 0, on_down = 0;
  for (const auto& r : p.rollouts) {
    const double y = r.points.back().y_m;  // step 20 = t 23: 10 m off the corridor
    if (y > 5) ++on_up;
    if (y < -5) ++on_down;
  }
  EXPECT_GT(on_up, 140) << on_up << " / " << on_down;
  EXPECT_GT(on_down, 140) << on_up << " / " << on_down;
  EXPECT_GT(on_up + on_down, 360);
  // The point forecast is one of the branches, not their mean in the corridor.
  EXPECT_GT(std::abs(p.point.back().y()), 7.0);
  // The exact NLL of a branch point is finite and lower than that of the corridor between.
  ASSERT_TRUE(p.nll_at);
  EXPECT_LT(p.nll_at(19, 13.0, 10.0), p.nll_at(19, 13.0, 0.0));
}

TEST(ForecasterMixture, TwoRoutesGetAboutHalfTheWeightEach) { expectTwoRoutes(fitTwoRoutes(true)); }

// The same with Laplace modes (`--density laplace`).
TEST(ForecasterMixture, TwoRoutesGetAboutHalfTheWeightEachWithLaplaceModes) {
  const TwoRouteFit f = fitTwoRoutes(true, "laplace");
  EXPECT_EQ(f.forecast.density, ForecasterDensity::kLaplace);
  expectTwoRoutes(f);
}

// The same with correlated modes (`--density correlated`: a loading per step on one latent offset
// shared by a draw's steps).
TEST(ForecasterMixture, TwoRoutesGetAboutHalfTheWeightEachWithCorrelatedModes) {
  const TwoRouteFit f = fitTwoRoutes(true, "correlated");
  EXPECT_EQ(f.forecast.density, ForecasterDensity::kCorrelated);
  ASSERT_EQ(f.forecast.loadings.size(), 2u);
  expectTwoRoutes(f);
}

// The same world without the anchors: the collapse that the anchors fix (so the test above can
// fail, and does with PyTorch's initialisation alone).
TEST(ForecasterMixture, TwoRoutesCollapseWithoutAnchors) {
  const TwoRouteFit f = fitTwoRoutes(false);
  const MixtureForecast& m = f.forecast;
  for (int k = 0; k < 2; ++k)
    std::printf("      mode %d: weight %.3f, step 20 at (%.2f, %.2f), spread %.2f m\n", k,
                m.weights[k], m.means[k][19].x(), m.means[k][19].y(), m.spreads[k][19]);
  // No mode sits on a route: the modes' step-20 means stay within 5 m of the corridor's y = 0, or
  // a mode carries almost no weight.
  bool both_on_routes = true;
  for (std::size_t k = 0; k < 2; ++k)
    both_on_routes = both_on_routes && m.weights[k] >= 0.3 && std::abs(m.means[k][19].y()) > 7.0;
  EXPECT_FALSE(both_on_routes) << m.weights[0] << " " << m.means[0][19].transpose() << " / "
                               << m.weights[1] << " " << m.means[1][19].transpose();
}

}  // namespace
}  // namespace lhmp::predictor
