// lhmp::viz: heading colours, world-to-pixel mapping, drawing and atomic PNG output.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/viz/Canvas.hpp"
#include "lhmp/viz/FlowField.hpp"

namespace fs = std::filesystem;
using lhmp::viz::Canvas;
using lhmp::viz::CanvasOptions;
using lhmp::viz::Color;
using lhmp::viz::WorldRect;

namespace {
int colourDistance(Color a, Color b) {
  return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
}
Color at(const Canvas& c, cv::Point2d p) {
  const auto v = c.image().at<cv::Vec3b>(static_cast<int>(p.y), static_cast<int>(p.x));
  return {v[2], v[1], v[0]};
}
}  // namespace

TEST(Viz, HeadingColourWheelIsCyclicAndHitsPrimaries) {
  EXPECT_EQ(colourDistance(lhmp::viz::headingColor(0.0), {255, 0, 0}), 0);
  EXPECT_EQ(colourDistance(lhmp::viz::headingColor(lhmp::kTwoPi / 3), {0, 255, 0}), 0);
  EXPECT_EQ(colourDistance(lhmp::viz::headingColor(2 * lhmp::kTwoPi / 3), {0, 0, 255}), 0);
  EXPECT_LE(colourDistance(lhmp::viz::headingColor(lhmp::kTwoPi - 1e-9), {255, 0, 0}), 1);
  EXPECT_EQ(
      colourDistance(lhmp::viz::headingColor(10.0), lhmp::viz::headingColor(10.0 - lhmp::kTwoPi)),
      0);
  // Neighbouring headings get neighbouring colours (no jumps on the wheel).
  for (double a = 0.0; a < lhmp::kTwoPi; a += 0.01)
    EXPECT_LE(colourDistance(lhmp::viz::headingColor(a), lhmp::viz::headingColor(a + 0.01)), 12)
        << a;
}

TEST(Viz, CanvasMapsMetresToPixelsWithYUp) {
  CanvasOptions o;
  o.px_per_m = 10.0;
  o.margin_left_px = 5;
  o.margin_top_px = 7;
  o.margin_right_px = 0;
  o.margin_bottom_px = 0;
  const Canvas c(WorldRect{-2.0, 3.0, 1.0, 5.0}, o);
  EXPECT_EQ(c.image().cols, 55);
  EXPECT_EQ(c.image().rows, 47);
  EXPECT_NEAR(c.toPixel(-2.0, 5.0).x, 5.0, 1e-12);
  EXPECT_NEAR(c.toPixel(-2.0, 5.0).y, 7.0, 1e-12);
  EXPECT_NEAR(c.toPixel(3.0, 1.0).x, 55.0, 1e-12);
  EXPECT_NEAR(c.toPixel(3.0, 1.0).y, 47.0, 1e-12);
  EXPECT_THROW(Canvas(WorldRect{1.0, 1.0, 0.0, 1.0}, o), lhmp::InvalidArgument);
  o.px_per_m = -1.0;
  EXPECT_THROW(Canvas(WorldRect{}, o), lhmp::InvalidArgument);
}

