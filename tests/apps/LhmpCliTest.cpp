// Integration tests: the lhmp binary on shipped real data, and on the recordings at the data
// location (lhmp::io::dataDir()) where present.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/LhmpCli.hpp"

namespace {

using lhmp::test::kDataDir;
using lhmp::test::kLhmp;
using lhmp::test::kSrc;
using lhmp::test::readJson;
using lhmp::test::run;

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path tmpDir() { return lhmp::test::tmpDir("lhmp_cli_"); }

std::string atcTests() {
  std::string s;
  for (const auto& e : fs::directory_iterator(kDataDir + "/atc/trajectories_20121024_1hz"))
    if (e.path().string().find("_test.csv.gz") != std::string::npos) s += " " + e.path().string();
  return s;
}

TEST(EvalNll, ScoresTheShippedSampleAndWritesPerSampleRows) {
  const auto d = tmpDir();
  const auto r =
      run("eval-nll --map " + kSrc + "/data/atc/cliff_map_20121024_full_day.csv --data " + kSrc +
          "/data/atc/atc-1024-20_test.csv.gz --bounds -60 80 -40 20 --json " +
          (d / "o.json").string() + " --per-sample " + (d / "o.csv").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = readJson(d / "o.json");
  EXPECT_EQ(j["n"].get<int>() + j["excluded"].get<int>(), 1332);  // rows of the 20:00 test file
  EXPECT_GT(j["nll_mean"].get<double>(), -2.0);
  EXPECT_LT(j["nll_mean"].get<double>(), 5.0);
  EXPECT_GE(j["nll_std"].get<double>(), 0.0);
  std::ifstream csv(d / "o.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "t,person_id,x,y,speed,heading,nll");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, j["n"].get<int>());
  // A paired comparison of a file with itself: zero difference.
  const auto c = run("compare-nll " + (d / "o.csv").string() + " " + (d / "o.csv").string() +
                     " --json " + (d / "c.json").string());
  ASSERT_EQ(c.status, 0) << c.output;
  EXPECT_EQ(readJson(d / "c.json")["diff_mean"].get<double>(), 0.0);
}

TEST(EvalNll, BadInputGivesOneClearMessageAndNonZeroExit) {
  const auto d = tmpDir();
  const std::string map = " --map " + kSrc + "/data/atc/cliff_map_20121024_full_day.csv";
  auto r = run("eval-nll" + map + " --data /no/such/file.csv --json " + (d / "o.json").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("/no/such/file.csv: cannot open"));
  r = run("eval-nll" + map + " --data " + kSrc + "/tests/data/atc_non_numeric.csv --json " +
          (d / "o.json").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("atc_non_numeric.csv:2: field 4 (y)"));
  r = run("eval-nll" + map + " --data x --data-format parquet --json " + (d / "o.json").string());
  EXPECT_THAT(r.output, HasSubstr("data format 'parquet' is unknown"));
  r = run("eval-nll --map " + kSrc + "/tests/data/atc_small.csv --map-format cliff-xml --data " +
          kSrc + "/tests/data/atc_small.csv --json " + (d / "o.json").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("malformed XML"));
  EXPECT_FALSE(fs::exists(d / "o.json"));
}

TEST(Convert, PublishedXmlToOursAndBackScoresTheSame) {
  const auto d = tmpDir();
  const std::string xml = kSrc + "/tests/data/cliff_small.xml";
  ASSERT_EQ(
      run("convert --map " + xml + " --to lhmp-discrete --out " + (d / "m.lhmp").string()).status,
      0);
  ASSERT_EQ(run("convert --map " + (d / "m.lhmp").string() + " --to cliff-xml --out " +
                (d / "m.xml").string())
                .status,
            0);
  const std::string data =
      " --data " + kSrc + "/tests/data/generic_positions.csv --data-format csv";
  ASSERT_EQ(run("eval-nll --map " + xml + data + " --json " + (d / "a.json").string()).status, 0);
  ASSERT_EQ(
      run("eval-nll --map " + (d / "m.xml").string() + data + " --json " + (d / "b.json").string())
          .status,
      0);
  EXPECT_EQ(readJson(d / "a.json")["nll_mean"], readJson(d / "b.json")["nll_mean"]);
}

TEST(Render, FlowFieldPanelsAndNllHeatMapAreWritten) {
  const auto d = tmpDir();
  const std::string map = " --map " + kSrc + "/data/atc/cliff_map_20121024_full_day.csv";
  auto r =
      run("render" + map + " --bounds -20 0 -10 10 --times 0,3600 --png " + (d / "f.png").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("in 2 panel(s)"));
  EXPECT_GT(fs::file_size(d / "f.png"), 1000u);
  r = run("render" + map + " --data " + kSrc +
          "/data/atc/atc-1024-20_test.csv.gz --nll --step 2 --png " + (d / "n.png").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("NLL heat map of 1332 samples"));
  r = run("render" + map + " --png " + (d / "bad.png").string() + " --min-weight 2");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("--min-weight = 2; must be in [0, 1]"));
}

// Flow pictures: each cell's heaviest component, the others only from --others-min-weight (0:
// every component from --min-weight, as before; 1: the heaviest alone), a bad value named.
TEST(Render, OthersMinWeightChoosesWhichComponentsBesideTheHeaviestAreDrawn) {
  const auto d = tmpDir();
  const std::string base = "render --map " + kSrc + "/data/atc/cliff_map_20121024_full_day.csv" +
                           " --bounds -20 0 -10 10 --time 0 --png " + (d / "w.png").string();
  const auto arrows = [&](const std::string& extra) {
    const auto r = run(base + extra);
    EXPECT_EQ(r.status, 0) << r.output;
    const auto at = r.output.find("flow field: ");
    return at == std::string::npos ? -1 : std::stoi(r.output.substr(at + 12));
  };
  const int all = arrows(" --others-min-weight 0"), fallback = arrows(""),
            heaviest = arrows(" --others-min-weight 1");
  EXPECT_GT(heaviest, 100);  // one arrow per cell
  EXPECT_GT(fallback, heaviest);
  EXPECT_GT(all, fallback);
  EXPECT_EQ(arrows(" --others-min-weight 0.25"), fallback);
  EXPECT_EQ(arrows(" --others-min-weight 1 --min-weight 0"), heaviest);
  const auto r = run(base + " --others-min-weight 1.5");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("--others-min-weight"));
}

// `lhmp train --ensemble K`: one model file with K members, a log with every member, and a map
// that eval-nll, export and a resumed run read as any other.
TEST(Train, EnsembleFlagWritesOneFileWithEveryMember) {
  const auto d = tmpDir();
  const std::string model = (d / "e.nemo").string();
  const std::string data = " --data " + kSrc + "/data/atc/atc-1024-20_train.csv.gz";
  auto r = run("train --config " + kSrc + "/configs/demo/nemo.yaml" + data +
               " --epochs 1 --ensemble 2 --out " + model);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("an ensemble of 2 members (seeds 42 to 43)"));
  EXPECT_THAT(r.output, HasSubstr("train: ensemble member 2/2 (seed 43)"));
  EXPECT_THAT(r.output, HasSubstr("trained 2 ensemble members"));
  EXPECT_TRUE(fs::exists(model + ".ckpt.member2"));
  std::ifstream in(model + ".log.json");
  const auto log = nlohmann::json::parse(in);
  ASSERT_EQ(log.at("ensemble_members").size(), 2u);
  EXPECT_EQ(log.at("selected_on"), "validation NLL");
  EXPECT_EQ(log["ensemble_members"][1]["seed"], 43);
  EXPECT_EQ(log["ensemble_members"][1]["epochs"].size(), 1u);
  r = run("eval-nll --map " + model + " --data " + kSrc +
          "/data/atc/atc-1024-20_test.csv.gz --json " + (d / "e.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("not found = 0"));
  r = run("train --config " + kSrc + "/configs/demo/nemo.yaml" + data +
          " --epochs 1 --ensemble 2 --resume --out " + model);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("checkpoints already hold 2 ensemble members"));
  r = run("train --config " + kSrc + "/configs/demo/nemo.yaml" + data +
          " --epochs 1 --ensemble 0 --out " + model);
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("--ensemble"));
}

