// The options the authors_python / stefmap_ros presets switch (docs/classical.md, "Presets"), each
// on hand-made data against hand-computed values, and the preset mechanism of the configs.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "lhmp/cliff/CliffConfig.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::cliff {
namespace {

std::string writeTemp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::path(LHMP_BINARY_DIR) / "test_cliff_preset_tmp";
  std::filesystem::create_directories(dir);
  const auto p = (dir / name).string();
  std::ofstream(p) << text;
  return p;
}

std::vector<VelocityPoint> blob(Rng& rng, int n, double mr, double sr, double mt, double st) {
  std::normal_distribution<double> a(mr, sr), b(mt, st);
  std::vector<VelocityPoint> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(std::max(0.0, a(rng)), wrapTo2Pi(b(rng)));
  return pts;
}

TEST(PresetOptions, OriginSpreadBandwidthByHand) {
  // Distances to the origin 1, 2, 3 (heading 0) → s = 1, h = (4 / 9)^(1/5).
  const std::vector<VelocityPoint> p{{1.0, 0.0}, {2.0, 0.0}, {3.0, 0.0}};
  const Eigen::Vector2d h = originSpreadBandwidth(p);
  EXPECT_NEAR(h(0), std::pow(4.0 / 9.0, 0.2), 1e-12);
  EXPECT_EQ(h(0), h(1));
  // circdiff(3π/2, 0) = π/2: distances √(π²/4 + 0) and 0 → s = π/(2√2); h = (4s⁵ / 6)^(1/5).
  const std::vector<VelocityPoint> q{{0.0, 1.5 * kPi}, {0.0, 0.0}};
  const double s = kPi / 2.0 / std::sqrt(2.0);
  EXPECT_NEAR(originSpreadBandwidth(q)(0), std::pow(4.0 * std::pow(s, 5) / 6.0, 0.2), 1e-12);
  EXPECT_EQ(originSpreadBandwidth({{1.0, 1.0}})(0), std::pow(4.0 / 3.0, 0.2));  // s = 1 for n = 1
}

TEST(PresetOptions, AbsoluteMergeJoinsCentresWithinGroupDistance) {
  Rng rng(5);
  // Two tight flows 0.8 rad apart: many bandwidths, but within the absolute distance 1.0.
  auto pts = blob(rng, 200, 1.0, 0.02, 1.0, 0.02);
  const auto b = blob(rng, 100, 1.0, 0.02, 1.8, 0.02);
  pts.insert(pts.end(), b.begin(), b.end());
  CliffFitOptions o;
  o.mode_merge = ModeMerge::kAbsolute;
  const Eigen::Vector2d h = originSpreadBandwidth(pts);
  const auto merged = meanShift(pts, h, o);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_EQ(merged[0].members.size(), 300u);
  EXPECT_NEAR(merged[0].mode(1), 1.0, 0.05);  // the stronger centre keeps the cluster
  o.group_distance = 0.5;
  const auto apart = meanShift(pts, Eigen::Vector2d(0.05, 0.05), o);
  ASSERT_EQ(apart.size(), 2u);
  EXPECT_EQ(apart[0].members.size(), 200u);  // nearest-centre assignment, strongest first
  EXPECT_EQ(apart[1].members.size(), 100u);
  // Centres are rounded to 3 decimals.
  EXPECT_EQ(apart[0].mode(0), std::nearbyint(apart[0].mode(0) * 1000.0) / 1000.0);
}

TEST(PresetOptions, ZeroBelowEpsLeavesFarPointsOut) {
  MixtureComponent c;
  c.weight = 1.0;
  c.mean << 1.0, 1.0;
  c.covariance = Eigen::Matrix2d::Identity() * 0.01;
  std::vector<VelocityPoint> pts{{1.0, 1.0}, {1.0, 1.1}, {1.1, 0.9}, {9.0, 1.0}};  // one far off
  const auto keep = eStepStatistics(pts, {c});
  const auto zero = eStepStatistics(pts, {c}, nullptr, true);
  EXPECT_NEAR(keep[0].n, 1.0, 1e-12);        // the lone component takes every point
  EXPECT_NEAR(zero[0].n, 3.0 / 4.0, 1e-12);  // the far one (density ~e^-3200) takes none
  EXPECT_NEAR(zero[0].s(0), (1.0 + 1.0 + 1.1) / 4.0, 1e-12);
}

