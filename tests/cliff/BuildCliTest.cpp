// Integration: `lhmp build` for every classical type on one small real ETH scene (person split),
// its output scored as it is by `lhmp eval-nll --map`; bad invocations fail with a clear message.
// Skips when the recordings are absent from the data location (lhmp::io::dataDir()).

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/LhmpCli.hpp"

namespace {

namespace fs = std::filesystem;
using CliRun = lhmp::test::Run;
using lhmp::test::kSrc;
using lhmp::test::run;

const std::string kScene = lhmp::test::kDataDir + "/eth_ucy/sgan_format/all_data/biwi_eth.txt";

class BuildCli : public ::testing::TestWithParam<std::array<const char*, 3>> {};

TEST_P(BuildCli, BuildsAMapThatEvalNllScoresAsItIs) {
  if (!fs::exists(kScene)) GTEST_SKIP() << "no recordings at " << kScene;
  const auto [type, config, out_name] = GetParam();
  const fs::path dir = fs::path(LHMP_BINARY_DIR) / "test_build_cli" / type;
  fs::remove_all(dir);
  const std::string out = (dir / out_name).string();  // folder created by lhmp build
  const CliRun b = run(std::string("build --type ") + type + " --config " + kSrc + "/" + config +
                       " --data-format sgan --persons train --data " + kScene + " --out " + out);
  ASSERT_EQ(b.status, 0) << b.output;
  EXPECT_TRUE(fs::exists(out + ".config.yaml"));
  std::ifstream bj(out + ".build.json");
  const auto summary = nlohmann::json::parse(bj);
  EXPECT_GT(summary["samples"].get<int>(), 1000);
  const std::string json = (dir / "nll.json").string();
  const CliRun e = run("eval-nll --map " + out + " --data-format sgan --persons test --data " +
                       kScene + " --json " + json);
  ASSERT_EQ(e.status, 0) << e.output;
  std::ifstream ej(json);
  const auto nll = nlohmann::json::parse(ej);
  const int n = nll["n"].get<int>();
  EXPECT_GT(n, 100);
  EXPECT_LT(nll["not_found"].get<int>(), n / 10);
  const double mean = nll["nll_mean"].get<double>();
  EXPECT_TRUE(std::isfinite(mean));
  // Well below the 27.631 "no information" score, i.e. the map is informative.
  EXPECT_LT(mean, 5.0);
}

INSTANTIATE_TEST_SUITE_P(
    Types, BuildCli,
    ::testing::Values(std::array<const char*, 3>{"cliff", "configs/ethucy/cliff.yaml", "eth.lhmp"},
                      std::array<const char*, 3>{"online-cliff", "configs/ethucy/online_cliff.yaml",
                                                 "eth_online.yaml"},
                      std::array<const char*, 3>{"stef", "configs/ethucy/stef.yaml", "eth.stef"}),
    [](const auto& param_info) {
      std::string s = param_info.param[0];
      for (auto& c : s)
        if (c == '-') c = '_';
      return s;
    });

TEST(BuildCliErrors, MismatchedTypeAndUnknownKeyAreReported) {
  if (!fs::exists(kScene)) GTEST_SKIP() << "no recordings at " << kScene;
  const fs::path dir = fs::path(LHMP_BINARY_DIR) / "test_build_cli";
  fs::create_directories(dir);
  const CliRun r = run("build --type online-cliff --config " + kSrc +
                       "/configs/ethucy/cliff.yaml --data-format sgan --data " + kScene +
                       " --out " + (dir / "x.yaml").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("does not match --type"), std::string::npos) << r.output;
  const fs::path bad = dir / "bad.yaml";
  std::ofstream(bad) << "type: stef\nstef:\n  cell_size: 1\n";
  const CliRun u =
      run("build --type stef --config " + bad.string() + " --data-format sgan --data " + kScene +
          " --out " + (dir / "x.stef").string());
  EXPECT_NE(u.status, 0);
  EXPECT_NE(u.output.find("cell_size"), std::string::npos) << u.output;
}

// Configs whose grid or period tables would not fit are refused with the key, the value and the
// size before the build allocates them (before: 3.9 GB / 4.2 GB within 20 s, never finishing).
TEST(BuildCliErrors, GridAndPeriodTablesBeyondTheLimitsAreRefusedBeforeTheBuild) {
  const fs::path dir = fs::path(LHMP_BINARY_DIR) / "test_build_cli" / "limits";
  fs::create_directories(dir);
  const std::string data = kSrc + "/tests/data/atc_small.csv";
  std::ofstream(dir / "cliff.yaml") << "type: cliff\ncliff:\n  grid_step_m: 1e-6\n";
  const CliRun c = run("build --type cliff --config " + (dir / "cliff.yaml").string() + " --data " +
                       data + " --out " + (dir / "c.lhmp").string());
  EXPECT_EQ(c.status, 1) << c.output;
  EXPECT_NE(c.output.find("lhmp: error: cliff.grid_step_m = 1e-06; the grid over the data (x "
                          "-33.661 .. 47.532, y -24.819 .. 2.608 m, widened by cliff.radius_m = "
                          "1) has 83193001 x 29427001"),
            std::string::npos)
      << c.output;
  std::ofstream(dir / "stef.yaml") << "type: stef\nstef:\n  num_periods: 1000000000\n";
  const CliRun s = run("build --type stef --config " + (dir / "stef.yaml").string() + " --data " +
                       data + " --out " + (dir / "s.stef").string());
  EXPECT_EQ(s.status, 1) << s.output;
  EXPECT_NE(s.output.find("lhmp: error: stef.num_periods = 1000000000; with the data's 1 "
                          "interval(s) of stef.interval_s = 3600 the period tables hold 1e+09 "
                          "entries; at most 2e7"),
            std::string::npos)
      << s.output;
  EXPECT_FALSE(fs::exists(dir / "c.lhmp"));
  EXPECT_FALSE(fs::exists(dir / "s.stef"));
}

}  // namespace
