// CLiFF-map fits on analytic worlds with known answers (docs/classical.md): uniform flow, a two-way
// corridor, a flow straddling heading 0/2π; map building, hourly sequences and determinism.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "lhmp/cliff/CliffFit.hpp"
#include "lhmp/cliff/CliffMap.hpp"
#include "lhmp/io/Manifest.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::cliff {
namespace {

constexpr std::uint64_t kSeed = 20240601;
// Sampling tolerances: means of n ≥ 300 draws with σ ≤ 0.15 have a standard error ≤ 0.009; we
// allow about 4 standard errors plus the bias of the mixture fit.
constexpr double kMeanTol = 0.04;
constexpr double kWeightTol = 0.04;

std::vector<VelocityPoint> draw(Rng& rng, int n, double mr, double sr, double mt, double st) {
  std::normal_distribution<double> a(mr, sr), b(mt, st);
  std::vector<VelocityPoint> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(std::max(0.0, a(rng)), wrapTo2Pi(b(rng)));
  return pts;
}

double circDist(double a, double b) { return std::abs(wrapToPi(a - b)); }

std::vector<MixtureComponent> sortedByWeight(std::vector<MixtureComponent> c) {
  std::sort(c.begin(), c.end(), [](const auto& x, const auto& y) { return x.weight > y.weight; });
  return c;
}

TEST(CliffFit, SilvermanBandwidthMatchesHandComputedValue) {
  // speeds 1, 2, 3: sample sd 1; headings all equal: circular sd 0 → floored at 1e−3.
  const std::vector<VelocityPoint> pts = {{1.0, 0.5}, {2.0, 0.5}, {3.0, 0.5}};
  const Eigen::Vector2d h = silvermanBandwidth(pts);
  const double factor = std::pow(4.0 / 9.0, 0.2);
  EXPECT_NEAR(h(0), 1.0 * factor, 1e-12);
  EXPECT_NEAR(h(1), 1e-3 * factor, 1e-12);
}

TEST(CliffFit, UniformFlowGivesOneComponentAtTheTrueVelocity) {
  Rng rng(kSeed);
  const auto pts = draw(rng, 500, 1.2, 0.1, 1.0, 0.1);
  const auto comps = fitCliffMixture(pts, {});
  ASSERT_EQ(comps.size(), 1u) << "seed " << kSeed;
  EXPECT_NEAR(comps[0].weight, 1.0, 1e-12);
  EXPECT_NEAR(comps[0].mean(0), 1.2, kMeanTol);
  EXPECT_NEAR(comps[0].mean(1), 1.0, kMeanTol);
  EXPECT_NEAR(std::sqrt(comps[0].covariance(0, 0)), 0.1, 0.015);
  EXPECT_NEAR(std::sqrt(comps[0].covariance(1, 1)), 0.1, 0.015);
}

TEST(CliffFit, TwoWayCorridorGivesTwoComponentsWithTheRightWeights) {
  Rng rng(kSeed);
  auto pts = draw(rng, 300, 1.0, 0.1, 0.3, 0.12);
  const auto back = draw(rng, 100, 1.3, 0.1, 0.3 + kPi, 0.12);
  pts.insert(pts.end(), back.begin(), back.end());
  const auto comps = sortedByWeight(fitCliffMixture(pts, {}));
  ASSERT_EQ(comps.size(), 2u) << "seed " << kSeed;
  EXPECT_NEAR(comps[0].weight, 0.75, kWeightTol);
  EXPECT_NEAR(comps[1].weight, 0.25, kWeightTol);
  EXPECT_LT(circDist(comps[0].mean(1), 0.3), kMeanTol);
  EXPECT_LT(circDist(comps[1].mean(1), 0.3 + kPi), kMeanTol);
  EXPECT_NEAR(comps[0].mean(0), 1.0, kMeanTol);
  EXPECT_NEAR(comps[1].mean(0), 1.3, kMeanTol);
}

TEST(CliffFit, MixtureStraddlingZeroHeadingIsOneComponentNearZero) {
  Rng rng(kSeed);
  const auto pts = draw(rng, 400, 0.8, 0.1, 0.0, 0.15);
  // Half the headings are just below 2π, half just above 0.
  const auto above =
      std::count_if(pts.begin(), pts.end(), [](const auto& p) { return p(1) < kPi; });
  ASSERT_GT(above, 100);
  ASSERT_LT(above, 300);
  const auto comps = fitCliffMixture(pts, {});
  ASSERT_EQ(comps.size(), 1u);
  EXPECT_GE(comps[0].mean(1), 0.0);
  EXPECT_LT(comps[0].mean(1), kTwoPi);
  EXPECT_LT(circDist(comps[0].mean(1), 0.0), kMeanTol);
  EXPECT_NEAR(std::sqrt(comps[0].covariance(1, 1)), 0.15, 0.02);
  // The fitted density is a valid mixture that scores the data well above the uniform floor.
  const Mixture m(comps);
  EXPECT_GT(m.logPdf(0.8, 2 * kPi - 0.01), m.logPdf(0.8, kPi));
}

TEST(CliffFit, BinnedMeanShiftFindsTheSameClustersAsExact) {
  Rng rng(kSeed);
  auto pts = draw(rng, 300, 1.0, 0.1, 0.3, 0.12);
  const auto back = draw(rng, 200, 1.3, 0.1, 4.0, 0.12);
  pts.insert(pts.end(), back.begin(), back.end());
  CliffFitOptions exact;
  exact.bin_fraction = 0.0;
  const auto a = sortedByWeight(fitCliffMixture(pts, exact));
  const auto b = sortedByWeight(fitCliffMixture(pts, {}));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t j = 0; j < a.size(); ++j) {
    EXPECT_NEAR(a[j].weight, b[j].weight, 1e-3);
    EXPECT_NEAR(a[j].mean(0), b[j].mean(0), 1e-3);
    EXPECT_LT(circDist(a[j].mean(1), b[j].mean(1)), 1e-3);
  }
}

