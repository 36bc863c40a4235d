// What the forecaster's offsets are measured from (docs/forecaster.md "target"): last (the last
// observed position, the models before the field) and cv (the constant-velocity extrapolation of
// the last observed step). Hand-computed constant-velocity steps and training targets; the served
// forecast of a cv model against the same parameters read as a last model (every served position
// shifted by exactly i v Δt, the exact NLL with it); zero parameters serve the constant velocity
// itself; the model file's field and its refusals.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "ForecasterTestUtil.hpp"
#include "TestFiles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Forecaster.hpp"

namespace lhmp::predictor {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

fs::path tmp(const std::string& name) { return testing::scratchPath("lhmp_target_", name); }

std::vector<TrajectoryPoint> points(std::vector<std::pair<double, double>> xy, double t0 = 50.0,
                                    double step_s = 1.0) {
  std::vector<TrajectoryPoint> o;
  for (std::size_t i = 0; i < xy.size(); ++i)
    o.push_back({t0 + step_s * static_cast<double>(i), xy[i].first, xy[i].second, 0, 0});
  return o;
}

ForecasterHeader header(const std::string& target, int observe = 3,
                        const std::string& frame = "world") {
  ForecasterHeader h;
  h.observe_points = observe;
  h.bounds = Bounds{-10, 10, -10, 10};
  h.target = target;
  h.frame = frame;
  return h;
}

TEST(ForecasterTarget, TheConstantVelocityStepIsTheLastStepOverItsTimeInTheFrame) {
  const auto obs = points({{0, 0}, {1, 0}, {1, 2}});
  EXPECT_EQ(forecasterCvStep(header("last"), obs.data()), Eigen::Vector2d::Zero());
  const Eigen::Vector2d w = forecasterCvStep(header("cv"), obs.data());
  EXPECT_NEAR(w.x(), 0.0, 1e-15);
  EXPECT_NEAR(w.y(), 2.0, 1e-15);
  // Steps of 2 s observed, a model of 0.4 s: v = (0, 1) m/s, v Δt = (0, 0.4).
  ForecasterHeader h = header("cv");
  h.dt_s = 0.4;
  const auto slow = points({{0, 0}, {1, 0}, {1, 2}}, 50.0, 2.0);
  EXPECT_NEAR(forecasterCvStep(h, slow.data()).y(), 0.4, 1e-15);
  EXPECT_NEAR(forecasterCvStep(h, slow.data()).x(), 0.0, 1e-15);
  // The heading frame: the last step (0, 2) points along +x, so (2, 0).
  const Eigen::Vector2d f = forecasterCvStep(header("cv", 3, "heading"), obs.data());
  EXPECT_NEAR(f.x(), 2.0, 1e-12);
  EXPECT_NEAR(f.y(), 0.0, 1e-12);
  // Two points at one time: no velocity, zero.
  auto same = obs;
  same[2].t_s = same[1].t_s;
  EXPECT_EQ(forecasterCvStep(header("cv"), same.data()), Eigen::Vector2d::Zero());
}

// A walker along a bend: steps (1, 0) for 5 s, then (0, 1).
std::vector<Trajectory> bend() {
  Trajectory t;
  t.person_id = 3;
  double x = 0, y = 0;
  for (int k = 0; k < 10; ++k) {
    t.points.push_back({10.0 + k, x, y, 1.0, 0.0});
    (k < 4 ? x : y) += 1.0;
  }
  return {t};
}

TEST(ForecasterTarget, TrainingTargetsAreDeviationsFromTheConstantVelocity) {
  ForecasterHeader last = header("last"), cv = header("cv");
  last.horizon_steps = cv.horizon_steps = 3;
  const ForecasterWindows a = forecasterWindows(last, bend(), 1);
  const ForecasterWindows b = forecasterWindows(cv, bend(), 1);
  ASSERT_EQ(a.n, b.n);
  ASSERT_EQ(a.n, 7u);  // windows starting at points 0 … 6 (each with ≥ 1 future point)
  // Window 1: observed (1,0) (2,0) (3,0), v Δt = (1, 0); futures (4,0) (4,1) (4,2), offsets
  // (1,0) (1,1) (1,2), minus (1,0) (2,0) (3,0): (0,0) (−1,1) (−2,2).
  const float want[] = {0, 0, -1, 1, -2, 2};
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(b.targets[6 + i], want[i], 1e-6) << i;
    EXPECT_NEAR(a.targets[6 + i] - b.targets[6 + i], (i % 2 ? 0.0 : i / 2 + 1.0), 1e-6) << i;
  }
  // The masks and inputs are the same; unreached steps stay 0.
  EXPECT_EQ(a.mask, b.mask);
  EXPECT_EQ(a.inputs, b.inputs);
  for (std::size_t k = 0; k < b.targets.size(); ++k)
    if (b.mask[k] == 0.f) EXPECT_EQ(b.targets[k], 0.f) << k;
}

ForecasterModel trained(const std::string& kind, const std::string& target) {
  std::vector<Trajectory> ts = bend();
  for (int i = 0; i < 4; ++i) {  // rotated copies, so that the training has several velocities
    Trajectory r = ts.front();
    r.person_id = 10 + i;
    const double a = kPi / 2 * (i + 1), c = std::cos(a), s = std::sin(a);
    for (auto& p : r.points) p = {p.t_s, c * p.x_m - s * p.y_m, s * p.x_m + c * p.y_m, 1.0, a};
    ts.push_back(r);
  }
  return trainForecaster(testing::tinyHeader(header(target), kind), ts, testing::tinyTraining(4));
}

