// lhmp::viz smooth KDE regions: marching squares on analytic fields with known level sets (a
// circle, an annulus, a saddle), the KDE outline's vertices on the density's level set, the
// one-sample region against the Gaussian's disc, no staircase, and the argument checks.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "lhmp/mod/Error.hpp"
#include "lhmp/viz/KdeRegion.hpp"
#include "lhmp/viz/PredictionFigure.hpp"

using namespace lhmp::viz;

namespace {

// f sampled on the nodes of a grid of n × n cells of h over [x0, x0 + n h]².
ScalarGrid sampled(const std::function<double(double, double)>& f, double x0, double h, int n) {
  ScalarGrid g;
  g.x0_m = g.y0_m = x0;
  g.cell_m = h;
  g.nx = g.ny = n + 1;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) g.values.push_back(f(x0 + i * h, x0 + j * h));
  return g;
}

double radiusOf(cv::Point2d p) { return std::hypot(p.x, p.y); }

// Largest change of direction [rad] between consecutive pieces of a closed outline.
double maxTurn(const std::vector<cv::Point2d>& ring) {
  std::vector<cv::Point2d> d;
  for (std::size_t i = 0; i + 1 < ring.size(); ++i) {
    const cv::Point2d v = ring[i + 1] - ring[i];
    if (std::hypot(v.x, v.y) > 1e-9) d.push_back(v);
  }
  double worst = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const cv::Point2d a = d[i], b = d[(i + 1) % d.size()];
    worst = std::max(worst, std::abs(std::atan2(a.x * b.y - a.y * b.x, a.x * b.x + a.y * b.y)));
  }
  return worst;
}

// 40 samples along an arc with noise (seed 7): a curved, uneven cloud like a rollout fan's end.
std::vector<cv::Point2d> arcCloud() {
  std::mt19937 gen(7);
  std::normal_distribution<double> n(0.0, 0.4);
  std::vector<cv::Point2d> s;
  for (int k = 0; k < 40; ++k) {
    const double a = 0.08 * k;
    s.push_back({6.0 * std::cos(a) + n(gen), 6.0 * std::sin(a) + n(gen)});
  }
  return s;
}

}  // namespace

// f = −(x² + y²) at level −1: the unit circle. Linear interpolation of a quadratic along an edge
// of h errs by at most h² |f''| / 8 = h² / 4 in f, i.e. h² / 8 in radius (|∇f| = 2).
TEST(LevelSet, CircleOfAQuadraticHasItsVerticesOnTheCircle) {
  const double h = 0.05;
  const auto g = sampled([](double x, double y) { return -(x * x + y * y); }, -2.0, h, 80);
  const auto rings = levelSet(g, -1.0);
  ASSERT_EQ(rings.size(), 1u);
  ASSERT_GT(rings[0].size(), 100u);
  EXPECT_EQ(rings[0].front(), rings[0].back());  // closed
  for (const auto& p : rings[0]) EXPECT_NEAR(radiusOf(p), 1.0, h * h / 8 + 1e-12) << p;
  EXPECT_LT(maxTurn(rings[0]), 0.1);  // a polygon of short chords, no right angles
}

// The ring 1.5 ≤ r ≤ 2.5: an outer outline and a hole, each on its circle.
TEST(LevelSet, AnnulusGivesTheOuterOutlineAndTheHole) {
  const auto g = sampled(
      [](double x, double y) {
        const double r = std::hypot(x, y) - 2.0;
        return -r * r;
      },
      -3.0, 0.02, 300);
  const auto rings = levelSet(g, -0.25);
  ASSERT_EQ(rings.size(), 2u);
  std::vector<double> radii;
  for (const auto& ring : rings) {
    double s = 0.0;
    for (const auto& p : ring) s += radiusOf(p);
    radii.push_back(s / ring.size());
  }
  std::sort(radii.begin(), radii.end());
  EXPECT_NEAR(radii[0], 1.5, 1e-3);
  EXPECT_NEAR(radii[1], 2.5, 1e-3);
}

// A field above the level up to the grid's edge is closed by the ring outside the grid; no node
// at the level gives nothing; two separate bumps give two outlines.
TEST(LevelSet, EdgesClosedEmptyAndSeparateBumps) {
  const auto flat = sampled([](double, double) { return 1.0; }, 0.0, 1.0, 4);
  const auto all = levelSet(flat, 0.5);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].front(), all[0].back());
  for (const auto& p : all[0]) {  // just outside the grid [0, 4]², within one cell
    EXPECT_GE(std::max(std::abs(p.x - 2.0), std::abs(p.y - 2.0)), 2.0);
    EXPECT_LE(std::max(std::abs(p.x - 2.0), std::abs(p.y - 2.0)), 3.0);
  }
  EXPECT_TRUE(levelSet(flat, 2.0).empty());
  const auto bumps = sampled(
      [](double x, double y) {
        return std::exp(-((x - 2) * (x - 2) + y * y)) + std::exp(-((x + 2) * (x + 2) + y * y));
      },
      -5.0, 0.05, 200);
  EXPECT_EQ(levelSet(bumps, 0.5).size(), 2u);
}