TEST(CliffFit, TooFewPointsGiveNoComponent) {
  const std::vector<VelocityPoint> pts = {{1.0, 0.1}, {1.1, 0.2}, {0.9, 0.15}};
  EXPECT_TRUE(fitCliffMixture(pts, {}).empty());  // every cluster < 5 points
}

TEST(CliffFit, OptionsRejectBadValues) {
  CliffFitOptions o;
  o.em_tolerance = -1.0;
  EXPECT_THROW(o.validate(), InvalidArgument);
  CliffMapOptions m;
  m.radius_m = 0.0;
  EXPECT_THROW(m.validate(), InvalidArgument);
  SequenceOptions s;
  s.interval_s = 7000.0;  // does not divide a day
  EXPECT_THROW(s.validate(), InvalidArgument);
}

// A 6 m × 4 m patch of uniform flow (heading 0.5, speed 1.1) at 1 Hz.
std::vector<VelocitySample> uniformWorld(Rng& rng, int n, double t0, double heading) {
  std::uniform_real_distribution<double> ux(0.0, 6.0), uy(0.0, 4.0), ut(0.0, 3599.0);
  std::normal_distribution<double> sp(1.1, 0.1), hd(heading, 0.1);
  std::vector<VelocitySample> out;
  for (int i = 0; i < n; ++i)
    out.push_back({t0 + ut(rng), i, ux(rng), uy(rng), std::max(0.0, sp(rng)), wrapTo2Pi(hd(rng))});
  return out;
}

TEST(CliffMap, UniformFlowWorldAnswersTheFlowEverywhere) {
  Rng rng(kSeed);
  const auto samples = uniformWorld(rng, 6000, 0.0, 0.5);
  const auto locs = buildCliffMap(samples, {}, 2);
  // Grid points 0..6 × 0..4 all see plenty of samples.
  ASSERT_EQ(locs.size(), 35u);
  double max_p = 0.0;
  for (const auto& l : locs) {
    // One dominant component at the flow. Mean shift with the Silverman bandwidth (≈ 0.3 σ) can
    // leave a tiny tail cluster of ≥ min_cluster_size points, as the reference does; it carries
    // little weight.
    ASSERT_GE(l.components.size(), 1u) << l.x_m << "," << l.y_m;
    const auto heavy =
        *std::max_element(l.components.begin(), l.components.end(),
                          [](const auto& a, const auto& b) { return a.weight < b.weight; });
    EXPECT_GT(heavy.weight, 0.97) << l.x_m << "," << l.y_m;
    EXPECT_NEAR(heavy.mean_heading_rad, 0.5, kMeanTol);
    EXPECT_NEAR(heavy.mean_speed_mps, 1.1, kMeanTol);
    EXPECT_GT(l.motion_ratio, 0.0);
    EXPECT_LE(l.motion_ratio, 1.0);
    max_p = std::max(max_p, l.motion_ratio);
  }
  EXPECT_EQ(max_p, 1.0);
  // Ordered by x, then y.
  EXPECT_TRUE(std::is_sorted(locs.begin(), locs.end(), [](const auto& a, const auto& b) {
    return std::make_pair(a.x_m, a.y_m) < std::make_pair(b.x_m, b.y_m);
  }));
  const DiscreteMap map(locs);
  const auto m = map.query(3.2, 1.9, 0.0);
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->components()[0].mean(1), 0.5, kMeanTol);
  EXPECT_FALSE(map.query(20.0, 20.0, 0.0));
}

