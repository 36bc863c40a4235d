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
