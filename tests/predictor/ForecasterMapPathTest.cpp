// The mixture forecaster's map path (issue 40, docs/forecaster.md "map path"): map_path cv (the
// constant-velocity line, the models before the field) and flow (the path the map's own flow
// leads to, with the path point's offset): hand-computed paths on analytic flow fields, cv's
// features against the implementation before the field, the model file's field and its
// refusals, and a tiny flow training served by the predictor.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <numeric>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "TestFiles.hpp"
#include "TestMaps.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/nn/Mlp.hpp"
#include "lhmp/predictor/Forecaster.hpp"

namespace lhmp::predictor {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

fs::path tmp(const std::string& name) { return testing::scratchPath("lhmp_mappath_", name); }

std::string text(const fs::path& p) { return testing::readBytes(p); }

// A map that records where and when it was asked.
struct Query {
  double x, y, t;
};
std::shared_ptr<const MapOfDynamics> recording(
    std::vector<Query>& log, std::function<std::optional<Mixture>(double, double, double)> fn) {
  return std::make_shared<lhmp::test::FunctionMap>([&log, fn](double x, double y, double t) {
    log.push_back({x, y, t});
    return fn(x, y, t);
  });
}

ForecasterHeader flowHeader(std::vector<double> times, double dt = 1.0) {
  ForecasterHeader h;
  h.kind = "mixture";
  h.modes = 2;
  h.observe_points = 2;
  h.dt_s = dt;
  h.map_times_s = std::move(times);
  h.map_path = "flow";
  return h;
}

// Two observed points: the last at (x, y) and time t, the velocity (vx, vy) over dt.
std::vector<TrajectoryPoint> walking(double x, double y, double vx, double vy, double t = 100.0,
                                     double dt = 1.0) {
  return {{t - dt, x - vx * dt, y - vy * dt, 0, 0}, {t, x, y, 0, 0}};
}

Mixture components(std::vector<std::pair<double, double>> speed_heading,
                   std::vector<double> weights) {
  std::vector<MixtureComponent> cs;
  for (std::size_t i = 0; i < speed_heading.size(); ++i) {
    MixtureComponent c;
    c.weight = weights[i];
    c.mean = Eigen::Vector2d(speed_heading[i].first, speed_heading[i].second);
    c.covariance = Eigen::Matrix2d::Identity() * 0.01;
    cs.push_back(c);
  }
  return Mixture(cs);
}

TEST(ForecasterMapPath, InputWidthIsElevenPerMapTimeForFlowAndNineForCv) {
  ForecasterHeader h = flowHeader({0, 5, 10, 20, 40});
  h.observe_points = 4;
  EXPECT_EQ(h.map_features_per_point(), 11);
  EXPECT_EQ(h.input_dim(), 2 + 2 * 3 + 2 + 5 * 11);
  h.map_path = "cv";
  EXPECT_EQ(h.map_features_per_point(), 9);
  EXPECT_EQ(h.input_dim(), 2 + 2 * 3 + 2 + 5 * 9);
  EXPECT_EQ(ForecasterHeader().map_path, "cv");  // the default
}

TEST(ForecasterMapPath, UniformFlowTurnsAWalkerOntoTheFlowAtTheFirstStep) {
  // Flow 1 m/s heading +y everywhere; the person walks +x at 1 m/s, last seen at (3, 4), t = 100.
  std::vector<Query> log;
  const auto map = recording(log, [](double, double, double) -> std::optional<Mixture> {
    return lhmp::test::narrow(1.0, kPi / 2);
  });
  const ForecasterHeader h = flowHeader({0, 5, 10});
  const auto obs = walking(3, 4, 1, 0);
  std::vector<float> f(3 * kFlowMapFeatures, 7.f);
  mapFeatures(h, map.get(), obs.data(), f.data());
  // The path: 10 steps (ceil(10 / 1)); step j asked at (p_{j−1}, 100 + j): p_0 = (3, 4), then
  // every step on +y: p_j = (3, 4 + j). Then one query per map time at (p(τ), 100 + τ).
  ASSERT_EQ(log.size(), 10u + 3u);
  for (int j = 1; j <= 10; ++j) {
    EXPECT_NEAR(log[j - 1].x, 3.0, 1e-12) << j;
    EXPECT_NEAR(log[j - 1].y, 4.0 + (j - 1), 1e-12) << j;
    EXPECT_DOUBLE_EQ(log[j - 1].t, 100.0 + j) << j;
  }
  const double taus[] = {0, 5, 10};
  for (int p = 0; p < 3; ++p) {
    EXPECT_NEAR(log[10 + p].x, 3.0, 1e-12);
    EXPECT_NEAR(log[10 + p].y, 4.0 + taus[p], 1e-12);
    EXPECT_DOUBLE_EQ(log[10 + p].t, 100.0 + taus[p]);
    const float* g = f.data() + p * kFlowMapFeatures;
    EXPECT_EQ(g[0], 1.f);          // answered
    EXPECT_NEAR(g[1], 0.0, 1e-6);  // mean velocity (0, 1)
    EXPECT_NEAR(g[2], 1.0, 1e-6);
    EXPECT_NEAR(g[3], 1.0, 1e-6);  // the one component: weight 1, velocity (0, 1)
    EXPECT_NEAR(g[5], 1.0, 1e-6);
    EXPECT_EQ(g[6], 0.f);               // no second component
    EXPECT_NEAR(g[9], 0.0, 1e-6) << p;  // offset p(τ) − p₀ = (0, τ)
    EXPECT_NEAR(g[10], taus[p], 1e-6) << p;
  }
  EXPECT_EQ(f[9], 0.f);  // τ = 0: p₀ itself
  EXPECT_EQ(f[10], 0.f);
  // The τ = 0 point's nine numbers are cv's (both ask at p₀, t₀).
  ForecasterHeader cv = h;
  cv.map_path = "cv";
  std::vector<float> c(3 * kMapFeatures);
  mapFeatures(cv, map.get(), obs.data(), c.data());
  for (int i = 0; i < kMapFeatures; ++i) EXPECT_EQ(f[i], c[i]) << i;
  // cv at τ = 10 asks on the +x line instead: (13, 4).
  EXPECT_NEAR(log.back().x, 13.0, 1e-12);
  EXPECT_NEAR(log.back().y, 4.0, 1e-12);
}

TEST(ForecasterMapPath, TheComponentNearestTheCurrentVelocityIsTaken) {
  // Two components everywhere: +y (heavier) and −x, both 1 m/s.
  std::vector<Query> log;
  const auto map = recording(log, [](double, double, double) -> std::optional<Mixture> {
    return components({{1.0, kPi / 2}, {1.0, kPi}}, {0.7, 0.3});
  });
  const ForecasterHeader h = flowHeader({5});
  std::vector<float> f(kFlowMapFeatures);
  // Walking −x at 1 m/s: −x is nearest (distance 0 against √2), kept: p(5) = p₀ + (−5, 0).
  mapFeatures(h, map.get(), walking(0, 0, -1, 0).data(), f.data());
  EXPECT_NEAR(f[9], -5.0, 1e-6);
  EXPECT_NEAR(f[10], 0.0, 1e-6);
  // Walking +x at 1 m/s: +y (√2) is nearer than −x (2); the walker turns onto +y and stays.
  mapFeatures(h, map.get(), walking(0, 0, 1, 0).data(), f.data());
  EXPECT_NEAR(f[9], 0.0, 1e-6);
  EXPECT_NEAR(f[10], 5.0, 1e-6);
  // Walking (−0.6, 0.5): to −x |(0.4, −0.5)|² = 0.41, to +y |(−0.6, −0.5)|² = 0.61: −x.
  mapFeatures(h, map.get(), walking(0, 0, -0.6, 0.5).data(), f.data());
  EXPECT_NEAR(f[9], -5.0, 1e-6);
  EXPECT_NEAR(f[10], 0.0, 1e-6);
  // The nine numbers at the path point are the map's answer (heaviest first, +y).
  EXPECT_EQ(f[0], 1.f);
  EXPECT_NEAR(f[1], 0.7 * 0.0 + 0.3 * -1.0, 1e-6);
  EXPECT_NEAR(f[2], 0.7, 1e-6);
  EXPECT_NEAR(f[3], 0.7, 1e-6);
  EXPECT_NEAR(f[6], 0.3, 1e-6);
  EXPECT_NEAR(f[7], -1.0, 1e-6);
}

TEST(ForecasterMapPath, WhereTheMapHasNoAnswerThePathContinuesAtTheCurrentVelocity) {
  // +y at 1 m/s only near the start (y < 0.5); nothing elsewhere.
  std::vector<Query> log;
  const auto map = recording(log, [](double, double y, double) -> std::optional<Mixture> {
    if (y >= 0.5) return std::nullopt;
    return lhmp::test::narrow(1.0, kPi / 2);
  });
  const ForecasterHeader h = flowHeader({0, 5});
  std::vector<float> f(2 * kFlowMapFeatures, 7.f);
  // Walking +x at 2 m/s: step 1 at (0, 0) turns it onto (0, 1); from (0, 1) on no answer: kept.
  mapFeatures(h, map.get(), walking(0, 0, 2, 0).data(), f.data());
  const float* g = f.data() + kFlowMapFeatures;
  EXPECT_EQ(g[0], 0.f);  // no answer at (0, 5): the nine numbers are zero ...
  for (int i = 1; i < kMapFeatures; ++i) EXPECT_EQ(g[i], 0.f) << i;
  EXPECT_NEAR(g[9], 0.0, 1e-6);  // ... the offset is the path's
  EXPECT_NEAR(g[10], 5.0, 1e-6);
  EXPECT_EQ(f[0], 1.f);  // τ = 0 is answered
  // A map without any answer: the path is the constant-velocity line, p(τ) = p₀ + v τ.
  const auto none = testing::noInformation();
  mapFeatures(h, none.get(), walking(1, 2, 0.5, -1.5).data(), f.data());
  for (int i = 0; i < kMapFeatures; ++i) EXPECT_EQ(g[i], 0.f) << i;
  EXPECT_NEAR(g[9], 2.5, 1e-6);
  EXPECT_NEAR(g[10], -7.5, 1e-6);
}

TEST(ForecasterMapPath, PathPointsBetweenGridStepsAreInterpolatedLinearly) {
  // Δt = 2 s. Near the start (x, y < 0.5): +y at 1 m/s; where y > 1.5: +x at 1 m/s.
  std::vector<Query> log;
  const auto map = recording(log, [](double x, double y, double) -> std::optional<Mixture> {
    if (x < 0.5 && y < 0.5) return lhmp::test::narrow(1.0, kPi / 2);
    if (y > 1.5) return lhmp::test::narrow(1.0, 0.0);
    return std::nullopt;
  });
  const ForecasterHeader h = flowHeader({3, 5}, 2.0);
  // Walking +x at 1 m/s from (0, 0): step 1 (t + 2) at (0, 0) → +y, p_1 = (0, 2); step 2 (t + 4)
  // at (0, 2) → +x, p_2 = (2, 2); step 3 (t + 6; ceil(5 / 2) = 3) at (2, 2) → +x, p_3 = (4, 2).
  std::vector<float> f(2 * kFlowMapFeatures);
  mapFeatures(h, map.get(), walking(0, 0, 1, 0, 100.0, 2.0).data(), f.data());
  ASSERT_EQ(log.size(), 3u + 2u);
  EXPECT_DOUBLE_EQ(log[0].t, 102.0);
  EXPECT_DOUBLE_EQ(log[1].t, 104.0);
  EXPECT_DOUBLE_EQ(log[2].t, 106.0);
  EXPECT_NEAR(log[2].x, 2.0, 1e-12);
  EXPECT_NEAR(log[2].y, 2.0, 1e-12);
  // τ = 3: halfway between p_1 and p_2, (1, 2), asked at t + 3; τ = 5: halfway p_2 → p_3, (3, 2).
  EXPECT_NEAR(log[3].x, 1.0, 1e-12);
  EXPECT_NEAR(log[3].y, 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(log[3].t, 103.0);
  EXPECT_NEAR(f[9], 1.0, 1e-6);
  EXPECT_NEAR(f[10], 2.0, 1e-6);
  EXPECT_EQ(f[0], 1.f);
  EXPECT_NEAR(f[1], 1.0, 1e-6);  // +x there
  EXPECT_NEAR(f[kFlowMapFeatures + 9], 3.0, 1e-6);
  EXPECT_NEAR(f[kFlowMapFeatures + 10], 2.0, 1e-6);
}

TEST(ForecasterMapPath, ZeroMapAndNullMapGiveZeros) {
  ForecasterHeader h = flowHeader({0, 5, 10});
  const auto map = testing::uniformFlow(1.0, kPi / 2);
  const auto obs = walking(3, 4, 1, 0);
  std::vector<float> f(3 * kFlowMapFeatures, 7.f);
  mapFeatures(h, nullptr, obs.data(), f.data());
  for (const float v : f) EXPECT_EQ(v, 0.f);
  std::fill(f.begin(), f.end(), 7.f);
  h.map_zero = true;
  mapFeatures(h, map.get(), obs.data(), f.data());
  for (const float v : f) EXPECT_EQ(v, 0.f);
}

// ---- cv: the features of the builds before map_path ----

// mapFeatures as it was before map_path (commit 06af591), verbatim but for the name.
void mapFeaturesBefore(const ForecasterHeader& h, const MapOfDynamics* map,
                       const TrajectoryPoint* obs, float* out) {
  const int P = static_cast<int>(h.map_times_s.size());
  std::fill(out, out + P * kMapFeatures, 0.f);
  if (!map || h.map_zero) return;
  const int m = h.observe_points;
  const TrajectoryPoint& a = obs[m - 2];
  const TrajectoryPoint& b = obs[m - 1];
  const double dt = b.t_s - a.t_s;
  const double vx = dt > 0 ? (b.x_m - a.x_m) / dt : 0.0, vy = dt > 0 ? (b.y_m - a.y_m) / dt : 0.0;
  for (int p = 0; p < P; ++p) {
    const double tau = h.map_times_s[p];
    const auto mix = map->query(b.x_m + vx * tau, b.y_m + vy * tau, b.t_s + tau);
    if (!mix) continue;
    float* f = out + p * kMapFeatures;
    f[0] = 1.f;
    std::vector<std::size_t> order(mix->components().size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
      return mix->components()[i].weight > mix->components()[j].weight;
    });
    double mx = 0, my = 0;
    for (const auto& c : mix->components()) {
      mx += c.weight * c.mean(0) * std::cos(c.mean(1));
      my += c.weight * c.mean(0) * std::sin(c.mean(1));
    }
    f[1] = static_cast<float>(mx);
    f[2] = static_cast<float>(my);
    for (std::size_t r = 0; r < 2 && r < order.size(); ++r) {
      const auto& c = mix->components()[order[r]];
      f[3 + 3 * r] = static_cast<float>(c.weight);
      f[4 + 3 * r] = static_cast<float>(c.mean(0) * std::cos(c.mean(1)));
      f[5 + 3 * r] = static_cast<float>(c.mean(0) * std::sin(c.mean(1)));
    }
  }
}

TEST(ForecasterMapPath, CvFeaturesAreByteForByteTheOnesBeforeTheField) {
  // A map whose answer varies in space and time (one to three components, none where x > 8).
  const auto map = std::make_shared<lhmp::test::FunctionMap>(
      [](double x, double y, double t) -> std::optional<Mixture> {
        if (x > 8) return std::nullopt;
        const int n = 1 + static_cast<int>(std::fabs(std::floor(x + y))) % 3;
        std::vector<std::pair<double, double>> sh;
        std::vector<double> w;
        for (int i = 0; i < n; ++i) {
          sh.push_back({0.5 + 0.3 * i + 0.01 * std::sin(t), 0.7 * i + 0.1 * x - 0.05 * y});
          w.push_back(1.0 / n + (i == 0 ? 0.01 : -0.01 / std::max(1, n - 1)));
        }
        return components(sh, w);
      });
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-6, 6);
  ForecasterHeader h;
  h.kind = "mixture";
  h.modes = 3;
  h.observe_points = 4;
  h.map_times_s = {0, 0.5, 5, 10, 20, 40};
  EXPECT_EQ(h.map_path, "cv");
  for (int w = 0; w < 50; ++w) {
    std::vector<TrajectoryPoint> obs(4);
    const double vx = u(rng) / 5, vy = u(rng) / 5, x = u(rng), y = u(rng);
    for (int k = 0; k < 4; ++k) obs[k] = {50.0 + k, x + vx * k, y + vy * k, 0, 0};
    std::vector<float> now(h.map_times_s.size() * kMapFeatures, 3.f),
        before(h.map_times_s.size() * kMapFeatures, 5.f);
    mapFeatures(h, map.get(), obs.data(), now.data());
    mapFeaturesBefore(h, map.get(), obs.data(), before.data());
    ASSERT_EQ(std::memcmp(now.data(), before.data(), now.size() * sizeof(float)), 0) << w;
  }
}

