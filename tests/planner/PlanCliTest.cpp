// Integration tests of `lhmp plan`: a synthetic corridor with a published-format CLiFF-map file,
// and the real ATC map with the authors' CLiFF-map where the data location has it.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "support/LhmpCli.hpp"

namespace {

using lhmp::test::kDataDir;
using lhmp::test::kLhmp;
using lhmp::test::kSrc;
using lhmp::test::readJson;
using lhmp::test::run;

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

fs::path tmpDir() { return lhmp::test::tmpDir("lhmp_plan_cli_"); }

// A 20 × 10 m free corridor (0.1 m/px) and a 1 m CLiFF grid in the published 11-column format
// (x, y, θ, ρ, Σ in (θ, ρ) order, weight, q, p): upper half flows +x, lower half −x.
void writeCorridor(const fs::path& d) {
  cv::Mat img(100, 200, CV_8UC1, cv::Scalar(255));
  cv::imwrite((d / "corridor.png").string(), img);
  std::ofstream(d / "corridor.yaml") << "image: corridor.png\nresolution: 0.1\n"
                                        "origin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                                        "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
  std::ofstream m(d / "corridor_cliff.csv");
  for (int x = 0; x <= 20; ++x)
    for (int y = 0; y <= 10; ++y) {
      const double heading = y >= 5 ? 0.0 : 3.141592653589793;
      m << x << "," << y << "," << heading << ",0.5,0.09,0,0,0.04,1,1,0.5\n";
    }
  std::ofstream(d / "plan.yaml") << "state_space: r2\niterations: 1500\nrange_m: 2.0\n"
                                    "robot_radius_m: 0.2\nseed: 3\ncost: dtc\nw_c: 0.1\n";
}

std::string corridorArgs(const fs::path& d) {
  return "plan --map " + (d / "corridor_cliff.csv").string() +
         " --map-format cliff-matlab-csv --occupancy " + (d / "corridor.yaml").string() +
         " --config " + (d / "plan.yaml").string();
}

}  // namespace

