// The prediction picture's KDE regions are the ones the calibration metric counts: for clouds of
// every size and shape, a truth is inside kdeScore's 50 % / 90 % region exactly when its density
// reaches viz::kdeRegionLevel on the metric's grid, and the drawn outline holds it (away from the
// boundary). And lhmp predict --png draws regions only for the trajectories it shows.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Report.hpp"
#include "lhmp/viz/KdeRegion.hpp"
#include "lhmp/viz/PredictionFigure.hpp"

namespace lhmp::predictor {
namespace {

namespace fs = std::filesystem;

// Three walkers at 1 m/s along x, far apart (y = 0, 30, 60 m), 70 s each.
std::vector<Trajectory> threeWalkers() {
  std::vector<Trajectory> data;
  for (int i = 0; i < 3; ++i) {
    Trajectory t;
    t.person_id = 100 + i;
    for (int k = 0; k < 70; ++k) t.points.push_back({double(k), double(k), 30.0 * i, 1.0, 0.0});
    data.push_back(t);
  }
  return data;
}

// Inside the even-odd union of the rings (holes are rings of their own).
bool insideRings(const std::vector<std::vector<cv::Point2d>>& rings, cv::Point2d p) {
  bool in = false;
  for (const auto& ring : rings) {
    std::vector<cv::Point2f> poly;
    for (const auto& q : ring) poly.emplace_back(static_cast<float>(q.x), static_cast<float>(q.y));
    if (cv::pointPolygonTest(poly, cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y)),
                             false) > 0)
      in = !in;
  }
  return in;
}

TEST(KdeRegionMetric, DrawnRegionsAreTheRegionsTheCoverageMetricCounts) {
  std::mt19937 gen(11);  // printed on failure through SCOPED_TRACE
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int checked = 0, inside50 = 0, outside90 = 0, drawn_checked = 0;
  for (int cloud = 0; cloud < 24; ++cloud) {
    SCOPED_TRACE("seed 11, cloud " + std::to_string(cloud));
    const int m = std::vector<int>{1, 2, 5, 20, 40}[cloud % 5];
    const double spread = 0.2 + 8.0 * u01(gen), floor_m = 0.05 + 1.5 * u01(gen);
    std::vector<Eigen::Vector2d> samples;
    std::vector<cv::Point2d> points;
    const bool two_groups = cloud % 3 == 0;
    for (int k = 0; k < m; ++k) {
      const double dx = two_groups && k % 2 ? 15.0 : 0.0;
      samples.emplace_back(10.0 + dx + spread * n01(gen), -5.0 + 0.4 * spread * n01(gen));
      points.emplace_back(samples.back().x(), samples.back().y());
    }
    const viz::GaussianKde2 kde(points, floor_m);
    const double level50 = viz::kdeRegionLevel(kde, 0.5, kKdeRegionCells);
    const double level90 = viz::kdeRegionLevel(kde, 0.9, kKdeRegionCells);
    const auto grid = viz::kdeDensityGrid(kde, 0.01);
    const auto rings50 = viz::levelSet(grid, level50);
    const auto rings90 = viz::levelSet(grid, level90);
    const viz::WorldRect box = kde.extent();
    for (int t = 0; t < 80; ++t) {
      // Half anywhere on the grid, half drawn from the KDE itself (near and inside the regions).
      const auto& s = samples[t % samples.size()];
      const Eigen::Vector2d truth =
          t % 2 ? Eigen::Vector2d(box.x_min + (box.x_max - box.x_min) * u01(gen),
                                  box.y_min + (box.y_max - box.y_min) * u01(gen))
                : Eigen::Vector2d(s.x() + std::sqrt(kde.hxx()) * n01(gen),
                                  s.y() + std::sqrt(kde.hyy()) * n01(gen));
      const KdeScore score = kdeScore(samples, truth, floor_m, 20.0);
      const double d = kde.density(truth.x(), truth.y());
      // Exact ties of a truth's density with a cell's are the only place the two may differ.
      for (const auto& [level, in, rings] : {std::tuple{level50, score.in_50, &rings50},
                                             std::tuple{level90, score.in_90, &rings90}}) {
        SCOPED_TRACE(rings == &rings50 ? "50 %" : "90 %");
        if (std::abs(d / level - 1.0) < 1e-9) continue;
        EXPECT_EQ(d >= level, in) << "truth (" << truth.x() << ", " << truth.y() << ")";
        ++checked;
        // The drawn outline, linear between grid nodes, is within 1 % of the level set.
        if (std::abs(d / level - 1.0) > 0.01) {
          EXPECT_EQ(insideRings(*rings, {truth.x(), truth.y()}), in)
              << "truth (" << truth.x() << ", " << truth.y() << ")";
          ++drawn_checked;
        }
      }
      inside50 += score.in_50;
      outside90 += !score.in_90;
    }
  }
  EXPECT_GT(checked, 3500);
  EXPECT_GT(drawn_checked, 3000);
  EXPECT_GT(inside50, 100);  // both sides of each boundary were tried
  EXPECT_GT(outside90, 100);
}

