// The options of the stefmap_ros preset (docs/classical.md, "Presets") on hand-made data, and the
// preset mechanism of the STeF config.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "lhmp/mod/Error.hpp"
#include "lhmp/stef/StefConfig.hpp"
#include "lhmp/stef/StefMap.hpp"

namespace lhmp::stef {
namespace {

std::string tempPath(const std::string& name) {
  const auto dir = std::filesystem::path(LHMP_BINARY_DIR) / "test_stef_preset_tmp";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// Cell (0, 0) sees heading 0 in hours 0 and 2; cell (5, 0) sees heading 0 in hour 1 only.
std::vector<VelocitySample> gappy() {
  return {{1800.0, 1, 0.0, 0.0, 1.0, 0.0},
          {7200.0 + 1800.0, 1, 0.0, 0.0, 1.0, 0.0},
          {3600.0 + 1800.0, 2, 5.0, 0.0, 1.0, 0.0}};
}

TEST(StefPreset, ZeroMissingIntervalsFeedsZeroStates) {
  StefOptions o;
  o.order = 0;
  const StefMap ours = buildStefMap(gappy(), o, 1);
  EXPECT_EQ(ours.cells()[0].bins[0].mean, 1.0);  // two states of 1
  o.missing_intervals = StefOptions::MissingIntervals::kZero;
  const StefMap zero = buildStefMap(gappy(), o, 1);
  EXPECT_NEAR(zero.cells()[0].bins[0].mean, 2.0 / 3.0, 1e-12);  // 1, 0, 1
  EXPECT_NEAR(zero.cells()[1].bins[0].mean, 1.0 / 3.0, 1e-12);  // 0, 1, 0
}

TEST(StefPreset, GlobalDurationAdmitsPeriodsForEveryCell) {
  // Periods 7200 / i; 1.5 · 3600 ≤ 7200 (the data's span), but cell (5, 0) alone spans 0 s.
  StefOptions o;
  o.longest_period_s = 7200.0;
  o.num_periods = 2;
  o.order = 1;
  o.missing_intervals = StefOptions::MissingIntervals::kZero;
  EXPECT_EQ(buildStefMap(gappy(), o, 1).cells()[1].bins[0].components.size(), 1u);  // zero-filled
  o.missing_intervals = StefOptions::MissingIntervals::kUnknown;
  EXPECT_TRUE(buildStefMap(gappy(), o, 1).cells()[1].bins[0].components.empty());
  o.duration = StefOptions::Duration::kGlobal;
  EXPECT_EQ(buildStefMap(gappy(), o, 1).cells()[1].bins[0].components.size(), 1u);
}

TEST(StefPreset, TruncatedPercentPredictionsAndTheFileKeepsTheFlag) {
  StefCell c;
  for (auto& b : c.bins) b.mean = 0.0;
  c.bins[0].mean = 0.509;  // → 0.50
  c.bins[1].mean = 0.259;  // → 0.25
  const StefMap plain({c}, 1.0, 0, 1.0), cut({c}, 1.0, 0, 1.0, true);
  EXPECT_NEAR(plain.binProbabilities(0, 0.0)[0], 0.509 / 0.768, 1e-12);
  EXPECT_NEAR(cut.binProbabilities(0, 0.0)[0], 0.50 / 0.75, 1e-12);
  const std::string p = tempPath("cut.stef");
  writeStef(p, cut);
  EXPECT_TRUE(readStef(p).truncatesPercent());
  writeStef(p, plain);
  EXPECT_FALSE(readStef(p).truncatesPercent());
}

TEST(StefPreset, ConfigPresetAndOverrides) {
  const std::string p = tempPath("ros.yaml");
  std::ofstream(p) << "type: stef\npreset: stefmap_ros\nstef:\n  truncate_percent: false\n";
  const StefOptions o = loadStefConfig(p);
  EXPECT_EQ(o.missing_intervals, StefOptions::MissingIntervals::kZero);
  EXPECT_EQ(o.duration, StefOptions::Duration::kGlobal);
  EXPECT_FALSE(o.truncate_percent);  // the written key wins
  const std::string q = tempPath("wrong.yaml");
  std::ofstream(q) << "type: stef\npreset: authors_python\n";
  try {
    loadStefConfig(q);
    FAIL();
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("wrong.yaml:2: preset = 'authors_python'"), std::string::npos) << m;
    EXPECT_NE(m.find("lhmp, stefmap_ros"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace lhmp::stef
