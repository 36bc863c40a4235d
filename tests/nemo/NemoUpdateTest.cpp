// Online NeMo (lhmp update): the balanced replay buffer (hand-counted shares), its file, the update
// on analytic worlds (a new time of day learnt, the old one kept), the L2-SP penalty, determinism,
// exact resume, the linear-time policy and the config's messages.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/nemo/Update.hpp"
#include "support/NemoWorlds.hpp"

namespace lhmp::nemo {
namespace {

namespace fs = std::filesystem;

NemoConfig tinyConfig() { return testing::tinyTrainingConfig(); }

// Samples of a uniform flow with `heading` at times in [t0, t1), speed 1.2, small noise, 4 samples
// per person (ids from id0).
std::vector<VelocitySample> flow(int n, std::uint64_t seed, double heading, double t0, double t1,
                                 std::int64_t id0 = 0) {
  return testing::flowWorld(
      n, seed, [heading](double, double, double) { return heading; }, t0, t1, id0);
}

double topHeading(const NemoModel& m, double x, double y, double t) {
  const NemoMap map(m, 1);
  const auto q = map.query(x, y, t);
  return q->components()[q->heaviest()].mean(1);
}
double circDist(double a, double b) { return std::abs(wrapToPi(a - b)); }

double paramDistance(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
  return std::sqrt(s);
}

UpdateOptions fastOptions() {
  UpdateOptions o;
  o.epochs = 10;
  o.batch_size = 64;
  o.learning_rate = 3e-3;
  o.replay_size = 1000;
  o.threads = 2;
  o.seed = 5;
  return o;
}

std::string tempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("lhmp_update_" + name)).string();
}

// Counts per batch.
std::vector<int> counts(const ReplayBuffer& r) {
  std::vector<int> c(r.batches, 0);
  for (int b : r.batch) ++c[b];
  return c;
}

TEST(NemoReplay, SharesAreBalancedAndFilledUpToTheCapacity) {
  ReplayBuffer r;
  r.capacity = 10;
  const auto a = flow(100, 1, 0, 0, 10), b = flow(100, 2, 1, 10, 20, 1000),
             c = flow(3, 3, 2, 20, 30, 2000);
  r.add(a, 7);
  EXPECT_EQ(counts(r), (std::vector<int>{10}));
  const std::vector<VelocitySample> kept_a(r.samples.begin(), r.samples.end());
  r.add(b, 7);
  EXPECT_EQ(counts(r), (std::vector<int>{5, 5}));
  // Batch 0 keeps the first 5 of the 10 it held (a prefix of a uniform subsample).
  for (int i = 0; i < 5; ++i) EXPECT_EQ(r.samples[i].t_s, kept_a[i].t_s);
  // Batch c has only 3: the 7 left are split 4 / 3, the remainder to the oldest.
  r.add(c, 7);
  EXPECT_EQ(counts(r), (std::vector<int>{4, 3, 3}));
  EXPECT_EQ(r.batches, 3);
  EXPECT_EQ(r.seen, 203u);
  EXPECT_EQ(r.size(), 10u);
  for (std::size_t i = 0; i < r.size(); ++i) {  // each sample lies in its batch's time window
    EXPECT_GE(r.samples[i].t_s, 10.0 * r.batch[i]);
    EXPECT_LT(r.samples[i].t_s, 10.0 * (r.batch[i] + 1));
  }
  // All distinct samples of their batch.
  std::set<double> ts;
  for (const auto& s : r.samples) ts.insert(s.t_s);
  EXPECT_EQ(ts.size(), r.size());
}

TEST(NemoReplay, SubsampleIsUniform) {
  // 1000 samples into 100 slots, 200 times with different seeds: each sample is kept with
  // probability 0.1; the first and second halves of the batch get the same share on average.
  const auto a = flow(1000, 4, 0, 0, 1);
  double first_half = 0;
  for (int seed = 0; seed < 200; ++seed) {
    ReplayBuffer r;
    r.capacity = 100;
    r.add(a, static_cast<std::uint64_t>(seed));
    for (const auto& s : r.samples) first_half += (s.person_id < 125) ? 1 : 0;
  }
  EXPECT_NEAR(first_half / 200.0, 50.0, 2.0);  // binomial sd of the mean ≈ 0.35
}

