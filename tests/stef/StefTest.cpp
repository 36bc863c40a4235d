// STeF-map with FreMEn (docs/classical.md): golden FreMEn fits, the 1.5·T duration rule, a flow
// that switches direction at known hours, the heading-only density and the file format.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/stef/StefMap.hpp"

namespace lhmp::stef {
namespace {

constexpr std::uint64_t kSeed = 4242;

TEST(Fremen, RecoversAPeriodicSignalExactlyFromAWeekOfHourlyStates) {
  // 168 hourly states spanning one week: the candidate frequencies i/week are orthogonal on this
  // sampling, so mean, amplitude and phase come out to rounding error.
  const double T = 604800.0 / 28.0;  // 6 h
  std::vector<double> t, s;
  for (int k = 0; k < 168; ++k) {
    t.push_back(3600.0 * k);
    s.push_back(0.5 + 0.4 * std::cos(kTwoPi * t.back() / T - 0.3));
  }
  const FremenModel m = fitFremen(t, s, {});
  EXPECT_NEAR(m.mean, 0.5, 1e-12);
  ASSERT_EQ(m.components.size(), 2u);
  EXPECT_NEAR(m.components[0].period_s, T, 1e-9);
  EXPECT_NEAR(m.components[0].amplitude, 0.2, 1e-12);  // p = ḡ + 2A cos(·): A = 0.4 / 2
  EXPECT_NEAR(m.components[0].phase_rad, 0.3, 1e-12);
  EXPECT_NEAR(m.components[1].amplitude, 0.0, 1e-12);
  EXPECT_NEAR(m.predict(12345.0), 0.5 + 0.4 * std::cos(kTwoPi * 12345.0 / T - 0.3), 1e-12);
}

TEST(Fremen, PeriodsLongerThanTwoThirdsOfTheDurationAreNotUsed) {
  // 11 hourly states (10 h observed): only T ≤ 10 h / 1.5 = 6.67 h qualify, i.e. i ≥ 26.
  std::vector<double> t, s;
  for (int k = 0; k <= 10; ++k) {
    t.push_back(3600.0 * k);
    s.push_back(k < 5 ? 1.0 : 0.0);
  }
  const FremenModel m = fitFremen(t, s, {});
  for (const auto& c : m.components) EXPECT_LE(1.5 * c.period_s, 36000.0);
  // A few minutes of data admit no period: the model is static.
  const FremenModel flat = fitFremen({0.0, 60.0, 120.0}, {1.0, 0.0, 0.5}, {});
  EXPECT_TRUE(flat.components.empty());
  EXPECT_NEAR(flat.predict(1e6), 0.5, 1e-15);
}

TEST(Fremen, PredictionIsClippedToTheUnitInterval) {
  FremenModel m;
  m.mean = 0.9;
  m.components.push_back({3600.0, 0.4, 0.0});
  EXPECT_EQ(m.predict(0.0), 1.0);
  EXPECT_NEAR(m.predict(1800.0), 0.1, 1e-12);
  m.mean = 0.1;
  EXPECT_EQ(m.predict(1800.0), 0.0);
}

TEST(Stef, HeadingBinsAreCentredOnMultiplesOf45Degrees) {
  const double deg = kPi / 180.0;
  EXPECT_EQ(headingBin(0.0), 0);
  EXPECT_EQ(headingBin(22.4 * deg), 0);
  EXPECT_EQ(headingBin(22.5 * deg), 1);
  EXPECT_EQ(headingBin(-22.5 * deg), 0);
  EXPECT_EQ(headingBin(2 * kPi - 1e-9), 0);
  EXPECT_EQ(headingBin(kPi), 4);
  EXPECT_EQ(headingBin(10.0), headingBin(10.0 - 2 * kPi));
}

// A 3 m × 3 m patch whose flow heads east (0) in the first 3 h of every 6 h and west (π) in the
// other 3 h, over two days.
std::vector<VelocitySample> switchingFlow(Rng& rng) {
  std::uniform_real_distribution<double> u(0.0, 3.0), ut(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::vector<VelocitySample> out;
  for (int hour = 0; hour < 48; ++hour)
    for (int i = 0; i < 200; ++i) {
      const double t = 3600.0 * (hour + ut(rng));
      const bool east = (hour % 6) < 3;
      out.push_back({t, i, u(rng), u(rng), 1.0, wrapTo2Pi((east ? 0.0 : kPi) + noise(rng))});
    }
  return out;
}

TEST(Stef, FlowThatSwitchesDirectionAtKnownHoursIsPredicted) {
  Rng rng(kSeed);
  const StefMap map = buildStefMap(switchingFlow(rng), {}, 2);
  const auto cell = map.nearestCell(1.0, 1.0);
  ASSERT_TRUE(cell);
  // Third day (extrapolation): hour 49.5 is an east phase, 52.5 a west phase.
  const auto east = map.binProbabilities(*cell, 3600.0 * 49.5);
  const auto west = map.binProbabilities(*cell, 3600.0 * 52.5);
  EXPECT_GT(east[0], 0.6) << "seed " << kSeed;
  EXPECT_LT(east[4], 0.2);
  EXPECT_GT(west[4], 0.6);
  EXPECT_LT(west[0], 0.2);
  // Scored density P_bin / (2π/8) over heading.
  const auto ll = map.logLikelihood(1.0, 1.0, 3600.0 * 49.5, {1.0, 0.0});
  ASSERT_TRUE(ll);
  EXPECT_NEAR(*ll, std::log(east[0] / (kTwoPi / 8)), 1e-12);
  EXPECT_FALSE(map.hasMixtures());
  EXPECT_FALSE(map.query(1.0, 1.0, 0.0));
}

TEST(Stef, ShortRecordingGivesAStaticMap) {
  Rng rng(kSeed);
  auto s = switchingFlow(rng);
  // Keep the first hour only, cut into 10-minute intervals: 50 min observed admits no period.
  std::vector<VelocitySample> first;
  for (const auto& v : s)
    if (v.t_s < 3600.0) first.push_back(v);
  StefOptions o;
  o.interval_s = 600.0;
  const StefMap map = buildStefMap(first, o, 1);
  for (const auto& c : map.cells())
    for (const auto& b : c.bins) EXPECT_TRUE(b.components.empty());
  const auto p0 = map.binProbabilities(0, 0.0), p1 = map.binProbabilities(0, 1e7);
  for (int b = 0; b < kBins; ++b) EXPECT_EQ(p0[b], p1[b]);
}

TEST(Stef, MissesOutsideTheRadiusAndFloorsEmptyBins) {
  std::vector<VelocitySample> s;
  for (int i = 0; i < 10; ++i) s.push_back({100.0 * i, i, 0.0, 0.0, 1.0, 0.0});
  const StefMap map = buildStefMap(s, {}, 1);
  ASSERT_EQ(map.cells().size(), 1u);
  EXPECT_FALSE(map.logLikelihood(1.01, 0.0, 0.0, {1.0, 0.0}));
  EXPECT_TRUE(map.logLikelihood(1.0, 0.0, 0.0, {1.0, 0.0}));  // radius inclusive
  const auto p = map.binProbabilities(0, 0.0);
  EXPECT_NEAR(p[0], 1.0, 1e-12);
  EXPECT_NEAR(*map.logLikelihood(0.0, 0.0, 0.0, {1.0, kPi}), -DensityFloors::kMaxNll, 1e-9);
  EXPECT_NEAR(*map.logLikelihood(0.0, 0.0, 0.0, {1.0, 0.1}), std::log(8.0 / kTwoPi), 1e-12);
}

TEST(Stef, SamplesFollowTheBinProbabilitiesAndHaveNoSpeed) {
  Rng rng(kSeed);
  const StefMap map = buildStefMap(switchingFlow(rng), {}, 2);
  const auto cell = *map.nearestCell(1.0, 1.0);
  const double t = 3600.0 * 49.5;
  const auto p = map.binProbabilities(cell, t);
  std::array<int, kBins> hits{};
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const auto v = map.sample(1.0, 1.0, t, rng);
    ASSERT_TRUE(v);
    EXPECT_TRUE(std::isnan(v->speed_mps));
    ++hits[headingBin(v->heading_rad)];
  }
  // Binomial standard error ≤ 0.0036 at n = 20000; allow 5.
  for (int b = 0; b < kBins; ++b) EXPECT_NEAR(hits[b] / double(n), p[b], 0.018) << "bin " << b;
}

TEST(Stef, FileRoundTripsAndLoadsThroughTheRegistry) {
  Rng rng(kSeed);
  const StefMap map = buildStefMap(switchingFlow(rng), {}, 2);
  const auto dir = std::filesystem::path(LHMP_BINARY_DIR) / "test_stef_tmp";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "switching.stef").string();
  writeStef(path, map);
  registerMapFormats();
  registerMapFormats();  // idempotent
  const auto loaded = io::loadMap(path);
  ASSERT_TRUE(loaded);
  EXPECT_EQ(loaded->typeName(), "stef");
  for (double t : {0.0, 5000.0, 3600.0 * 52.5})
    for (double h : {0.0, 1.0, kPi})
      EXPECT_EQ(*loaded->logLikelihood(1.0, 2.0, t, {1.0, h}),
                *map.logLikelihood(1.0, 2.0, t, {1.0, h}));
}

TEST(Stef, MalformedFileNamesTheLine) {
  const auto dir = std::filesystem::path(LHMP_BINARY_DIR) / "test_stef_tmp";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "bad.stef").string();
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("lhmp-stef 1\ncell_size_m 1\norder 2\ncells 1\n0 0 0.5 x\n", f);
    std::fclose(f);
  }
  try {
    readStef(path);
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find(":5"), std::string::npos) << e.what();
  }
}

