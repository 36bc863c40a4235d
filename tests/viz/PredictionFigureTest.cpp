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

TEST(LinePlot, TheHeightDoesNotFollowTheValuesRange) {
  // One scale for both axes made a 10 km ADE curve over 60 s 113 884 px tall (refused beyond
  // 20 000 px) and a 0.01 range a strip of a few pixels; each axis has its own scale now.
  const auto path = (tmpDir() / "range.png").string();
  int heights[3] = {0, 0, 0};
  const double tops[3] = {0.01, 5.0, 1e4};
  for (int i = 0; i < 3; ++i) {
    fs::remove(path);
    saveLinePlot({{"a", {{0, 0}, {30, tops[i] / 2}, {60, tops[i]}}}}, {"ADE", "h [s]", "m"}, path);
    const cv::Mat img = cv::imread(path);
    ASSERT_FALSE(img.empty());
    heights[i] = img.rows;
  }
  EXPECT_NEAR(heights[0], heights[1], 1);  // ±1 px of rounding up
  EXPECT_NEAR(heights[1], heights[2], 1);
  EXPECT_GT(heights[0], 400);  // 0.55 of a 900 px data area, plus the margins
  EXPECT_LT(heights[0], 700);
  LinePlotOptions bad;
  bad.height_fraction = 0;
  EXPECT_THROW(saveLinePlot({{"a", {{0, 0}, {1, 1}}}}, bad, path), lhmp::InvalidArgument);
}

namespace {

Color pixelAt(const Canvas& c, cv::Point2d world) {
  const cv::Point2d p = c.toPixel(world.x, world.y);
  const auto v =
      c.image().at<cv::Vec3b>(static_cast<int>(std::floor(p.y)), static_cast<int>(std::floor(p.x)));
  return {v[2], v[1], v[0]};
}

// White under `layers` fills of colour c at opacities a_k, as Canvas::fillRegion blends them.
Color tinted(Color c, std::vector<double> alphas) {
  double keep = 1.0;
  for (const double a : alphas) keep *= 1.0 - a;
  const auto m = [&](std::uint8_t v) {
    return static_cast<std::uint8_t>(std::lround(255.0 - (1.0 - keep) * (255.0 - v)));
  };
  return {m(c.r), m(c.g), m(c.b)};
}

int distance(Color a, Color b) {
  return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
}

// A case walking down +y at x = cx towards (cx, cy): a short fan, final positions near the end.
PredictedCase caseAt(double cx, double cy) {
  PredictedCase c;
  c.observed = {{cx, cy + 3.0}, {cx, cy + 2.5}, {cx, cy + 2.0}};
  c.truth = {{cx, cy + 2.0}, {cx, cy + 1.0}, {cx, cy}};
  for (int k = -2; k <= 2; ++k) {
    c.rollouts.push_back({{cx, cy + 2.0}, {cx + 0.05 * k, cy}});
    c.final_positions.emplace_back(cx + 0.05 * k, cy);
  }
  c.point_prediction = {{cx, cy + 2.0}, {cx, cy}};
  return c;
}

}  // namespace

// A map free above y = 10 m and occupied below: the 90 % region (radius ≈ 2.15 · 1.5 m) of a case
// ending at y = 12 reaches past the wall. Below it nothing is tinted, not even the outline; just
// above it the region is filled at its full size (clipped, not shrunk).
TEST(PredictionFigure, RegionsAreClippedToTheWalkableAreaNotShrunk) {
  cv::Mat states(200, 200, CV_8UC1, cv::Scalar(0));  // 20 × 20 m at 0.1 m, row 0 at the top
  states.rowRange(100, 200).setTo(1);                // y < 10 m occupied
  const lhmp::occupancy::OccupancyMap map(states, 0.1, 0.0, 0.0);
  PredictionFigureOptions o;
  o.kde_floor_m = 1.5;
  const Canvas c = drawPredictionFigure({caseAt(10.0, 12.0)}, &map, o);
  // The picture shows the walkable part plus its margin: y from 8 m.
  EXPECT_NEAR(c.world().y_min, 8.0, 1e-9);
  const Color occupied = Color::grey(60);
  int checked = 0;
  for (double y = 8.2; y < 9.95; y += 0.05)  // off the plot's frame
    for (double x = 0.2; x < 19.8; x += 0.05, ++checked)
      ASSERT_EQ(distance(pixelAt(c, {x, y}), occupied), 0) << x << ", " << y;
  EXPECT_GT(checked, 10000);
  // Inside the 90 % region, outside the 50 % one, on the free side of the wall.
  EXPECT_LE(
      distance(pixelAt(c, {11.5, 10.1}), tinted(trajectoryColor(0), {0.5 * o.kde_fill_alpha})), 3);
  EXPECT_EQ(distance(pixelAt(c, {18.0, 10.1}), Color::white()), 0);  // beyond the region
}

