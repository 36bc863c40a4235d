// predictor.type pool and the forecaster section of a predict config (issue 40 item 4): the keys,
// their refusals and round trip, and the pool's exact property: its rollouts are the first
// predictor's followed by the second's, each what that predictor alone gives with the generator
// seeded by the pool's first (second) draw.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "TestMaps.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/PoolPredictor.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"

namespace lhmp::predictor {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string refusal(const std::string& yaml) {
  try {
    parsePredictConfig(yaml, "x.yaml");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(PredictConfigForecaster, KeysParseRoundTripAndDefaultsStayUnwritten) {
  const PredictConfig d = parsePredictConfig("", "empty");
  EXPECT_EQ(d.type, PredictorType::kMod);
  EXPECT_EQ(d.forecaster.map_check, ForecasterMapCheck::kHash);
  EXPECT_DOUBLE_EQ(d.forecaster.pool_share, 0.5);
  EXPECT_EQ(d.forecaster.pool_point, PoolPoint::kModel);
  EXPECT_DOUBLE_EQ(d.forecaster.spread_scale, 1.0);
  // A config of the sampler writes what it wrote before these keys existed.
  EXPECT_THAT(toYaml(d), Not(HasSubstr("type:")));
  EXPECT_THAT(toYaml(d), Not(HasSubstr("forecaster:")));

  const std::string yaml =
      "predictor:\n  num_rollouts: 20\n  type: pool\nforecaster:\n  model: m/f.lhmpf\n"
      "  map_check: type\n  pool_share: 0.25\n  pool_point: rollouts\n";
  const PredictConfig c = parsePredictConfig(yaml, "c.yaml");
  EXPECT_EQ(c.type, PredictorType::kPool);
  EXPECT_EQ(c.forecaster.model, "m/f.lhmpf");
  EXPECT_EQ(c.forecaster.map_check, ForecasterMapCheck::kType);
  EXPECT_DOUBLE_EQ(c.forecaster.pool_share, 0.25);
  EXPECT_EQ(c.forecaster.pool_point, PoolPoint::kRollouts);
  EXPECT_TRUE(c.sets("predictor.type"));
  EXPECT_FALSE(c.sets("evaluation.point_prediction"));
  EXPECT_EQ(c.where("forecaster.model = 'x'; rule"), "c.yaml:5: ");
  EXPECT_EQ(c.where("evaluation.observe_points = 3; rule"), "c.yaml: ");
  const std::string out = toYaml(c);
  EXPECT_THAT(out, HasSubstr("  type: pool\n"));
  EXPECT_THAT(out, HasSubstr("forecaster:\n  model: m/f.lhmpf\n  map_check: type\n"));
  const PredictConfig back = parsePredictConfig(out, "back");
  EXPECT_EQ(back.type, c.type);
  EXPECT_EQ(back.forecaster.model, c.forecaster.model);
  EXPECT_EQ(back.forecaster.map_check, c.forecaster.map_check);
  EXPECT_DOUBLE_EQ(back.forecaster.pool_share, c.forecaster.pool_share);
  EXPECT_EQ(back.forecaster.pool_point, c.forecaster.pool_point);
  EXPECT_EQ(toYaml(back), out);
  EXPECT_THAT(out, Not(HasSubstr("spread_scale")));  // 1 is not written
  const PredictConfig t = parsePredictConfig("forecaster:\n  model: a\n  spread_scale: 0.8\n", "t");
  EXPECT_DOUBLE_EQ(t.forecaster.spread_scale, 0.8);
  EXPECT_THAT(toYaml(t), HasSubstr("  spread_scale: 0.8\n"));
  EXPECT_DOUBLE_EQ(parsePredictConfig(toYaml(t), "t2").forecaster.spread_scale, 0.8);
  EXPECT_DOUBLE_EQ(t.forecaster.spread_exponent, 0.0);
  EXPECT_THAT(toYaml(t), Not(HasSubstr("spread_exponent")));  // 0 is not written
  const PredictConfig e =
      parsePredictConfig("forecaster:\n  model: a\n  spread_exponent: 0.25\n", "e");
  EXPECT_DOUBLE_EQ(e.forecaster.spread_exponent, 0.25);
  EXPECT_DOUBLE_EQ(parsePredictConfig(toYaml(e), "e2").forecaster.spread_exponent, 0.25);
  // Every type name reads back.
  for (const auto t :
       {PredictorType::kMod, PredictorType::kCvm, PredictorType::kForecaster, PredictorType::kPool})
    EXPECT_EQ(parsePredictorType(toString(t)), t);
  // A model set with the sampler's type is written too (the key is kept).
  const PredictConfig m = parsePredictConfig("forecaster:\n  model: a.lhmpf\n", "m");
  EXPECT_THAT(toYaml(m), HasSubstr("forecaster:\n  model: a.lhmpf\n"));
  EXPECT_THAT(toYaml(m), Not(HasSubstr("type:")));
}

TEST(PredictConfigForecaster, BadValuesAreRefusedWithFileLineKeyAndRule) {
  EXPECT_THAT(refusal("predictor:\n  type: grid\n"),
              HasSubstr("x.yaml:2: predictor.type = 'grid'; must be one of mod, cvm, forecaster, "
                        "pool"));
  EXPECT_THAT(refusal("forecaster:\n  map_check: name\n"),
              HasSubstr("x.yaml:2: forecaster.map_check = 'name'; must be one of hash, type"));
  EXPECT_THAT(
      refusal("forecaster:\n  pool_point: mean\n"),
      HasSubstr("x.yaml:2: forecaster.pool_point = 'mean'; must be one of model, rollouts"));
  for (const char* share : {"0", "1", "1.5", "-0.2", ".nan"})
    EXPECT_THAT(refusal(std::string("forecaster:\n  model: f\n  pool_share: ") + share + "\n"),
                HasSubstr("x.yaml:3: forecaster.pool_share = "))
        << share;
  EXPECT_THAT(refusal("forecaster:\n  pool_share: 1\n"),
              HasSubstr("forecaster.pool_share = 1; must be in (0, 1)"));
  EXPECT_THAT(refusal("forecaster:\n  pool_share: text\n"), HasSubstr("forecaster.pool_share"));
  for (const char* scale : {"0", "-1", ".nan", ".inf", "text"})
    EXPECT_THAT(refusal(std::string("forecaster:\n  model: f\n  spread_scale: ") + scale + "\n"),
                HasSubstr("x.yaml:3: forecaster.spread_scale = "))
        << scale;
  for (const char* beta : {"1.5", "-2", ".nan", "text"})
    EXPECT_THAT(refusal(std::string("forecaster:\n  model: f\n  spread_exponent: ") + beta + "\n"),
                HasSubstr("x.yaml:3: forecaster.spread_exponent = "))
        << beta;
  EXPECT_THAT(refusal("forecaster:\n  modle: f\n"), HasSubstr("unknown key 'forecaster.modle'"));
  // A pool needs a rollout of each part: round(0.02 · 20) = 0 and round(0.98 · 20) = 20 refused.
  EXPECT_THAT(refusal("predictor:\n  type: pool\n  num_rollouts: 20\nforecaster:\n"
                      "  pool_share: 0.02\n"),
              HasSubstr("x.yaml:5: forecaster.pool_share = 0.02; round(pool_share x "
                        "predictor.num_rollouts = 20) = 0 forecaster rollouts"));
  EXPECT_THAT(refusal("predictor:\n  type: pool\n  num_rollouts: 20\nforecaster:\n"
                      "  pool_share: 0.98\n"),
              HasSubstr("= 20 forecaster rollouts; a pool needs 1 to k - 1 of them"));
  EXPECT_EQ(refusal("predictor:\n  type: pool\n  num_rollouts: 20\nforecaster:\n"
                    "  pool_share: 0.05\n"),
            "(accepted)");
  // The same share is fine for the sampler's type (no pool is built).
  EXPECT_EQ(refusal("predictor:\n  num_rollouts: 20\nforecaster:\n  pool_share: 0.02\n"),
            "(accepted)");
}

TEST(PredictConfigForecaster, ARelativeModelPathStartsAtTheConfigsDirectory) {
  const auto dir = std::filesystem::temp_directory_path() / "lhmp_pool_config";
  std::filesystem::create_directories(dir / "sub");
  std::ofstream(dir / "sub" / "P.yaml") << "forecaster:\n  model: ../m.lhmpf\n";
  std::ofstream(dir / "A.yaml") << "forecaster:\n  model: /abs/m.lhmpf\n";
  const PredictConfig c = loadPredictConfig((dir / "sub" / "P.yaml").string());
  EXPECT_EQ(c.forecasterModelPath(), (dir / "m.lhmpf").lexically_normal().string());
  EXPECT_EQ(c.forecaster.model, "../m.lhmpf");  // written back as it was given
  EXPECT_EQ(loadPredictConfig((dir / "A.yaml").string()).forecasterModelPath(), "/abs/m.lhmpf");
  // Text that is no file: relative to the working directory.
  EXPECT_EQ(parsePredictConfig("forecaster:\n  model: m.lhmpf\n", "<dict>").forecasterModelPath(),
            "m.lhmpf");
  EXPECT_EQ(PredictConfig{}.forecasterModelPath(), "");
}

// Two noisy constant velocities of different spread stand in for the forecaster and the sampler:
// the pool's property does not depend on what the parts are.
std::shared_ptr<const Predictor> noisyCvm(int k, double heading_sigma, double dt = 1.0) {
  PredictorOptions o;
  o.dt_s = dt;
  o.horizon_s = 10.0;
  o.num_rollouts = k;
  CvmOptions c;
  c.rollouts = k;
  c.heading_sigma_rad = heading_sigma;
  c.speed_sigma_mps = 0.1;
  return std::make_shared<ConstantVelocityPredictor>(o, FreeSpaceFn{}, c);
}

void expectSameRollouts(const std::vector<Rollout>& a, std::size_t from, const Prediction& b) {
  ASSERT_GE(a.size(), from + b.rollouts.size());
  for (std::size_t r = 0; r < b.rollouts.size(); ++r) {
    const auto& x = a[from + r].points;
    const auto& y = b.rollouts[r].points;
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      EXPECT_EQ(x[i].x_m, y[i].x_m);
      EXPECT_EQ(x[i].y_m, y[i].y_m);
      EXPECT_EQ(x[i].t_s, y[i].t_s);
    }
  }
}

TEST(PoolPredictor, EachPartIsWhatItsPredictorGivesAloneWithTheDrawnSeed) {
  const auto first = noisyCvm(5, 0.05);
  const auto second = noisyCvm(15, 0.8);
  const PoolPredictor pool(first, second);
  EXPECT_EQ(pool.options().num_rollouts, 20);
  EXPECT_EQ(pool.name(), "pool");
  const StartState s = testing::startState(0, 0, 1.2, 0.3);
  Rng rng(7);
  const Prediction p = pool.predictObserved(Observation{s, {}}, rng);
  ASSERT_EQ(p.rollouts.size(), 20u);
  Rng seeds(7);
  Rng r1(seeds()), r2(seeds());
  const Prediction a = first->predict(s, r1);
  const Prediction b = second->predict(s, r2);
  expectSameRollouts(p.rollouts, 0, a);
  expectSameRollouts(p.rollouts, 5, b);
  // The parts' spreads are their own: the first 5 hug the heading, the rest fan out.
  double spread_first = 0, spread_second = 0;
  for (int r = 0; r < 5; ++r)
    spread_first += std::abs(p.rollouts[r].points.back().y_m - a.rollouts[0].points.back().y_m);
  for (int r = 5; r < 20; ++r)
    spread_second += std::abs(p.rollouts[r].points.back().y_m - a.rollouts[0].points.back().y_m);
  EXPECT_LT(spread_first / 5, spread_second / 15);
  // Deterministic for a seed; another seed gives other draws.
  Rng again(7), other(8);
  const Prediction q = pool.predictObserved(Observation{s, {}}, again);
  expectSameRollouts(q.rollouts, 0, p);
  const Prediction o = pool.predictObserved(Observation{s, {}}, other);
  EXPECT_NE(o.rollouts[0].points.back().x_m, p.rollouts[0].points.back().x_m);
  // The caller's generator moved by the two seed draws only.
  Rng after(7);
  after();
  after();
  EXPECT_EQ(rng(), after());
}

TEST(PoolPredictor, ShareOfTheRolloutsAndRefusals) {
  EXPECT_EQ(poolFirstRollouts(0.5, 20), 10);
  EXPECT_EQ(poolFirstRollouts(0.25, 20), 5);
  EXPECT_EQ(poolFirstRollouts(0.75, 20), 15);
  EXPECT_EQ(poolFirstRollouts(0.33, 20), 7);
  EXPECT_THROW(PoolPredictor(nullptr, noisyCvm(3, 0.1)), InvalidArgument);
  try {
    PoolPredictor(noisyCvm(3, 0.1, 1.0), noisyCvm(3, 0.1, 0.5));
    ADD_FAILURE() << "different grids accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("a pool needs one grid"));
  }
}

}  // namespace
}  // namespace lhmp::predictor