TEST(NemoReplay, FileRoundTripsExactlyAndRejectsBadFiles) {
  ReplayBuffer r;
  r.capacity = 50;
  r.add(flow(40, 5, 0.3, 1.351e9, 1.351e9 + 3600, 9190600), 1);
  r.add(flow(40, 6, 2.3, 1.351e9 + 3600, 1.351e9 + 7200, 9290600), 1);
  const std::string p = tempPath("rt.replay");
  saveReplay(p, r);
  const ReplayBuffer q = loadReplay(p);
  EXPECT_EQ(q.capacity, r.capacity);
  EXPECT_EQ(q.batches, r.batches);
  EXPECT_EQ(q.seen, r.seen);
  ASSERT_EQ(q.size(), r.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_EQ(q.batch[i], r.batch[i]);
    EXPECT_EQ(q.samples[i].t_s, r.samples[i].t_s);  // exact: shortest round-trip text
    EXPECT_EQ(q.samples[i].person_id, r.samples[i].person_id);
    EXPECT_EQ(q.samples[i].x_m, r.samples[i].x_m);
    EXPECT_EQ(q.samples[i].heading_rad, r.samples[i].heading_rad);
  }
  const std::string text = io::readWholeFile(p);
  EXPECT_EQ(text.rfind("# lhmp-nemo-replay 1\n", 0), 0u);
  auto expectParseError = [&](const std::string& content, const std::string& needle) {
    const std::string bad = tempPath("bad.replay");
    std::ofstream(bad) << content;
    try {
      loadReplay(bad);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  };
  expectParseError("x,y\n", "not a NeMo replay file");
  expectParseError("# lhmp-nemo-replay 2\n", "version");
  // Truncated: one row less than declared.
  expectParseError(text.substr(0, text.rfind('\n', text.size() - 2) + 1), "truncated");
  // A bad field names the line (line 4 is the first row).
  std::string edited = text;
  const std::size_t row1 = edited.find('\n', edited.find("batch,t")) + 1;
  edited.replace(row1, 1, "7");  // batch 7 of 2
  expectParseError(edited, ":4: field 1 (batch) = 7");
}

TEST(NemoUpdate, LearnsANewTimeOfDayAndKeepsTheOld) {
  // Morning: heading 0.5; afternoon (new data): heading 2.5. The base never saw the afternoon.
  const auto morning = flow(3000, 11, 0.5, 6 * 3600, 10 * 3600);
  const auto afternoon = flow(3000, 12, 2.5, 14 * 3600, 18 * 3600, 100000);
  const TrainResult base = train(tinyConfig(), morning);
  ASSERT_LT(circDist(topHeading(base.model, 5, 0, 8 * 3600), 0.5), 0.15);
  ReplayBuffer replay;
  replay.capacity = 1000;
  replay.add(morning, 1);
  UpdateOptions o = fastOptions();
  o.epochs = 40;
  const UpdateResult u = update(base.model, replay, afternoon, o);
  EXPECT_EQ(u.new_samples, 3000u);
  EXPECT_EQ(u.replay_samples, 1000u);
  // The base answers the afternoon with the morning's flow (about 2 rad off); the update moves it
  // most of the way (the heading converges slowly in 40 epochs of this tiny net: 2.25 of 2.5).
  const double base_err = circDist(topHeading(base.model, 5, 0, 16 * 3600), 2.5);
  const double new_err = circDist(topHeading(u.model, 5, 0, 16 * 3600), 2.5);
  EXPECT_GT(base_err, 1.5);
  EXPECT_LT(new_err, 0.35) << "new hours learnt";
  EXPECT_LT(new_err, 0.2 * base_err);
  EXPECT_LT(circDist(topHeading(u.model, 5, 0, 8 * 3600), 0.5), 0.05) << "old hours kept";
  EXPECT_EQ(u.replay.batches, 2);
  EXPECT_EQ(counts(u.replay), (std::vector<int>{500, 500}));
  // The history: one entry with the counts (info_json is compact JSON), the base's summary kept.
  const std::string& info = u.model.info_json;
  EXPECT_NE(info.find("\"update_history\":[{"), std::string::npos) << info.substr(0, 200);
  EXPECT_NE(info.find("\"new_samples\":3000"), std::string::npos);
  EXPECT_NE(info.find("\"replay_samples\":1000"), std::string::npos);
  EXPECT_NE(info.find("\"training\":"), std::string::npos);
  const UpdateResult u2 =
      update(u.model, u.replay, flow(400, 13, 1.0, 20 * 3600, 21 * 3600, 2e5), o);
  std::size_t entries = 0;
  for (std::size_t p = 0; (p = u2.model.info_json.find("\"new_samples\":", p)) != std::string::npos;
       ++p)
    ++entries;
  EXPECT_EQ(entries, 2u);
  EXPECT_EQ(counts(u2.replay), (std::vector<int>{334, 333, 333}));
}

TEST(NemoUpdate, PenaltyKeepsParametersNearTheStart) {
  const auto a = flow(1500, 21, 0.5, 0, 86400);
  const auto b = flow(1500, 22, 2.0, 0, 86400, 100000);
  NemoConfig c = tinyConfig();
  c.training.epochs = 5;
  const TrainResult base = train(c, a);
  UpdateOptions o = fastOptions();
  o.replay_size = 0;
  o.epochs = 5;
  const double free_d = paramDistance(update(base.model, {}, b, o).model.params, base.model.params);
  o.penalty_weight = 50.0;
  const double held_d = paramDistance(update(base.model, {}, b, o).model.params, base.model.params);
  EXPECT_GT(free_d, 0.0);
  EXPECT_LT(held_d, 0.5 * free_d) << "free " << free_d << " held " << held_d;
}

TEST(NemoUpdate, DeterministicAndResumable) {
  const auto a = flow(1200, 31, 0.5, 0, 43200);
  const auto b = flow(1200, 32, 2.0, 43200, 86400, 100000);
  NemoConfig c = tinyConfig();
  c.training.epochs = 4;
  const TrainResult base = train(c, a);
  ReplayBuffer replay;
  replay.capacity = 500;
  replay.add(a, 2);
  UpdateOptions o = fastOptions();
  o.epochs = 6;
  o.penalty_weight = 0.1;
  const UpdateResult u1 = update(base.model, replay, b, o);
  const UpdateResult u2 = update(base.model, replay, b, o);
  EXPECT_EQ(u1.model.params, u2.model.params);
  const std::string p1 = tempPath("d1.replay"), p2 = tempPath("d2.replay");
  saveReplay(p1, u1.replay);
  saveReplay(p2, u2.replay);
  EXPECT_EQ(io::readWholeFile(p1), io::readWholeFile(p2));
  // Interrupted after 3 epochs, resumed to 6: the same parameters as the straight run.
  const std::string ck = tempPath("u.ckpt");
  fs::remove(ck);
  UpdateRunOptions ro;
  ro.checkpoint_path = ck;
  ro.resume = true;
  UpdateOptions o3 = o;
  o3.epochs = 3;
  update(base.model, replay, b, o3, ro);
  const UpdateResult resumed = update(base.model, replay, b, o, ro);
  EXPECT_EQ(resumed.model.params, u1.model.params);
  // A checkpoint of another starting point is refused.
  NemoModel other = base.model;
  other.params[0] += 1.0f;
  EXPECT_THROW(update(other, replay, b, o, ro), InvalidArgument);
  // Another seed gives other parameters.
  o.seed = 6;
  EXPECT_NE(update(base.model, replay, b, o).model.params, u1.model.params);
  fs::remove(ck);
}

TEST(NemoUpdate, LinearTimeOutsideTheTrainedRangeIsRefusedByDefault) {
  NemoConfig c = tinyConfig();
  c.normalization.time_mode = TimeMode::kLinear;
  c.training.epochs = 3;
  const TrainResult base = train(c, flow(800, 41, 0.5, 1000, 2000));
  EXPECT_GE(base.model.normalization.t_min, 1000.0);
  const auto later = flow(400, 42, 2.0, 2500, 3000, 100000);
  UpdateOptions o = fastOptions();
  o.epochs = 2;
  try {
    update(base.model, {}, later, o);
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("400 of 400 new samples lie outside"), std::string::npos) << m;
    EXPECT_NE(m.find("update.linear_time = refuse"), std::string::npos) << m;
  }
  o.linear_time = LinearTimePolicy::kClamp;
  const UpdateResult clamped = update(base.model, {}, later, o);
  EXPECT_EQ(clamped.outside_time_range, 400u);
  EXPECT_EQ(clamped.model.normalization.t_max, base.model.normalization.t_max) << "kept";
  for (const auto& s : clamped.replay.samples) EXPECT_EQ(s.t_s, base.model.normalization.t_max);
  o.linear_time = LinearTimePolicy::kExtrapolate;
  const UpdateResult ex = update(base.model, {}, later, o);
  EXPECT_NE(ex.model.params, clamped.model.params);
  // Inside the range: no policy needed.
  o.linear_time = LinearTimePolicy::kRefuse;
  const UpdateResult inside = update(base.model, {}, flow(400, 43, 2.0, 1200, 1800, 1e5), o);
  EXPECT_EQ(inside.outside_time_range, 0u);
}

