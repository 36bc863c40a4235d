// NeMo coverage: hand-counted cells and hours, the bounds' edges, static maps, the model file
// round trip and the map's intensity().

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/Coverage.hpp"
#include "lhmp/nemo/ModelFile.hpp"
#include "lhmp/nemo/NemoMap.hpp"

namespace lhmp::nemo {
namespace {

Normalization box() {
  Normalization n;
  n.x_min = 0;
  n.x_max = 10;
  n.y_min = 0;
  n.y_max = 10;
  n.time_mode = TimeMode::kDay;
  return n;
}

VelocitySample at(double x, double y, double t) {
  VelocitySample s;
  s.x_m = x;
  s.y_m = y;
  s.t_s = t;
  return s;
}

// 2 × 2 cells of 5 m, 24 hourly bins: 3 samples in the lower-left cell at 05:xx, 1 upper-right at
// 05:00, 2 lower-right at 13:xx, one outside (not counted).
std::vector<VelocitySample> samples() {
  return {at(1, 1, 5 * 3600 + 10), at(2, 3, 5 * 3600 + 20), at(4.9, 4.9, 5 * 3600 + 3599),
          at(9, 9, 5 * 3600),      at(9, 1, 13 * 3600 + 1), at(10, 0, 13 * 3600 + 2),
          at(11, 5, 5 * 3600)};
}

TEST(Coverage, CountsCellsAndHoursByHand) {
  const Normalization n = box();
  const Coverage c = countCoverage(n, samples(), 2, 2, 24);
  ASSERT_EQ(c.counts.size(), 2u * 2u * 24u);
  EXPECT_EQ(c.reference_count, 3.0f);
  const auto count = [&](int bin, int row, int col) { return c.counts[(bin * 2 + row) * 2 + col]; };
  EXPECT_EQ(count(5, 0, 0), 3.0f);
  EXPECT_EQ(count(5, 1, 1), 1.0f);
  EXPECT_EQ(count(13, 0, 1), 2.0f);  // (10, 0): the upper x edge belongs to the last cell
  double total = 0;
  for (const float v : c.counts) total += v;
  EXPECT_EQ(total, 6.0);  // (11, 5) is outside the bounds
  EXPECT_DOUBLE_EQ(*c.value(n, 3, 3, 5 * 3600 + 1800), 1.0);
  EXPECT_DOUBLE_EQ(*c.value(n, 7, 2, 13 * 3600 + 60), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(*c.value(n, 7, 2, 14 * 3600), 0.0);  // an hour without samples
  EXPECT_FALSE(c.value(n, -0.1, 2, 0).has_value());
  // The reference is the 95th percentile of the non-empty cells, not the largest: one cell with
  // 100 samples among 39 with 1 leaves the others at 1 / 1 (rank ceil(0.95 · 40) = 38 is a 1).
  std::vector<VelocitySample> many;
  for (int i = 0; i < 100; ++i) many.push_back(at(0.1, 0.1, 0));
  for (int k = 1; k < 40; ++k) many.push_back(at(0.1 + 0.25 * k, 9.9, 0));
  const Coverage skewed = countCoverage(n, many, 40, 1, 1);
  EXPECT_EQ(skewed.reference_count, 1.0f);
  EXPECT_DOUBLE_EQ(*skewed.value(n, 0.1, 0.1, 0), 1.0);  // capped
  EXPECT_DOUBLE_EQ(*skewed.value(n, 5.05, 5, 0), 1.0);
  EXPECT_NO_THROW(c.validate());
}

TEST(Coverage, StaticMapsUseOneBinAndBadSizesAreRefused) {
  Normalization n = box();
  n.time_mode = TimeMode::kStatic;
  const Coverage c = countCoverage(n, samples(), 2, 2, 24);
  EXPECT_EQ(c.nt, 1);
  EXPECT_EQ(c.counts[0], 3.0f);
  EXPECT_EQ(c.counts[1], 2.0f);
  EXPECT_EQ(c.counts[3], 1.0f);
  EXPECT_THROW(countCoverage(n, samples(), 0, 2, 24), InvalidArgument);
  Coverage bad = c;
  bad.counts.pop_back();
  EXPECT_THROW(bad.validate(), InvalidArgument);
  bad = c;
  bad.counts[0] = -1;
  EXPECT_THROW(bad.validate(), InvalidArgument);
}

NemoModel smallModel() {
  NemoModel m;
  m.network.grid_height = 5;
  m.network.grid_width = 6;
  m.network.grid_features = 4;
  m.network.spatial_hidden = 16;
  m.network.spatial_out = 8;
  m.network.siren_hidden = 16;
  m.normalization = box();
  const Network<float> net(m.network);
  m.params.resize(net.numParams());
  std::mt19937_64 rng(3);
  net.initialise(m.params.data(), rng);
  return m;
}

TEST(Coverage, TravelsWithTheModelFileAndIsTheMapsIntensity) {
  const auto dir = std::filesystem::path(LHMP_BINARY_DIR) / "test_nemo_coverage_tmp";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "m.nemo").string();
  NemoModel m = smallModel();
  saveModel(path, m);
  EXPECT_FALSE(loadModel(path).coverage.has_value());
  EXPECT_FALSE(NemoMap(loadModel(path), 1).intensity(3, 3, 0).has_value());
  EXPECT_FALSE(NemoMap(loadModel(path), 1).hasIntensity()) << "no coverage: no intensity at all";

  m.coverage = countCoverage(m.network, m.normalization, samples());
  EXPECT_EQ(m.coverage->nx, 6);
  EXPECT_EQ(m.coverage->ny, 5);
  saveModel(path, m);
  const NemoModel back = loadModel(path);
  ASSERT_TRUE(back.coverage.has_value());
  EXPECT_EQ(back.coverage->counts, m.coverage->counts);
  EXPECT_EQ(back.coverage->reference_count, m.coverage->reference_count);
  EXPECT_EQ(back.params, m.params);
  const NemoMap map(back, 1);
  EXPECT_TRUE(map.hasIntensity());
  // Cells of 10/6 × 2 m: (9, 1) and (10, 0) share the last column's first row at 13:xx (the
  // largest count, 2); every other sample has a cell of its own.
  EXPECT_EQ(back.coverage->reference_count, 2.0f);
  EXPECT_DOUBLE_EQ(*map.intensity(9.5, 0.5, 13 * 3600 + 5), 1.0);
  EXPECT_DOUBLE_EQ(*map.intensity(1.2, 1.5, 5 * 3600 + 5), 0.5);
  EXPECT_DOUBLE_EQ(*map.intensity(9, 9, 5 * 3600 + 5), 0.5);
  EXPECT_DOUBLE_EQ(*map.intensity(9, 9, 6 * 3600 + 5), 0.0);
  EXPECT_FALSE(map.intensity(10.5, 9, 0).has_value());
}

}  // namespace
}  // namespace lhmp::nemo
