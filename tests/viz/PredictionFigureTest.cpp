// lhmp::viz prediction pictures: KDE highest-density regions against the Gaussian's known radii,
// the fading fan's colours, the figure file and its option checks; the line plot.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "lhmp/mod/Error.hpp"
#include "lhmp/viz/LinePlot.hpp"
#include "lhmp/viz/PredictionFigure.hpp"

namespace fs = std::filesystem;
using namespace lhmp::viz;

namespace {

fs::path tmpDir() {
  const auto d = fs::path(LHMP_BINARY_DIR) / "test_viz_prediction_tmp";
  fs::create_directories(d);
  return d;
}

// Mean and spread of the outline points' distances from c.
std::pair<double, double> radius(const std::vector<std::vector<cv::Point2d>>& lines,
                                 cv::Point2d c) {
  double s = 0, s2 = 0;
  std::size_t n = 0;
  for (const auto& l : lines)
    for (const auto& p : l) {
      const double r = std::hypot(p.x - c.x, p.y - c.y);
      s += r;
      s2 += r * r;
      ++n;
    }
  const double m = s / n;
  return {m, std::sqrt(std::max(0.0, s2 / n - m * m))};
}

}  // namespace

// One sample: the KDE is N(s, f² I); the region of mass P is the disc of radius f·sqrt(−2 ln(1−P))
// (the 2-D Gaussian's radial distribution), e.g. 1.1774 f for 50 %, 2.1460 f for 90 %.
TEST(KdeContours, OneSampleGivesTheGaussiansDiscs) {
  const cv::Point2d s{3.0, -2.0};
  const double f = 0.5, cell = 0.01;
  for (const double mass : {0.5, 0.9}) {
    SCOPED_TRACE(mass);
    const auto lines = kdeContours({s}, f, mass, cell);
    ASSERT_EQ(lines.size(), 1u);
    const auto [mean, spread] = radius(lines, s);
    const double expected = f * std::sqrt(-2.0 * std::log(1.0 - mass));
    // The grid (cells of ≥ 0.01 m, ±4 bandwidths over 160 cells = 0.025 m here) rounds the disc.
    EXPECT_NEAR(mean, expected, 0.03);
    EXPECT_LT(spread, 0.03);
    EXPECT_EQ(lines[0].front(), lines[0].back());  // closed
  }
}

// Two far-apart equal clusters: two separate regions; a higher mass gives a larger region.
TEST(KdeContours, SeparateClustersGiveSeparateRegionsAndMassGrowsThem) {
  std::vector<cv::Point2d> samples;
  for (int i = 0; i < 10; ++i) {
    samples.push_back({0.0 + 0.01 * i, 0.0});
    samples.push_back({50.0 + 0.01 * i, 0.0});
  }
  // The covariance spans both clusters, so the floor must carry the local width: use a wide floor.
  const auto half = kdeContours(samples, 2.0, 0.5, 0.1);
  const auto most = kdeContours(samples, 2.0, 0.95, 0.1);
  ASSERT_EQ(half.size(), 2u);
  ASSERT_GE(most.size(), 1u);
  // Each region is centred on its own cluster (x ≈ 0.05 or 50.05), one region per cluster.
  std::vector<double> centres;
  for (const auto& l : half) {
    double mx = 0;
    for (const auto& p : l) mx += p.x;
    centres.push_back(mx / l.size());
  }
  std::sort(centres.begin(), centres.end());
  EXPECT_NEAR(centres[0], 0.05, 5.0);  // outline vertices, not area centroids: within 5 m
  EXPECT_NEAR(centres[1], 50.05, 5.0);
  double extent_half = 0, extent_most = 0;
  for (const auto& l : half)
    for (const auto& p : l) extent_half = std::max(extent_half, std::abs(p.y));
  for (const auto& l : most)
    for (const auto& p : l) extent_most = std::max(extent_most, std::abs(p.y));
  EXPECT_GT(extent_most, extent_half);
}

TEST(KdeContours, BadArgumentsNameTheRule) {
  EXPECT_TRUE(kdeContours({}, 0.1, 0.5, 0.1).empty());
  try {
    kdeContours({{0, 0}}, 0.1, 0.0, 0.1);
    FAIL();
  } catch (const lhmp::InvalidArgument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("mass = 0; must be in (0, 1]"));
  }
  EXPECT_THROW(kdeContours({{0, 0}}, 0.0, 0.5, 0.1), lhmp::InvalidArgument);
  EXPECT_THROW(kdeContours({{NAN, 0}}, 0.1, 0.5, 0.1), lhmp::InvalidArgument);
}

// The fan starts in its colour and ends `fade` of the way to the background.
TEST(PredictionFigure, FadingPolylineGoesFromColourTowardsTheBackground) {
  CanvasOptions co;
  co.px_per_m = 10.0;
  Canvas canvas(WorldRect{0, 100, -5, 5}, co);
  std::vector<cv::Point2d> line;
  for (int i = 0; i <= 100; ++i) line.emplace_back(i, 0.0);
  const Color c{0, 0, 255};
  fadingPolyline(canvas, line, c, Color::white(), 0.8, 3);
  const auto px = [&](double x) {
    const cv::Point2d p = canvas.toPixel(x, 0.0);
    const auto v = canvas.image().at<cv::Vec3b>(static_cast<int>(std::lround(p.y)),
                                                static_cast<int>(std::lround(p.x)));
    return Color{v[2], v[1], v[0]};
  };
  EXPECT_LE(px(1.0).r, 10);                // near the start: the colour itself
  EXPECT_NEAR(px(99.0).r, 0.8 * 255, 12);  // near the end: 80 % white
  EXPECT_GT(px(50.0).r, px(10.0).r);
  EXPECT_GT(px(90.0).r, px(50.0).r);
}

TEST(PredictionFigure, WritesAPngAndChecksItsOptions) {
  PredictedCase c;
  c.observed = {{0, 0}, {1, 0}, {2, 0}};
  c.truth = {{2, 0}, {5, 1}, {8, 3}};
  for (int k = 0; k < 5; ++k) {
    c.rollouts.push_back({{2, 0}, {5, 0.5 * k}, {8, 1.0 * k}});
    c.final_positions.emplace_back(8, 1.0 * k);
  }
  c.point_prediction = {{2, 0}, {5, 1}, {8, 2}};
  const auto path = (tmpDir() / "fan.png").string();
  fs::remove(path);
  PredictionFigureOptions o;
  o.title = "test";
  savePredictionFigure({c}, nullptr, o, path);
  const cv::Mat img = cv::imread(path);
  ASSERT_FALSE(img.empty());
  EXPECT_GT(img.cols, 100);
  o.fade = 1.0;
  try {
    savePredictionFigure({c}, nullptr, o, path);
    FAIL();
  } catch (const lhmp::InvalidArgument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("fade = 1; must be in [0, 1)"));
  }
}

TEST(LinePlot, WritesAPngAndRefusesNonFinitePoints) {
  const auto path = (tmpDir() / "curves.png").string();
  fs::remove(path);
  saveLinePlot({{"a", {{0, 0}, {10, 2}, {20, 5}}}, {"b", {{0, 0}, {10, 3}, {20, 4}}}},
               {"ADE", "horizon [s]", "ADE [m]"}, path);
  EXPECT_FALSE(cv::imread(path).empty());
  EXPECT_THROW(saveLinePlot({}, {}, path), lhmp::InvalidArgument);
  EXPECT_THROW(saveLinePlot({{"a", {{0, NAN}}}}, {}, path), lhmp::InvalidArgument);
}
