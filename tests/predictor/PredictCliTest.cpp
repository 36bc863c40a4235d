// Integration tests of `lhmp predict` and `lhmp predict-plot`: an analytic world written to files
// (a uniform CLiFF-map and people walking straight through it), the shipped ATC sample, and errors.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "support/LhmpCli.hpp"

namespace {

using lhmp::test::kDataDir;
using lhmp::test::kLhmp;
using lhmp::test::kSrc;
using lhmp::test::readJson;
using lhmp::test::run;

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path tmpDir() { return lhmp::test::tmpDir("lhmp_predict_"); }

// A uniform flow along +x at 1 m/s on a 1 m grid x ∈ [−5, 90], y ∈ [−3, 3], in the published
// 11-column CLiFF-map format (x, y, θ, ρ, cov in (θ, ρ) order, weight, two ratio columns).
// σ_θ² = 1e−3, σ_ρ² = 1e−2 (det 1e−5 passes the usability test det ≥ 1e−6).
void writeUniformMap(const fs::path& p) {
  std::ofstream out(p);
  for (int x = -5; x <= 90; ++x)
    for (int y = -3; y <= 3; ++y) out << x << "," << y << ",0,1,0.001,0,0,0.01,1,1,1\n";
}

// Three people walking straight along +x at 1.3 m/s (heading 0) for 70 s at 1 Hz, ATC columns
// (t, id, x, y, speed, heading). At 1.3 m/s the speed decay of configs/atc/lhmp.yaml (T = 960 s ·
// 1.3^16 ≈ 18 h) takes about 4 cm off the 78 m walked in 60 s.
void writeWalkers(const fs::path& p) {
  std::ofstream out(p);
  for (int id = 1; id <= 3; ++id)
    for (int i = 0; i < 70; ++i)
      out << 1351040000 + 100 * id + i << "," << id << "," << 1.3 * i << "," << (id - 2)
          << ",1.3,0\n";
}

const std::vector<std::string> kHorizonKeys = {"horizon_s", "n",       "ade_mean",  "ade_std",
                                               "fde_mean",  "fde_std", "ade_min_k", "fde_min_k"};

// The shipped configs/atc/lhmp.yaml with the values of some of its `  key:` lines replaced.
fs::path shippedAtcWith(const fs::path& dir,
                        const std::vector<std::pair<std::string, std::string>>& values) {
  std::ifstream in(kSrc + "/configs/atc/lhmp.yaml");
  std::ostringstream out;
  std::string line;
  std::size_t replaced = 0;
  while (std::getline(in, line)) {
    for (const auto& [key, value] : values)
      if (line.rfind("  " + key + ":", 0) == 0) {
        line = "  " + key + ": " + value;
        ++replaced;
      }
    out << line << "\n";
  }
  EXPECT_EQ(replaced, values.size());  // every key is in the shipped file
  const fs::path p = dir / "atc_without_spread.yaml";
  std::ofstream(p) << out.str();
  return p;
}

TEST(PredictCli, UniformFlowAndStraightWalkersGiveNearZeroErrors) {
  const auto d = tmpDir();
  writeUniformMap(d / "map.csv");
  writeWalkers(d / "walk.csv");
  // The error bounds hold for the shipped sampler without its spread of futures (issue #35:
  // speed noise, stops, position noise and the relaxation toward the map's 1 m/s, which the
  // 1.3 m/s walkers do not follow); the shipped config itself is run below.
  const fs::path bare = shippedAtcWith(d, {{"start_speed_sigma_mps", "0.0"},
                                           {"stop_rate_per_s", "0.0"},
                                           {"position_noise_m_per_sqrt_s", "0.0"},
                                           {"speed_relaxation_time_s", "0.0"}});
  const std::string common =
      " --data " + (d / "walk.csv").string() + " --config " + bare.string() + " --quiet";
  const auto cvm = run("predict --predictor cvm" + common + " --json " + (d / "cvm.json").string());
  ASSERT_EQ(cvm.status, 0) << cvm.output;
  const auto mod =
      run("predict --map " + (d / "map.csv").string() + " --map-format cliff-matlab-csv" + common +
          " --json " + (d / "mod.json").string() + " --csv " + (d / "pred.csv").string() +
          " --png " + (d / "pred.png").string());
  ASSERT_EQ(mod.status, 0) << mod.output;
  const auto jc = readJson(d / "cvm.json");
  const auto jm = readJson(d / "mod.json");
  ASSERT_EQ(jm["horizons"].size(), 6u);
  for (std::size_t h = 0; h < 6; ++h) {
    for (const auto& k : kHorizonKeys) EXPECT_TRUE(jm["horizons"][h].contains(k)) << k;
    EXPECT_DOUBLE_EQ(jm["horizons"][h]["horizon_s"].get<double>(), 10.0 * (h + 1));
    EXPECT_EQ(jm["horizons"][h]["n"].get<int>(), 3);  // 70 points: 66 s after the 4th
    // Constant velocity is exact on a straight walk.
    EXPECT_NEAR(jc["horizons"][h]["ade_mean"].get<double>(), 0.0, 1e-9);
    EXPECT_NEAR(jc["horizons"][h]["fde_mean"].get<double>(), 0.0, 1e-9);
    // The map agrees with the walk: only the sampled heading noise (σ_θ ≈ 0.032 rad per step, a
    // lateral random walk of ≈ 0.25 m after 60 steps) separates prediction and truth.
    EXPECT_LT(jm["horizons"][h]["ade_mean"].get<double>(), 0.5);
    EXPECT_LT(jm["horizons"][h]["fde_mean"].get<double>(), 1.0);
    // The best rollout is at least as good as any rollout (a mean of rollouts can beat it).
    EXPECT_LE(
        jm["horizons"][h]["ade_min_k"].get<double>(),
        jm["horizons"][h]["by_point_prediction"]["sampled_density"]["ade_mean"].get<double>());
    EXPECT_LE(jm["horizons"][h]["ade_min_k"].get<double>(),
              jm["horizons"][h]["ade_avg_k"].get<double>());
  }
  EXPECT_EQ(jm["evaluated"].get<int>(), 3);
  // k and the point prediction as configs/atc/lhmp.yaml ships them.
  const int k = jm["config"]["predictor"]["num_rollouts"].get<int>();
  const auto point = jm["point_prediction"].get<std::string>();
  EXPECT_EQ(point, jm["config"]["evaluation"]["point_prediction"].get<std::string>());
  EXPECT_EQ(jm["rollouts"].get<int>(), 3 * k);
  EXPECT_EQ(jm["unsampled_points"].get<int>(), 0);  // the walk stays on the map
  for (const char* p : {"sampled_density", "executed_density", "mean", "medoid", "weighted_mean",
                        "geometric_median"})
    EXPECT_TRUE(jm["horizons"][5]["by_point_prediction"].contains(p)) << p;
  EXPECT_DOUBLE_EQ(jm["horizons"][5]["by_point_prediction"][point]["ade_mean"].get<double>(),
                   jm["horizons"][5]["ade_mean"].get<double>());
  // Narrow rollouts around the truth: under the standard KDE-NLL (0.01 m floor) their spread
  // along the walk is a few millimetres, so the speed decay's 4 cm shortfall costs nats, but the
  // value stays below the 20-nat clip; at 10 s (no decay to speak of yet) it is low.
  EXPECT_LT(jm["horizons"][5]["kde_nll_mean"].get<double>(), 20.0);
  EXPECT_LT(jm["horizons"][0]["kde_nll_mean"].get<double>(), 5.0);
  EXPECT_TRUE(jm["horizons"][5].contains("kde_nll_std"));
  std::ifstream csv(d / "pred.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line,
            "person_id,trajectory_index,rollout,step,t_s,x_m,y_m,log_density,executed_log_density,"
            "most_likely");
  int rows = 0, most_likely = 0;
  while (std::getline(csv, line)) {
    ++rows;
    most_likely += line.back() == '1';
  }
  EXPECT_EQ(rows, 3 * k * 60);
  // One flagged rollout per trajectory, except for the means and the median, which are no rollout.
  const bool summary = point == "mean" || point == "weighted_mean" || point == "geometric_median";
  EXPECT_EQ(most_likely, summary ? 0 : 3 * 60);
  EXPECT_GT(fs::file_size(d / "pred.png"), 1000u);

  const auto plot =
      run("predict-plot --json " + (d / "cvm.json").string() + " " + (d / "mod.json").string() +
          " --labels cvm mod --metric fde --png " + (d / "curves.png").string());
  ASSERT_EQ(plot.status, 0) << plot.output;
  EXPECT_GT(fs::file_size(d / "curves.png"), 1000u);

  // The shipped config: a spread of futures around the walk. The rollouts' speeds are
  // stratified around the observed 1.3 m/s, so the best of the 20 stays near the truth while
  // the point prediction, the median, lags behind it (stops; the map's 1 m/s); the truth lies
  // inside the KDE's 90 % region at every horizon, and the standing steps of stopped rollouts
  // draw no map sample.
  const auto shipped =
      run("predict --map " + (d / "map.csv").string() + " --map-format cliff-matlab-csv --data " +
          (d / "walk.csv").string() + " --config " + kSrc + "/configs/atc/lhmp.yaml --quiet" +
          " --json " + (d / "shipped.json").string());
  ASSERT_EQ(shipped.status, 0) << shipped.output;
  const auto js = readJson(d / "shipped.json");
  for (std::size_t h = 0; h < 6; ++h) {
    const auto& hj = js["horizons"][h];
    EXPECT_LT(hj["ade_min_k"].get<double>(), 0.1 * hj["horizon_s"].get<double>());
    EXPECT_LE(hj["ade_min_k"].get<double>(), hj["ade_mean"].get<double>());
    EXPECT_DOUBLE_EQ(hj["kde_coverage_90"].get<double>(), 1.0);
    EXPECT_LT(hj["kde_nll_mean"].get<double>(), 20.0);
  }
  EXPECT_GT(js["unsampled_points"].get<int>(), 0);
}

TEST(PredictCli, SameSeedSameResultsForAnyThreadCount) {
  const auto d = tmpDir();
  writeUniformMap(d / "map.csv");
  writeWalkers(d / "walk.csv");
  std::string base = "predict --map " + (d / "map.csv").string() + " --data " +
                     (d / "walk.csv").string() + " --config " + kSrc +
                     "/configs/atc/lhmp.yaml --quiet --seed 7";
  ASSERT_EQ(run(base + " --threads 1 --json " + (d / "a.json").string()).status, 0);
  ASSERT_EQ(run(base + " --threads 2 --json " + (d / "b.json").string()).status, 0);
  EXPECT_EQ(readJson(d / "a.json")["horizons"], readJson(d / "b.json")["horizons"]);
}

TEST(PredictCli, NoisyConstantVelocityAndItsNoiseEstimate) {
  const auto d = tmpDir();
  writeWalkers(d / "walk.csv");
  {
    std::ofstream cfg(d / "noisy.yaml");
    cfg << "cvm:\n  heading_sigma_rad: 0.1\n  speed_sigma_mps: 0.05\n  rollouts: 10\n";
  }
  const auto r = run("predict --predictor cvm --data " + (d / "walk.csv").string() + " --config " +
                     (d / "noisy.yaml").string() + " --quiet --json " + (d / "o.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = readJson(d / "o.json");
  EXPECT_EQ(j["rollouts"].get<int>(), 30);
  EXPECT_DOUBLE_EQ(j["config"]["cvm"]["heading_sigma_rad"].get<double>(), 0.1);
  EXPECT_GT(j["horizons"][0]["ade_min_k"].get<double>(), 0.0);
  // The straight walkers need no noise at all.
  const auto n = run("cvm-noise --data " + (d / "walk.csv").string() + " --config " + kSrc +
                     "/configs/atc/lhmp.yaml --json " + (d / "noise.json").string());
  ASSERT_EQ(n.status, 0) << n.output;
  const auto jn = readJson(d / "noise.json");
  EXPECT_EQ(jn["trajectories"].get<int>(), 3);
  EXPECT_NEAR(jn["pooled"]["heading_rms_rad"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(jn["pooled"]["speed_rms_mps"].get<double>(), 0.0, 1e-9);
  EXPECT_EQ(jn["pooled"]["n"].get<int>(), 18);  // 3 walkers × 6 horizons
  EXPECT_THAT(n.output, HasSubstr("heading_sigma_rad"));
}

TEST(PredictCli, StartStrideCutsWindowsAndThePngStillDraws) {
  const auto d = tmpDir();
  writeUniformMap(d / "map.csv");
  writeWalkers(d / "walk.csv");
  // 70 points at 1 Hz (t = 0 .. 69 s after each walker's first), observe 4 (t0 = start + 3 s),
  // horizons 10..60 s, a start every 5 s: the truth reaches t0 + 10 for starts 0, 5, ..., 55, 12
  // windows per walker; it reaches t0 + 60 for the starts at 0 and 5 only.
  const std::string common = " --data " + (d / "walk.csv").string() + " --config " + kSrc +
                             "/configs/atc/lhmp.yaml --quiet --start-stride 5";
  const auto cvm = run("predict --predictor cvm" + common + " --json " + (d / "cvm.json").string());
  ASSERT_EQ(cvm.status, 0) << cvm.output;
  const auto mod =
      run("predict --map " + (d / "map.csv").string() + " --map-format cliff-matlab-csv" + common +
          " --json " + (d / "mod.json").string() + " --png " + (d / "pred.png").string() +
          " --per-trajectory " + (d / "per.csv").string());
  ASSERT_EQ(mod.status, 0) << mod.output;
  for (const auto& j : {readJson(d / "cvm.json"), readJson(d / "mod.json")}) {
    EXPECT_EQ(j["trajectories"].get<int>(), 3);
    EXPECT_EQ(j["windows"].get<int>(), 36);
    EXPECT_EQ(j["evaluated"].get<int>(), 36);
    EXPECT_DOUBLE_EQ(j["config"]["evaluation"]["start_stride_s"].get<double>(), 5.0);
    EXPECT_EQ(j["horizons"][0]["n"].get<int>(), 36);
    EXPECT_EQ(j["horizons"][5]["n"].get<int>(), 6);
  }
  EXPECT_NEAR(readJson(d / "cvm.json")["horizons"][5]["ade_mean"].get<double>(), 0.0, 1e-9);
  EXPECT_GT(fs::file_size(d / "pred.png"), 1000u);
  const auto bad = run("predict --predictor cvm" + common + " --start-stride -2 --json " +
                       (d / "bad.json").string());
  EXPECT_NE(bad.status, 0);
  EXPECT_THAT(bad.output, HasSubstr("--start-stride"));
}

// People at 2.5 Hz (0.4 s steps) in the generic csv format (t, id, x, y), walking along +x at
// 1 m/s in lanes, some turning north after a while: enough persons for validation and a map.
void writeLanes(const fs::path& p) {
  std::ofstream out(p);
  out << "t,person_id,x,y\n";
  for (int id = 1; id <= 60; ++id)
    for (int i = 0; i < 60; ++i) {
      const double t = 0.4 * i + 2.0 * id;
      const double turn = (id % 3 == 0 && i > 30) ? 0.4 * (i - 30) : 0.0;
      out << t << "," << id << ","
          << 0.4 * std::min(i, 30) + (id % 3 == 0 ? 0.0 : 0.4 * std::max(0, i - 30)) << ","
          << (id % 5) + turn << "\n";
    }
}

TEST(PredictCli, WithoutAConfigTheProtocolFollowsTheRecordingsRate) {
  const auto d = tmpDir();
  writeLanes(d / "lanes.csv");
  const auto r = run("predict --predictor cvm --data " + (d / "lanes.csv").string() +
                     " --data-format csv --json " + (d / "p.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("no --config"));
  EXPECT_THAT(r.output, HasSubstr("2.5 Hz protocol"));
  const auto j = readJson(d / "p.json");
  EXPECT_DOUBLE_EQ(j["config"]["predictor"]["dt_s"].get<double>(), 0.4);
  EXPECT_EQ(j["config"]["evaluation"]["observe_points"].get<int>(), 8);
  ASSERT_EQ(j["horizons"].size(), 2u);
  EXPECT_DOUBLE_EQ(j["horizons"][1]["horizon_s"].get<double>(), 12.0);
  EXPECT_TRUE(j["horizons"][0].contains("kde_coverage_50"));
  EXPECT_TRUE(j["horizons"][0].contains("kde_degenerate_fraction"));
}

TEST(PredictCli, CalibrateWritesAConfigThatPredictAndTheBaselineRead) {
  const auto d = tmpDir();
  writeLanes(d / "lanes.csv");
  const std::string data = " --data " + (d / "lanes.csv").string() + " --data-format csv";
  const auto cal = run("calibrate" + data + " --persons train --map-type cliff --out " +
                       (d / "P.yaml").string() + " --json " + (d / "cal.json").string());
  ASSERT_EQ(cal.status, 0) << cal.output;
  // Every choice is printed and kept in the file's comments.
  for (const char* what :
       {"cvm.start_velocity", "cvm.heading_sigma_rad", "predictor.beta",
        "predictor.mixture_cvm_share", "validation persons", "predictor.component_draw",
        "predictor.speed_relaxation_time_s", "predictor.stop_rate_per_s",
        "predictor.heading_noise_rad_per_sqrt_s", "predictor.position_noise_m_per_sqrt_s",
        "predictor.start_noise_sampling", "predictor.resample_factor",
        "evaluation.weight_temperature"})
    EXPECT_THAT(cal.output, HasSubstr(what)) << what;
  const auto j = readJson(d / "cal.json");
  const auto& c = j["config"];
  // The file holds what was printed (issue #35 item 2: the sampler's spread).
  EXPECT_THAT(cal.output,
              HasSubstr("predictor.start_noise_sampling = " +
                        c["predictor"]["start_noise_sampling"].get<std::string>() + ":"));
  EXPECT_THAT(cal.output, HasSubstr("predictor.component_draw = " +
                                    c["predictor"]["component_draw"].get<std::string>() + ":"));
  EXPECT_THAT(cal.output,
              HasSubstr("evaluation.weight_temperature = " +
                        std::to_string(c["evaluation"]["weight_temperature"].get<int>()) + ":"));
  EXPECT_EQ(c["cvm"]["rollouts"].get<int>(), c["predictor"]["num_rollouts"].get<int>());
  EXPECT_GT(c["cvm"]["heading_sigma_rad"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(c["evaluation"]["kde_bandwidth_growth_mps"].get<double>(), 0.0);
  // The held-back check's commands: build the map, predict with the config, and the noisy CVM.
  ASSERT_EQ(
      run("build --type cliff" + data + " --persons train --out " + (d / "M.lhmp").string()).status,
      0);
  const auto mod = run("predict --map " + (d / "M.lhmp").string() + data +
                       " --persons test --start-stride 4 --config " + (d / "P.yaml").string() +
                       " --json " + (d / "mod.json").string());
  ASSERT_EQ(mod.status, 0) << mod.output;
  const auto cvm =
      run("predict --predictor cvm" + data + " --persons test --start-stride 4 --config " +
          (d / "P.yaml").string() + " --json " + (d / "cvm.json").string());
  ASSERT_EQ(cvm.status, 0) << cvm.output;
  EXPECT_GT(readJson(d / "mod.json")["horizons"][0]["n"].get<int>(), 0);
  EXPECT_EQ(readJson(d / "cvm.json")["rollouts"].get<int>() /
                readJson(d / "cvm.json")["evaluated"].get<int>(),
            c["predictor"]["num_rollouts"].get<int>());
  // A bad map type names the flag.
  const auto bad = run("calibrate" + data + " --map-type grid --out " + (d / "X.yaml").string());
  EXPECT_NE(bad.status, 0);
  EXPECT_THAT(bad.output, HasSubstr("--map-type = 'grid'"));
}

TEST(PredictCli, ErrorsNameTheProblem) {
  const auto d = tmpDir();
  writeWalkers(d / "walk.csv");
  {
    std::ofstream cfg(d / "bad.yaml");
    cfg << "predictor:\n  num_rollout: 5\n";
  }
  auto r = run("predict --predictor cvm --data " + (d / "walk.csv").string() + " --config " +
               (d / "bad.yaml").string() + " --json " + (d / "o.json").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("predictor.num_rollout"));
  r = run("predict --data " + (d / "walk.csv").string() + " --config " + kSrc +
          "/configs/atc/lhmp.yaml --json " + (d / "o.json").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("--map"));
  r = run("predict --predictor best --data " + (d / "walk.csv").string() + " --config " + kSrc +
          "/configs/atc/lhmp.yaml --json " + (d / "o.json").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("known: mod, cvm"));
  EXPECT_FALSE(fs::exists(d / "o.json"));
}

// Issue 37: predictor.min_coverage > 0 with a map that has no coverage (here a model file written
// before coverage existed) is an error naming the key and the map, not a run without the option;
// a map with an intensity (the uniform CLiFF-map's p = 1) takes it.
TEST(PredictCli, MinCoverageNeedsAMapWithCoverage) {
  const auto d = tmpDir();
  writeUniformMap(d / "map.csv");
  writeWalkers(d / "walk.csv");
  {
    std::ofstream cfg(d / "cov.yaml");
    cfg << "predictor:\n  horizon_s: 10\n  min_coverage: 0.1\nevaluation:\n  horizons_s: [10]\n";
  }
  const std::string old_model = kSrc + "/tests/data/nemo_v1_tiny.nemo";
  const std::string common = " --data " + (d / "walk.csv").string() + " --config " +
                             (d / "cov.yaml").string() + " --json " + (d / "o.json").string();
  auto r = run("predict --map " + old_model + common);
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("lhmp: error: predictor.min_coverage = 0.1; needs a map with "
                                  "coverage (an intensity), and the map " +
                                  old_model + " (nemo) has none"));
  EXPECT_FALSE(fs::exists(d / "o.json"));
  r = run("predict --map " + (d / "map.csv").string() + common + " --quiet");
  EXPECT_EQ(r.status, 0) << r.output;
}

TEST(PredictCli, ShippedAtcSampleWithTheAuthorsMap) {
  const std::string map = kSrc + "/data/atc/cliff_map_20121024_full_day.csv";
  const std::string data = kSrc + "/data/atc/atc-1024-20_test.csv.gz";
  if (!fs::exists(map) || !fs::exists(data)) GTEST_SKIP() << "shipped ATC sample not present";
  const auto d = tmpDir();
  const auto r = run("predict --map " + map + " --data " + data + " --config " + kSrc +
                     "/configs/atc/lhmp_published.yaml --quiet --json " + (d / "o.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = readJson(d / "o.json");
  EXPECT_EQ(j["trajectories"].get<int>(), 35);  // persons in the 20:00 test file
  const auto& h10 = j["horizons"][0];
  EXPECT_GT(h10["n"].get<int>(), 0);
  // Loose sanity bounds for 10 s on a real mall (people walk ≈ 1.2 m/s).
  EXPECT_GT(h10["ade_mean"].get<double>(), 0.1);
  EXPECT_LT(h10["ade_mean"].get<double>(), 10.0);
}

TEST(PredictCli, OccupancyOnRealAtcMap) {
  const std::string occ = kSrc + "/configs/atc/map.yaml";
  const std::string data = kSrc + "/data/atc/atc-1024-20_test.csv.gz";
  if (!fs::exists(kDataDir + "/atc/maps/atc-occu-black.png") || !fs::exists(data))
    GTEST_SKIP() << "ATC occupancy image not at the data location " << kDataDir;
  const auto d = tmpDir();
  const auto r = run("predict --predictor cvm --occupancy " + occ + " --data " + data +
                     " --config " + kSrc + "/configs/atc/lhmp.yaml --quiet --json " +
                     (d / "o.json").string() + " --png " + (d / "o.png").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(readJson(d / "o.json")["occupancy"].is_string());
  EXPECT_GT(fs::file_size(d / "o.png"), 1000u);
}

}  // namespace