TEST(PresetOptions, ClusteredEmDataDropsOutliers) {
  Rng rng(9);
  auto pts = blob(rng, 300, 1.2, 0.1, 2.0, 0.1);
  const std::vector<VelocityPoint> outliers{{3.0, 5.0}, {3.1, 5.1}, {2.9, 5.2}};  // < 5: no cluster
  pts.insert(pts.end(), outliers.begin(), outliers.end());
  CliffFitOptions o;
  o.bandwidth = BandwidthRule::kOriginSpread;
  o.mode_merge = ModeMerge::kAbsolute;
  o.em_init = EmInit::kModeDecade;
  o.em_stop = EmStop::kSum;
  o.em_data = EmData::kClustered;
  const auto clustered = fitCliffMixture(pts, o);
  ASSERT_EQ(clustered.size(), 1u);
  double mean = 0.0;
  for (int i = 0; i < 300; ++i) mean += pts[i](0);
  mean /= 300.0;
  EXPECT_NEAR(clustered[0].mean(0), mean, 1e-6);  // EM on the 300 cluster points: their mean
  o.em_data = EmData::kAll;
  const auto all = fitCliffMixture(pts, o);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_GT(all[0].mean(0), mean + 0.01);  // the outliers pull the one component
  EXPECT_GT(all[0].covariance(1, 1), clustered[0].covariance(1, 1) * 2.0);
}

TEST(PresetOptions, OnlineParametersStateKeepsTheFitAndRounds) {
  Rng rng(3);
  const auto batch = blob(rng, 400, 1.0, 0.1, 1.0, 0.1);
  OnlineCliffOptions o;
  o.fit_state = OnlineCliffOptions::FitState::kParameters;
  o.state_decimals = 5;
  OnlineCliffMap::Cell cell;
  OnlineCliffMap::updateCell(cell, batch, o);
  const auto fit = fitCliffMixture(batch, o.map.fit);
  ASSERT_EQ(cell.components.size(), fit.size());
  for (std::size_t j = 0; j < fit.size(); ++j) {
    EXPECT_NEAR(cell.components[j].mean(0), fit[j].mean(0), 5e-6);
    EXPECT_NEAR(cell.components[j].covariance(1, 1), fit[j].covariance(1, 1), 5e-6);
    EXPECT_EQ(cell.components[j].mean(1) * 1e5, std::nearbyint(cell.components[j].mean(1) * 1e5));
  }
  // The statistics are the batch's E-step of the kept mixture.
  const auto st = eStepStatistics(batch, cell.components);
  EXPECT_NEAR(cell.stats[0].n, st[0].n, 1e-3);
}

TEST(PresetOptions, EmptyCellsKeepTheirImportance) {
  Rng rng(4);
  OnlineCliffOptions o;
  o.map.min_samples = 1;
  o.empty_cells = OnlineCliffOptions::EmptyCells::kKeep;
  std::vector<VelocitySample> s;
  for (int i = 0; i < 2; ++i) s.push_back({0.0, 1, 0.0, 0.0, 1.0, 1.0});  // 2 samples: no fit
  OnlineCliffMap m(o);
  m.update(s, nullptr, 1);
  ASSERT_TRUE(m.cells().count({0, 0}));
  EXPECT_TRUE(m.cells().at({0, 0}).components.empty());
  EXPECT_EQ(m.cells().at({0, 0}).importance, 2.0);
  EXPECT_TRUE(m.locations().empty());
  std::vector<VelocitySample> s2;
  for (const auto& p : blob(rng, 300, 1.0, 0.1, 1.0, 0.1))
    s2.push_back({3600.0, 2, 0.0, 0.0, p(0), p(1)});
  m.update(s2, nullptr, 1);
  EXPECT_EQ(m.cells().at({0, 0}).importance, 0.5 * 2.0 + 300.0);  // λ s + n
  EXPECT_FALSE(m.cells().at({0, 0}).components.empty());
  o.empty_cells = OnlineCliffOptions::EmptyCells::kDrop;
  OnlineCliffMap d(o);
  d.update(s, nullptr, 1);
  EXPECT_FALSE(d.cells().count({0, 0}));
}

