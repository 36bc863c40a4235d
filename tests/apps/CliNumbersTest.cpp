// Command-line numbers are checked like config keys: an out-of-range value fails with one message
// of the config shape, "--flag = value; rule", and a non-zero exit, before any work. So are output
// files that cannot be written (a directory, or a folder that does not exist): refused while
// parsing, before a training or a prediction runs and fails at its end.

#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "support/LhmpCli.hpp"

namespace {

using lhmp::test::kSrc;
using lhmp::test::run;

struct BadNumber {
  const char* args;      ///< the subcommand and its arguments, one value out of range
  const char* expected;  ///< the whole message after "lhmp: error: "
};

class CliNumbers : public ::testing::TestWithParam<BadNumber> {};

TEST_P(CliNumbers, OutOfRangeValueNamesFlagValueAndRule) {
  const BadNumber& c = GetParam();
  const auto r = run(c.args);
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(std::string("lhmp: error: ") + c.expected), std::string::npos)
      << "args: " << c.args << "\noutput: " << r.output;
}

const std::string kTrain = kSrc + "/data/atc/atc-1024-20_train.csv.gz";
const std::string kTest = kSrc + "/data/atc/atc-1024-20_test.csv.gz";
const std::string kCliff = kSrc + "/data/atc/cliff_map_20121024_full_day.csv";
const std::string kMask = kSrc + "/data/atc/map.yaml";
const std::string kNemoCfg = kSrc + "/configs/demo/nemo.yaml";
const std::string kPredictCfg = kSrc + "/configs/atc/lhmp.yaml";

// Kept alive for the test's lifetime: GoogleTest stores the parameter structs by value, with
// pointers into these strings.
// An existing folder, for outputs that are never written (every case is refused first).
const std::string kDir = [] {
  const auto d = std::filesystem::temp_directory_path() / "lhmp_cli_numbers_outputs";
  std::filesystem::create_directories(d);
  return d.string();
}();

const std::vector<std::string>& argStrings() {
  static const std::vector<std::string> a = {
      "train --config " + kNemoCfg + " --data " + kTrain + " --out " + kDir + "/x.nemo --epochs -5",
      "train --config " + kNemoCfg + " --data " + kTrain + " --out " + kDir +
          "/x.nemo --threads -3",
      "eval-nll --map " + kCliff + " --data " + kTest + " --radius 0",
      "eval-nll --map " + kCliff + " --data " + kTest + " --person-modulus 0",
      "eval-nll --map " + kCliff + " --data " + kTest + " --bounds -60 80 -40 inf",
      "eval-nll --map " + kCliff + " --data " + kTest + " --utc-offset-h 30",
      "eval-nll --map " + kCliff + " --data " + kTest + " --utc-offset-h 9 --exclude-hours 24",
      "eval-nll --map " + kCliff + " --data " + kTest + " --data-format sgan --sgan-step-s -0.4",
      "predict --map " + kCliff + " --data " + kTest + " --config " + kPredictCfg + " --json " +
          kDir + "/p.json --png-trajectories 0",
      "plan --map " + kCliff + " --occupancy " + kMask +
          " --start -23 nan --goal 41 -17 --time 1351065600",
      "plan --map " + kCliff + " --occupancy " + kMask +
          " --start -23 1 --goal 41 -17 --time 1351065600 --iterations 0",
      "plan --map " + kCliff + " --occupancy " + kMask +
          " --start -23 1 --goal 41 -17 --time 1351065600 --w-c -1",
      "render --map " + kCliff + " --time 0 --step -1 --png " + kDir + "/r.png",
      "render --map " + kCliff + " --times 0,inf --png " + kDir + "/r.png",
      "render --map " + kCliff + " --time 0 --min-weight 2 --png " + kDir + "/r.png",
      "export --map " + kCliff + " --time 0 --step 0 --out " + kDir + "/e.csv",
      "train --config " + kNemoCfg + " --data " + kTrain + " --out /nonexistent/x.nemo",
      "train-forecaster --kind mlp --data " + kTrain + " --out " + kDir,
      "predict --map " + kCliff + " --data " + kTest + " --json " + kDir + "/p.json --csv " + kDir,
      "calibrate --data " + kTrain + " --out " + kDir + "/p.yaml --json /nonexistent/c.json",
      "--out = '/nonexistent/x.nemo'; its directory '/nonexistent' does not exist",
      "--out = '" + kDir + "'; is a directory, not a file",
      "--csv = '" + kDir + "'; is a directory, not a file",
      "--json = '/nonexistent/c.json'; its directory '/nonexistent' does not exist",
      // 24, 25: plan started 100000 threads and aborted; a seed past 2^64 - 1 ran as 2^64 - 1.
      "plan --map " + kCliff + " --occupancy " + kMask +
          " --start -23 1 --goal 41 -17 --time 1351065600 --threads 100000",
      "predict --predictor cvm --data " + kTest + " --json " + kDir +
          "/p.json --seed 18446744073709551616",
  };
  return a;
}