TEST(CliffMap, OutputDoesNotDependOnThreadCount) {
  Rng rng(kSeed);
  const auto samples = uniformWorld(rng, 3000, 0.0, 2.0);
  const auto a = buildCliffMap(samples, {}, 1);
  const auto b = buildCliffMap(samples, {}, 2);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].components.size(), b[i].components.size());
    for (std::size_t j = 0; j < a[i].components.size(); ++j) {
      EXPECT_EQ(a[i].components[j].weight, b[i].components[j].weight);
      EXPECT_EQ(a[i].components[j].mean_heading_rad, b[i].components[j].mean_heading_rad);
      EXPECT_EQ(a[i].components[j].covariance, b[i].components[j].covariance);
    }
  }
}

TEST(CliffMap, SamplesOnTheRadiusAreIncluded) {
  // Three samples exactly 1 m from the grid point (0, 0), none closer: the point has 3 samples.
  std::vector<VelocitySample> s = {
      {0, 1, 1.0, 0.0, 1, 0}, {0, 2, 0.0, 1.0, 1, 0}, {0, 3, -1.0, 0.0, 1, 0}};
  const auto g = gatherOnGrid(s, nullptr, 1.0, 1.0);
  const auto it = std::find(g.cells.begin(), g.cells.end(), std::make_pair(0LL, 0LL));
  ASSERT_NE(it, g.cells.end());
  EXPECT_EQ(g.members[it - g.cells.begin()].size(), 3u);
}

// A grid step far below the data's extent (6 m x 4 m at 1e-6 m: 3.5e13 locations) or a radius
// reaching millions of locations per sample is refused before any location is gathered, naming
// the key, the value and the size (before: lhmp build grew past 4 GB and never finished).
TEST(CliffMap, AGridTooFineOrARadiusTooWideIsRefusedWithTheKeyAndTheSize) {
  Rng rng(kSeed);
  const auto samples = uniformWorld(rng, 1000, 0.0, 0.5);
  auto message = [&](double step, double radius) -> std::string {
    CliffMapOptions o;
    o.grid_step_m = step;
    o.radius_m = radius;
    try {
      buildCliffMap(samples, o, 1);
    } catch (const InvalidArgument& e) {
      return e.what();
    }
    return "no error";
  };
  const std::string fine = message(1e-6, 1.0);
  EXPECT_EQ(fine.rfind("cliff.grid_step_m = 1e-06; the grid over the data (x ", 0), 0u) << fine;
  EXPECT_NE(fine.find(" locations; at most 5e7"), std::string::npos) << fine;
  const std::string wide = message(0.01, 20.0);
  EXPECT_EQ(wide.rfind("cliff.radius_m = 20; with cliff.grid_step_m = 0.01 each sample reaches up "
                       "to 16008001 grid locations",
                       0),
            0u)
      << wide;
  // The online map checks each batch the same way.
  OnlineCliffOptions online;
  online.map.grid_step_m = 1e-6;
  OnlineCliffMap m(online);
  EXPECT_THROW(m.update(samples, nullptr, 1), InvalidArgument);
  // Ordinary steps still build.
  EXPECT_EQ(message(1.0, 1.0), "no error");
}

TEST(CliffSequence, HourlyMapsFollowTheLocalHourAndLoadBackAsASequence) {
  Rng rng(kSeed);
  // Local hour = UTC + 9: UTC 0:00–1:00 is local 9:00, UTC 2:00–3:00 is local 11:00.
  auto samples = uniformWorld(rng, 4000, 0.0, 0.5);
  const auto later = uniformWorld(rng, 4000, 7200.0, 3.5);
  samples.insert(samples.end(), later.begin(), later.end());
  SequenceOptions seq;
  seq.utc_offset_h = 9.0;
  const auto maps = buildCliffSequence(samples, {}, seq, 2);
  ASSERT_EQ(maps.size(), 2u);
  EXPECT_EQ(maps[0].start, 9.0);
  EXPECT_EQ(maps[0].end, 10.0);
  EXPECT_EQ(maps[1].start, 11.0);
  const auto dir = std::filesystem::path(LHMP_BINARY_DIR) / "test_cliff_tmp";
  std::filesystem::create_directories(dir);
  const std::string manifest = (dir / "hourly.yaml").string();
  writeDiscreteSequence(manifest, seq, maps);
  const auto loaded = io::loadMap(manifest);
  ASSERT_TRUE(loaded);
  const auto q9 = loaded->query(3.0, 2.0, 1800.0);   // local 9:30
  const auto q11 = loaded->query(3.0, 2.0, 9000.0);  // local 11:30
  ASSERT_TRUE(q9 && q11);
  EXPECT_LT(circDist(q9->components()[0].mean(1), 0.5), kMeanTol);
  EXPECT_LT(circDist(q11->components()[0].mean(1), 3.5), kMeanTol);
  EXPECT_TRUE(loaded->coversTime(1800.0));
  EXPECT_FALSE(loaded->coversTime(5400.0));  // local 10:30: no map of its own
}

}  // namespace
}  // namespace lhmp::cliff