// Three walkers far apart (y = 0, 30, 60 m) over an all-free map, two shown: the picture spreads
// them over the list (the first and the second), and only those two get a region; around the
// third's end the map stays white.
TEST(KdeRegionMetric, OnlyTheShownTrajectoriesGetRegions) {
  PredictConfig cfg;
  cfg.evaluation.kde_bandwidth_floor_m = 2.0;  // constant velocity agrees with itself: a disc
  const std::vector<Trajectory> data = threeWalkers();
  const ConstantVelocityPredictor cvm(cfg.predictor);
  const EvaluationRun run = evaluatePredictor(cvm, data, cfg.evaluation, 7, 1, true);
  ASSERT_EQ(run.trajectories.size(), 3u);
  const occupancy::OccupancyMap map(cv::Mat(200, 180, CV_8UC1, cv::Scalar(0)), 0.5, -10.0, -10.0);
  const auto dir = fs::path(LHMP_BINARY_DIR) / "test_report_tmp";
  fs::create_directories(dir);
  const auto png = (dir / "regions_shown.png").string();
  writePredictionPng(png, run, data, cfg, &map, "cvm", 2);
  const cv::Mat img = cv::imread(png);
  ASSERT_FALSE(img.empty());
  // The whole map is walkable, so the picture shows all of it at the default scale.
  const viz::Canvas frame(viz::WorldRect{-10.0, 80.0, -10.0, 90.0}, viz::CanvasOptions{});
  ASSERT_EQ(img.size(), frame.image().size());
  const double end_x = cfg.evaluation.observe_points - 1 + cfg.evaluation.horizons_s.back();
  const auto colour = [&](double x, double y) {
    const cv::Point2d p = frame.toPixel(x, y);
    const auto v = img.at<cv::Vec3b>(static_cast<int>(p.y), static_cast<int>(p.x));
    return viz::Color{v[2], v[1], v[0]};
  };
  const auto white = [](viz::Color c) { return c.r == 255 && c.g == 255 && c.b == 255; };
  // 1.5 m beside the end (the 50 % disc has a radius of 2.35 m), off the straight fan.
  EXPECT_FALSE(white(colour(end_x, 0.0 + 1.5)));
  EXPECT_FALSE(white(colour(end_x, 30.0 + 1.5)));
  EXPECT_TRUE(white(colour(end_x, 60.0 + 1.5)));
  EXPECT_TRUE(white(colour(end_x, 60.0)));  // nor a fan, a truth or a point prediction
}

// --png-window 1 --png-horizon 10: the second walker alone, its region around where it is at 10 s,
// none at its 60 s end and none around the first walker; a horizon the config does not score
// and a window the run lacks are errors naming the option.
TEST(KdeRegionMetric, OneWindowAtAnEarlierHorizon) {
  PredictConfig cfg;
  cfg.evaluation.kde_bandwidth_floor_m = 2.0;
  const std::vector<Trajectory> data = threeWalkers();
  const ConstantVelocityPredictor cvm(cfg.predictor);
  const EvaluationRun run = evaluatePredictor(cvm, data, cfg.evaluation, 7, 1, true);
  const occupancy::OccupancyMap map(cv::Mat(200, 180, CV_8UC1, cv::Scalar(0)), 0.5, -10.0, -10.0);
  const auto dir = fs::path(LHMP_BINARY_DIR) / "test_report_tmp";
  fs::create_directories(dir);
  const auto png = (dir / "one_window_10s.png").string();
  writePredictionPng(png, run, data, cfg, &map, "cvm", 25, 10.0, std::size_t{1});
  const cv::Mat img = cv::imread(png);
  ASSERT_FALSE(img.empty());
  const viz::Canvas frame(viz::WorldRect{-10.0, 80.0, -10.0, 90.0}, viz::CanvasOptions{});
  ASSERT_EQ(img.size(), frame.image().size());
  const auto colour = [&](double x, double y) {
    const cv::Point2d p = frame.toPixel(x, y);
    const auto v = img.at<cv::Vec3b>(static_cast<int>(p.y), static_cast<int>(p.x));
    return viz::Color{v[2], v[1], v[0]};
  };
  const auto white = [](viz::Color c) { return c.r == 255 && c.g == 255 && c.b == 255; };
  const double at10 = cfg.evaluation.observe_points - 1 + 10.0;
  const double at60 = cfg.evaluation.observe_points - 1 + 60.0;
  EXPECT_FALSE(white(colour(at10, 30.0 + 1.5)));  // its region at 10 s
  EXPECT_TRUE(white(colour(at60, 30.0 + 1.5)));   // none at 60 s
  EXPECT_TRUE(white(colour(at60 - 5.0, 30.0)));   // nor a fan, truth or point beyond 10 s
  EXPECT_TRUE(white(colour(at10, 0.0 + 1.5)));    // the other walkers are not drawn
  EXPECT_TRUE(white(colour(at10, 0.0)));
  try {
    writePredictionPng(png, run, data, cfg, &map, "cvm", 25, 15.0);
    ADD_FAILURE() << "a horizon outside evaluation.horizons_s was drawn";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("--png-horizon = 15; must be one of "
                                         "evaluation.horizons_s (10, 20, 30, 40, 50, 60)"),
              std::string::npos)
        << e.what();
  }
  try {
    writePredictionPng(png, run, data, cfg, &map, "cvm", 25, std::nullopt, std::size_t{3});
    ADD_FAILURE() << "a window the run lacks was drawn";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("--png-window = 3: no evaluated window"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace lhmp::predictor