// One person: validation_fraction 0.1 holds out nobody. The best epoch is chosen on the training
// NLL and the log says so (it read as a validation NLL of 0 validation samples).
TEST(Train, WithoutValidationSamplesTheLogSaysWhatChoseTheEpoch) {
  const auto d = tmpDir();
  const std::string one = (d / "one.csv").string();
  { std::ofstream(one) << "1,7,0,0,1,0\n2,7,1,0,1,0\n3,7,2,0,1,0\n"; }
  const std::string model = (d / "one.nemo").string();
  const auto r = run("train --config " + kSrc + "/configs/demo/nemo.yaml --data " + one +
                     " --epochs 1 --out " + model);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("train: note: no validation sample"));
  std::ifstream in(model + ".log.json");
  const auto log = nlohmann::json::parse(in);
  EXPECT_EQ(log.at("validation_samples"), 0);
  EXPECT_EQ(log.at("selected_on"), "training NLL (no validation samples)");
}

TEST(Export, GridAndLocationsOfADiscreteMapReadBackAsMaps) {
  const auto d = tmpDir();
  const std::string model = (d / "m.nemo").string();
  auto r = run("train --config " + kSrc + "/configs/demo/nemo.yaml --data " + kSrc +
               "/data/atc/atc-1024-20_train.csv.gz --epochs 1 --out " + model);
  ASSERT_EQ(r.status, 0) << r.output;
  // The model carries its coverage (lhmp train counts its samples): render --intensity draws it
  // on every 2 m cell of the bounds (70 × 30), both --intensity and --nll is an error.
  r = run("render --map " + model +
          " --intensity --time 1351078200 --bounds -60 80 -40 20 --step 2 --png " +
          (d / "i.png").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("intensity heat map: 2100 cells"));
  r = run("render --map " + model + " --intensity --nll --bounds -60 80 -40 20 --png " +
          (d / "i2.png").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("--intensity and --nll draw different pictures"));
  // On a grid: 3 × 2 locations at step 5 m.
  r = run("export --map " + model + " --bounds 0 10 0 5 --step 5 --time 1351076400 --out " +
          (d / "grid.csv").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("export: 6 locations (3 × 2 grid, step 5 m)"));
  // At the locations of the shipped full-day CLiFF-map, keeping their motion ratios p.
  const std::string cliff = kSrc + "/data/atc/cliff_map_20121024_full_day.csv";
  r = run("export --map " + model + " --locations-from " + cliff +
          " --format lhmp-discrete --time 1351076400 --out " + (d / "at.txt").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("(the locations of " + cliff + ")"));
  // Locations outside the model's bounds [-60, 80] x [-40, 20] get no components.
  EXPECT_THAT(r.output, HasSubstr("outside the model's bounds have no components"));
  // 1 m inside those bounds, every answering CLiFF location is inside them too, so both files
  // find the same samples.
  const std::string data = " --data " + kSrc + "/data/atc/atc-1024-20_test.csv.gz";
  const std::string inside = " --bounds -59 79 -39 19";
  r = run("eval-nll --map " + (d / "at.txt").string() + data + inside + " --json " +
          (d / "at.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = run("eval-nll --map " + cliff + data + inside + " --json " + (d / "cliff.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto at = readJson(d / "at.json"), cl = readJson(d / "cliff.json");
  EXPECT_EQ(at["n"], cl["n"]);
  EXPECT_EQ(at["not_found"], cl["not_found"]);  // same locations, same lookup
  // The published predictor's largest-p lookup works on the exported map (p was copied).
  r = run("predict --map " + (d / "at.txt").string() + data + " --config " + kSrc +
          "/configs/atc/lhmp_published_code.yaml --json " + (d / "p.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  // Errors name the problem.
  r = run("export --map " + model + " --locations-from " + model + " --time 0 --out " +
          (d / "x.csv").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("has no locations; give a discrete map"));
  r = run("export --map " + model + " --locations-from " + cliff + " --step 2 --time 0 --out " +
          (d / "x.csv").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("--locations-from replaces the grid"));
  EXPECT_FALSE(fs::exists(d / "x.csv"));
}

class SharedData : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kDataDir + "/atc/mods/cliff_map_20121024_full_day.csv"))
      GTEST_SKIP() << "no recordings at the data location " << kDataDir;
  }
};