// ---- The model file and training ----

std::shared_ptr<ForecasterModel> tinyModel(const std::string& map_path) {
  auto m = std::make_shared<ForecasterModel>();
  ForecasterHeader& h = m->header;
  h.kind = "mixture";
  h.modes = 2;
  h.horizon_steps = 3;
  h.observe_points = 4;
  h.map_times_s = {0.0, 2.0};
  h.map_type = "test-function";
  h.map_hash = "0123456789abcdef";
  h.map_path = map_path;
  h.bounds = Bounds{-10, 10, -10, 10};
  h.widths = {h.input_dim(), 4, h.output_dim()};
  const nn::Mlp<float> net(h.widths);
  m->params.resize(net.numParams());
  for (std::size_t j = 0; j < m->params.size(); ++j)
    m->params[j] = 0.01f * static_cast<float>(static_cast<int>(j % 17) - 8);
  return m;
}

void write(const fs::path& p, const std::string& bytes) { testing::writeBytes(p, bytes); }

TEST(ForecasterMapPath, ModelFileRoundTripsFlowAndRefusesAnUnknownPath) {
  const auto m = tinyModel("flow");
  const fs::path p = tmp("flow.lhmpf");
  saveForecaster(*m, p.string());
  const ForecasterModel r = loadForecaster(p.string());
  EXPECT_EQ(r.header.map_path, "flow");
  EXPECT_TRUE(r.header.flow_path());
  EXPECT_EQ(r.header.widths, m->header.widths);
  EXPECT_EQ(r.header.widths.front(), 2 + 6 + 2 + 2 * 11);
  EXPECT_EQ(r.params, m->params);
  const std::string bytes = text(p);
  EXPECT_THAT(bytes, HasSubstr("\"map_path\":\"flow\""));
  // A cv model's file has no map_path field (the bytes of the builds before it) and reads as cv.
  const fs::path c = tmp("cv.lhmpf");
  saveForecaster(*tinyModel("cv"), c.string());
  EXPECT_EQ(text(c).find("map_path"), std::string::npos);
  EXPECT_EQ(loadForecaster(c.string()).header.map_path, "cv");
  // Another name: refused with the file, the line and the field.
  std::string bad = bytes;
  bad.replace(bad.find("\"flow\""), 6, "\"wind\"");
  const fs::path q = tmp("bad.lhmpf");
  write(q, bad);
  try {
    loadForecaster(q.string());
    FAIL() << "no ParseError";
  } catch (const ParseError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr(q.string() + ": line 3: field 'map_path' = 'wind'; must be one of: "
                                       "cv, flow"));
  }
  // The field as cv: the widths (11 per map time) no longer fit the input (9 per map time).
  std::string cv = bytes;
  cv.replace(cv.find("\"flow\""), 6, "\"cv\"");
  const fs::path g = tmp("cvwidths.lhmpf");
  write(g, cv);
  try {
    loadForecaster(g.string());
    FAIL() << "no ParseError";
  } catch (const ParseError& e) {
    EXPECT_THAT(e.what(), HasSubstr("field 'widths' must start with the input width 28"));
  }
  // The wrong type.
  std::string num = bytes;
  num.replace(num.find("\"flow\""), 6, "17");
  write(q, num);
  EXPECT_THROW(loadForecaster(q.string()), ParseError);
  // The command-line / config name.
  EXPECT_NO_THROW(checkMapPath("cv", "--map-path"));
  EXPECT_NO_THROW(checkMapPath("flow", "--map-path"));
  try {
    checkMapPath("straight", "--map-path");
    FAIL() << "no InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "--map-path = 'straight'; must be one of: cv, flow");
  }
}

