// Seed ensembles (training.ensemble_members; docs/nemo.md "Ensembles"): the members are exactly the
// single runs of their seeds, the file keeps every member, and the map's density is the mean of
// the members' densities (checked against the members loaded as single maps).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/nemo/NemoYaml.hpp"
#include "lhmp/nemo/Trainer.hpp"
#include "lhmp/nemo/Update.hpp"
#include "support/NemoWorlds.hpp"

namespace lhmp::nemo {
namespace {

namespace fs = std::filesystem;

std::string tempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("lhmp_ensemble_test_" + name)).string();
}

std::vector<VelocitySample> corridor() {
  return testing::flowWorld(1200, 21, [](double, double y, double) { return y > 0 ? 0.0 : 3.1; });
}

NemoConfig ensembleConfig(int members) {
  NemoConfig c = testing::tinyTrainingConfig();
  c.training.epochs = 3;
  c.training.ensemble_members = members;
  return c;
}

TEST(NemoEnsemble, MembersAreTheSingleRunsOfSeedsSeedToSeedPlusKMinusOne) {
  const auto data = corridor();
  const std::string ck = tempPath("members.ckpt");
  for (const std::string& p : {ck, ck + ".member2", ck + ".member3"}) fs::remove(p);
  TrainRunOptions ro;
  ro.checkpoint_path = ck;
  const TrainResult e = train(ensembleConfig(3), data, ro);
  ASSERT_EQ(e.model.memberCount(), 3);
  ASSERT_EQ(e.members.size(), 3u);
  double seconds = 0.0;
  for (int k = 0; k < 3; ++k) {
    NemoConfig one = ensembleConfig(1);
    one.training.seed = 3 + k;
    const TrainResult s = train(one, data);
    EXPECT_EQ(e.model.memberParams(k), s.model.params) << "member " << k + 1;
    EXPECT_EQ(e.members[k].seed, 3u + k);
    EXPECT_EQ(e.members[k].best_epoch, s.best_epoch);
    EXPECT_EQ(e.members[k].best_validation_nll, s.best_validation_nll);
    seconds += e.members[k].seconds;
  }
  EXPECT_DOUBLE_EQ(e.seconds, seconds);
  EXPECT_EQ(e.best_epoch, e.members[0].best_epoch);  // the top-level fields are member 1's
  // Each member checkpoints on its own: the path, then PATH.member2, PATH.member3.
  EXPECT_EQ(ensembleCheckpointPath(ck, 0), ck);
  EXPECT_EQ(ensembleCheckpointPath(ck, 2), ck + ".member3");
  EXPECT_EQ(ensembleCheckpointPath("", 2), "");
  for (const std::string& p : {ck, ck + ".member2", ck + ".member3"})
    EXPECT_TRUE(fs::exists(p)) << p;
  // Resuming a finished ensemble trains nothing and gives the same model.
  ro.resume = true;
  const TrainResult again = train(ensembleConfig(3), data, ro);
  EXPECT_EQ(again.status, TrainResult::Status::kNothingToDo);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(again.model.memberParams(k), e.model.memberParams(k));
  // The stored config is the ensemble's: base seed, three members.
  const std::string y = tempPath("stored.yaml");
  { std::ofstream(y) << e.model.training_config_yaml; }
  const NemoConfig stored = loadNemoConfig(y);
  EXPECT_EQ(stored.training.ensemble_members, 3);
  EXPECT_EQ(stored.training.seed, 3u);
  for (const std::string& p : {ck, ck + ".member2", ck + ".member3", y}) fs::remove(p);
}

TEST(NemoEnsemble, ResumeOfAKilledEnsembleReproducesTheStraightRun) {
  const auto data = corridor();
  const std::string a = tempPath("straight.ckpt"), b = tempPath("killed.ckpt");
  for (const std::string& p : {a, a + ".member2", b, b + ".member2"}) fs::remove(p);
  TrainRunOptions ro;
  ro.checkpoint_path = a;
  const TrainResult straight = train(ensembleConfig(2), data, ro);
  // "Killed" during member 2: member 1 complete, member 2 after one epoch.
  ro.checkpoint_path = b;
  NemoConfig first = ensembleConfig(1);
  train(first, data, ro);
  NemoConfig second = ensembleConfig(1);
  second.training.seed = 4;
  second.training.epochs = 1;
  ro.checkpoint_path = b + ".member2";
  train(second, data, ro);
  ro.checkpoint_path = b;
  ro.resume = true;
  const TrainResult resumed = train(ensembleConfig(2), data, ro);
  EXPECT_EQ(resumed.status, TrainResult::Status::kCompleted);
  EXPECT_EQ(resumed.members[0].message.rfind("checkpoint already holds", 0), 0u);
  for (int k = 0; k < 2; ++k)
    EXPECT_EQ(resumed.model.memberParams(k), straight.model.memberParams(k)) << k;
  for (const std::string& p : {a, a + ".member2", b, b + ".member2"}) fs::remove(p);
}

