// Online CLiFF-map (stochastic EM; docs/classical.md): updates against hand-computed step sizes,
// the novelty test, re-wrapping μ_θ across 0/2π and keeping Σ positive definite.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>

#include "lhmp/cliff/CliffMap.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::cliff {
namespace {

constexpr std::uint64_t kSeed = 77;
// Standard error of a mean heading over 500 draws with σ = 0.1 is 0.0045; allow ~3.
constexpr double kMeanTol = 0.015;

std::vector<VelocityPoint> draw(Rng& rng, int n, double mr, double sr, double mt, double st) {
  std::normal_distribution<double> a(mr, sr), b(mt, st);
  std::vector<VelocityPoint> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(std::max(0.0, a(rng)), wrapTo2Pi(b(rng)));
  return pts;
}

double circMean(const std::vector<VelocityPoint>& p) {
  double c = 0, s = 0;
  for (const auto& v : p) {
    c += std::cos(v(1));
    s += std::sin(v(1));
  }
  return std::atan2(s, c);
}

TEST(OnlineCliff, FirstBatchIsAFullFitWithImportanceN) {
  Rng rng(kSeed);
  OnlineCliffMap::Cell cell;
  const auto b1 = draw(rng, 500, 1.0, 0.1, 1.0, 0.1);
  EXPECT_FALSE(OnlineCliffMap::updateCell(cell, b1, {}));
  ASSERT_EQ(cell.components.size(), 1u);
  EXPECT_EQ(cell.importance, 500.0);
  EXPECT_NEAR(cell.stats[0].n, 1.0, 1e-9);
  EXPECT_NEAR(cell.components[0].mean(1), 1.0, kMeanTol);
}

TEST(OnlineCliff, StochasticUpdateMovesTheMeanByGamma) {
  Rng rng(kSeed);
  OnlineCliffMap::Cell cell;
  const auto b1 = draw(rng, 500, 1.0, 0.1, 1.0, 0.1);
  const auto b2 = draw(rng, 500, 1.0, 0.1, 1.1, 0.1);  // same flow, slightly turned: not novel
  OnlineCliffMap::updateCell(cell, b1, {});
  const double m1 = cell.components[0].mean(1);
  EXPECT_FALSE(OnlineCliffMap::updateCell(cell, b2, {}));
  ASSERT_EQ(cell.components.size(), 1u);
  // s = 0.5·500 = 250, γ = 500 / 750 = 2/3; one component takes all responsibility, so μ moves
  // by γ toward the batch mean.
  const double expected = m1 + 2.0 / 3.0 * wrapToPi(circMean(b2) - m1);
  EXPECT_NEAR(cell.components[0].mean(1), expected, 2e-3);
  EXPECT_EQ(cell.importance, 750.0);
}

TEST(OnlineCliff, NovelBatchAppendsAFreshFitWithScaledWeights) {
  Rng rng(kSeed);
  OnlineCliffMap::Cell cell;
  OnlineCliffMap::updateCell(cell, draw(rng, 300, 1.0, 0.1, 0.5, 0.1), {});
  // The opposite heading has density ~0 under the first component: novel.
  EXPECT_TRUE(OnlineCliffMap::updateCell(cell, draw(rng, 300, 1.2, 0.1, 0.5 + kPi, 0.1), {}));
  ASSERT_EQ(cell.components.size(), 2u);
  // s = 150, n = 300: old weight 150/450, new 300/450.
  EXPECT_NEAR(cell.components[0].weight, 1.0 / 3.0, 1e-6);
  EXPECT_NEAR(cell.components[1].weight, 2.0 / 3.0, 1e-6);
  EXPECT_NEAR(cell.components[0].mean(1), 0.5, 0.03);
  EXPECT_NEAR(cell.components[1].mean(1), 0.5 + kPi, 0.03);
}

TEST(OnlineCliff, MeanHeadingIsRewrappedAndTheStatisticsFollow) {
  Rng rng(kSeed);
  OnlineCliffMap::Cell cell;
  const auto b1 = draw(rng, 500, 1.0, 0.1, 0.05, 0.1);
  const auto b2 = draw(rng, 500, 1.0, 0.1, -0.05, 0.1);
  const auto b3 = draw(rng, 500, 1.0, 0.1, -0.05, 0.1);
  OnlineCliffMap::updateCell(cell, b1, {});
  const double m1 = wrapToPi(cell.components[0].mean(1));
  OnlineCliffMap::updateCell(cell, b2, {});
  const double m2 = m1 + 2.0 / 3.0 * wrapToPi(circMean(b2) - m1);  // γ = 500 / 750
  EXPECT_NEAR(wrapToPi(cell.components[0].mean(1)), m2, 2e-3);
  EXPECT_GE(cell.components[0].mean(1), 0.0);
  EXPECT_LT(cell.components[0].mean(1), kTwoPi);
  // Statistics shifted with the mean: S_θ / N equals the stored mean.
  EXPECT_NEAR(cell.stats[0].s(1) / cell.stats[0].n, cell.components[0].mean(1), 1e-9);
  OnlineCliffMap::updateCell(cell, b3, {});
  const double m3 = m2 + 500.0 / 875.0 * wrapToPi(circMean(b3) - m2);  // s = 375, γ = 500/875
  EXPECT_NEAR(wrapToPi(cell.components[0].mean(1)), m3, 2e-3);
  // Heading spread stays that of the data (a missed shift would inflate σ_θ² by ~(2π)²·γ(1−γ)).
  EXPECT_LT(cell.components[0].covariance(1, 1), 0.02);
}

TEST(OnlineCliff, CovarianceStaysPositiveDefinite) {
  Rng rng(kSeed);
  OnlineCliffMap::Cell cell;
  OnlineCliffMap::updateCell(cell, draw(rng, 300, 1.0, 0.1, 1.0, 0.1), {});
  cell.importance = 1e-12;  // γ ≈ 1: the next batch replaces the statistics
  const std::vector<VelocityPoint> same(20, VelocityPoint(1.0, 1.0));
  OnlineCliffOptions o;
  EXPECT_FALSE(OnlineCliffMap::updateCell(cell, same, o));
  ASSERT_EQ(cell.components.size(), 1u);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cell.components[0].covariance);
  EXPECT_GE(es.eigenvalues()(0), o.min_eigenvalue * (1 - 1e-9));
  EXPECT_NO_THROW(Mixture(cell.components));
}