// num_periods = 1e9 would allocate 1e9 candidate periods and cos/sin tables of intervals x 1e9
// doubles (before: 4.2 GB in 20 s); the table size is checked against the data first.
TEST(Stef, CandidatePeriodTablesBeyondTheLimitAreRefusedBeforeAllocation) {
  Rng rng(kSeed);
  const auto samples = switchingFlow(rng);
  StefOptions o;
  o.num_periods = 1'000'000'000;
  try {
    buildStefMap(samples, o, 1);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("stef.num_periods = 1000000000; with the data's ", 0), 0u) << m;
    EXPECT_NE(m.find("entries; at most 2e7"), std::string::npos) << m;
  }
  // Zero-filled missing intervals count every interval between the first and the last.
  o = {};
  o.interval_s = 1e-6;
  o.missing_intervals = StefOptions::MissingIntervals::kZero;
  EXPECT_THROW(buildStefMap(samples, o, 1), InvalidArgument);
  o = {};
  o.num_periods = 1'000'000'000;
  EXPECT_THROW(fitFremen({0.0, 1.0}, {0.0, 1.0}, o), InvalidArgument);
}

TEST(Stef, OptionsRejectBadValues) {
  StefOptions o;
  o.interval_s = 0.0;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = {};
  o.order = -1;
  EXPECT_THROW(o.validate(), InvalidArgument);
}

}  // namespace
}  // namespace lhmp::stef

