// Whether the forecaster reads the last position (docs/forecaster.md "position"): absolute (the
// models before the field) or none (the two inputs held at 0, the place only through the map).
// The inputs themselves; a position-free model serves the same offsets wherever the window lies
// (a translated window gives a translated forecast: draws, point, modes and exact NLL), which an
// absolute model does not; the model file's field and its refusals.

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

fs::path tmp(const std::string& name) { return testing::scratchPath("lhmp_position_", name); }

ForecasterHeader header(const std::string& position) {
  ForecasterHeader h;
  h.observe_points = 3;
  h.bounds = Bounds{-10, 10, -10, 10};
  h.position = position;
  return h;
}

Observation window(double dx = 0, double dy = 0) {
  Observation o;
  const double xy[3][2] = {{1, 2}, {1.6, 2.8}, {2.1, 3.7}};
  for (int i = 0; i < 3; ++i) o.observed.push_back({200.0 + i, xy[i][0] + dx, xy[i][1] + dy, 0, 0});
  o.start.t_s = o.observed.back().t_s;
  o.start.x_m = o.observed.back().x_m;
  o.start.y_m = o.observed.back().y_m;
  return o;
}

TEST(ForecasterPosition, NoneHoldsThePositionInputsAtZeroAndKeepsTheRest) {
  const Observation o = window();
  for (const std::string kind : {"mlp", "mixture"}) {
    const ForecasterHeader a = testing::tinyHeader(header("absolute"), kind);
    const ForecasterHeader n = testing::tinyHeader(header("none"), kind);
    ASSERT_EQ(a.input_dim(), n.input_dim()) << kind;
    std::vector<float> xa(a.input_dim()), xn(n.input_dim());
    forecasterInput(a, o.observed.data(), xa.data());
    forecasterInput(n, o.observed.data(), xn.data());
    // Absolute: 2 (x − x_min) / w − 1 = 2 · 12.1 / 20 − 1 = 0.21, 2 · 13.7 / 20 − 1 = 0.37.
    EXPECT_NEAR(xa[0], 0.21f, 1e-6) << kind;
    EXPECT_NEAR(xa[1], 0.37f, 1e-6) << kind;
    EXPECT_EQ(xn[0], 0.f) << kind;
    EXPECT_EQ(xn[1], 0.f) << kind;
    for (std::size_t i = 2; i < xa.size(); ++i) EXPECT_EQ(xa[i], xn[i]) << kind << " " << i;
  }
}

// A walker along a bend (steps (1, 0) for 4 s, then (0, 1)) and rotated copies of it, placed
// around the bounds so that an absolute model can learn something of the place.
ForecasterModel trained(const std::string& kind, const std::string& position) {
  std::vector<Trajectory> ts;
  for (int i = 0; i < 5; ++i) {
    Trajectory t;
    t.person_id = 3 + i;
    const double a = kPi / 2 * i, c = std::cos(a), s = std::sin(a);
    double x = 0, y = 0;
    for (int k = 0; k < 10; ++k) {
      t.points.push_back({10.0 + k, c * x - s * y - 4 + 2 * i, s * x + c * y + 3 - i, 1.0, a});
      (k < 4 ? x : y) += 1.0;
    }
    ts.push_back(t);
  }
  return trainForecaster(testing::tinyHeader(header(position), kind), ts, testing::tinyTraining(4));
}

TEST(ForecasterPosition, APositionFreeModelServesTheSameOffsetsWhereverTheWindowLies) {
  const Eigen::Vector2d d(5.0, -3.0);
  for (const std::string kind : {"mlp", "mixture"}) {
    for (const std::string position : {"none", "absolute"}) {
      const auto m = std::make_shared<const ForecasterModel>(trained(kind, position));
      const ForecasterPredictor f(m, nullptr, 5);
      Rng g1(4), g2(4);
      const Prediction p = f.predictObserved(window(), g1);
      const Prediction q = f.predictObserved(window(d.x(), d.y()), g2);
      ASSERT_EQ(p.rollouts.size(), q.rollouts.size());
      double worst = 0;  // the largest deviation from the translated forecast
      for (std::size_t k = 0; k < p.rollouts.size(); ++k)
        for (std::size_t i = 0; i < 4; ++i) {
          const auto &a = p.rollouts[k].points[i], &b = q.rollouts[k].points[i];
          worst = std::max(worst, std::hypot(b.x_m - a.x_m - d.x(), b.y_m - a.y_m - d.y()));
          EXPECT_EQ(a.t_s, b.t_s);
        }
      if (kind == "mixture")
        for (int i = 0; i < 4; ++i) {
          worst = std::max(worst, (q.point[i] - p.point[i] - d).norm());
          for (std::size_t k = 0; k < 2; ++k)
            worst = std::max(worst, (q.modes->means[k][i] - p.modes->means[k][i] - d).norm());
          const Eigen::Vector2d z(2.4 + 0.2 * i, 3.9 + 0.1 * i), zd = z + d;
          worst =
              std::max(worst, std::abs(q.nll_at(i, zd.x(), zd.y()) - p.nll_at(i, z.x(), z.y())));
        }
      if (position == "none")
        EXPECT_LT(worst, 1e-5) << kind;
      else  // the check can fail: an absolute model's forecast depends on the place
        EXPECT_GT(worst, 1e-3) << kind;
    }
  }
}

TEST(ForecasterPosition, ModelFileRoundTripsThePositionAndRefusesAnUnknownOne) {
  const ForecasterModel m = trained("mixture", "none");
  const fs::path p = tmp("none.lhmpf");
  saveForecaster(m, p.string());
  const ForecasterModel r = loadForecaster(p.string());
  EXPECT_FALSE(r.header.position_input());
  EXPECT_EQ(r.params, m.params);
  const std::string bytes = testing::readBytes(p);
  EXPECT_THAT(bytes, HasSubstr("\"position\":\"none\""));
  // An absolute model's file has no position field (the bytes of the builds before it).
  const fs::path a = tmp("absolute.lhmpf");
  saveForecaster(trained("mlp", "absolute"), a.string());
  EXPECT_EQ(testing::readBytes(a).find("\"position\""), std::string::npos);
  EXPECT_EQ(loadForecaster(a.string()).header.position, "absolute");
  std::string bad = bytes;
  bad.replace(bad.find("\"position\":\"none\""), 17, "\"position\":\"here\"");
  const fs::path q = tmp("bad.lhmpf");
  testing::writeBytes(q, bad);
  EXPECT_THAT(
      [&] { loadForecaster(q.string()); },
      ::testing::ThrowsMessage<ParseError>(HasSubstr(
          q.string() + ": line 3: field 'position' = 'here'; must be one of: absolute, none")));
  EXPECT_THAT([] { checkForecasterPosition("here", "--position"); },
              ::testing::ThrowsMessage<InvalidArgument>(
                  ::testing::StrEq("--position = 'here'; must be one of: absolute, none")));
  EXPECT_THAT([] { trained("mlp", "here"); },
              ::testing::ThrowsMessage<InvalidArgument>(::testing::StrEq(
                  "forecaster.position = 'here'; must be one of: absolute, none")));
}

}  // namespace
}  // namespace lhmp::predictor