std::vector<BadNumber> cases() {
  const auto& a = argStrings();
  return {
      {a[0].c_str(), "--epochs = -5; must be >= 1"},
      {a[1].c_str(), "--threads = -3; must be in [0, 1024] (0 = all cores)"},
      {a[2].c_str(), "--radius = 0; must be finite and > 0"},
      {a[3].c_str(), "--person-modulus = 0; must be >= 1"},
      {a[4].c_str(), "--bounds = inf; must be finite"},
      {a[5].c_str(), "--utc-offset-h = 30; must be in [-24, 24]"},
      {a[6].c_str(), "--exclude-hours = 24; must be in [0, 24)"},
      {a[7].c_str(), "--sgan-step-s = -0.4; must be finite and > 0"},
      {a[8].c_str(), "--png-trajectories = 0; must be >= 1"},
      {a[9].c_str(), "--start = nan; must be finite"},
      {a[10].c_str(), "--iterations = 0; must be >= 1"},
      {a[11].c_str(), "--w-c = -1; must be finite and >= 0"},
      {a[12].c_str(),
       "--step = -1; must be finite and >= 0 (0: flow at a discrete map's own "
       "locations, else 1 m cells)"},
      {a[13].c_str(), "--times = inf; must be finite"},
      {a[14].c_str(), "--min-weight = 2; must be in [0, 1]"},
      {a[15].c_str(), "--step = 0; must be finite and > 0"},
      {a[16].c_str(), a[20].c_str()},
      {a[17].c_str(), a[21].c_str()},
      {a[18].c_str(), a[22].c_str()},
      {a[19].c_str(), a[23].c_str()},
      {a[24].c_str(), "--threads = 100000; must be in [0, 1024] (0 = all cores)"},
      {a[25].c_str(), "--seed = 18446744073709551616; must be at most 18446744073709551615"},
  };
}

INSTANTIATE_TEST_SUITE_P(EverySubcommand, CliNumbers, ::testing::ValuesIn(cases()));

TEST(CliNumbers, InRangeValuesStillWork) {
  const auto dir = lhmp::test::tmpDir("lhmp_cli_numbers_");
  const auto r = run("eval-nll --map " + kCliff + " --data " + kTest +
                     " --radius 1.5 --threads 1 --json " + (dir / "nll.json").string());
  EXPECT_EQ(r.status, 0) << r.output;
  const auto s = run("predict --predictor cvm --data " + kTest + " --json " +
                     (dir / "p.json").string() + " --seed 18446744073709551615 --quiet");
  EXPECT_EQ(s.status, 0) << s.output;
}

// --threads 0 is the cores this process may run on: under `taskset -c 0` one (it was every core
// of the machine, so a pinned process ran two threads on one core).
TEST(CliNumbers, ThreadsZeroFollowsTheCpuAffinity) {
  if (std::system("taskset -c 0 true > /dev/null 2>&1") != 0) GTEST_SKIP() << "no taskset";
  const auto dir = lhmp::test::tmpDir("lhmp_cli_affinity_");
  const std::string json = (dir / "p.json").string();
  const int rc =
      std::system(("taskset -c 0 " + lhmp::test::kLhmp + " predict --predictor cvm " + "--data " +
                   kTest + " --threads 0 --quiet --json " + json + " > /dev/null 2>&1")
                      .c_str());
  ASSERT_EQ(rc, 0);
  std::ifstream in(json);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"threads\": 1,"), std::string::npos) << text.substr(0, 400);
}

}  // namespace