TEST_F(SharedData, AuthorsFullDayMapMatchesTheIndependentProtocol) {
  const auto d = tmpDir();
  const auto r =
      run("eval-nll --map " + kDataDir + "/atc/mods/cliff_map_20121024_full_day.csv --data" +
          atcTests() + " --bounds -60 80 -40 20 --json " + (d / "o.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = readJson(d / "o.json");
  // An independent implementation of the NLL protocol (docs/math.md) gives about 1.43 on these
  // samples (issue #2).
  EXPECT_NEAR(j["nll_mean"].get<double>(), 1.43, 0.01);
  EXPECT_GT(j["n"].get<int>(), 69000);
}

TEST_F(SharedData, AuthorsHourlyOnlineMapsAsOneSequence) {
  const auto d = tmpDir();
  const auto r = run("eval-nll --map " + kSrc +
                     "/configs/atc/authors_online_cliff_hourly.yaml --data" + atcTests() +
                     " --bounds -60 80 -40 20 --utc-offset-h 9 --json " + (d / "o.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = readJson(d / "o.json");
  EXPECT_EQ(j["map_type"], "sequence");
  EXPECT_EQ(j["time_fallback"].get<int>(), 0);  // the authors have a map for every hour, 12:00 too
  EXPECT_EQ(j["by_local_hour"].size(), 12u);
  EXPECT_GT(j["nll_mean"].get<double>(), 0.5);
  EXPECT_LT(j["nll_mean"].get<double>(), 3.0);
}

TEST_F(SharedData, PublishedMapFilesRoundTripThroughOurFormat) {
  const auto d = tmpDir();
  struct Case {
    std::string file, format;
  };
  for (const Case& c :
       {Case{"cliff_map_20121024_full_day.csv", "cliff-matlab-csv"},
        Case{"cliff_map_20121024_middle_area.csv", "cliff-matlab-csv"},
        Case{"cliff_map_atc_planning.xml", "cliff-xml"},
        Case{"online_cliff_20121024_hourly/atc_1024_13_14.csv", "cliff-python-csv"}}) {
    const std::string in = kDataDir + "/atc/mods/" + c.file;
    ASSERT_EQ(run("convert --map " + in + " --map-format " + c.format +
                  " --to lhmp-discrete --out " + (d / "m.lhmp").string())
                  .status,
              0);
    ASSERT_EQ(run("convert --map " + (d / "m.lhmp").string() + " --to " + c.format + " --out " +
                  (d / "back").string())
                  .status,
              0);
    // Same numbers, row by row (text may differ: "1" for "1.0").
    std::ifstream a(in), b(d / "back");
    std::string la, lb;
    std::size_t rows = 0;
    // The XML layout differs in whitespace; its numbers are compared exactly in test_io.
    if (c.format == "cliff-xml") continue;
    while (std::getline(a, la)) {
      ASSERT_TRUE(std::getline(b, lb)) << c.file << " row " << rows;
      std::stringstream sa(la), sb(lb);
      std::string fa, fb;
      while (std::getline(sa, fa, ',')) {
        ASSERT_TRUE(std::getline(sb, fb, ','));
        ASSERT_EQ(std::stod(fa), std::stod(fb)) << c.file << " row " << rows;
      }
      ++rows;
    }
    EXPECT_FALSE(std::getline(b, lb)) << c.file;
    EXPECT_GT(rows, 1000u);
  }
}

}  // namespace
