// lhmp update end to end on the shipped ATC hour: a 1-epoch base, an update seeded from its data
// with --past-data, a chained update reading the replay buffer beside the map, the history in the
// model, and the command's refusals (numbers, --out = --map, --past-data beside a buffer).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "lhmp/nemo/ModelFile.hpp"
#include "support/LhmpCli.hpp"

namespace {

using lhmp::test::kSrc;
using lhmp::test::run;
namespace fs = std::filesystem;

const std::string kTrain = kSrc + "/data/atc/atc-1024-20_train.csv.gz";
const std::string kTest = kSrc + "/data/atc/atc-1024-20_test.csv.gz";
const std::string kNemoCfg = kSrc + "/configs/demo/nemo.yaml";
const std::string kUpdateCfg = kSrc + "/configs/atc/online_nemo.yaml";

std::string firstLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

// A seed-ensemble base (lhmp train --ensemble 2): the update keeps both members, each updated.
TEST(UpdateCli, AnEnsembleBaseStaysAnEnsemble) {
  const auto dir = lhmp::test::tmpDir("lhmp_update_cli_ens_");
  const std::string base = (dir / "base.nemo").string(), u1 = (dir / "u1.nemo").string();
  auto r = run("train --config " + kNemoCfg + " --data " + kTrain +
               " --epochs 1 --ensemble 2 --threads 2 --out " + base + " --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  r = run("update --map " + base + " --past-data " + kTrain + " --data " + kTest + " --config " +
          kUpdateCfg + " --epochs 1 --threads 2 --out " + u1);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("update: ensemble member 2/2"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(u1 + ".ckpt.member2"));
  const lhmp::nemo::NemoModel b = lhmp::nemo::loadModel(base), u = lhmp::nemo::loadModel(u1);
  ASSERT_EQ(u.memberCount(), 2);
  EXPECT_NE(u.memberParams(0), b.memberParams(0));
  EXPECT_NE(u.memberParams(1), b.memberParams(1));
  const auto info = nlohmann::json::parse(u.info_json);
  EXPECT_EQ(info.at("update_history").back().at("ensemble_members").size(), 2u);
}

TEST(UpdateCli, BaseThenTwoUpdatesKeepAHistoryAndAReplayBuffer) {
  const auto dir = lhmp::test::tmpDir("lhmp_update_cli_");
  const std::string base = (dir / "base.nemo").string(), u1 = (dir / "u1.nemo").string(),
                    u2 = (dir / "u2.nemo").string();
  auto r = run("train --config " + kNemoCfg + " --data " + kTrain +
               " --epochs 1 --threads 2 --out " + base + " --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  // The test file stands in for a new hour's recording.
  r = run("update --map " + base + " --past-data " + kTrain + " --data " + kTest + " --config " +
          kUpdateCfg + " --epochs 1 --threads 2 --out " + u1 + " --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(firstLine(u1 + ".replay"), "# lhmp-nemo-replay 1");
  EXPECT_TRUE(fs::exists(u1 + ".log.json"));
  EXPECT_TRUE(fs::exists(u1 + ".update.yaml"));
  r = run("update --map " + u1 + " --data " + kTest + " --epochs 1 --threads 2 --out " + u2 +
          " --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto info = nlohmann::json::parse(lhmp::nemo::loadModel(u2).info_json);
  ASSERT_EQ(info.at("update_history").size(), 2u);
  const auto& h0 = info["update_history"][0];
  EXPECT_EQ(h0.at("data").at(0).get<std::string>(), kTest);
  EXPECT_EQ(h0.at("base_map").get<std::string>(), base);
  EXPECT_GT(h0.at("new_samples").get<int>(), 0);
  EXPECT_EQ(h0.at("options").at("epochs").get<int>(), 1);
  EXPECT_TRUE(h0.contains("updated_at"));
  // The second update replayed the buffer the first one wrote: batch 0 (base data) and 1.
  EXPECT_EQ(info["update_history"][1].at("replay_after").at("batches").get<int>(), 3);
  EXPECT_GT(info["update_history"][1].at("replay_samples").get<int>(), 0);
  EXPECT_TRUE(info.contains("training")) << "the base's training summary is kept";

  r = run("update --map " + u1 + " --data " + kTest + " --out " + u1);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("must differ from --map"), std::string::npos) << r.output;
  r = run("update --map " + u1 + " --past-data " + kTrain + " --data " + kTest + " --out " + u2);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("already holds the past"), std::string::npos) << r.output;
  r = run("update --map " + u1 + " --data " + kTest + " --out " + u2 + " --epochs -5");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("lhmp: error: --epochs = -5; must be >= 1"), std::string::npos)
      << r.output;
}

}  // namespace