Observation window() {
  Observation o;
  o.observed = points({{1, 2}, {1.6, 2.8}, {2.1, 3.7}}, 200.0);
  o.start.t_s = o.observed.back().t_s;
  o.start.x_m = o.observed.back().x_m;
  o.start.y_m = o.observed.back().y_m;
  return o;
}

TEST(ForecasterTarget, ACvModelServesItsOffsetsFromTheConstantVelocity) {
  const Observation o = window();
  const Eigen::Vector2d v(0.5, 0.9);  // the last observed step over 1 s, Δt 1 s
  for (const std::string kind : {"mlp", "mixture"}) {
    const ForecasterModel cv = trained(kind, "cv");
    ForecasterModel as_last = cv;
    as_last.header.target = "last";  // the same network, its offsets read from the last point
    const ForecasterPredictor a(std::make_shared<const ForecasterModel>(cv), nullptr, 5);
    const ForecasterPredictor b(std::make_shared<const ForecasterModel>(as_last), nullptr, 5);
    Rng g1(4), g2(4);
    const Prediction pa = a.predictObserved(o, g1), pb = b.predictObserved(o, g2);
    ASSERT_EQ(pa.rollouts.size(), pb.rollouts.size()) << kind;
    for (std::size_t k = 0; k < pa.rollouts.size(); ++k)
      for (std::size_t i = 0; i < 4; ++i) {
        const auto &qa = pa.rollouts[k].points[i], &qb = pb.rollouts[k].points[i];
        EXPECT_NEAR(qa.x_m - qb.x_m, (i + 1) * v.x(), 1e-6) << kind << k << i;
        EXPECT_NEAR(qa.y_m - qb.y_m, (i + 1) * v.y(), 1e-6) << kind << k << i;
        EXPECT_EQ(qa.t_s, qb.t_s);
      }
    if (kind == "mlp") continue;
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR((pa.point[i] - pb.point[i] - (i + 1) * v).norm(), 0.0, 1e-6) << i;
      for (std::size_t k = 0; k < 2; ++k)
        EXPECT_NEAR((pa.modes->means[k][i] - pb.modes->means[k][i] - (i + 1) * v).norm(), 0.0,
                    1e-6);
      // The exact NLL moves with the density: at a point shifted by i v it is the same.
      const Eigen::Vector2d q(2.4 + 0.2 * i, 3.9 + 0.1 * i), qa = q + (i + 1) * v;
      EXPECT_NEAR(pa.nll_at(i, qa.x(), qa.y()), pb.nll_at(i, q.x(), q.y()), 1e-9) << i;
      // … and the check can fail: not at the unshifted point.
      EXPECT_GT(std::abs(pa.nll_at(i, q.x(), q.y()) - pb.nll_at(i, q.x(), q.y())), 1e-3) << i;
    }
  }
}

TEST(ForecasterTarget, ZeroParametersServeTheConstantVelocity) {
  const Observation o = window();
  ForecasterModel m = trained("mlp", "cv");
  std::fill(m.params.begin(), m.params.end(), 0.f);
  const ForecasterPredictor f(std::make_shared<const ForecasterModel>(m), nullptr, 1);
  Rng g(1);
  const Prediction p = f.predictObserved(o, g);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(p.rollouts[0].points[i].x_m, 2.1 + 0.5 * (i + 1), 1e-6) << i;
    EXPECT_NEAR(p.rollouts[0].points[i].y_m, 3.7 + 0.9 * (i + 1), 1e-6) << i;
  }
}

TEST(ForecasterTarget, ModelFileRoundTripsTheTargetAndRefusesAnUnknownOne) {
  const ForecasterModel m = trained("mixture", "cv");
  const fs::path p = tmp("cv.lhmpf");
  saveForecaster(m, p.string());
  const ForecasterModel r = loadForecaster(p.string());
  EXPECT_TRUE(r.header.cv_target());
  EXPECT_EQ(r.params, m.params);
  const std::string bytes = testing::readBytes(p);
  EXPECT_THAT(bytes, HasSubstr("\"target\":\"cv\""));
  // A last model's file has no target field (the bytes of the builds before it).
  const fs::path l = tmp("last.lhmpf");
  saveForecaster(trained("mlp", "last"), l.string());
  EXPECT_EQ(testing::readBytes(l).find("target"), std::string::npos);
  EXPECT_EQ(loadForecaster(l.string()).header.target, "last");
  std::string bad = bytes;
  bad.replace(bad.find("\"target\":\"cv\""), 13, "\"target\":\"ab\"");
  const fs::path q = tmp("bad.lhmpf");
  testing::writeBytes(q, bad);
  // The refusals, with the file, line and field, or the key and its rule.
  EXPECT_THAT([&] { loadForecaster(q.string()); },
              ::testing::ThrowsMessage<ParseError>(HasSubstr(
                  q.string() + ": line 3: field 'target' = 'ab'; must be one of: last, cv")));
  EXPECT_THAT([] { checkForecasterTarget("ab", "--target"); },
              ::testing::ThrowsMessage<InvalidArgument>(
                  ::testing::StrEq("--target = 'ab'; must be one of: last, cv")));
  EXPECT_THAT([] { trained("mlp", "ab"); },
              ::testing::ThrowsMessage<InvalidArgument>(
                  ::testing::StrEq("forecaster.target = 'ab'; must be one of: last, cv")));
}

}  // namespace
}  // namespace lhmp::predictor