TEST(PresetOptions, BoundingBoxGridLeavesOutTheUpperEdge) {
  std::vector<VelocitySample> s{{0.0, 1, 0.2, 0.0, 1.0, 1.0}, {0.0, 1, 2.5, 0.0, 1.0, 1.0}};
  GridBounds b;
  b.cover(s, nullptr, 1.0);
  EXPECT_EQ(b.ix0, 0);
  EXPECT_EQ(b.ix1, 3);  // ceil(2.5): centres 0, 1, 2
  EXPECT_EQ(b.iy0, 0);
  EXPECT_EQ(b.iy1, 1);  // one row where the data span no step
  const auto all = gatherOnGrid(s, nullptr, 1.0, 1.0);
  const auto boxed = gatherOnGrid(s, nullptr, 1.0, 1.0, &b);
  bool has3 = false;
  for (const auto& c : all.cells) has3 = has3 || c.first == 3;
  EXPECT_TRUE(has3);  // x = 3 is within 1 m of 2.5
  for (const auto& c : boxed.cells) {
    EXPECT_LT(c.first, 3);
    EXPECT_EQ(c.second, 0);  // y = −1 and 1 fall outside [0, 1)
  }
}

TEST(PresetConfig, AuthorsPythonSetsTheDefaultsAndKeysOverride) {
  const auto p = writeTemp("authors.yaml",
                           "type: online-cliff\npreset: authors_python\nonline:\n  decay: 0.7\n"
                           "sequence: {utc_offset_h: 9}\n");
  const auto c = loadCliffBuildConfig(p);
  EXPECT_EQ(c.preset, "authors_python");
  EXPECT_EQ(c.cliff.fit.bandwidth, BandwidthRule::kOriginSpread);
  EXPECT_EQ(c.cliff.fit.mode_merge, ModeMerge::kAbsolute);
  EXPECT_EQ(c.online.map.fit.em_init, EmInit::kModeDecade);  // online.map is a copy of cliff
  EXPECT_EQ(c.online.fit_state, OnlineCliffOptions::FitState::kParameters);
  EXPECT_EQ(c.online.decay, 0.7);  // the written key wins
  EXPECT_EQ(c.online.novelty_threshold, 0.1);
  const auto shipped =
      loadCliffBuildConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/online_cliff_authors.yaml");
  EXPECT_EQ(shipped.cliff.heading_decimals, 3);
  const auto hourly =
      loadCliffBuildConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/cliff_hourly_authors.yaml");
  EXPECT_EQ(hourly.type, "cliff");
  EXPECT_EQ(hourly.cliff.fit.em_data, EmData::kClustered);
  // The written effective config reads back to the same options.
  const auto again = writeTemp("authors_again.yaml", toYaml(c));
  const auto c2 = loadCliffBuildConfig(again);
  EXPECT_EQ(c2.cliff.grid_extent, GridExtent::kBoundingBox);
  EXPECT_EQ(c2.online.decay, 0.7);
  EXPECT_EQ(toYaml(c2), toYaml(c));
}

TEST(PresetConfig, APresetOfAnotherMapTypeIsAnErrorNamingTheChoices) {
  const auto p = writeTemp("wrong.yaml", "type: cliff\npreset: stefmap_ros\n");
  try {
    loadCliffBuildConfig(p);
    FAIL();
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("wrong.yaml:2: preset = 'stefmap_ros'"), std::string::npos) << m;
    EXPECT_NE(m.find("lhmp, authors_python"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace lhmp::cliff