// A mean over no sample is no score: a selection that leaves nothing to score is an error, not a
// perfect 0 (eval-nll wrote NLL = 0, predict ADE = 0, cvm-noise σ = 0 as a ready-to-use config),
// and a horizon no window reaches has n = 0 and null metrics, which predict-plot leaves out.
TEST(CliNumbers, NothingToScoreIsAnErrorNotAPerfectZero) {
  namespace fs = std::filesystem;
  const auto dir = lhmp::test::tmpDir("lhmp_cli_nothing_");
  const std::string json = (dir / "out.json").string();
  const std::string none = " --persons train --person-modulus 1";  // every person is test-side
  const auto refused = [&](const std::string& args, const std::string& what) {
    const auto r = run(args);
    EXPECT_NE(r.status, 0) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(what), std::string::npos) << args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(json)) << args;
  };
  refused("eval-nll --map " + kCliff + " --data " + kTest + none + " --json " + json,
          "eval-nll: no sample to score: 0 outside --bounds, ");
  refused("cvm-noise --data " + kTest + none + " --config " + kPredictCfg + " --json " + json,
          "cvm-noise: no window's truth reaches a horizon (0 trajectories");
  refused("cvm-noise --data " + kTest + " --config " + kPredictCfg +
              " --min-displacement 1e9 --json " + json,
          "no sample to estimate the heading noise from");
  refused("predict --predictor cvm --data " + kTest + none + " --config " + kPredictCfg +
              " --json " + json,
          "no window could be scored: of 0 trajectories");

  const std::string cfg = (dir / "far.yaml").string();
  std::ofstream(cfg) << "predictor:\n  dt_s: 1.0\n  horizon_s: 5000.0\nevaluation:\n"
                        "  observe_points: 4\n  horizons_s: [10, 5000]\n";
  const auto r =
      run("predict --predictor cvm --data " + kTest + " --config " + cfg + " --json " + json);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("(no window's truth reaches this horizon)"), std::string::npos)
      << r.output;
  std::ifstream in(json);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"ade_mean\": null"), std::string::npos);
  EXPECT_NE(text.find("\"n\": 0"), std::string::npos);
  const auto plot = run("predict-plot --json " + json + " --png " + (dir / "p.png").string());
  EXPECT_EQ(plot.status, 0) << plot.output;
}

// Options that shape an output not asked for, or a map the predictor does not read, are refused
// rather than ignored.
TEST(CliNumbers, PictureOptionsWithoutThePictureAndAMapForTheConstantVelocityAreRefused) {
  const auto dir = lhmp::test::tmpDir("lhmp_cli_ignored_");
  const std::string base = "predict --data " + kTest + " --config " + kPredictCfg + " --json " +
                           (dir / "p.json").string();
  for (const auto& [args, what] : std::vector<std::pair<std::string, std::string>>{
           {" --map " + kCliff + " --png-horizon 10",
            "--png-horizon shapes the picture of --png, which is not given"},
           {" --map " + kCliff + " --png-window 2", "--png-window shapes the picture of --png"},
           {" --map " + kCliff + " --png-trajectories 3",
            "--png-trajectories shapes the picture of --png"},
           {" --predictor cvm --map " + kCliff,
            "--map: --predictor cvm reads no map (the constant velocity)"}}) {
    const auto r = run(base + args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.output.find(what), std::string::npos) << args << "\n" << r.output;
  }
}

// The image an occupancy YAML names is an input too; sgan options cannot change a cache's times;
// a folder is not a config.
TEST(CliNumbers, TheOccupancyImageSganOptionsOnACacheAndAFolderAsConfigAreRefused) {
  const auto dir = lhmp::test::tmpDir("lhmp_cli_inputs_");
  const std::string image = kSrc + "/data/atc/atc_walkable_0.2m.png";
  for (const auto& [args, what] : std::vector<std::pair<std::string, std::string>>{
           {"render --map " + kCliff + " --occupancy " + kMask + " --time 0 --png " + image,
            "; is the image of --occupancy " + kMask},
           {"plan --map " + kCliff + " --occupancy " + kMask +
                " --start -23 1 --goal 41 -17 --time 1351065600 --png " + image,
            "; is the image of --occupancy"},
           {"predict --predictor cvm --data " + kTest + " --config " + dir.string() + " --json " +
                (dir / "p.json").string(),
            ": is a directory, not a YAML file"},
           {"train --config " + dir.string() + " --data " + kTrain + " --out " +
                (dir / "t.nemo").string(),
            ": is a directory, not a YAML file"}}) {
    const auto r = run(args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.output.find(what), std::string::npos) << args << "\n" << r.output;
  }
  const std::string cache = (dir / "t.lhmpd").string();
  ASSERT_EQ(run("pack " + kTest + " --out " + cache).status, 0);
  const auto r = run("eval-nll --map " + kCliff + " --data " + cache + " --sgan-step-s 4 --json " +
                     (dir / "e.json").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--sgan-step-s applies when sgan files are read or packed; " + cache),
            std::string::npos)
      << r.output;
}

