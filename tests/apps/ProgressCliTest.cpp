// Integration: progress of `lhmp build`, `predict` and `train` with stderr redirected to a file is
// plain lines (no '\r', one update per line, about every 10 % and the last); --quiet silences it;
// on a terminal (a pseudo-terminal from `script`) the bar is redrawn in place.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/LhmpCli.hpp"

namespace {

namespace fs = std::filesystem;
using lhmp::test::kLhmp;
using lhmp::test::kSrc;
using ::testing::HasSubstr;

const std::string kTrain = kSrc + "/data/atc/atc-1024-20_train.csv.gz";
const std::string kTest = kSrc + "/data/atc/atc-1024-20_test.csv.gz";

fs::path tmpDir() { return lhmp::test::tmpDir("lhmp_progress_cli_"); }

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `lhmp ARGS` with stdout and stderr in files of `dir`; returns the exit code, sets err.
int runToFiles(const std::string& args, const fs::path& dir, std::string& err) {
  const fs::path out = dir / "stdout.txt", log = dir / "stderr.txt";
  const int st =
      std::system((kLhmp + " " + args + " >" + out.string() + " 2>" + log.string()).c_str());
  err = readFile(log);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::vector<std::string> linesWith(const std::string& text, const std::string& what) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.find(what) != std::string::npos) out.push_back(line);
  return out;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The rules of a log: no carriage return, at most one update of `label` per line, between 1 and
// 11 update lines (about every 10 % plus the last), the last one complete.
void expectPlainProgressLines(const std::string& log, const std::string& label) {
  EXPECT_EQ(log.find('\r'), std::string::npos) << log;
  EXPECT_EQ(log.find("\x1b["), std::string::npos) << log;
  const auto lines = linesWith(log, label);
  ASSERT_GE(lines.size(), 1u) << log;
  EXPECT_LE(lines.size(), 11u) << log;
  for (const auto& l : lines) EXPECT_EQ(count(l, label), 1u) << l;
  EXPECT_THAT(lines.back(), HasSubstr("(100 %)")) << log;
}

TEST(ProgressLog, BuildWritesOneUpdatePerLineAndQuietSilencesIt) {
  const auto d = tmpDir();
  const std::string build = "build --type cliff --config " + kSrc +
                            "/configs/ethucy/cliff.yaml --data " + kTrain + " --out " +
                            (d / "m.lhmp").string();
  std::string err;
  ASSERT_EQ(runToFiles(build, d, err), 0) << err;
  expectPlainProgressLines(err, "build: CLiFF locations");
  // Thousands of locations, so there were many more updates than lines: some in between.
  EXPECT_GE(linesWith(err, "build: CLiFF locations").size(), 5u) << err;
  EXPECT_THAT(err, HasSubstr("build: wrote"));
  ASSERT_EQ(runToFiles(build + " --quiet", d, err), 0) << err;
  EXPECT_EQ(err, "");
  ASSERT_EQ(runToFiles("--quiet " + build, d, err), 0) << err;  // before the subcommand too
  EXPECT_EQ(err, "");
}

TEST(ProgressLog, SequenceBuildAndPredictToo) {
  const auto d = tmpDir();
  std::string err;
  ASSERT_EQ(runToFiles("build --type online-cliff --config " + kSrc +
                           "/configs/atc/online_cliff.yaml --data " + kTrain + " --out " +
                           (d / "online.yaml").string(),
                       d, err),
            0)
      << err;
  expectPlainProgressLines(err, "build: online CLiFF batches");
  // A small protocol of our own (the shipped ones are tuned and may change).
  std::ofstream(d / "p.yaml") << "predictor: {dt_s: 1.0, horizon_s: 20.0, num_rollouts: 2}\n"
                                 "evaluation: {observe_points: 4, horizons_s: [10, 20], "
                                 "horizon_tolerance_s: 0.1}\n";
  const std::string predict = "predict --predictor cvm --data " + kTest + " --config " +
                              (d / "p.yaml").string() + " --json " + (d / "p.json").string();
  ASSERT_EQ(runToFiles(predict, d, err), 0) << err;
  expectPlainProgressLines(err, "predict: trajectories");
  // predict's own --quiet spelling keeps working: now the common flag.
  ASSERT_EQ(runToFiles(predict + " --quiet", d, err), 0) << err;
  EXPECT_EQ(err, "");
  EXPECT_THAT(readFile(d / "stdout.txt"), HasSubstr("wrote " + (d / "p.json").string()));
}

TEST(ProgressLog, TrainingEpochsAreLinesAndQuietSilencesThem) {
  const auto d = tmpDir();
  const std::string train = "train --config " + kSrc + "/configs/demo/nemo.yaml --data " + kTrain +
                            " --epochs 3 --out " + (d / "m.nemo").string();
  std::string err;
  ASSERT_EQ(runToFiles(train, d, err), 0) << err;
  EXPECT_EQ(err.find('\r'), std::string::npos) << err;
  // 3 epochs: each crosses a 10 % step, so each has its line with the losses and the ETA.
  const auto epochs = linesWith(err, "epoch ");
  ASSERT_EQ(epochs.size(), 3u) << err;
  EXPECT_THAT(epochs[0], HasSubstr("epoch    1/3"));
  EXPECT_THAT(epochs[2], HasSubstr("epoch    3/3"));
  for (const auto& l : epochs) {
    EXPECT_THAT(l, HasSubstr("train NLL"));
    EXPECT_THAT(l, HasSubstr("ETA"));
    EXPECT_EQ(count(l, "epoch "), 1u) << l;
  }
  ASSERT_EQ(runToFiles(train + " --quiet", d, err), 0) << err;
  EXPECT_EQ(err, "");
  EXPECT_THAT(readFile(d / "stdout.txt"), HasSubstr("model written to"));
}

TEST(ProgressLog, EverySubcommandTakesQuiet) {
  // Every subcommand `lhmp --help` lists ("  name   description" lines after "Subcommands:").
  const auto help = lhmp::test::run("--help");
  ASSERT_EQ(help.status, 0) << help.output;
  std::vector<std::string> subs;
  std::istringstream in(help.output.substr(help.output.find("Subcommands:")));
  for (std::string line; std::getline(in, line);)
    if (line.size() > 3 && line.rfind("  ", 0) == 0 && line[2] != ' ')
      subs.push_back(line.substr(2, line.find(' ', 2) - 2));
  for (const char* known : {"eval-nll", "compare-nll", "convert", "train", "export", "predict",
                            "predict-plot", "build", "plan", "render"})
    EXPECT_NE(std::find(subs.begin(), subs.end(), known), subs.end()) << known;
  // The common flag is known to each (CLI11 refuses unknown options).
  for (const auto& sub : subs) {
    const auto r = lhmp::test::run(sub + " --help");
    EXPECT_EQ(r.status, 0) << sub;
    EXPECT_THAT(r.output, HasSubstr("--quiet")) << sub;
  }
  // And it parses: an invalid run fails on its own error, not on --quiet.
  const auto r = lhmp::test::run("compare-nll --quiet /no/such/a.csv /no/such/b.csv --json " +
                                 (tmpDir() / "c.json").string());
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("/no/such/a.csv"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("quiet")));
  // plan keeps its own --verbose.
  EXPECT_THAT(lhmp::test::run("plan --help").output, HasSubstr("--verbose"));
}

TEST(ProgressTerminal, BarIsRedrawnInPlaceOnATerminal) {
  if (std::system("command -v script >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "no `script` to give the command a terminal";
  const auto d = tmpDir();
  const fs::path log = d / "tty.txt";
  // script(1) runs the command on a pseudo-terminal and copies what it shows to stdout.
  const std::string cmd = "script -qec \"" + kLhmp + " build --type cliff --config " + kSrc +
                          "/configs/ethucy/cliff.yaml --data " + kTrain + " --out " +
                          (d / "m.lhmp").string() + "\" /dev/null >" + log.string() + " 2>&1";
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << readFile(log);
  const std::string out = readFile(log);
  EXPECT_NE(out.find("\rbuild: CLiFF locations ["), std::string::npos) << out;
  EXPECT_THAT(out, HasSubstr("100 %"));
  EXPECT_THAT(out, HasSubstr("locations/s"));
}

}  // namespace