// Walkers along +x at 1 m/s, their rows 1 m apart; the map's flow turns them onto +y.
std::vector<Trajectory> walkers() {
  std::vector<Trajectory> ts;
  for (int i = 0; i < 6; ++i) {
    Trajectory t;
    t.person_id = i;
    for (int k = 0; k < 20; ++k) t.points.push_back({100.0 + k, -5.0 + k * 0.5, i - 3.0, 0.5, 0});
    ts.push_back(t);
  }
  return ts;
}

TEST(ForecasterMapPath, AFlowModelTrainsServesAndRefusesItsPathOnTheMlp) {
  ForecasterHeader h;
  h.kind = "mixture";
  h.modes = 2;
  h.horizon_steps = 4;
  h.observe_points = 3;
  h.map_times_s = {0, 2, 4};
  h.bounds = Bounds{-10, 10, -10, 10};
  h.map_path = "flow";
  h.point_head = true;
  ForecasterTraining t;
  t.hidden_width = 8;
  t.epochs = 2;
  t.batch_size = 16;
  t.threads = 1;
  ForecasterMaps maps;
  maps.map = testing::uniformFlow(1.0, kPi / 2);
  const ForecasterModel m = trainForecaster(h, walkers(), t, {}, {}, &maps);
  EXPECT_EQ(m.header.map_path, "flow");
  EXPECT_EQ(m.header.widths.front(), 2 + 4 + 2 + 3 * 11);
  const fs::path p = tmp("trained_flow.lhmpf");
  saveForecaster(m, p.string());
  const auto loaded = std::make_shared<const ForecasterModel>(loadForecaster(p.string()));
  EXPECT_EQ(loaded->params, m.params);
  // Served: the same prediction from the trained and the loaded model.
  Observation o;
  for (int k = 0; k < 3; ++k) o.observed.push_back({200.0 + k, 0.5 * k, 0.0, 0.5, 0});
  o.start.t_s = o.observed.back().t_s;
  o.start.x_m = o.observed.back().x_m;
  ForecasterPredictor a(std::make_shared<const ForecasterModel>(m), maps.map, 5);
  ForecasterPredictor b(loaded, maps.map, 5);
  Rng ra(3), rb(3);
  const Prediction pa = a.predictObserved(o, ra), pb = b.predictObserved(o, rb);
  ASSERT_EQ(pa.rollouts.size(), pb.rollouts.size());
  for (std::size_t r = 0; r < pa.rollouts.size(); ++r)
    for (std::size_t i = 0; i < pa.rollouts[r].points.size(); ++i) {
      EXPECT_EQ(pa.rollouts[r].points[i].x_m, pb.rollouts[r].points[i].x_m);
      EXPECT_EQ(pa.rollouts[r].points[i].y_m, pb.rollouts[r].points[i].y_m);
    }
  // Another model than cv's with the same settings.
  h.map_path = "cv";
  const ForecasterModel cv = trainForecaster(h, walkers(), t, {}, {}, &maps);
  EXPECT_NE(cv.header.widths.front(), m.header.widths.front());
  // Refusals.
  h.map_path = "wind";
  try {
    trainForecaster(h, walkers(), t, {}, {}, &maps);
    FAIL() << "no InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "forecaster.map_path = 'wind'; must be one of: cv, flow");
  }
  ForecasterHeader mlp;
  mlp.horizon_steps = 4;
  mlp.observe_points = 3;
  mlp.bounds = h.bounds;
  mlp.map_path = "flow";
  EXPECT_THROW(trainForecaster(mlp, walkers(), t), InvalidArgument);
}

}  // namespace
}  // namespace lhmp::predictor