TEST(NemoUpdateConfig, KeysRulesAndMessages) {
  const UpdateOptions d =
      parseUpdateConfig("update:\n  epochs: 3\n  linear_time: clamp\n", "u.yaml");
  EXPECT_EQ(d.epochs, 3);
  EXPECT_EQ(d.linear_time, LinearTimePolicy::kClamp);
  EXPECT_EQ(d.replay_size, UpdateOptions{}.replay_size);
  EXPECT_EQ(parseUpdateConfig(toYaml(d), "echo").epochs, 3);
  auto message = [](const std::string& yaml) {
    try {
      parseUpdateConfig(yaml, "u.yaml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("update:\n  learning_rate: -1\n").find("u.yaml:2: update.learning_rate = -1"),
            std::string::npos)
      << message("update:\n  learning_rate: -1\n");
  EXPECT_NE(message("update:\n  replay: 5\n").find("unknown key"), std::string::npos);
  EXPECT_NE(message("update:\n  linear_time: stretch\n").find("must be one of refuse, clamp"),
            std::string::npos)
      << message("update:\n  linear_time: stretch\n");
  EXPECT_NE(message("update:\n  penalty_weight: -0.5\n").find("update.penalty_weight = -0.5"),
            std::string::npos);
}

}  // namespace
}  // namespace lhmp::nemo