// Two cases far apart: each region in its own trajectory's colour, at the opacities of its two
// regions; where no case is, the background stays white.
TEST(PredictionFigure, EachShownCaseGetsRegionsInItsOwnColourAndNoOtherDoes) {
  PredictionFigureOptions o;
  o.kde_floor_m = 1.0;
  o.margin_m = 10.0;
  const Canvas c = drawPredictionFigure({caseAt(0.0, 0.0), caseAt(30.0, 0.0)}, nullptr, o);
  const std::vector<double> both{0.5 * o.kde_fill_alpha, o.kde_fill_alpha};
  // 0.8 m beside the end: inside the 50 % region (radius ≈ 1.18 m), off every line.
  EXPECT_LE(distance(pixelAt(c, {0.8, 0.0}), tinted(trajectoryColor(0), both)), 3);
  EXPECT_LE(distance(pixelAt(c, {30.8, 0.0}), tinted(trajectoryColor(1), both)), 3);
  EXPECT_NE(trajectoryColor(0).r, trajectoryColor(1).r);
  EXPECT_EQ(distance(pixelAt(c, {15.0, 0.0}), Color::white()), 0);  // between them: nothing
  // A case without final positions gets no region, and nothing breaks.
  PredictedCase bare = caseAt(0.0, 0.0);
  bare.final_positions.clear();
  const Canvas d = drawPredictionFigure({bare}, nullptr, o);
  EXPECT_EQ(distance(pixelAt(d, {0.8, 0.0}), Color::white()), 0);
}

TEST(PredictionFigure, LegendSaysWhatIsDrawn) {
  PredictionFigureOptions o;
  o.point_label = "point prediction (mean)";
  const auto legend = predictionLegend(o);
  std::vector<std::string> labels;
  for (const auto& e : legend) labels.push_back(e.label);
  EXPECT_THAT(labels, ::testing::Contains("observed"));
  EXPECT_THAT(labels, ::testing::Contains("point prediction (mean), dashed"));
  EXPECT_THAT(labels, ::testing::Contains(::testing::HasSubstr(
                          "KDE 50 and 90 % regions at the title's horizon (the 50 % one darker")));
  EXPECT_THAT(labels, ::testing::Contains("each trajectory in its own colour"));
  o.kde_masses = {0.9, 0.5, 0.75};
  bool found = false;
  for (const auto& e : predictionLegend(o))
    found |= e.label.find("KDE 50, 75 and 90 % regions") != std::string::npos;
  EXPECT_TRUE(found);
  o.kde_masses.clear();
  for (const auto& e : predictionLegend(o)) EXPECT_EQ(e.label.find("KDE"), std::string::npos);
}

TEST(PredictionFigure, DashedPolylineLeavesGaps) {
  CanvasOptions co;
  co.px_per_m = 50.0;
  Canvas canvas(WorldRect{0, 10, -1, 1}, co);
  dashedPolyline(canvas, {{0.0, 0.0}, {5.0, 0.0}, {10.0, 0.0}}, Color::blue(), 2, 1.0);
  // Dashes of 1 m from 0, 1.5, …, 9 m (gaps of 0.5 m = 25 px, less the round caps): seven runs
  // of coloured pixels, the one over the vertex at 5 m unbroken.
  std::vector<int> dashes, gaps;
  bool was_on = false;
  for (double x = 0.01; x < 10.0; x += 0.02) {
    const bool on = distance(pixelAt(canvas, {x, 0.0}), Color::white()) > 200;
    if (on != was_on || (dashes.empty() && on)) (on ? dashes : gaps).push_back(0);
    if (on && !dashes.empty()) ++dashes.back();
    if (!on && !gaps.empty()) ++gaps.back();
    was_on = on;
  }
  ASSERT_EQ(dashes.size(), 7u);
  for (std::size_t k = 0; k + 1 < dashes.size(); ++k) EXPECT_NEAR(dashes[k], 50, 6) << k;
  ASSERT_EQ(gaps.size(), 6u);
  for (const int g : gaps) EXPECT_NEAR(g, 25, 6);
  EXPECT_THROW(dashedPolyline(canvas, {{0, 0}, {1, 0}}, Color::blue(), 1, 0.0),
               lhmp::InvalidArgument);
}
