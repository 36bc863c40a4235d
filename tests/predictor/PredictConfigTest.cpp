// The predictor's YAML configs: every shipped config loads and validates; unknown keys and bad
// values are errors that name the key.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/io/YamlUtil.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"

namespace lhmp::predictor {
namespace {

using ::testing::HasSubstr;

TEST(PredictConfig, AtcPoolIsTheAtcSamplerWithTheChosenPool) {
  // configs/atc/lhmp_pool.yaml: configs/atc/lhmp.yaml's sampler, evaluation and cvm sections with
  // predictor.type pool and the share and point chosen on validation persons
  // (experiments/predictor_tune_pool.py); the model is given on the command line.
  const auto pool = loadPredictConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/lhmp_pool.yaml");
  EXPECT_NO_THROW(pool.validate());
  EXPECT_EQ(pool.type, PredictorType::kPool);
  EXPECT_DOUBLE_EQ(pool.forecaster.pool_share, 0.25);
  EXPECT_EQ(pool.forecaster.pool_point, PoolPoint::kModel);
  EXPECT_TRUE(pool.forecaster.model.empty());
  auto sampler = loadPredictConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/lhmp.yaml");
  sampler.type = pool.type;
  sampler.forecaster = pool.forecaster;
  sampler.key_lines = pool.key_lines;
  EXPECT_EQ(toYaml(sampler), toYaml(pool));  // the two sampler sections stay the same
}

TEST(PredictConfig, AtcCalibratedIsTheAtcConfigWithTheTemperedForecaster) {
  // configs/atc/lhmp_calibrated.yaml: configs/atc/lhmp.yaml's sections with predictor.type
  // forecaster, the forecaster's own point forecast and the spread scale and exponent chosen on
  // validation persons (experiments/predictor_tune_spread.py); the models are given on the
  // command line.
  const auto cal =
      loadPredictConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/lhmp_calibrated.yaml");
  EXPECT_NO_THROW(cal.validate());
  EXPECT_EQ(cal.type, PredictorType::kForecaster);
  EXPECT_EQ(cal.evaluation.point_prediction, PointPrediction::kModel);
  EXPECT_DOUBLE_EQ(cal.forecaster.spread_scale, 0.35);
  EXPECT_DOUBLE_EQ(cal.forecaster.spread_exponent, 0.3);
  EXPECT_TRUE(cal.forecaster.model.empty());
  auto atc = loadPredictConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/lhmp.yaml");
  atc.type = cal.type;
  atc.forecaster = cal.forecaster;
  atc.evaluation.point_prediction = cal.evaluation.point_prediction;
  atc.key_lines = cal.key_lines;
  EXPECT_EQ(toYaml(atc), toYaml(cal));  // every other setting is lhmp.yaml's
}

TEST(PredictConfig, ShippedConfigsLoadAndValidate) {
  for (const char* name :
       {"configs/atc/lhmp.yaml", "configs/atc/lhmp_published.yaml",
        "configs/atc/lhmp_published_code.yaml", "configs/atc/lhmp_cvm_noisy.yaml",
        "configs/ethucy/lhmp.yaml", "configs/atc/lhmp_cvm_noisy_cvmnoise.yaml",
        "configs/atc/forecaster.yaml", "configs/atc/forecaster_peer.yaml"}) {
    SCOPED_TRACE(name);
    const auto cfg = loadPredictConfig(std::string(LHMP_SOURCE_DIR) + "/" + name);
    EXPECT_NO_THROW(cfg.validate());
  }
  // The two forecaster protocols differ in the window rule alone (configs/README.md).
  auto product = loadPredictConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/forecaster.yaml");
  const auto peer =
      loadPredictConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/forecaster_peer.yaml");
  EXPECT_EQ(product.evaluation.window_rule, WindowRule::kProduct);
  EXPECT_EQ(peer.evaluation.window_rule, WindowRule::kPeer);
  product.evaluation.window_rule = peer.evaluation.window_rule;
  product.key_lines = peer.key_lines;
  EXPECT_EQ(toYaml(product), toYaml(peer));
  const auto atc = loadPredictConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/lhmp.yaml");
  EXPECT_EQ(atc.evaluation.observe_points, 4);
  // The settings tuned on validation persons (docs/results/predictor.md).
  // k = 20: the noisy constant-velocity baseline's k (the same k for every compared predictor).
  EXPECT_EQ(atc.predictor.num_rollouts, 20);
  EXPECT_EQ(atc.evaluation.point_prediction, PointPrediction::kGeometricMedian);
  // The baseline's own start velocity, chosen by its validation ADE (issue #35).
  EXPECT_DOUBLE_EQ(atc.cvm.apply(atc.predictor).velocity_sigma_steps, 0.75);
  EXPECT_EQ(atc.cvm.apply(atc.predictor).start_velocity, StartVelocity::kDisplacements);
  EXPECT_EQ(atc.cvm.rollouts, 1);  // the deterministic floor
  EXPECT_EQ(atc.predictor.no_information, NoInformation::kConstantVelocity);
  EXPECT_DOUBLE_EQ(atc.evaluation.horizons_s.back(), 60.0);
  EXPECT_EQ(atc.evaluation.stopped_rollouts, StoppedRollouts::kHold);
  const auto trunc =
      loadPredictConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/lhmp_published_code.yaml");
  EXPECT_EQ(trunc.evaluation.stopped_rollouts, StoppedRollouts::kTruncate);
  EXPECT_EQ(trunc.predictor.no_information, NoInformation::kStop);
  EXPECT_EQ(trunc.evaluation.point_prediction, PointPrediction::kSampledDensity);
  EXPECT_EQ(trunc.predictor.num_rollouts, 5);
  const auto eth = loadPredictConfig(std::string(LHMP_SOURCE_DIR) + "/configs/ethucy/lhmp.yaml");
  EXPECT_EQ(eth.evaluation.observe_points, 8);
  EXPECT_DOUBLE_EQ(eth.predictor.dt_s, 0.4);
  // The second tuning round (docs/results/predictor.md): ATC and ETH/UCY values of their own, the
  // same KDE rule for the MoD predictor and the noisy floor.
  EXPECT_DOUBLE_EQ(atc.predictor.beta_ramp_s, 3.0);
  // Equal weights since issue #35 item 2 (the density weights favour the map's typical speed
  // over a rollout's own once the speeds are spread).
  EXPECT_DOUBLE_EQ(atc.evaluation.weight_temperature, 0.0);
  // Third round: the speed decay with its start-speed threshold, on ATC only; the baseline keeps
  // its constant velocity.
  EXPECT_DOUBLE_EQ(atc.predictor.speed_decay_time_s, 960.0);
  EXPECT_DOUBLE_EQ(atc.predictor.speed_decay_exponent, 16.0);
  EXPECT_DOUBLE_EQ(atc.cvm.speed_decay_time_s, 0.0);
  // Issue #35 item 2: a calibrated spread of futures (docs/predictor.md).
  EXPECT_DOUBLE_EQ(atc.predictor.start_speed_sigma_mps, 0.26);
  EXPECT_EQ(atc.predictor.start_noise_sampling, NoiseSampling::kStratified);
  EXPECT_EQ(atc.predictor.component_draw, ComponentDraw::kCurrentVelocity);
  EXPECT_DOUBLE_EQ(atc.predictor.stop_rate_per_s, 0.005);
  EXPECT_DOUBLE_EQ(atc.predictor.position_noise_m_per_sqrt_s, 0.15);
  // Second round: importance resampling of 2k candidates; the speed random walk stays off.
  EXPECT_EQ(atc.predictor.resample_factor, 2);
  EXPECT_DOUBLE_EQ(atc.predictor.resample_temperature, 0.5);
  EXPECT_DOUBLE_EQ(atc.predictor.speed_noise_mps_per_sqrt_s, 0.0);
  // Every other shipped config leaves the new keys off.
  for (const char* name :
       {"configs/atc/lhmp_published.yaml", "configs/atc/lhmp_published_code.yaml",
        "configs/atc/lhmp_cvm_noisy.yaml", "configs/ethucy/lhmp.yaml"}) {
    const auto c = loadPredictConfig(std::string(LHMP_SOURCE_DIR) + "/" + name);
    EXPECT_EQ(c.predictor.start_noise_sampling, NoiseSampling::kRandom) << name;
    EXPECT_DOUBLE_EQ(c.predictor.stop_rate_per_s, 0.0) << name;
    EXPECT_DOUBLE_EQ(c.predictor.position_noise_m_per_sqrt_s, 0.0) << name;
    EXPECT_DOUBLE_EQ(c.predictor.heading_noise_rad_per_sqrt_s, 0.0) << name;
    EXPECT_EQ(c.predictor.resample_factor, 1) << name;
    EXPECT_DOUBLE_EQ(c.predictor.speed_noise_mps_per_sqrt_s, 0.0) << name;
    EXPECT_NE(c.predictor.component_draw, ComponentDraw::kPersistent) << name;
  }
  const auto noisy =
      loadPredictConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/lhmp_cvm_noisy.yaml");
  EXPECT_DOUBLE_EQ(noisy.evaluation.kde_bandwidth_growth_mps,
                   atc.evaluation.kde_bandwidth_growth_mps);
  EXPECT_DOUBLE_EQ(noisy.evaluation.kde_bandwidth_floor_m, atc.evaluation.kde_bandwidth_floor_m);
  EXPECT_EQ(eth.evaluation.point_prediction, PointPrediction::kGeometricMedian);
  EXPECT_DOUBLE_EQ(eth.cvm.apply(eth.predictor).velocity_sigma_steps, 0.5);
  // Fourth round on ETH/UCY (every-window validation too): no relaxation toward the map's speeds,
  // a plain 30 s decay; the shipped protocol still predicts once per person.
  EXPECT_DOUBLE_EQ(eth.predictor.speed_relaxation_time_s, 0.0);
  EXPECT_DOUBLE_EQ(eth.predictor.speed_decay_time_s, 30.0);
  EXPECT_DOUBLE_EQ(eth.predictor.speed_decay_exponent, 0.0);
  EXPECT_DOUBLE_EQ(eth.evaluation.start_stride_s, 0.0);
}

TEST(PredictConfig, EmptyTextGivesTheDefaults) {
  const auto cfg = parsePredictConfig("", "empty.yaml");
  EXPECT_EQ(cfg.predictor.num_rollouts, PredictorOptions{}.num_rollouts);
  EXPECT_EQ(cfg.evaluation.horizons_s, EvaluationOptions{}.horizons_s);
}

TEST(PredictConfig, UnknownKeyIsAnErrorNamingIt) {
  try {
    parsePredictConfig("predictor:\n  dt_s: 1.0\n  rollouts: 5\n", "x.yaml");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_THAT(e.what(), HasSubstr("x.yaml:3"));
    EXPECT_THAT(e.what(), HasSubstr("predictor.rollouts"));
  }
  EXPECT_THROW(parsePredictConfig("predictorr: {}\n", "x.yaml"), ParseError);
  EXPECT_THAT(
      [] {
        try {
          parsePredictConfig("cvm:\n  rollouts: 2\n  noise: 1\n", "x.yaml");
        } catch (const ParseError& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("x.yaml:3: unknown key 'cvm.noise'; known keys: heading_sigma_rad, "
                "speed_sigma_mps, rollouts, velocity_sigma_steps"));
}

TEST(PredictConfig, BadValuesNameKeyAndRule) {
  try {
    parsePredictConfig("predictor:\n  dt_s: -0.1\n", "x.yaml");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("x.yaml:2: predictor.dt_s = -0.1; must be finite and > 0"));
  }
  try {
    parsePredictConfig("predictor:\n  num_rollouts: five\n", "x.yaml");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_THAT(e.what(), HasSubstr("x.yaml:2"));
    EXPECT_THAT(e.what(), HasSubstr("num_rollouts"));
  }
  EXPECT_THROW(parsePredictConfig("predictor:\n  no_information: halt\n", "x.yaml"),
               InvalidArgument);
  try {
    parsePredictConfig("evaluation:\n  horizons_s: [10, 90]\n", "x.yaml");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("evaluation.horizons_s[1] = 90; must be <= "
                                    "predictor.horizon_s = 60"));
  }
  try {
    parsePredictConfig("evaluation:\n  observe_points: 4\n  stopped_rollouts: drop\n", "x.yaml");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("x.yaml:3"));
    EXPECT_THAT(e.what(), HasSubstr("evaluation.stopped_rollouts = 'drop'"));
    EXPECT_THAT(e.what(), HasSubstr("hold, truncate"));
  }
  EXPECT_THROW(parsePredictConfig("predictor: [1, 2\n", "x.yaml"), ParseError);
  EXPECT_THROW(loadPredictConfig("/nonexistent/lhmp.yaml"), IoError);
}

TEST(PredictConfig, EffectiveYamlReadsBack) {
  PredictConfig c;
  c.predictor.dt_s = 0.4;
  c.predictor.horizon_s = 12.0;
  c.predictor.beta = 0.3;
  c.predictor.no_information = NoInformation::kConstantVelocity;
  c.predictor.location_choice = LocationChoice::kLargestMotionRatio;
  c.predictor.sqrt_radius = true;
  c.evaluation.observe_points = 8;
  c.evaluation.horizons_s = {4.8, 12.0};
  c.evaluation.horizon_tolerance_s = 0.01;
  c.evaluation.stopped_rollouts = StoppedRollouts::kTruncate;
  const auto back = parsePredictConfig(toYaml(c), "round-trip");
  EXPECT_EQ(toYaml(back), toYaml(c));
  EXPECT_DOUBLE_EQ(back.predictor.beta, 0.3);
  EXPECT_EQ(back.predictor.location_choice, LocationChoice::kLargestMotionRatio);
  EXPECT_EQ(back.evaluation.horizons_s, c.evaluation.horizons_s);
  EXPECT_EQ(back.evaluation.stopped_rollouts, StoppedRollouts::kTruncate);
  c.predictor.location_choice = LocationChoice::kPooled;
  c.predictor.sqrt_radius = false;
  const auto pooled = parsePredictConfig(toYaml(c), "round-trip");
  EXPECT_EQ(pooled.predictor.location_choice, LocationChoice::kPooled);
  EXPECT_EQ(toYaml(pooled), toYaml(c));
}

// The field lists carry the same rules as the structs' validate(): a refused value gets the
// same message from both (the readers' docs and the checks cannot drift apart).
TEST(PredictConfig, FieldRulesAgreeWithValidate) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"predictor:\n  dt_s: 0\n", "predictor.dt_s = 0; must be finite and > 0"},
      {"predictor:\n  num_rollouts: 0\n", "predictor.num_rollouts = 0; must be in [1, 100000]"},
      {"predictor:\n  beta: -1\n", "predictor.beta = -1; must be finite and >= 0"},
      {"predictor:\n  max_occupancy_redraws: -2\n",
       "predictor.max_occupancy_redraws = -2; must be in [0, 10000]"},
      {"evaluation:\n  idle_min_distance_m: -1\n",
       "evaluation.idle_min_distance_m = -1; must be finite and >= 0"},
      {"evaluation:\n  idle_window_points: -1\n",
       "evaluation.idle_window_points = -1; must be >= 0 (0: off)"},
      {"evaluation:\n  kde_max_nll: 0\n", "evaluation.kde_max_nll = 0; must be finite and > 0"},
      {"cvm:\n  rollouts: 0\n", "cvm.rollouts = 0; must be in [1, 100000]"},
      {"cvm:\n  velocity_sigma_steps: -1\n",
       "cvm.velocity_sigma_steps = -1; must be finite and >= 0 (0: "
       "predictor.velocity_sigma_steps)"},
  };
  for (const auto& [yaml, message] : bad) {
    SCOPED_TRACE(yaml);
    std::string from_validate, from_fields;
    try {
      parsePredictConfig(yaml, "x.yaml");
    } catch (const InvalidArgument& e) {
      from_validate = e.what();
    }
    PredictConfig raw;
    PredictConfig::fields().read(io::loadYamlString(yaml, "x.yaml"), "x.yaml", raw);
    try {
      PredictConfig::fields().check(raw);
    } catch (const InvalidArgument& e) {
      from_fields = e.what();
    }
    EXPECT_THAT(from_validate, HasSubstr("x.yaml:2: " + message));
    EXPECT_THAT(from_fields, HasSubstr(message));
  }
}

}  // namespace
}  // namespace lhmp::predictor
