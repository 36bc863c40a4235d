// The NLL protocol and the paired t-test against hand-computed values.

#include <gtest/gtest.h>

#include <cmath>

#include "lhmp/eval/Nll.hpp"
#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::eval {
namespace {

TEST(PairedComparison, MatchesHandComputedTTest) {
  // d = baseline − ours = [1, 2, 3, 4, 6]: mean 3.2, sd (ddof 1) √3.7, se √3.7/√5, t = 3.71992,
  // df 4; t_{0.975,4} = 2.776445105 (tables); one-sided p = ∫_t^∞ t-pdf(4) = 0.0102379368
  // (numerical quadrature).
  const auto c = comparePaired({0, 0, 0, 0, 0}, {1, 2, 3, 4, 6});
  EXPECT_EQ(c.n, 5u);
  EXPECT_NEAR(c.diff_mean, 3.2, 1e-12);
  EXPECT_NEAR(c.diff_std, std::sqrt(3.7), 1e-12);
  const double se = std::sqrt(3.7) / std::sqrt(5.0);
  EXPECT_NEAR(c.ci95_low, 3.2 - 2.776445105 * se, 1e-8);
  EXPECT_NEAR(c.ci95_high, 3.2 + 2.776445105 * se, 1e-8);
  EXPECT_NEAR(c.p_value, 0.0102379368, 1e-8);
  // Ours worse: p near 1.
  EXPECT_NEAR(comparePaired({1, 2, 3, 4, 6}, {0, 0, 0, 0, 0}).p_value, 1 - 0.0102379368, 1e-8);
  EXPECT_THROW(comparePaired({1}, {1}), InvalidArgument);
  EXPECT_THROW(comparePaired({1, 2}, {1}), InvalidArgument);
}

TEST(NllProtocol, NotFoundScoresTheCapAndSummaryUsesDdofZero) {
  MapLocation l;
  RawComponent c;
  c.weight = 1;
  c.mean_speed_mps = 1;
  c.covariance << 0.25, 0, 0, 0.04;
  l.components = {c};
  const DiscreteMap map({l});
  std::vector<VelocitySample> s = {{0, 1, 0.0, 0.0, 1.0, 0.0}, {0, 2, 5.0, 5.0, 1.0, 0.0}};
  const auto scores = scoreSamples(map, s, 2);
  EXPECT_NEAR(scores[0].nll, std::log(2 * M_PI * 0.5 * 0.2), 1e-12);
  EXPECT_TRUE(scores[0].found);
  EXPECT_EQ(scores[1].nll, DensityFloors::kMaxNll);
  EXPECT_FALSE(scores[1].found);
  const auto sum = summarise(scores);
  EXPECT_EQ(sum.n, 2u);
  EXPECT_EQ(sum.not_found, 1u);
  EXPECT_NEAR(sum.nll_mean, (scores[0].nll + scores[1].nll) / 2, 1e-12);
  EXPECT_NEAR(sum.nll_std, std::abs(scores[0].nll - scores[1].nll) / 2, 1e-12);
}

}  // namespace
}  // namespace lhmp::eval