#include "lhmp/stef/StefConfig.hpp"

namespace lhmp::stef {
namespace {

TEST(StefConfig, ShippedConfigsLoadAndUnknownKeysAreErrors) {
  const auto o = loadStefConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/stef.yaml");
  EXPECT_EQ(o.order, 2);
  EXPECT_EQ(o.interval_s, 3600.0);
  const auto eth = std::string(LHMP_SOURCE_DIR) + "/configs/ethucy/stef.yaml";
  if (std::filesystem::exists(eth)) {
    EXPECT_NO_THROW(loadStefConfig(eth));
  }
  const auto dir = std::filesystem::path(LHMP_BINARY_DIR) / "test_stef_tmp";
  std::filesystem::create_directories(dir);
  const auto p = (dir / "bad.yaml").string();
  {
    std::FILE* f = std::fopen(p.c_str(), "w");
    std::fputs("type: stef\nstef:\n  bins: 16\n", f);
    std::fclose(f);
  }
  EXPECT_THROW(loadStefConfig(p), ParseError);
}

TEST(StefConfig, ErrorsNameFileLineKeyValueAndRuleAndToYamlReadsBack) {
  const auto dir = std::filesystem::path(LHMP_BINARY_DIR) / "test_stef_tmp";
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& text) {
    const auto p = (dir / "cfg.yaml").string();
    std::FILE* f = std::fopen(p.c_str(), "w");
    std::fputs(text.c_str(), f);
    std::fclose(f);
    return p;
  };
  const auto message = [&](const std::string& text) {
    try {
      loadStefConfig(write(text));
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const std::string p = (dir / "cfg.yaml").string();
  EXPECT_EQ(message("type: stef\nstef:\n  order: 1\n  cell_size_m: -0.5\n"),
            p + ":4: stef.cell_size_m = -0.5; must be finite and > 0");
  EXPECT_EQ(message("stef:\n  num_periods: 0\n"), p + ":2: stef.num_periods = 0; must be >= 1");
  EXPECT_EQ(message("# a STeF map\ntype: cliff\n"), p + ":2: type = 'cliff'; must be stef");
  EXPECT_NE(message("type: stef\nsteff: {}\n")
                .find(":2: unknown key 'steff'; known keys: type, preset, stef"),
            std::string::npos);
  EXPECT_EQ(message("stef:\n  order: two\n"), p + ":2: stef.order = 'two'; must be an integer");
  EXPECT_NE(message("stef:\n  bins: 16\n")
                .find(":2: unknown key 'stef.bins'; known keys: cell_size_m, interval_s, origin_s, "
                      "order, num_periods, longest_period_s, min_duration_factor, radius_m"),
            std::string::npos);
  StefOptions o;
  o.cell_size_m = 0.4;
  o.interval_s = 40.0;
  o.origin_s = -1e9;
  o.order = 0;
  o.min_duration_factor = 1.0 / 3.0;
  const StefOptions back = loadStefConfig(write(toYaml(o)));
  EXPECT_EQ(toYaml(back), toYaml(o));
  EXPECT_EQ(back.min_duration_factor, o.min_duration_factor);
  EXPECT_EQ(back.origin_s, o.origin_s);
  EXPECT_EQ(loadStefConfig(write("type: stef\n")).longest_period_s, StefOptions{}.longest_period_s);
}

TEST(Stef, BuildDoesNotDependOnThreadCount) {
  Rng rng(kSeed);
  const auto samples = switchingFlow(rng);
  const StefMap one = buildStefMap(samples, {}, 1), two = buildStefMap(samples, {}, 2);
  ASSERT_EQ(one.cells().size(), two.cells().size());
  for (std::size_t i = 0; i < one.cells().size(); ++i)
    for (int b = 0; b < kBins; ++b) {
      EXPECT_EQ(one.cells()[i].bins[b].mean, two.cells()[i].bins[b].mean);
      ASSERT_EQ(one.cells()[i].bins[b].components.size(), two.cells()[i].bins[b].components.size());
    }
}

}  // namespace
}  // namespace lhmp::stef