TEST(Viz, DrawsOccupancyPolylinesAndSavesPngAtomically) {
  cv::Mat states(10, 20, CV_8UC1, cv::Scalar(0));
  states(cv::Rect(0, 0, 10, 10)).setTo(1);  // left half occupied
  const lhmp::occupancy::OccupancyMap map(states, 0.1, 0.0, 0.0);
  CanvasOptions o;
  o.px_per_m = 50.0;
  Canvas c = Canvas::overOccupancy(map, o);
  EXPECT_EQ(colourDistance(at(c, c.toPixel(0.5, 0.5)), Color::grey(60)), 0);
  EXPECT_EQ(colourDistance(at(c, c.toPixel(1.5, 0.5)), Color::white()), 0);
  c.polyline({{1.2, 0.2}, {1.8, 0.2}}, Color::blue(), 3);
  EXPECT_LE(colourDistance(at(c, c.toPixel(1.5, 0.2)), Color::blue()), 30);
  c.headingArrow(1.2, 0.7, 0.0, 0.6, 3);
  EXPECT_LE(colourDistance(at(c, c.toPixel(1.4, 0.7)), {255, 0, 0}), 30);
  c.axes();
  c.title("test");
  c.legend({{"path", Color::blue()}});
  c.headingWheel();
  const fs::path d = fs::temp_directory_path() / "lhmp_viz_test";
  fs::create_directories(d);
  const fs::path png = d / "c.png";
  c.savePng(png.string());
  const cv::Mat back = cv::imread(png.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(cv::norm(back, c.image(), cv::NORM_INF), 0.0);
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_EQ(e.path().filename(), "c.png") << "temporary file left behind";
  EXPECT_THROW(c.savePng((d / "no_such_folder" / "x.png").string()), lhmp::IoError);
  fs::remove_all(d);
}

TEST(Viz, FlowFieldDrawsOneHeadingColouredArrowPerAnsweringGridPoint) {
  // One location at (1, 1) heading π/2 (green-yellow on the wheel), radius 1 m.
  lhmp::MapLocation loc;
  loc.x_m = 1.0;
  loc.y_m = 1.0;
  lhmp::RawComponent r;
  r.weight = 1.0;
  r.mean_speed_mps = 1.0;
  r.mean_heading_rad = lhmp::kPi / 2;
  r.covariance = Eigen::Vector2d(0.04, 0.09).asDiagonal();
  loc.components.push_back(r);
  const lhmp::DiscreteMap map({loc});
  CanvasOptions o;
  o.px_per_m = 40.0;
  Canvas c(WorldRect{0.0, 4.0, 0.0, 4.0}, o);
  lhmp::viz::FlowFieldStyle style;
  style.spacing_m = 1.0;
  style.thickness_px = 3;
  // Grid points at 0.5, 1.5, ...: those within 1 m of (1, 1) are (0.5|1.5, 0.5|1.5).
  EXPECT_EQ(lhmp::viz::drawFlowField(c, map, 0.0, style), 4u);
  const Color want = lhmp::viz::headingColor(lhmp::kPi / 2);
  EXPECT_LE(colourDistance(at(c, c.toPixel(0.5, 0.5)), want), 40);
  EXPECT_EQ(colourDistance(at(c, c.toPixel(3.5, 3.5)), Color::white()), 0);
  style.spacing_m = 0.0;
  EXPECT_THROW(lhmp::viz::drawFlowField(c, map, 0.0, style), lhmp::InvalidArgument);
}

namespace {
lhmp::MixtureComponent component(double weight, double heading_rad, double speed_mps = 1.0) {
  lhmp::MixtureComponent c;
  c.weight = weight;
  c.mean << speed_mps, heading_rad;
  c.covariance = Eigen::Vector2d(0.04, 0.09).asDiagonal();
  return c;
}
std::vector<double> weights(const std::vector<lhmp::viz::FlowArrow>& arrows) {
  std::vector<double> w;
  for (const auto& a : arrows) w.push_back(a.weight);
  return w;
}
}  // namespace

// The cell's heaviest component first and marked dominant, then only the others from the
// threshold, heaviest first; --min-weight still hides everything lighter.
TEST(FlowArrows, DominantComponentThenOthersFromTheirThreshold) {
  using lhmp::viz::cellArrows;
  const std::vector<lhmp::MixtureComponent> comps{component(0.15, 1.0), component(0.5, 2.0),
                                                  component(0.3, 3.0), component(0.05, 4.0)};
  auto a = cellArrows(comps, 0.05, 0.25);
  ASSERT_EQ(weights(a), (std::vector<double>{0.5, 0.3}));
  EXPECT_TRUE(a[0].dominant);
  EXPECT_FALSE(a[1].dominant);
  EXPECT_DOUBLE_EQ(a[0].heading_rad, 2.0);
  EXPECT_DOUBLE_EQ(a[1].heading_rad, 3.0);
  EXPECT_EQ(weights(cellArrows(comps, 0.05, 0.0)), (std::vector<double>{0.5, 0.3, 0.15, 0.05}));
  EXPECT_EQ(weights(cellArrows(comps, 0.2, 0.0)), (std::vector<double>{0.5, 0.3}));
  EXPECT_EQ(weights(cellArrows(comps, 0.05, 1.0)), (std::vector<double>{0.5}));
  EXPECT_TRUE(cellArrows(comps, 0.6, 0.0).empty());
  EXPECT_TRUE(cellArrows({}, 0.0, 0.0).empty());
  // Ties: the first of equal weights is the dominant one.
  a = cellArrows({component(0.4, 1.0), component(0.4, 2.0), component(0.2, 3.0)}, 0.0, 0.25);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_TRUE(a[0].dominant);
  EXPECT_DOUBLE_EQ(a[0].heading_rad, 1.0);
  try {
    cellArrows(comps, 0.05, 1.5);
    FAIL();
  } catch (const lhmp::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("others_min_weight = 1.5; must be in [0, 1]"),
              std::string::npos);
  }
}