TEST(OnlineCliff, LocationsWithoutDataOnlyDecay) {
  Rng rng(kSeed);
  std::uniform_real_distribution<double> u(0.0, 2.0);
  std::normal_distribution<double> h(1.0, 0.1), sp(1.0, 0.1);
  std::vector<VelocitySample> a, b;
  for (int i = 0; i < 2000; ++i) a.push_back({0.0, i, u(rng), u(rng), sp(rng), wrapTo2Pi(h(rng))});
  for (int i = 0; i < 2000; ++i)
    b.push_back({3600.0, i, 10.0 + u(rng), u(rng), sp(rng), wrapTo2Pi(h(rng))});
  OnlineCliffMap map({});
  const auto s1 = map.update(a, nullptr, 2);
  EXPECT_GT(s1.created, 0u);
  const auto before = map.cells();
  const auto s2 = map.update(b, nullptr, 2);
  EXPECT_EQ(s2.decayed, s1.created);
  for (const auto& [k, c] : before) {
    const auto& now = map.cells().at(k);
    EXPECT_EQ(now.importance, 0.5 * c.importance);
    ASSERT_EQ(now.components.size(), c.components.size());
    EXPECT_EQ(now.components[0].mean, c.components[0].mean);
  }
}

TEST(OnlineCliff, SequenceHasOneMapPerBatchAndIsDeterministic) {
  Rng rng(kSeed);
  std::uniform_real_distribution<double> u(0.0, 3.0), ut(0.0, 3599.0);
  std::normal_distribution<double> h(1.0, 0.1), sp(1.0, 0.1);
  std::vector<VelocitySample> s;
  for (int hour = 0; hour < 3; ++hour)
    for (int i = 0; i < 1500; ++i)
      s.push_back(
          {hour * 3600.0 + ut(rng), i, u(rng), u(rng), sp(rng), wrapTo2Pi(h(rng) + 0.2 * hour)});
  SequenceOptions seq;
  seq.time_base = TimeBase::kAbsolute;
  const auto a = buildOnlineCliffSequence(s, {}, seq, 1);
  const auto b = buildOnlineCliffSequence(s, {}, seq, 2);
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    ASSERT_EQ(a[k].locations.size(), b[k].locations.size());
    for (std::size_t i = 0; i < a[k].locations.size(); ++i)
      EXPECT_EQ(a[k].locations[i].components[0].mean_heading_rad,
                b[k].locations[i].components[0].mean_heading_rad);
  }
  EXPECT_EQ(a[2].start, 7200.0);
}

}  // namespace
}  // namespace lhmp::cliff