TEST(PlanCli, WritesTheIssuesJsonKeysCsvAndPng) {
  const auto d = tmpDir();
  writeCorridor(d);
  const auto r =
      run(corridorArgs(d) + " --start 1 4 --goal 19 4 --time 0 --json " + (d / "p.json").string() +
          " --csv " + (d / "p.csv").string() + " --png " + (d / "p.png").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(d / "p.json");
  const auto j = nlohmann::json::parse(in);
  std::set<std::string> keys;
  for (const auto& kv : j.items()) keys.insert(kv.key());
  // Issue #6's keys, then issue #15's, then issue #36's, then the query time T ("time").
  EXPECT_EQ(keys, (std::set<std::string>{
                      "solved", "length_m", "mod_cost", "total_cost", "against_flow_fraction",
                      "time_s", "iterations", "mod_cost_timed", "against_flow_fraction_weighted",
                      "cost_table_s", "guide_s", "search_s", "people_cost", "time"}));
  EXPECT_EQ(j["time"].get<double>(), 0.0);
  EXPECT_THAT(r.output, Not(HasSubstr("no --time")));
  // A static map: the timed MoD cost is the proxy's (up to the order of the sums).
  EXPECT_NEAR(j["mod_cost_timed"].get<double>(), j["mod_cost"].get<double>(),
              1e-9 * j["mod_cost"].get<double>());
  EXPECT_TRUE(j["solved"].get<bool>());
  EXPECT_EQ(j["iterations"].get<int>(), 1500);
  EXPECT_LT(j["against_flow_fraction"].get<double>(), 0.3);  // it takes the +x lane
  EXPECT_TRUE(fs::exists(d / "p.effective.yaml"));
  std::ifstream csv(d / "p.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "x_m,y_m,yaw_rad");
  EXPECT_FALSE(cv::imread((d / "p.png").string()).empty());
  // The plain shortest path (--w-c 0) goes against the flow.
  const auto p =
      run(corridorArgs(d) + " --w-c 0 --start 1 4 --goal 19 4 --json " + (d / "q.json").string());
  ASSERT_EQ(p.status, 0) << p.output;
  // Without --time it plans at T = 0 and says so; the JSON records T.
  EXPECT_THAT(p.output, HasSubstr("plan: note: no --time; planning at T = 0"));
  std::ifstream in2(d / "q.json");
  const auto q = nlohmann::json::parse(in2);
  EXPECT_EQ(q["time"].get<double>(), 0.0);
  EXPECT_GT(q["against_flow_fraction"].get<double>(), 0.8);
  EXPECT_GT(q["mod_cost"].get<double>(), j["mod_cost"].get<double>());
}

// --png-compare draws a second path (an lhmp plan --csv) under the planned one, its pieces
// coloured along / against the flow: y = 2 m lies in the −x lane, so a path to +x there is
// against the flow (orange), one to −x along it (light blue); neither colour is drawn without it.
TEST(PlanCli, PngCompareDrawsASecondPathColouredByTheFlow) {
  const auto d = tmpDir();
  writeCorridor(d);
  std::ofstream(d / "east.csv") << "x_m,y_m,yaw_rad\n2,2,0\n10,2,0\n18,2,0\n";
  std::ofstream(d / "west.csv") << "x_m,y_m,yaw_rad\n18,2,3.14\n10,2,3.14\n2,2,3.14\n";
  const std::string common = corridorArgs(d) + " --start 1 6 --goal 19 6 --time 0 --json " +
                             (d / "c.json").string() + " --png " + (d / "c.png").string() +
                             " --png-px-per-m 40";
  // Pixels of exactly that colour in the band 1.5 m < y < 2.5 m (the map's 10 m at 40 px/m below
  // the 40 px top margin: image rows 340 to 380), well below the legend.
  const auto count = [&](cv::Vec3b bgr) {
    const cv::Mat img = cv::imread((d / "c.png").string());
    EXPECT_GT(img.rows, 400);
    int n = 0;
    for (int r = 340; r < 380 && r < img.rows; ++r)
      for (int c = 0; c < img.cols; ++c) n += img.at<cv::Vec3b>(r, c) == bgr;
    return n;
  };
  const cv::Vec3b orange(14, 127, 255), light_blue(240, 200, 120);  // shortestPathStyle, BGR
  auto r = run(common);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(count(orange), 0);
  EXPECT_EQ(count(light_blue), 0);
  r = run(common + " --png-compare " + (d / "east.csv").string() + " --png-compare-label east");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_GT(count(orange), 300);
  EXPECT_EQ(count(light_blue), 0);
  r = run(common + " --png-compare " + (d / "west.csv").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_GT(count(light_blue), 300);
  EXPECT_EQ(count(orange), 0);
  // The JSON is the planned path's, with or without a compared one.
  EXPECT_TRUE(readJson(d / "c.json")["solved"].get<bool>());
  // Errors: no --png, a label alone, --pairs, a file without x_m / y_m, a bad number.
  r = run(corridorArgs(d) + " --start 1 6 --goal 19 6 --json " + (d / "e.json").string() +
          " --png-compare " + (d / "east.csv").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("--png-compare draws into --png; give --png"));
  r = run(common + " --png-compare-label x");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("--png-compare-label needs --png-compare"));
  std::ofstream(d / "bad.csv") << "a,b\n1,2\n";
  r = run(common + " --png-compare " + (d / "bad.csv").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("bad.csv:1: the header names no x_m and y_m columns"));
  std::ofstream(d / "nan.csv") << "x_m,y_m\n1,2\n3,oops\n";
  r = run(common + " --png-compare " + (d / "nan.csv").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("nan.csv:3"));
}

TEST(PlanCli, BadInputGivesOneClearMessageAndNonZeroExit) {
  const auto d = tmpDir();
  writeCorridor(d);
  const auto off =
      run(corridorArgs(d) + " --start 1 4 --goal 25 4 --json " + (d / "x.json").string());
  EXPECT_NE(off.status, 0);
  EXPECT_THAT(off.output, HasSubstr("goal (25, 4) is off the occupancy map"));
  std::ofstream(d / "bad.yaml") << "iterations: 10\ncolour: red\n";
  const auto bad = run("plan --map " + (d / "corridor_cliff.csv").string() +
                       " --map-format cliff-matlab-csv --occupancy " +
                       (d / "corridor.yaml").string() + " --config " + (d / "bad.yaml").string() +
                       " --start 1 4 --goal 19 4 --json " + (d / "x.json").string());
  EXPECT_NE(bad.status, 0);
  EXPECT_THAT(bad.output, HasSubstr("unknown key 'colour'"));
  EXPECT_FALSE(fs::exists(d / "x.json"));
}

// Bad input (docs/planner.md, "Bad input"): refused with the flag, key or file before any planning.
TEST(PlanCli, BadPairsOutDirFlagsAndMapsAreRefusedBeforePlanning) {
  const auto d = tmpDir();
  writeCorridor(d);
  const std::string pairs = (d / "pairs.yaml").string(), out = (d / "out").string();
  const auto refused = [&](const std::string& args, const std::string& message) {
    const auto r = run(corridorArgs(d) + " " + args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_THAT(r.output, HasSubstr(message)) << args;
  };
  // A pair's name is its files' stem: "../escape" wrote DIR/../escape_aware.csv (exit 0).
  std::ofstream(pairs) << "pairs:\n  - {name: ../escape, start: [1, 4], goal: [19, 4], time: 0}\n";
  refused("--pairs " + pairs + " --out-dir " + out,
          pairs + ":2: pairs[0].name = '../escape'; must be a plain file name stem");
  EXPECT_FALSE(fs::exists(d / "escape_aware.csv"));
  std::ofstream(pairs) << "pairs:\n  - {name: a, start: [1, 4], goal: [19, 4], time: 0}\n"
                          "  - {name: a, start: [1, 4], goal: [18, 4], time: 0}\n";
  refused("--pairs " + pairs + " --out-dir " + out,
          pairs + ":3: pairs[1].name = 'a'; must be unique: line 2 has it");
  // --out-dir naming a file: std::filesystem's "cannot create directories: Not a directory".
  std::ofstream(pairs) << "pairs:\n  - {name: a, start: [1, 4], goal: [19, 4], time: 0}\n";
  refused("--pairs " + pairs + " --out-dir " + pairs,
          "--out-dir = '" + pairs + "'; is a file, not a directory");
  // Flags of the other mode, silently ignored before.
  const std::string single = " --start 1 4 --goal 19 4 --json " + (d / "x.json").string();
  refused(single + " --baseline-w-c 0",
          "--baseline-w-c plans a second path for every pair of "
          "--pairs; a single query has none");
  refused(single + " --out-dir " + out, "--out-dir is the output folder of --pairs");
  refused(single + " --no-png", "--no-png is for --pairs");
  refused("--pairs " + pairs + " --out-dir " + out + " --json " + (d / "x.json").string(),
          "--json, --csv and --png are a single query's outputs; --pairs writes into --out-dir");
  // 1e-6 m between flow arrows hung (2e14 arrows); 1e6 over the 20 × 10 m map at most.
  refused(single + " --png " + (d / "x.png").string() + " --png-arrow-spacing 1e-6",
          "--png-arrow-spacing = 1e-06; must be >= 0.0142 on this map (at most 1e6 flow arrows "
          "over " +
              (d / "corridor.yaml").string() + ", 20 × 10 m; this spacing would draw 2e+14)");
  // A picture scale too large for the canvas limit is refused before planning (after it before:
  // the plan ran, the JSON was written, then the PNG was refused).
  refused(single + " --png " + (d / "x.png").string() + " --png-px-per-m 1e4",
          "--png-px-per-m = 10000; too large for " + (d / "corridor.yaml").string() +
              " (viz: canvas of ");
  EXPECT_FALSE(fs::exists(d / "x.json"));
  refused("--pairs " + pairs + " --out-dir " + out + " --png-px-per-m 1e4",
          "--png-px-per-m = 10000; too large for ");
  // A grid the map makes too fine names the config (std::bad_alloc before).
  std::ofstream(d / "fine.yaml") << "state_space: r2\nguide_cell_m: 1e-6\n";
  const auto fine =
      run("plan --map " + (d / "corridor_cliff.csv").string() +
          " --map-format cliff-matlab-csv --occupancy " + (d / "corridor.yaml").string() +
          " --config " + (d / "fine.yaml").string() + single);
  EXPECT_NE(fine.status, 0);
  EXPECT_THAT(fine.output,
              HasSubstr((d / "fine.yaml").string() + ": guide_cell_m = 1e-06; must be >= "));
  // An implausible occupancy YAML names itself and the key (OMPL's messages before).
  std::ofstream(d / "huge.yaml") << "image: corridor.png\nresolution: 1e30\norigin: [0, 0, 0]\n";
  const auto huge = run("plan --map " + (d / "corridor_cliff.csv").string() +
                        " --map-format cliff-matlab-csv --occupancy " + (d / "huge.yaml").string() +
                        " --config " + (d / "plan.yaml").string() + single);
  EXPECT_NE(huge.status, 0);
  EXPECT_THAT(huge.output, HasSubstr((d / "huge.yaml").string() +
                                     ": resolution = 1e+30; must be <= 500 for the 200 × 100 "
                                     "px image"));
  EXPECT_THAT(huge.output, Not(HasSubstr("OMPL")));
  EXPECT_FALSE(fs::exists(d / "x.json"));
  // The goal at the start: a plan of one state at once (17 s and "not solved" before).
  const auto same = run(corridorArgs(d) + " --start 5 4 --goal 5 4 --time 0 --json " +
                        (d / "s.json").string() + " --csv " + (d / "s.csv").string());
  ASSERT_EQ(same.status, 0) << same.output;
  const auto s = readJson(d / "s.json");
  EXPECT_TRUE(s["solved"].get<bool>());
  EXPECT_EQ(s["length_m"].get<double>(), 0.0);
  std::ifstream csv(d / "s.csv");
  std::string header, row, none;
  std::getline(csv, header);
  std::getline(csv, row);
  EXPECT_EQ(row, "5,4,0");
  EXPECT_FALSE(std::getline(csv, none));
}

TEST(PlanCli, AtcPairsWithTheAuthorsCliffMapStayInFreeSpace) {
  const std::string map = kDataDir + "/atc/mods/cliff_map_20121024_full_day.csv";
  if (!fs::exists(map)) GTEST_SKIP() << "shared ATC data not present";
  const auto d = tmpDir();
  const auto r = run("plan --map " + map + " --map-format cliff-matlab-csv --occupancy " + kSrc +
                     "/configs/atc/map.yaml --config " + kSrc + "/configs/atc/plan.yaml --pairs " +
                     kSrc + "/configs/atc/plan_pairs.yaml --out-dir " + d.string() +
                     " --iterations 1500 --baseline-w-c 0");
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(d / "summary.json");
  const auto s = nlohmann::json::parse(in);
  ASSERT_GE(s["pairs"].size(), 4u);
  for (const auto& p : s["pairs"]) {
    for (const char* which : {"aware", "baseline"}) {
      EXPECT_TRUE(p[which]["solved"].get<bool>()) << p["name"] << " " << which;
      EXPECT_TRUE(p[which]["all_states_free"].get<bool>()) << p["name"] << " " << which;
      EXPECT_GT(p[which]["mod_cost"].get<double>(), 0.0);
    }
    // One planner answers every pair: a table per time window, not per query.
    EXPECT_EQ(p["baseline"]["cost_table_s"].get<double>(), 0.0);
    EXPECT_FALSE(p["aware"]["cost_curve"].empty());
    EXPECT_TRUE(fs::exists(d / (p["name"].get<std::string>() + ".png")));
  }
}

TEST(PlanCli, PeopleArePredictedAvoidedAndBadRowsAreClearErrors) {
  // Issue #36: a person walking slowly toward the robot's start along y = 4 is present at T,
  // predicted and drawn; nobody before their track; --people needs --time; a bad row names its
  // file and line.
  const auto d = tmpDir();
  writeCorridor(d);
  {
    std::ofstream p(d / "people.csv");
    for (int i = 0; i <= 10; ++i)  // t, id, x, y, speed, heading (the atc layout)
      p << 90 + i << ",7," << 15.0 - 0.1 * i << ",4.0,0.1,3.14159\n";
    p << 105 << ",7,13.5,4.0,0.1,3.14159\n";  // after T: never read by the planner
  }
  const std::string common = corridorArgs(d) + " --start 1 4 --goal 19 4 --predictor-config " +
                             kSrc + "/configs/atc/lhmp.yaml --people " +
                             (d / "people.csv").string();
  const auto r = run(common + " --time 100 --json " + (d / "p.json").string() + " --png " +
                     (d / "p.png").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(d / "p.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["solved"].get<bool>());
  EXPECT_EQ(j["people"]["present"].get<int>(), 1);
  EXPECT_EQ(j["people"]["person_ids"][0].get<int>(), 7);
  EXPECT_GE(j["people_cost"].get<double>(), 0.0);
  EXPECT_TRUE(fs::exists(d / "p.png"));
  // Nobody present at T = 50 (before the track): people_cost 0, the flow-only plan.
  const auto early = run(common + " --time 50 --json " + (d / "e.json").string());
  ASSERT_EQ(early.status, 0) << early.output;
  std::ifstream ein(d / "e.json");
  EXPECT_EQ(nlohmann::json::parse(ein)["people"]["present"].get<int>(), 0);
  // ... and it says so (a time outside the recording planned without a word).
  EXPECT_THAT(early.output, HasSubstr("plan: note: --time 50 is outside the --people recording "
                                      "(90 to 105 s): nobody is observed"));
  EXPECT_THAT(r.output, Not(HasSubstr("outside the --people recording")));
  EXPECT_THAT(r.output, Not(HasSubstr("robot_radius_m")));  // 0.2 m on 0.1 m cells
  // A robot radius under one cell inflates nothing: said (a 1-cell wall's corner can be cut).
  std::ofstream(d / "thin.yaml") << "state_space: r2\niterations: 300\nrange_m: 2.0\n"
                                    "robot_radius_m: 0.05\nseed: 3\ncost: dtc\nw_c: 0.1\n";
  const auto thin = run("plan --map " + (d / "corridor_cliff.csv").string() +
                        " --map-format cliff-matlab-csv --occupancy " +
                        (d / "corridor.yaml").string() + " --config " + (d / "thin.yaml").string() +
                        " --start 1 4 --goal 19 4 --time 100 --json " + (d / "t.json").string());
  EXPECT_EQ(thin.status, 0) << thin.output;
  EXPECT_THAT(thin.output, HasSubstr("plan: warning: robot_radius_m = 0.05 is below the occupancy "
                                     "map's cell of 0.1 m"));
  // --people without --time, and a bad row: one clear message each.
  const auto no_t = run(common + " --json " + (d / "x.json").string());
  EXPECT_NE(no_t.status, 0);
  EXPECT_THAT(no_t.output, HasSubstr("--people needs --time"));
  { std::ofstream(d / "bad.csv") << "90,7,15,4,0.1,3.1\n91,7,abc,4,0.1,3.1\n"; }
  const auto bad = run(corridorArgs(d) + " --start 1 4 --goal 19 4 --time 100 --people " +
                       (d / "bad.csv").string() + " --predictor-config " + kSrc +
                       "/configs/atc/lhmp.yaml --json " + (d / "x.json").string());
  EXPECT_NE(bad.status, 0);
  EXPECT_THAT(bad.output, HasSubstr("bad.csv:2"));
  EXPECT_FALSE(fs::exists(d / "x.json"));
}

TEST(PlanCli, PeopleFlagsAndKeysAreNamedInTheirErrors) {
  const auto d = tmpDir();
  writeCorridor(d);
  {
    std::ofstream p(d / "people.csv");
    for (int i = 0; i <= 10; ++i) p << 90 + i << ",7,6.0,4.0,0.0,0.0\n";
  }
  const std::string args = corridorArgs(d) + " --start 1 4 --goal 19 4 --time 100 --people " +
                           (d / "people.csv").string() + " --json " + (d / "p.json").string();
  // Without --predictor-config, from a folder other than the source tree: the shipped default is
  // found (before: "cannot read config 'configs/atc/lhmp.yaml'", no flag named).
  const std::string cmd = "cd " + d.string() + " && " + kLhmp + " " + args + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(readJson(d / "p.json")["people"]["present"].get<int>(), 1);
  const auto missing = run(args + " --predictor-config " + (d / "nope.yaml").string());
  EXPECT_NE(missing.status, 0);
  EXPECT_THAT(missing.output,
              HasSubstr("--predictor-config = '" + (d / "nope.yaml").string() + "'; no such file"));
  // people.horizon_s beyond the predictor's 1e6 steps: named as the plan config's key (before:
  // "predictor.horizon_s = ...", a key of neither file).
  std::string predictor;
  {
    std::ifstream in(kSrc + "/configs/atc/lhmp.yaml");
    predictor.assign(std::istreambuf_iterator<char>(in), {});
  }
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"dt_s: 1.0", "dt_s: 0.001"},
                                 {"horizon_tolerance_s: 0.1", "horizon_tolerance_s: 0.0001"}}) {
    const auto at = predictor.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    predictor.replace(at, from.size(), to);
  }
  std::ofstream(d / "fine_dt.yaml") << predictor;
  std::ofstream(d / "long.yaml") << "state_space: r2\niterations: 300\nrobot_radius_m: 0.2\n"
                                    "cost: dtc\npeople:\n  horizon_s: 3000\n";
  const auto horizon =
      run("plan --map " + (d / "corridor_cliff.csv").string() +
          " --map-format cliff-matlab-csv --occupancy " + (d / "corridor.yaml").string() +
          " --config " + (d / "long.yaml").string() + " --start 1 4 --goal 19 4 --time 100 " +
          "--people " + (d / "people.csv").string() + " --predictor-config " +
          (d / "fine_dt.yaml").string() + " --json " + (d / "h.json").string());
  EXPECT_NE(horizon.status, 0);
  EXPECT_THAT(horizon.output,
              HasSubstr((d / "long.yaml").string() +
                        ": people.horizon_s = 3000; must be <= 1e6 steps of predictor.dt_s = "
                        "0.001"));
  // --people-risk is for --pairs --people.
  const auto risk = run(args + " --people-risk");
  EXPECT_NE(risk.status, 0);
  EXPECT_THAT(risk.output, HasSubstr("--people-risk needs --pairs and --people"));
}

TEST(PlanCli, PeopleRiskSaysWhatThePredictionPutOnEachPath) {
  // --pairs --people --people-risk: per path the field at the robot every 0.5 s of robot time
  // and per person present the largest share of rollouts within 1 m (one person standing ahead).
  const auto d = tmpDir();
  writeCorridor(d);
  {
    std::ofstream p(d / "people.csv");
    for (int i = 0; i <= 10; ++i) p << 90 + i << ",7,6.0,4.0,0.0,0.0\n";
  }
  std::ofstream(d / "pairs.yaml") << "pairs:\n  - {name: east, start: [1, 4, 0], goal: [19, 4, 0], "
                                     "time: 100}\n";
  const auto r =
      run("plan --map " + (d / "corridor_cliff.csv").string() +
          " --map-format cliff-matlab-csv --occupancy " + (d / "corridor.yaml").string() +
          " --config " + (d / "plan.yaml").string() + " --pairs " + (d / "pairs.yaml").string() +
          " --out-dir " + (d / "out").string() + " --no-png --people-risk --predictor-config " +
          kSrc + "/configs/atc/lhmp.yaml --people " + (d / "people.csv").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(d / "out" / "summary.json");
  const auto s = nlohmann::json::parse(in);
  const auto& p = s["pairs"][0];
  ASSERT_EQ(p["people"]["present"].get<int>(), 1);
  for (const char* which : {"flow_only", "aware"}) {
    const auto& risk = p[which]["people_risk"];
    ASSERT_FALSE(risk["profile"].empty()) << which;
    EXPECT_EQ(risk["profile"][0][0].get<double>(), 0.0);
    const double duration = p[which]["length_m"].get<double>() / 0.5;
    EXPECT_NEAR(risk["profile"].back()[0].get<double>(), duration, 0.051) << which;
    for (const auto& e : risk["profile"]) EXPECT_GE(e[1].get<double>(), 0.0);
    ASSERT_EQ(risk["persons"].size(), 1u);
    const double share = risk["persons"][0]["max_share_1m"].get<double>();
    EXPECT_GE(share, 0.0);
    EXPECT_LE(share, 1.0);
  }
}
