// lhmp update end to end on the shipped ATC hour: a 1-epoch base, an update seeded from its data
// with --past-data, a chained update reading the replay buffer beside the map, the history in the
// model, and the command's refusals (numbers, --out = --map, --past-data beside a buffer).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "lhmp/io/TextFile.hpp"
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

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The first `rows` rows of an ATC recording as plain CSV (t,id,x,y,speed,heading), x moved by
// dx [m], then `extra` rows of the same first person 2 km east (x + 2000).
std::string atcRows(const std::string& path, std::size_t rows, double dx, int extra,
                    std::size_t* written = nullptr) {
  lhmp::io::LineReader in(path);
  std::string line, out, first;
  std::size_t n = 0;
  while (n < rows && in.next(line)) {
    if (line.empty()) continue;
    const auto f = lhmp::io::splitFields(line, ",");
    const double x = std::stod(std::string(f[2])) + dx;
    std::string row = std::string(f[0]) + "," + std::string(f[1]) + "," + std::to_string(x) + "," +
                      std::string(f[3]) + "," + std::string(f[4]) + "," + std::string(f[5]);
    if (first.empty()) first = line;
    out += row + "\n";
    ++n;
  }
  const auto f = lhmp::io::splitFields(first, ",");
  for (int k = 0; k < extra; ++k)
    out += std::to_string(std::stod(std::string(f[0])) + 1000 + k) + "," + std::string(f[1]) + "," +
           std::to_string(std::stod(std::string(f[2])) + 2000) + "," + std::string(f[3]) + "," +
           std::string(f[4]) + "," + std::string(f[5]) + "\n";
  if (written) *written = n + extra;
  return out;
}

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
  // refused while parsing, as every command's output that names one of its inputs
  EXPECT_NE(r.output.find("; is also --map: an output must not overwrite the command's input"),
            std::string::npos)
      << r.output;
  r = run("update --map " + u1 + " --past-data " + kTrain + " --data " + kTest + " --out " + u2);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("already holds the past"), std::string::npos) << r.output;
  r = run("update --map " + u1 + " --data " + kTest + " --out " + u2 + " --epochs -5");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("lhmp: error: --epochs = -5; must be >= 1"), std::string::npos)
      << r.output;
}

// Issue 37: new samples outside the model's normalisation bounds are refused by default, before
// anything is written, naming the file, the count and the key; update.spatial = drop leaves them
// out with a count; an update whose best validation NLL is above the density floor's (27.631) is
// refused with both numbers and writes nothing (the previous OUT stays as it was).
TEST(UpdateCli, OutOfBoundsSamplesAndAHopelessUpdateAreRefused) {
  const auto dir = lhmp::test::tmpDir("lhmp_update_cli_bounds_");
  const std::string base = (dir / "base.nemo").string(), out = (dir / "u.nemo").string();
  auto r = run("train --config " + kNemoCfg + " --data " + kTrain +
               " --epochs 1 --threads 2 --out " + base + " --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  std::size_t total = 0;
  const std::string far = (dir / "far.csv").string();
  lhmp::io::writeFileAtomically(far, atcRows(kTest, 600, 0.0, 2, &total));
  // far alone: beside kTest its first 600 rows would be persons twice at one time (refused).
  r = run("update --map " + base + " --data " + far + " --epochs 1 --threads 2 --out " + out);
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("new samples lie outside the model's spatial normalisation bounds x "
                          "[-60, 80], y [-40, 20] m (" +
                          far + ": 2); update.spatial = refuse"),
            std::string::npos)
      << r.output;
  for (const std::string& p :
       {out, out + ".replay", out + ".update.yaml", out + ".ckpt", out + ".log.json"})
    EXPECT_FALSE(fs::exists(p)) << p;

  const std::string drop = (dir / "drop.yaml").string();
  lhmp::io::writeFileAtomically(drop, "update:\n  spatial: drop\n  epochs: 1\n");
  r = run("update --map " + base + " --data " + far + " --config " + drop + " --threads 2 --out " +
          out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("update: 2 of " + std::to_string(total) +
                          " new samples outside x [-60, 80], y [-40, 20] m dropped "
                          "(update.spatial = drop)"),
            std::string::npos)
      << r.output;
  const auto entry =
      nlohmann::json::parse(lhmp::nemo::loadModel(out).info_json).at("update_history").back();
  EXPECT_EQ(entry.at("new_samples"), total - 2);
  EXPECT_EQ(entry.at("outside_bounds"), 2);

  // Every new sample 2 km east, trained where it lies: hopeless, refused; the earlier u.nemo stays.
  const std::string hopeless = (dir / "hopeless.csv").string(),
                    cfg = (dir / "extrapolate.yaml").string();
  lhmp::io::writeFileAtomically(hopeless, atcRows(kTest, 600, 2000.0, 0));
  lhmp::io::writeFileAtomically(cfg, "update:\n  spatial: extrapolate\n  epochs: 1\n");
  const std::string before = readAll(out), replay_before = readAll(out + ".replay");
  r = run("update --map " + base + " --data " + hopeless + " --config " + cfg +
          " --threads 2 --out " + out);
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("update: 600 of 600 new samples outside"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("lhmp: error: update: the best validation NLL of the update is "),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find(", above the density floor's NLL 27.631"), std::string::npos) << r.output;
  EXPECT_EQ(readAll(out), before) << "the previous model is untouched";
  EXPECT_EQ(readAll(out + ".replay"), replay_before);
  EXPECT_FALSE(fs::exists(out + ".ckpt")) << "the refused run's checkpoint is removed";
}