// Outputs that would lose a file or succeed without writing (a probe with full and read-only
// disks, 2026-12-25): eval-nll --per-sample over an input or the --json, a sidecar named from an
// output over an input, '-' taken as a file name, and lost standard output exiting 0.
TEST(CliOutputs, SidecarsPerSampleDashAndLostStdoutAreRefused) {
  const auto dir = lhmp::test::tmpDir("lhmp_cli_outputs_");
  const std::string json = (dir / "e.json").string();
  const std::string copy = (dir / "test.csv.gz").string();
  std::filesystem::copy_file(kTest, copy);
  const std::string plan_cfg = (dir / "q.effective.yaml").string();
  std::filesystem::copy_file(kSrc + "/configs/atc/plan.yaml", plan_cfg);
  const std::string ckpt_data = (dir / "tr.csv.gz.ckpt").string();
  std::filesystem::copy_file(kTrain, ckpt_data);
  for (const auto& [args, what] : std::vector<std::pair<std::string, std::string>>{
           {"eval-nll --map " + kCliff + " --data " + copy + " --json " + json + " --per-sample " +
                copy,
            "--per-sample = '" + copy + "'; is also --data: an output must not overwrite"},
           {"eval-nll --map " + kCliff + " --data " + copy + " --json " + json + " --per-sample " +
                json,
            "; is also --per-sample: two outputs cannot share one file"},
           {"eval-nll --map " + kCliff + " --data " + copy + " --json -",
            "--json = '-'; names a file here, not standard output (give /dev/stdout for that)"},
           {"train --config " + kNemoCfg + " --data " + ckpt_data + " --out " +
                (dir / "tr.csv.gz").string() + " --epochs 1",
            "--out's default checkpoint '" + ckpt_data + "' (named from --out = '" +
                (dir / "tr.csv.gz").string() + "') is also --data"},
           {"plan --map " + kCliff + " --occupancy " + kMask + " --config " + plan_cfg +
                " --start -23 1 --goal 41 -17 --time 1351065600 --json " +
                (dir / "q.json").string(),
            "--json's effective config '" + plan_cfg + "'"}}) {
    const auto r = run(args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.output.find(what), std::string::npos) << args << "\n" << r.output;
  }
  // The inputs are as they were.
  EXPECT_EQ(std::filesystem::file_size(copy), std::filesystem::file_size(kTest));
  EXPECT_EQ(std::filesystem::file_size(ckpt_data), std::filesystem::file_size(kTrain));
  // Given --checkpoint, OUT.ckpt is not written, so it may be anything.
  EXPECT_EQ(run("train --config " + kNemoCfg + " --data " + ckpt_data + " --out " +
                (dir / "tr.csv.gz").string() + " --checkpoint " + (dir / "c.ckpt").string() +
                " --epochs 1 --quiet")
                .status,
            0);
  // Standard output lost: exit 1 with the reason (exit 0 before).
  if (std::filesystem::is_character_file("/dev/full")) {
    // stderr to the pipe we read, stdout to /dev/full.
    const auto toFull = [](const std::string& args) {
      const std::string cmd = lhmp::test::kLhmp + " " + args + " 2>&1 >/dev/full";
      FILE* p = popen(cmd.c_str(), "r");
      std::string out;
      std::array<char, 4096> buf{};
      while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
      const int st = p ? pclose(p) : -1;
      return lhmp::test::Run{WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
    };
    const auto r =
        toFull("eval-nll --map " + kCliff + " --data " + copy + " --json " + json + " --quiet");
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("lhmp: error: standard output: cannot write"), std::string::npos)
        << r.output;
    EXPECT_EQ(toFull("predict --help").status, 1);
  }
}