TEST(NemoEnsemble, TheFileKeepsEveryMemberAndTheMapIsTheirMeanDensity) {
  const auto data = corridor();
  const TrainResult e = train(ensembleConfig(3), data);
  const std::string p = tempPath("three.nemo");
  saveModel(p, e.model);
  const NemoModel back = loadModel(p);
  ASSERT_EQ(back.memberCount(), 3);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(back.memberParams(k), e.model.memberParams(k));
  EXPECT_EQ(readNemoFile(p).version, kNemoFormatVersion);  // ensembles since version 3

  const NemoMap ens(back, 1);
  std::vector<NemoMap> singles;
  for (int k = 0; k < 3; ++k) {
    NemoModel m = back;
    m.params = back.memberParams(k);
    m.ensemble_params.clear();
    singles.emplace_back(m, 1);
  }
  EXPECT_EQ(ens.headDim(), 3 * singles[0].headDim());
  std::vector<QueryPoint> pts;
  std::vector<Velocity> vs;
  for (int i = 0; i < 40; ++i) {
    pts.push_back({0.25 * i, -4.5 + 0.23 * i, 100.0 * i});
    vs.push_back({0.5 + 0.03 * i, 0.16 * i});
  }
  const std::vector<double> batch = ens.logLikelihoodBatch(pts, vs);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    double mean_p = 0.0;
    for (const auto& s : singles)
      mean_p += std::exp(*s.logLikelihood(pts[i].x_m, pts[i].y_m, pts[i].t_s, vs[i])) / 3.0;
    const double ll = *ens.logLikelihood(pts[i].x_m, pts[i].y_m, pts[i].t_s, vs[i]);
    EXPECT_NEAR(ll, std::log(mean_p), 1e-9) << i;
    EXPECT_NEAR(batch[i], ll, 1e-5) << i;  // the batch forward pass: float rounding
    // 3 · J components, each member's weights scaled by 1/3: they still sum to 1.
    const auto mix = ens.query(pts[i].x_m, pts[i].y_m, pts[i].t_s);
    ASSERT_TRUE(mix);
    EXPECT_EQ(mix->components().size(), 6u);
    double w = 0.0;
    for (const auto& c : mix->components()) w += c.weight;
    EXPECT_NEAR(w, 1.0, 1e-6);
  }
  const auto batch_mix = ens.queryBatch(pts);
  ASSERT_TRUE(batch_mix[7]);
  EXPECT_NEAR(batch_mix[7]->components()[4].weight,
              ens.query(pts[7].x_m, pts[7].y_m, pts[7].t_s)->components()[4].weight, 1e-6);
  EXPECT_FALSE(ens.query(11.0, 0.0, 0.0));  // outside the bounds: no information
  fs::remove(p);
}

TEST(NemoEnsemble, BadFilesConfigsAndUpdatesFailClearly) {
  // A header that declares more members than the file holds names the missing array.
  NemoModel m = train(ensembleConfig(2), corridor()).model;
  const std::string p = tempPath("bad.nemo");
  saveModel(p, m);
  NemoFile f = readNemoFile(p);
  f.arrays.erase(f.arrays.begin() + 1);  // params_2
  writeNemoFile(p, f);
  try {
    loadModel(p);
    FAIL() << "expected a ParseError";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find(p + ": NeMo model file has no array 'params_2'"),
              std::string::npos)
        << e.what();
  }
  f = readNemoFile(p);
  f.extra_json = R"({"ensemble_members": 0})";
  writeNemoFile(p, f);
  EXPECT_THROW(loadModel(p), ParseError);
  fs::remove(p);

  NemoConfig c = ensembleConfig(0);
  try {
    c.validate();
    FAIL() << "expected an InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "training.ensemble_members = 0; must be in [1, 64]");
  }
  // Continued training (the trainer's initial_params) takes one network.
  TrainRunOptions ro;
  ro.initial_params = m.params;
  EXPECT_THROW(train(ensembleConfig(2), corridor(), ro), InvalidArgument);
}

// lhmp update on an ensemble: every member updated as a model of its own (member k with
// update.seed + k) on the same new samples and replay; the buffer after it is member 1's.
TEST(NemoEnsemble, AnUpdateUpdatesEveryMemberAsItsOwnModel) {
  const NemoModel base = train(ensembleConfig(2), corridor()).model;
  const auto fresh = testing::flowWorld(
      600, 31, [](double, double, double) { return 1.5; }, 0, 86400, 100000);
  ReplayBuffer replay;
  replay.capacity = 300;
  replay.add(corridor(), 5);
  UpdateOptions o;
  o.epochs = 2;
  o.replay_size = 300;
  o.seed = 11;
  o.threads = 2;
  const UpdateResult u = update(base, replay, fresh, o);
  ASSERT_EQ(u.model.memberCount(), 2);
  for (int k = 0; k < 2; ++k) {
    NemoModel member = base;
    member.params = base.memberParams(k);
    member.ensemble_params.clear();
    UpdateOptions ok = o;
    ok.seed = 11 + k;
    const UpdateResult alone = update(member, replay, fresh, ok);
    EXPECT_EQ(u.model.memberParams(k), alone.model.params) << "member " << k + 1;
    if (k == 0) {  // the buffer after the update is member 1's
      ASSERT_EQ(u.replay.samples.size(), alone.replay.samples.size());
      for (std::size_t i = 0; i < u.replay.samples.size(); ++i)
        ASSERT_EQ(u.replay.samples[i].x_m, alone.replay.samples[i].x_m) << i;
    }
  }
  EXPECT_NE(u.model.memberParams(0), base.memberParams(0));
  const auto entry = nlohmann::json::parse(u.history_entry_json);
  ASSERT_EQ(entry.at("ensemble_members").size(), 2u);
  EXPECT_EQ(entry["ensemble_members"][1]["seed"], 12);
  const auto info = nlohmann::json::parse(u.model.info_json);
  EXPECT_EQ(info["update_history"].back()["ensemble_members"].size(), 2u);
}

}  // namespace
}  // namespace lhmp::nemo