// Outputs named from --out (OUT.replay, …) or the map's replay buffer (MAP.replay) that would
// overwrite an input or another output are refused before anything is read or written (before:
// exit 0, the map's replay buffer replaced by the new model or by the JSON log).
TEST(UpdateCli, OutputsOnTheMapsReplayBufferOrOnEachOtherAreRefused) {
  const auto dir = lhmp::test::tmpDir("lhmp_update_cli_paths_");
  const std::string map = (dir / "u1.nemo").string(), u3 = (dir / "u3.nemo").string();
  std::ofstream(map) << "model";
  std::ofstream(map + ".replay") << "replay";
  auto r = run("update --map " + map + " --data " + kTest + " --out " + map + ".replay");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--out = '" + map + ".replay'; is also --map's replay buffer"),
            std::string::npos)
      << r.output;
  r = run("update --map " + map + " --data " + kTest + " --out " + u3 + " --log " + u3 + ".replay");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--log = '" + u3 +
                          ".replay'; is also --out's replay buffer: two "
                          "outputs cannot share one file"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(readAll(map), "model");
  EXPECT_EQ(readAll(map + ".replay"), "replay");
  EXPECT_FALSE(fs::exists(u3));
  fs::remove_all(dir);
}

// lhmp train that diverges (no finite NLL) or fails on its data writes neither the model nor the
// config beside it (before: the random initialisation written, exit 0; OUT.config.yaml rewritten
// beside an older model it no longer described).
TEST(TrainCli, ADivergedOrFailedRunWritesNoModelAndKeepsTheConfigBesideIt) {
  const auto dir = lhmp::test::tmpDir("lhmp_train_cli_diverged_");
  const std::string cfg = (dir / "c.yaml").string(), out = (dir / "t.nemo").string();
  std::ofstream(cfg) << "network:\n  grid_height: 8\n  grid_width: 8\n  grid_features: 4\n"
                        "  spatial_hidden: 16\n  spatial_out: 8\n  siren_hidden: 16\n"
                        "normalization:\n  bounds: [-60, 80, -40, 20]\n"
                        "training:\n  epochs: 1\n  threads: 2\n  weight_decay: 1.0e+300\n";
  std::ofstream(out) << "older model";
  std::ofstream(out + ".config.yaml") << "older config";
  auto r = run("train --config " + cfg + " --data " + kTest + " --out " + out + " --quiet");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("training diverged: reached no finite NLL in 1 epoch(s); nothing "
                          "written to " +
                          out),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("training.weight_decay (1"), std::string::npos) << r.output;
  r = run("train --config " + cfg + " --data " + (dir / "missing.csv").string() + " --out " + out +
          " --quiet");
  EXPECT_NE(r.status, 0);
  EXPECT_EQ(readAll(out), "older model");
  EXPECT_EQ(readAll(out + ".config.yaml"), "older config");
  fs::remove_all(dir);
}

}  // namespace