// A probe of the less-used commands (2026-12-25, afternoon): outputs over a map a manifest lists
// or over the summary view reads beside a --plan CSV, a flow field of 1e-9 m cells (ran for
// ever), --intensity with --times (drew t = 0), pack's sgan options on a cache (ignored),
// time_covered of nothing (a perfect 0), and a file name that is not UTF-8 (the JSON failed
// after the work).
TEST(CliOutputs, ManifestMapsPlanSummaryRenderLimitsPackAndNames) {
  namespace fs = std::filesystem;
  const auto dir = lhmp::test::tmpDir("lhmp_cli_probe_e_");
  const std::string map = (dir / "m.csv").string();
  fs::copy_file(kCliff, map);
  const std::string seq = (dir / "s.yaml").string();
  std::ofstream(seq) << "type: sequence\nmaps:\n  - {start: 9, end: 10, file: m.csv}\n";
  const auto refused = [](const std::string& args, const std::string& what) {
    const auto r = run(args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.output.find(what), std::string::npos) << args << "\n" << r.output;
  };
  const std::string listed = "; is read through --map " + seq + ": an output must not overwrite";
  refused("eval-nll --map " + seq + " --data " + kTest + " --json " + map, listed);
  refused("view --map " + seq + " --out " + map, listed);
  refused("render --map " + seq + " --time 72000 --png " + map, listed);
  EXPECT_EQ(fs::file_size(map), fs::file_size(kCliff));
  const std::string plan = (dir / "pl.csv").string(), summary = (dir / "pl.json").string();
  std::ofstream(plan) << "x\n";
  std::ofstream(summary) << "{}\n";
  refused("view --map " + kCliff + " --plan " + plan + " --out " + summary,
          "--out = '" + summary + "'; is read through --plan " + plan);
  const std::string png = (dir / "r.png").string();
  refused("render --map " + kCliff + " --step 1e-9 --png " + png,
          "arrow cells; at most 1e6 for the flow field");
  // A NeMo model is drawn over the area it was trained on (its normalisation bounds): render's
  // own --help example failed with "give --bounds" before.
  const auto nemo = run("render --map " + kSrc + "/tests/data/nemo_v1_tiny.nemo --time 0 --png " +
                        (dir / "n.png").string());
  EXPECT_EQ(nemo.status, 0) << nemo.output;
  EXPECT_TRUE(fs::exists(dir / "n.png"));
  refused("render --map " + kCliff + " --intensity --times 0,3600 --png " + png,
          "--intensity draws the map at one time: give --time, not --times");
  std::string times = "0";
  for (int i = 1; i < 49; ++i) times += "," + std::to_string(i * 60);
  refused("render --map " + kCliff + " --times " + times + " --png " + png,
          "--times: 49 panels; at most 48");
  EXPECT_FALSE(fs::exists(png));
  const std::string cache = (dir / "c.lhmpd").string();
  ASSERT_EQ(run("pack " + kTest + " --out " + cache + " --quiet").status, 0);
  refused("pack " + cache + " --sgan-step-s 0.1 --out " + (dir / "c2.lhmpd").string(),
          "--sgan-step-s applies when sgan files are packed; " + cache + " is a data cache");
  // The manifest covers 9:00-10:00 only: every 20:00 test sample falls back, time_covered is
  // n = 0 with null means.
  const std::string json = (dir / "e.json").string();
  ASSERT_EQ(run("eval-nll --map " + seq + " --data " + kTest + " --json " + json).status, 0);
  std::ifstream in(json);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = text.find("\"time_covered\"");
  ASSERT_NE(at, std::string::npos) << text;
  const std::string covered = text.substr(at, 200);
  EXPECT_NE(covered.find("\"n\": 0"), std::string::npos) << covered;
  EXPECT_NE(covered.find("\"nll_mean\": null"), std::string::npos) << covered;
  // A recording named in Latin-1: the JSON names it with U+FFFD, exit 0.
  const std::string latin1 = (dir / "d\xff.csv.gz").string();
  fs::copy_file(kTest, latin1);
  const auto r = run("eval-nll --map " + kCliff + " --data '" + latin1 + "' --json " + json);
  EXPECT_EQ(r.status, 0) << r.output;
  std::ifstream in2(json);
  const std::string t2((std::istreambuf_iterator<char>(in2)), std::istreambuf_iterator<char>());
  EXPECT_NE(t2.find("d\xEF\xBF\xBD.csv.gz"), std::string::npos) << t2.substr(0, 300);
}
