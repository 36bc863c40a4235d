// The learned forecaster's frame (docs/forecaster.md "frame"): world (the data's axes, the models
// before the field) and heading (the observed steps, the map's velocities and the predicted
// offsets rotated so that the last observed step points along +x). Hand-computed angles, inputs,
// map features and targets; the served forecast's equivariance under rotations about the last
// point (which the world frame does not have); the model file's field and its refusals.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "ForecasterTestUtil.hpp"
#include "TestFiles.hpp"
#include "TestMaps.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Forecaster.hpp"

namespace lhmp::predictor {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

fs::path tmp(const std::string& name) { return testing::scratchPath("lhmp_frame_", name); }

std::string text(const fs::path& p) { return testing::readBytes(p); }

void write(const fs::path& p, const std::string& bytes) { testing::writeBytes(p, bytes); }

std::vector<TrajectoryPoint> points(std::vector<std::pair<double, double>> xy, double t0 = 50.0) {
  std::vector<TrajectoryPoint> o;
  for (std::size_t i = 0; i < xy.size(); ++i)
    o.push_back({t0 + static_cast<double>(i), xy[i].first, xy[i].second, 0, 0});
  return o;
}

ForecasterHeader header(const std::string& frame, int observe = 4) {
  ForecasterHeader h;
  h.observe_points = observe;
  h.bounds = Bounds{-10, 10, -10, 10};
  h.frame = frame;
  return h;
}

TEST(ForecasterFrame, TheAngleIsTheLastStepsDirectionWithItsFallbacks) {
  const auto north = points({{0, 0}, {0, 1}, {0, 2}, {0, 3}});
  EXPECT_EQ(forecasterFrameAngle(header("world"), north.data()), 0.0);
  EXPECT_NEAR(forecasterFrameAngle(header("heading"), north.data()), kPi / 2, 1e-15);
  // The last step under 1 mm: the first-to-last displacement (2, 2).
  const auto stopped = points({{0, 0}, {1, 1}, {2, 2}, {2.0005, 2}});
  EXPECT_NEAR(forecasterFrameAngle(header("heading"), stopped.data()), kPi / 4, 1e-3);
  // Standing still: 0 (the world's axes).
  const auto standing = points({{3, 4}, {3, 4}, {3, 4}, {3, 4}});
  EXPECT_EQ(forecasterFrameAngle(header("heading"), standing.data()), 0.0);
  const auto west = points({{0, 0}, {-1, 0}, {-2, 0}, {-3, 0}});
  EXPECT_NEAR(std::abs(forecasterFrameAngle(header("heading"), west.data())), kPi, 1e-15);
}

TEST(ForecasterFrame, TheInputRotatesTheStepsAndKeepsThePositionAndTime) {
  // Steps (0, 1), (0, 1), (1, 1): φ = π/4; R(−π/4) (0, 1) = (√½, √½), R(−π/4) (1, 1) = (√2, 0).
  const auto obs = points({{0, 0}, {0, 1}, {0, 2}, {1, 3}});
  ForecasterHeader w = header("world"), h = header("heading");
  std::vector<float> a(w.input_dim()), b(h.input_dim());
  forecasterInput(w, obs.data(), a.data());
  forecasterInput(h, obs.data(), b.data());
  const double r = std::sqrt(0.5);
  const double expect[] = {r, r, r, r, std::sqrt(2.0), 0.0};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(b[2 + i], expect[i], 1e-6) << i;
  EXPECT_FLOAT_EQ(a[6], 1.f);  // the world frame: the steps as they are
  EXPECT_FLOAT_EQ(a[7], 1.f);
  for (const int i : {0, 1, 8, 9}) EXPECT_EQ(a[i], b[i]) << i;  // position, time of day
}

TEST(ForecasterFrame, MapFeaturesAreTheFlowRelativeToTheHeading) {
  // Flow 1 m/s along +y everywhere. Walking +y, the flow is straight ahead (+x of the frame);
  // walking −x (φ = π) it is to the right (−y of the frame).
  const auto map = testing::uniformFlow(1.0, kPi / 2);
  ForecasterHeader h = header("heading", 2);
  h.kind = "mixture";
  h.modes = 1;
  h.map_times_s = {0, 4};
  std::vector<float> f(2 * kMapFeatures);
  const auto north = points({{0, 0}, {0, 1}});
  mapFeatures(h, map.get(), north.data(), f.data());
  for (int p = 0; p < 2; ++p) {
    const float* g = f.data() + p * kMapFeatures;
    EXPECT_EQ(g[0], 1.f);
    EXPECT_NEAR(g[1], 1.0, 1e-6) << p;  // mean velocity
    EXPECT_NEAR(g[2], 0.0, 1e-6) << p;
    EXPECT_NEAR(g[3], 1.0, 1e-6) << p;  // the one component's weight and velocity
    EXPECT_NEAR(g[4], 1.0, 1e-6) << p;
    EXPECT_NEAR(g[5], 0.0, 1e-6) << p;
  }
  const auto west = points({{0, 0}, {-1, 0}});
  mapFeatures(h, map.get(), west.data(), f.data());
  EXPECT_NEAR(f[1], 0.0, 1e-6);
  EXPECT_NEAR(f[2], -1.0, 1e-6);
  EXPECT_NEAR(f[5], -1.0, 1e-6);
  // The world frame: the flow as it is, (0, 1).
  h.frame = "world";
  mapFeatures(h, map.get(), west.data(), f.data());
  EXPECT_NEAR(f[1], 0.0, 1e-6);
  EXPECT_NEAR(f[2], 1.0, 1e-6);
  // The flow path's offsets rotate too: walking −y, the flow turns the path onto +y, the
  // world offset (0, τ) is (−τ, 0) in the frame (φ = −π/2).
  h.frame = "heading";
  h.map_path = "flow";
  std::vector<float> g(2 * kFlowMapFeatures);
  const auto south = points({{0, 0}, {0, -1}});
  mapFeatures(h, map.get(), south.data(), g.data());
  EXPECT_NEAR(g[kFlowMapFeatures + kMapFeatures], -4.0, 1e-5);
  EXPECT_NEAR(g[kFlowMapFeatures + kMapFeatures + 1], 0.0, 1e-5);
  EXPECT_NEAR(g[kFlowMapFeatures + 1], -1.0, 1e-6);  // the flow +y is behind: (−1, 0)
  EXPECT_NEAR(g[kFlowMapFeatures + 2], 0.0, 1e-6);
}

// Walkers in eight directions at 1 m/s, each from another point.
std::vector<Trajectory> walkers() {
  std::vector<Trajectory> ts;
  for (int i = 0; i < 8; ++i) {
    const double a = i * kPi / 4;
    Trajectory t;
    t.person_id = i;
    for (int k = 0; k < 14; ++k)
      t.points.push_back(
          {100.0 + k, 0.3 * i - 1 + k * std::cos(a), 0.5 - 0.2 * i + k * std::sin(a), 1.0, a});
    ts.push_back(t);
  }
  return ts;
}

TEST(ForecasterFrame, TrainingTargetsAreOffsetsInTheFrame) {
  ForecasterHeader h = header("heading", 3);
  h.horizon_steps = 2;
  const ForecasterWindows w = forecasterWindows(h, walkers(), 5);
  ASSERT_GT(w.n, 8u);
  // Every walker goes straight at 1 m/s: every reached target is (i, 0) in its frame.
  for (std::size_t n = 0; n < w.n; ++n)
    for (int i = 1; i <= 2; ++i) {
      if (w.mask[n * 4 + 2 * i - 2] == 0.f) continue;
      EXPECT_NEAR(w.targets[n * 4 + 2 * i - 2], i, 1e-5) << n;
      EXPECT_NEAR(w.targets[n * 4 + 2 * i - 1], 0.0, 1e-5) << n;
    }
}

ForecasterModel trained(const std::string& kind, const std::string& frame) {
  return trainForecaster(testing::tinyHeader(header(frame, 3), kind), walkers(),
                         testing::tinyTraining(8, 2));
}

Eigen::Vector2d rotatedAbout(const Eigen::Vector2d& p, const Eigen::Vector2d& c, double a) {
  const Eigen::Vector2d d = p - c;
  return c + Eigen::Vector2d(std::cos(a) * d.x() - std::sin(a) * d.y(),
                             std::sin(a) * d.x() + std::cos(a) * d.y());
}

// The largest distance between the forecast of an observed window rotated by `a` about its last
// point and the original forecast rotated likewise (draws with the same seed, the point, the
// modes' means), and the largest difference of the exact NLL at the rotated points.
std::pair<double, double> equivarianceError(const ForecasterModel& m, double a) {
  Observation o, r;
  o.observed = points({{1, 2}, {1.6, 2.8}, {2.1, 3.7}}, 200.0);
  const Eigen::Vector2d c(o.observed.back().x_m, o.observed.back().y_m);
  for (auto q : o.observed) {
    const Eigen::Vector2d p = rotatedAbout(Eigen::Vector2d(q.x_m, q.y_m), c, a);
    q.x_m = p.x();
    q.y_m = p.y();
    r.observed.push_back(q);
  }
  for (Observation* w : {&o, &r}) {
    w->start.t_s = w->observed.back().t_s;
    w->start.x_m = w->observed.back().x_m;
    w->start.y_m = w->observed.back().y_m;
  }
  const ForecasterPredictor f(std::make_shared<const ForecasterModel>(m), nullptr, 6);
  Rng g1(9), g2(9);
  const Prediction po = f.predictObserved(o, g1), pr = f.predictObserved(r, g2);
  double dist = 0, nll = 0;
  const auto at = [&](double x, double y, double x2, double y2) {
    const Eigen::Vector2d want = rotatedAbout(Eigen::Vector2d(x, y), c, a);
    dist = std::max(dist, (want - Eigen::Vector2d(x2, y2)).norm());
  };
  EXPECT_EQ(po.rollouts.size(), pr.rollouts.size());
  for (std::size_t k = 0; k < po.rollouts.size(); ++k)
    for (std::size_t i = 0; i < po.rollouts[k].points.size(); ++i)
      at(po.rollouts[k].points[i].x_m, po.rollouts[k].points[i].y_m, pr.rollouts[k].points[i].x_m,
         pr.rollouts[k].points[i].y_m);
  for (std::size_t i = 0; i < po.point.size(); ++i)
    at(po.point[i].x(), po.point[i].y(), pr.point[i].x(), pr.point[i].y());
  if (po.modes)
    for (std::size_t k = 0; k < po.modes->means.size(); ++k)
      for (std::size_t i = 0; i < po.modes->means[k].size(); ++i)
        at(po.modes->means[k][i].x(), po.modes->means[k][i].y(), pr.modes->means[k][i].x(),
           pr.modes->means[k][i].y());
  if (po.nll_at)
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d q(2.5 + 0.3 * i, 4.0 - 0.2 * i);
      const Eigen::Vector2d q2 = rotatedAbout(q, c, a);
      nll = std::max(nll, std::abs(po.nll_at(i, q.x(), q.y()) - pr.nll_at(i, q2.x(), q2.y())));
    }
  return {dist, nll};
}

