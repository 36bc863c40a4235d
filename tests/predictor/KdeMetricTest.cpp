// The standard KDE-NLL and its calibration (issue #35): the negative log-density against
// closed-form Gaussians, the singular-covariance flag, and the 50 % / 90 % highest-density regions
// against the radii of an isotropic Gaussian (the probability mass within radius r is
// 1 − exp(−r² / 2σ²), so the α region of one kernel of std σ is the disc of radius
// σ √(−2 ln(1 − α))). Also the per-horizon shares that evaluatePredictor aggregates.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"

namespace lhmp::predictor {
namespace {

TEST(KdeMetric, DefaultsAreTheStandardMetric) {
  const EvaluationOptions o;
  EXPECT_DOUBLE_EQ(o.kde_bandwidth_floor_m, 0.01);
  EXPECT_DOUBLE_EQ(o.kde_bandwidth_growth_mps, 0.0);
  EXPECT_DOUBLE_EQ(o.kde_max_nll, 20.0);
  // Every shipped config scores with the standard metric.
  for (const char* name :
       {"atc/lhmp.yaml", "atc/lhmp_cvm_noisy.yaml", "atc/lhmp_published.yaml",
        "atc/lhmp_published_code.yaml", "ethucy/lhmp.yaml", "atc/lhmp_cvm_noisy_cvmnoise.yaml"}) {
    const auto c = loadPredictConfig(std::string(LHMP_SOURCE_DIR) + "/configs/" + name);
    EXPECT_DOUBLE_EQ(c.evaluation.kde_bandwidth_floor_m, 0.01) << name;
    EXPECT_DOUBLE_EQ(c.evaluation.kde_bandwidth_growth_mps, 0.0) << name;
    EXPECT_DOUBLE_EQ(c.evaluation.kde_max_nll, 20.0) << name;
  }
  // The ATC forecast and its noisy constant-velocity baseline draw the same k.
  const auto atc = loadPredictConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/lhmp.yaml");
  const auto noisy =
      loadPredictConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/lhmp_cvm_noisy.yaml");
  EXPECT_EQ(atc.predictor.num_rollouts, noisy.cvm.rollouts);
  const auto raw =
      loadPredictConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/lhmp_cvm_noisy_cvmnoise.yaml");
  EXPECT_EQ(atc.predictor.num_rollouts, raw.cvm.rollouts);
  EXPECT_DOUBLE_EQ(raw.cvm.heading_sigma_rad, 0.6935);  // lhmp cvm-noise's as measured
  EXPECT_EQ(raw.cvm.apply(raw.predictor).start_velocity, StartVelocity::kColumns);
}

TEST(KdeMetric, OneSampleIsAGaussianOfTheFloor) {
  // One sample: Σ̂ = 0, H = f² I, NLL = log(2π f²) + d² / (2 f²); singular covariance.
  const double f = 0.5;
  const Eigen::Vector2d s(1, 2), t(1.3, 2.4);
  const double d2 = 0.09 + 0.16;
  const auto k = kdeScore({s}, t, f, 20.0);
  EXPECT_NEAR(k.nll, std::log(2 * M_PI * f * f) + d2 / (2 * f * f), 1e-12);
  EXPECT_TRUE(k.degenerate);
  EXPECT_NEAR(kdeNll({s}, t, f, 20.0), k.nll, 1e-15);
  // Far away: clipped at 20 nats (log-density −20).
  EXPECT_DOUBLE_EQ(kdeScore({s}, {50, 50}, f, 20.0).nll, 20.0);
}

TEST(KdeMetric, ScottBandwidthOfThreeSamples) {
  // Three samples, Σ̂ by hand (m − 1), H = 3^(−1/3) Σ̂ + f² I, density the mean of three Gaussians.
  const std::vector<Eigen::Vector2d> s = {{0, 0}, {2, 0}, {0, 1}};
  const double f = 0.01;
  // Mean (2/3, 1/3); Σ̂ = [[4/3, −2/3], [−2/3, 1/3]] · ... by hand:
  // dx = (−2/3, 4/3, −2/3), dy = (−1/3, −1/3, 2/3):
  // sxx = (4/9 + 16/9 + 4/9) / 2 = 4/3, syy = (1/9 + 1/9 + 4/9) / 2 = 1/3,
  // sxy = (2/9 − 4/9 − 4/9) / 2 = −1/3.
  const double c = std::pow(3.0, -1.0 / 3.0);
  const double hxx = c * 4.0 / 3.0 + f * f, hyy = c / 3.0 + f * f, hxy = -c / 3.0;
  const double det = hxx * hyy - hxy * hxy;
  const Eigen::Vector2d t(0.5, 0.5);
  double dens = 0.0;
  for (const auto& p : s) {
    const double dx = t.x() - p.x(), dy = t.y() - p.y();
    const double q = (hyy * dx * dx - 2 * hxy * dx * dy + hxx * dy * dy) / det;
    dens += std::exp(-0.5 * q) / (2 * M_PI * std::sqrt(det)) / 3.0;
  }
  const auto k = kdeScore(s, t, f, 20.0);
  EXPECT_NEAR(k.nll, -std::log(dens), 1e-12);
  EXPECT_FALSE(k.degenerate);
}

TEST(KdeMetric, CollinearAndStackedSamplesAreDegenerate) {
  EXPECT_TRUE(kdeScore({{0, 0}, {1, 1}, {2, 2}, {3, 3}}, {1, 1}, 0.01, 20.0).degenerate);
  EXPECT_TRUE(kdeScore({{4, 4}, {4, 4}, {4, 4}}, {4, 4}, 0.01, 20.0).degenerate);
  EXPECT_FALSE(kdeScore({{0, 0}, {1, 1}, {2, 2.1}, {3, 3}}, {1, 1}, 0.01, 20.0).degenerate);
  // Stacked rollouts on a standing person: finite, floored by 0.01 m, not near-infinite.
  const double nll = kdeScore({{4, 4}, {4, 4}, {4, 4}}, {4, 4}, 0.01, 20.0).nll;
  EXPECT_NEAR(nll, std::log(2 * M_PI * 1e-4), 1e-12);
}

TEST(KdeMetric, HighestDensityRegionsOfOneKernel) {
  // One kernel of std σ = f: the 50 % region is the disc of radius 1.1774 σ, the 90 % one 2.1460 σ.
  const double f = 2.0;
  const Eigen::Vector2d c(10, -5);
  const auto at = [&](double r_sigma, double angle) {
    return kdeScore({c}, c + r_sigma * f * Eigen::Vector2d(std::cos(angle), std::sin(angle)), f,
                    20.0);
  };
  for (const double a : {0.0, 0.7, 2.0, 4.0}) {
    EXPECT_TRUE(at(0.0, a).in_50);
    EXPECT_TRUE(at(1.05, a).in_50);
    EXPECT_TRUE(at(1.05, a).in_90);
    EXPECT_FALSE(at(1.30, a).in_50);
    EXPECT_TRUE(at(1.30, a).in_90);
    EXPECT_TRUE(at(2.05, a).in_90);
    EXPECT_FALSE(at(2.25, a).in_90);
    EXPECT_FALSE(at(8.0, a).in_90);
  }
}

TEST(KdeMetric, RegionsHoldTheirShareOfDrawsFromTheKde) {
  // Truths drawn from the KDE itself fall inside its α region about α of the time: draw 4000
  // truths from a fixed elongated, two-cluster KDE and count.
  std::mt19937_64 gen(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<Eigen::Vector2d> s;
  for (int i = 0; i < 20; ++i)
    s.emplace_back((i < 12 ? 0.0 : 8.0) + 2.0 * n01(gen), (i < 12 ? 0.0 : 3.0) + 0.7 * n01(gen));
  // The KDE's bandwidth by hand, to draw from it.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : s) mean += p / 20.0;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : s) cov += (p - mean) * (p - mean).transpose() / 19.0;
  const Eigen::Matrix2d h = std::pow(20.0, -1.0 / 3.0) * cov + 1e-4 * Eigen::Matrix2d::Identity();
  // Its Cholesky factor by hand.
  Eigen::Matrix2d l = Eigen::Matrix2d::Zero();
  l(0, 0) = std::sqrt(h(0, 0));
  l(1, 0) = h(1, 0) / l(0, 0);
  l(1, 1) = std::sqrt(h(1, 1) - l(1, 0) * l(1, 0));
  std::uniform_int_distribution<int> pick(0, 19);
  int in50 = 0, in90 = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d t = s[pick(gen)] + l * Eigen::Vector2d(n01(gen), n01(gen));
    const auto k = kdeScore(s, t, 0.01, 20.0);
    in50 += k.in_50;
    in90 += k.in_90;
  }
  // Binomial std at n = 4000: 0.008 (50 %), 0.005 (90 %); the grid adds a little.
  EXPECT_NEAR(in50 / static_cast<double>(n), 0.5, 0.03);
  EXPECT_NEAR(in90 / static_cast<double>(n), 0.9, 0.02);
}

TEST(KdeMetric, EvaluationReportsDegenerateAndCoverageShares) {
  // A constant-velocity predictor with one rollout per trajectory: every KDE is one kernel of the
  // floor (degenerate). Walkers at 1 m/s east; the truth of walker i ends i · 0.01 m north of the
  // predicted point after 10 s (a sideways drift), so with f = 0.02 walkers 0–2 are inside the
  // 50 % region (≤ 1.18 f = 0.0235 m), 0–4 inside the 90 % one (≤ 2.15 f = 0.043 m).
  std::vector<Trajectory> trajs;
  for (int i = 0; i < 8; ++i) {
    Trajectory tr;
    tr.person_id = i;
    for (int j = 0; j <= 13; ++j) {
      const double drift = j >= 3 ? 0.001 * i * (j - 3) : 0.0;
      tr.points.push_back({100.0 + j, 1.0 * j, 10.0 * i + drift, 1.0, 0.0});
    }
    trajs.push_back(tr);
  }
  PredictorOptions po;
  po.horizon_s = 10.0;
  EvaluationOptions eo;
  eo.horizons_s = {10.0};
  eo.kde_bandwidth_floor_m = 0.02;
  const ConstantVelocityPredictor cvm(po);
  const auto run = evaluatePredictor(cvm, trajs, eo, 1, 1);
  ASSERT_EQ(run.horizons.size(), 1u);
  EXPECT_EQ(run.horizons[0].n, 8u);
  EXPECT_DOUBLE_EQ(run.horizons[0].kde_degenerate_fraction, 1.0);
  EXPECT_DOUBLE_EQ(run.horizons[0].kde_coverage_50, 3.0 / 8.0);
  EXPECT_DOUBLE_EQ(run.horizons[0].kde_coverage_90, 5.0 / 8.0);
}

}  // namespace
}  // namespace lhmp::predictor