// A hand-built map: a two-way corridor cell (east 0.7, west 0.3) and a one-way cell (north 0.85,
// south 0.15). With the default threshold the corridor shows both ways, the one-way cell north
// only; the key says so.
TEST(FlowArrows, HandBuiltMapShowsTheDominantWayAndStrongOthers) {
  const auto location = [](double x, std::vector<std::pair<double, double>> wh) {
    lhmp::MapLocation loc;
    loc.x_m = x;
    loc.y_m = 0.0;
    for (const auto& [w, h] : wh) {
      lhmp::RawComponent r;
      r.weight = w;
      r.mean_speed_mps = 1.2;
      r.mean_heading_rad = h;
      r.covariance = Eigen::Vector2d(0.04, 0.09).asDiagonal();
      loc.components.push_back(r);
    }
    return loc;
  };
  const lhmp::DiscreteMap map({location(0.0, {{0.3, lhmp::kPi}, {0.7, 0.0}}),
                               location(5.0, {{0.85, lhmp::kPi / 2}, {0.15, -lhmp::kPi / 2}})});
  const double others = lhmp::viz::kDefaultOthersMinWeight;
  const auto corridor = lhmp::viz::cellArrows(map.query(0.0, 0.0, 0.0)->components(), 0.05, others);
  ASSERT_EQ(corridor.size(), 2u);
  EXPECT_TRUE(corridor[0].dominant);
  EXPECT_NEAR(corridor[0].heading_rad, 0.0, 1e-12);
  EXPECT_NEAR(corridor[0].weight, 0.7, 1e-12);
  EXPECT_NEAR(corridor[1].heading_rad, lhmp::kPi, 1e-12);
  const auto oneway = lhmp::viz::cellArrows(map.query(5.0, 0.0, 0.0)->components(), 0.05, others);
  ASSERT_EQ(oneway.size(), 1u);
  EXPECT_NEAR(oneway[0].heading_rad, lhmp::kPi / 2, 1e-12);
  EXPECT_NEAR(oneway[0].speed_mps, 1.2, 1e-12);
  const auto key = lhmp::viz::flowLegend(0.05, others, true);
  ASSERT_EQ(key.size(), 2u);
  EXPECT_EQ(key[0].label, "per cell: heaviest component (full colour = heading, length = speed)");
  EXPECT_EQ(key[1].label, "other components (paler) only with weight >= 0.25");
  EXPECT_EQ(lhmp::viz::flowLegend(0.3, 0.1, false)[1].label,
            "other heading bins (paler) only with weight >= 0.3");
  EXPECT_EQ(lhmp::viz::flowLegend(0.05, 1.0, true)[1].label, "no other component drawn");
}

// fillRegion blends at the given opacity inside the polygon (holes by the even-odd rule) and only
// where the clip mask allows; outlineRegion is clipped the same way.
TEST(Viz, FillRegionBlendsInsideItsRingsAndOnlyWhereTheClipAllows) {
  CanvasOptions o;
  o.px_per_m = 10.0;
  Canvas c(WorldRect{0.0, 10.0, 0.0, 10.0}, o);
  const std::vector<cv::Point2d> outer{{1, 1}, {9, 1}, {9, 9}, {1, 9}, {1, 1}};
  const std::vector<cv::Point2d> hole{{4, 4}, {6, 4}, {6, 6}, {4, 6}, {4, 4}};
  cv::Mat clip = cv::Mat::zeros(c.image().size(), CV_8UC1);
  const cv::Point2d split = c.toPixel(5.0, 0.0);
  clip.colRange(0, static_cast<int>(split.x)).setTo(255);  // only x < 5 m
  c.fillRegion({outer, hole}, Color::blue(), 0.5, &clip);
  const auto half = [](std::uint8_t v) {
    return static_cast<std::uint8_t>(std::lround(0.5 * 255 + 0.5 * v));
  };
  const Color blue = Color::blue(), mixed{half(blue.r), half(blue.g), half(blue.b)};
  EXPECT_LE(colourDistance(at(c, c.toPixel(2.0, 2.0)), mixed), 3);
  EXPECT_EQ(colourDistance(at(c, c.toPixel(4.5, 5.0)), Color::white()), 0);  // the hole
  EXPECT_EQ(colourDistance(at(c, c.toPixel(8.0, 2.0)), Color::white()), 0);  // clipped away
  EXPECT_EQ(colourDistance(at(c, c.toPixel(0.5, 0.5)), Color::white()), 0);  // outside
  c.outlineRegion({outer}, Color::red(), 3, 1.0, &clip);
  EXPECT_LE(colourDistance(at(c, c.toPixel(1.0, 5.0)), Color::red()), 30);
  EXPECT_EQ(colourDistance(at(c, c.toPixel(9.0, 5.0)), Color::white()), 0);
  EXPECT_THROW(c.fillRegion({outer}, Color::red(), 0.5, &c.image()), lhmp::InvalidArgument);
}