TEST(ForecasterFrame, TheHeadingFrameForecastTurnsWithTheWindowAndTheWorldFramesDoesNot) {
  for (const std::string kind : {"mlp", "mixture"}) {
    const ForecasterModel heading = trained(kind, "heading");
    const ForecasterModel world = trained(kind, "world");
    for (const double a : {0.7, -2.0, kPi}) {
      const auto [dist, nll] = equivarianceError(heading, a);
      EXPECT_LT(dist, 1e-4) << kind << " " << a;
      EXPECT_LT(nll, 1e-6) << kind << " " << a;
      // The check can fail: the world frame's forecast does not turn with the window.
      EXPECT_GT(equivarianceError(world, a).first, 1e-2) << kind << " " << a;
    }
  }
}

TEST(ForecasterFrame, ModelFileRoundTripsTheFrameAndRefusesAnUnknownOne) {
  const ForecasterModel m = trained("mixture", "heading");
  EXPECT_EQ(m.header.frame, "heading");
  const fs::path p = tmp("heading.lhmpf");
  saveForecaster(m, p.string());
  const ForecasterModel r = loadForecaster(p.string());
  EXPECT_EQ(r.header.frame, "heading");
  EXPECT_TRUE(r.header.heading_frame());
  EXPECT_EQ(r.params, m.params);
  const std::string bytes = text(p);
  EXPECT_THAT(bytes, HasSubstr("\"frame\":\"heading\""));
  // A world model's file has no frame field (the bytes of the builds before it), reads as world.
  const fs::path w = tmp("world.lhmpf");
  saveForecaster(trained("mlp", "world"), w.string());
  EXPECT_EQ(text(w).find("frame"), std::string::npos);
  EXPECT_EQ(loadForecaster(w.string()).header.frame, "world");
  std::string bad = bytes;
  bad.replace(bad.find("\"heading\""), 9, "\"ego\"");
  const fs::path q = tmp("bad.lhmpf");
  write(q, bad);
  try {
    loadForecaster(q.string());
    FAIL() << "no ParseError";
  } catch (const ParseError& e) {
    EXPECT_THAT(e.what(), HasSubstr(q.string() + ": line 3: field 'frame' = 'ego'; must be one "
                                                 "of: world, heading"));
  }
  try {
    checkForecasterFrame("ego", "--frame");
    FAIL() << "no InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "--frame = 'ego'; must be one of: world, heading");
  }
  try {
    trained("mlp", "ego");
    FAIL() << "no InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "forecaster.frame = 'ego'; must be one of: world, heading");
  }
}

}  // namespace
}  // namespace lhmp::predictor