// One cell with its two high corners on a diagonal: the mean of the four (0.5) decides whether
// they join (level 0.5: one outline) or stay apart (level 0.6: two).
TEST(LevelSet, SaddleCellsFollowTheMeanOfTheirCorners) {
  ScalarGrid g;
  g.nx = g.ny = 2;
  g.values = {1.0, 0.0, 0.0, 1.0};  // (0,0) and (1,1) high
  EXPECT_EQ(levelSet(g, 0.5).size(), 1u);
  EXPECT_EQ(levelSet(g, 0.6).size(), 2u);
  g.values.pop_back();
  EXPECT_THROW(levelSet(g, 0.5), lhmp::InvalidArgument);
  g.values.push_back(1.0);
  EXPECT_THROW(levelSet(g, NAN), lhmp::InvalidArgument);
}

// The drawn outline of a curved cloud lies on the KDE's level set: every vertex's density is the
// region's level within 0.5 % (a grid of ≤ 160 000 cells, ≥ 10 cells a bandwidth here, errs
// by about (h / σ)² / 8 ≈ 0.1 %). kdeContours' staircase (cell centres) does not: the check can
// fail.
TEST(KdeRegion, OutlineVerticesLieOnTheDensityLevelSet) {
  const GaussianKde2 kde(arcCloud(), 0.3);
  const double kTolerance = 0.005;
  for (const double mass : {0.5, 0.9}) {
    SCOPED_TRACE(mass);
    const double level = kdeRegionLevel(kde, mass, 64);
    ASSERT_GT(level, 0.0);
    const auto grid = kdeDensityGrid(kde, 0.01);
    EXPECT_GE(std::sqrt(std::min(kde.hxx(), kde.hyy())) / grid.cell_m, 10.0);
    const auto rings = levelSet(grid, level);
    ASSERT_FALSE(rings.empty());
    std::size_t n = 0;
    for (const auto& ring : rings)
      for (const auto& p : ring) {
        EXPECT_NEAR(kde.density(p.x, p.y) / level, 1.0, kTolerance) << p;
        ++n;
      }
    EXPECT_GT(n, 200u);
    double staircase = 0.0;
    for (const auto& ring : kdeContours(kde.samples(), 0.3, mass, 0.01))
      for (const auto& p : ring)
        staircase = std::max(staircase, std::abs(kde.density(p.x, p.y) / level - 1.0));
    EXPECT_GT(staircase, 10 * kTolerance);
  }
}

// One sample: the KDE is N(s, f² I) and the region of mass P the disc of radius
// f·√(−2 ln(1 − P)). The level comes from the metric's 64-cell grid (cells of f / 8 over ±4 f),
// whose ranking rounds the mass to a cell: within 2 % of the radius.
TEST(KdeRegion, OneSampleRegionIsTheGaussiansDisc) {
  const cv::Point2d s{3.0, -2.0};
  const double f = 0.5;
  const GaussianKde2 kde({s}, f);
  for (const double mass : {0.5, 0.9}) {
    SCOPED_TRACE(mass);
    const auto rings = levelSet(kdeDensityGrid(kde, 0.005), kdeRegionLevel(kde, mass, 64));
    ASSERT_EQ(rings.size(), 1u);
    const double expected = f * std::sqrt(-2.0 * std::log(1.0 - mass));
    for (const auto& p : rings[0]) EXPECT_NEAR(radiusOf(p - s), expected, 0.02 * expected);
    // Smooth: consecutive chords turn by a few degrees; the staircase turns by 90°.
    EXPECT_LT(maxTurn(rings[0]), 0.2);
    const auto stairs = kdeContours({s}, f, mass, 0.005);
    ASSERT_EQ(stairs.size(), 1u);
    EXPECT_GT(maxTurn(stairs[0]), 0.7);
  }
}

TEST(KdeRegion, BadArgumentsNameTheRule) {
  EXPECT_THROW(GaussianKde2({}, 0.1), lhmp::InvalidArgument);
  EXPECT_THROW(GaussianKde2({{NAN, 0.0}}, 0.1), lhmp::InvalidArgument);
  try {
    GaussianKde2({{0.0, 0.0}}, 0.0);
    FAIL();
  } catch (const lhmp::InvalidArgument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("floor_m = 0; must be finite and > 0"));
  }
  const GaussianKde2 kde({{0.0, 0.0}}, 0.1);
  EXPECT_THROW(kdeRegionLevel(kde, 0.0, 64), lhmp::InvalidArgument);
  EXPECT_THROW(kdeRegionLevel(kde, 0.5, 0), lhmp::InvalidArgument);
  EXPECT_THROW(kdeDensityGrid(kde, 0.0), lhmp::InvalidArgument);
  EXPECT_THROW(kdeDensityGrid(kde, 0.1, 3), lhmp::InvalidArgument);
}
