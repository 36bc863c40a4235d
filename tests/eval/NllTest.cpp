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

// Issue 37: the scores kept by a streamed eval-nll summarise as the whole vector does, for every
// sample, the time-covered ones and each label; checked against hand-computed values and against
// summarise() with masks to the last bit.
TEST(ScoreStream, HandComputedSummaries) {
  ScoreStream st;
  st.add({1.0, true, true}, 3);
  st.add({3.0, true, false}, 3);
  st.add({DensityFloors::kMaxNll, false, true}, 5);
  st.add({-1.0, true, true}, 5);
  const auto a = st.all();
  EXPECT_EQ(a.n, 4u);
  EXPECT_EQ(a.not_found, 1u);
  EXPECT_EQ(a.time_fallback, 1u);
  EXPECT_NEAR(a.nll_mean, (3.0 + DensityFloors::kMaxNll) / 4, 1e-12);
  const auto c = st.timeCovered();  // 1, cap, -1
  EXPECT_EQ(c.n, 3u);
  EXPECT_EQ(c.time_fallback, 0u);
  EXPECT_NEAR(c.nll_mean, DensityFloors::kMaxNll / 3, 1e-12);
  const auto l = st.byLabel();
  ASSERT_EQ(l.size(), 2u);
  EXPECT_EQ(l[0].first, 3);
  EXPECT_EQ(l[0].second.n, 2u);
  EXPECT_EQ(l[0].second.nll_mean, 2.0);
  EXPECT_EQ(l[0].second.nll_std, 1.0);  // ddof 0 of {1, 3}
  EXPECT_EQ(l[1].first, 5);
  EXPECT_EQ(l[1].second.not_found, 1u);
  EXPECT_THROW(st.add({0, true, true}, 64), InvalidArgument);
  EXPECT_THROW(st.add({0, true, true}, -1), InvalidArgument);
  EXPECT_EQ(ScoreStream().all().n, 0u);
}

TEST(ScoreStream, BitIdenticalToSummariseWithMasks) {
  std::uint64_t state = 12345;
  auto next = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return state >> 11;
  };
  std::vector<SampleNll> scores;
  std::vector<int> labels;
  ScoreStream st;
  for (int i = 0; i < 100000; ++i) {
    SampleNll s;
    s.nll = -3.0 + 9.0 * static_cast<double>(next()) * 0x1.0p-53;
    s.found = next() % 17 != 0;
    if (!s.found) s.nll = DensityFloors::kMaxNll;
    s.time_covered = next() % 5 != 0;
    const int label = static_cast<int>(next() % 24);
    scores.push_back(s);
    labels.push_back(label);
    st.add(s, label);
  }
  auto same = [](const NllSummary& a, const NllSummary& b) {
    EXPECT_EQ(a.n, b.n);
    EXPECT_EQ(a.not_found, b.not_found);
    EXPECT_EQ(a.time_fallback, b.time_fallback);
    EXPECT_EQ(a.nll_mean, b.nll_mean);  // exactly, not nearly
    EXPECT_EQ(a.nll_std, b.nll_std);
  };
  same(st.all(), summarise(scores));
  std::vector<bool> covered(scores.size());
  for (std::size_t i = 0; i < scores.size(); ++i) covered[i] = scores[i].time_covered;
  same(st.timeCovered(), summarise(scores, covered));
  const auto by = st.byLabel();
  ASSERT_EQ(by.size(), 24u);
  for (const auto& [label, s] : by) {
    std::vector<bool> m(scores.size());
    for (std::size_t i = 0; i < scores.size(); ++i) m[i] = labels[i] == label;
    same(s, summarise(scores, m));
  }
  // An independent sum in double agrees to rounding (the summaries are not merely self-consistent).
  double naive = 0;
  for (const auto& s : scores) naive += s.nll;
  EXPECT_NEAR(st.all().nll_mean, naive / scores.size(), 1e-9);
}

}  // namespace
}  // namespace lhmp::eval
