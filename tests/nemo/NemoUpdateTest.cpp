// Online NeMo (lhmp update): the balanced replay buffer (hand-counted shares), its file, the update
// on analytic worlds (a new time of day learnt, the old one kept), the L2-SP penalty, determinism,
// exact resume, the linear-time policy, parameter averaging (update.ema_decay: the average starts
// from the model being updated, resumes exactly) and the config's messages.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Mixture.hpp"
#include "lhmp/nemo/ModelFile.hpp"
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

// What an update with `o` and no replay is: training from `base` on `rows` with the update's
// options as training options (the independent reference of the tests below).
std::vector<float> trainedAsUpdate(const NemoModel& base, const UpdateOptions& o,
                                   const std::vector<VelocitySample>& rows) {
  NemoConfig direct;
  direct.network = base.network;
  direct.normalization = base.normalization;
  direct.training.epochs = o.epochs;
  direct.training.batch_size = o.batch_size;
  direct.training.learning_rate = o.learning_rate;
  direct.training.validation_fraction = o.validation_fraction;
  direct.training.split = SplitMode::kPerson;
  direct.training.seed = o.seed;
  direct.training.threads = o.threads;
  direct.training.weight_decay = o.weight_decay;
  direct.training.lr_schedule = o.lr_schedule;
  direct.training.lr_min_fraction = o.lr_min_fraction;
  TrainRunOptions ro;
  ro.initial_params = base.params;
  ro.keep_normalization = true;
  return train(direct, rows, ro).model.params;
}

// The setting of the option tests: a 3-epoch base model trained on a morning flow (seed `seed`)
// and the afternoon flow that updates it (seed + 1), with fastOptions() less the replay, 3 epochs.
struct OptionCase {
  TrainResult base;
  std::vector<VelocitySample> fresh;
  UpdateOptions options;
};
OptionCase optionCase(std::uint64_t seed) {
  OptionCase k;
  NemoConfig c = tinyConfig();
  c.training.epochs = 3;
  k.base = train(c, flow(800, seed, 0.5, 0, 43200));
  k.fresh = flow(800, seed + 1, 2.0, 43200, 86400, 100000);
  k.options = fastOptions();
  k.options.replay_size = 0;
  k.options.epochs = 3;
  return k;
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

// update.spatial (issue 37): new samples outside the model's spatial normalisation bounds are
// refused by default; drop is the update on the samples inside, clamp the update on the samples
// moved to the bounds, extrapolate the update on them where they lie (each checked against the
// update it must equal, built by hand).
TEST(NemoUpdate, SamplesOutsideTheSpatialBoundsAreRefusedByDefault) {
  const OptionCase k = optionCase(81);
  UpdateOptions o = k.options;
  o.epochs = 2;
  std::vector<VelocitySample> fresh = k.fresh;  // inside x [0, 10], y [-5, 5]
  VelocitySample far = fresh[5];
  far.x_m = 2000.0;  // 2 km east
  far.person_id = 999001;
  fresh.push_back(far);
  far.y_m = -7.5;  // beyond y_min only
  far.x_m = 4.0;
  far.person_id = 999002;
  fresh.push_back(far);
  ASSERT_EQ(countOutsideBounds(k.base.model.normalization, k.fresh), 0u);
  ASSERT_EQ(countOutsideBounds(k.base.model.normalization, fresh), 2u);
  EXPECT_TRUE(insideBounds(k.base.model.normalization, 10.0, -5.0)) << "edges are inside";
  EXPECT_EQ(o.spatial, SpatialPolicy::kRefuse) << "the default";
  try {
    update(k.base.model, {}, fresh, o);
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("2 of " + std::to_string(fresh.size()) + " new samples lie outside"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("x [0, 10], y [-5, 5] m"), std::string::npos) << m;
    EXPECT_NE(m.find("update.spatial = refuse"), std::string::npos) << m;
  }
  std::vector<std::string> messages;
  UpdateRunOptions ro;
  ro.on_message = [&](const std::string& m) { messages.push_back(m); };
  o.spatial = SpatialPolicy::kDrop;
  const UpdateResult dropped = update(k.base.model, {}, fresh, o, ro);
  EXPECT_EQ(dropped.outside_bounds, 2u);
  EXPECT_EQ(dropped.new_samples, k.fresh.size());
  o.spatial = SpatialPolicy::kRefuse;
  EXPECT_EQ(dropped.model.params, update(k.base.model, {}, k.fresh, o).model.params);
  ASSERT_FALSE(messages.empty());
  EXPECT_NE(messages[0].find("2 of " + std::to_string(fresh.size())), std::string::npos)
      << messages[0];
  EXPECT_NE(messages[0].find("dropped (update.spatial = drop)"), std::string::npos) << messages[0];
  std::vector<VelocitySample> moved = fresh;
  moved[moved.size() - 2].x_m = 10.0;
  moved[moved.size() - 1].y_m = -5.0;
  o.spatial = SpatialPolicy::kClamp;
  const UpdateResult clamped = update(k.base.model, {}, fresh, o);
  EXPECT_EQ(clamped.new_samples, fresh.size());
  o.spatial = SpatialPolicy::kRefuse;
  EXPECT_EQ(clamped.model.params, update(k.base.model, {}, moved, o).model.params);
  o.spatial = SpatialPolicy::kExtrapolate;
  const UpdateResult where = update(k.base.model, {}, fresh, o);
  EXPECT_EQ(where.model.params, trainedAsUpdate(k.base.model, o, fresh));
  EXPECT_NE(where.model.params, clamped.model.params);
  const auto entry = nlohmann::json::parse(where.history_entry_json);
  EXPECT_EQ(entry.at("outside_bounds"), 2);
  EXPECT_EQ(entry.at("options").at("spatial"), "extrapolate");
  // Nothing left after dropping is an error of its own.
  o.spatial = SpatialPolicy::kDrop;
  try {
    update(k.base.model, {}, {fresh.back()}, o);
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("none is left"), std::string::npos) << e.what();
  }
  const UpdateOptions parsed =
      parseUpdateConfig("update:\n  spatial: clamp\n  epochs: 2\n", "u.yaml");
  EXPECT_EQ(parsed.spatial, SpatialPolicy::kClamp);
  EXPECT_EQ(parseUpdateConfig(toYaml(parsed), "echo").spatial, SpatialPolicy::kClamp);
  try {
    parseUpdateConfig("update:\n  spatial: wrap\n", "u.yaml");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("u.yaml:2"), std::string::npos) << m;
    EXPECT_NE(m.find("update.spatial"), std::string::npos) << m;
  }
}

// An update whose best validation NLL is above the density floor's −ln 1e−12 = 27.631 (here: all
// new samples 2 km outside the bounds, trained where they lie, so the grid extrapolates 400-fold)
// is refused with both numbers; the same update inside the bounds is not.
TEST(NemoUpdate, AnUpdateWorseThanTheDensityFloorIsRefused) {
  const OptionCase k = optionCase(91);
  UpdateOptions o = k.options;
  o.epochs = 1;
  o.spatial = SpatialPolicy::kExtrapolate;
  std::vector<VelocitySample> far = k.fresh;
  for (auto& s : far) s.x_m += 2000.0;
  try {
    const UpdateResult r = update(k.base.model, {}, far, o);
    ADD_FAILURE() << "no error; best validation NLL " << r.training.best_validation_nll;
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("the best validation NLL of the update is "), std::string::npos) << m;
    EXPECT_NE(m.find("above the density floor's NLL 27.631"), std::string::npos) << m;
    EXPECT_NE(m.find("the model is not written"), std::string::npos) << m;
  }
  const UpdateResult ok = update(k.base.model, {}, k.fresh, o);
  EXPECT_LT(ok.training.best_validation_nll, DensityFloors::kMaxNll);
}

// Parameter averaging during an update. One Adam step per epoch (the batch holds every training
// row), so the checkpoint after epoch t holds the raw iterate θ_t and the average A_t: with
// d = 0.9 (a plain mean of the first 10 members) A_t must be the mean of the model being updated
// θ_0 and θ_1..θ_t, written out here in double (t + 1 members, not the t iterates alone).
TEST(NemoUpdateAveraging, TheAverageStartsFromTheModelBeingUpdated) {
  const auto a = flow(600, 51, 0.5, 0, 43200);
  const auto b = flow(400, 52, 2.0, 43200, 86400, 100000);
  NemoConfig c = tinyConfig();
  c.training.epochs = 3;
  const TrainResult base = train(c, a);
  UpdateOptions o = fastOptions();
  o.replay_size = 0;
  o.epochs = 4;
  o.batch_size = 4096;  // ≥ the 400 new rows: one step per epoch
  const std::string ck = tempPath("ema_rec.ckpt");
  auto record = [&](const UpdateOptions& opt, std::vector<std::vector<float>>& raw,
                    std::vector<std::vector<float>>& avg) {
    fs::remove(ck);
    UpdateRunOptions ro;
    ro.checkpoint_path = ck;
    ro.on_epoch = [&](const EpochRecord&, double) {
      const NemoFile f = readNemoFile(ck);
      raw.push_back(f.array("params", ck));
      if (opt.ema_decay > 0) avg.push_back(f.array("ema", ck));
    };
    return update(base.model, {}, b, opt, ro);
  };
  std::vector<std::vector<float>> raw0, none, raw, avg;
  const UpdateResult off = record(o, raw0, none);
  o.ema_decay = 0.9;
  const UpdateResult on = record(o, raw, avg);
  fs::remove(ck);
  ASSERT_EQ(raw.size(), 4u);
  ASSERT_EQ(avg.size(), 4u);
  EXPECT_EQ(raw, raw0) << "averaging changed the raw update";
  const std::vector<float>& theta0 = base.model.params;
  const std::size_t P = theta0.size();
  double gap_to_iterates_only = 0.0;
  for (std::size_t t = 1; t <= 4; ++t) {
    for (std::size_t i = 0; i < P; ++i) {
      double with_start = theta0[i], iterates = 0.0;
      for (std::size_t k = 0; k < t; ++k) with_start += raw[k][i], iterates += raw[k][i];
      with_start /= double(t + 1);
      iterates /= double(t);
      ASSERT_NEAR(avg[t - 1][i], with_start, 1e-6) << "step " << t << ", parameter " << i;
      gap_to_iterates_only = std::max(gap_to_iterates_only, std::abs(with_start - iterates));
    }
  }
  EXPECT_GT(gap_to_iterates_only, 1e-3) << "the test could not tell the two warm starts apart";
  // The kept model is the average of the best epoch and differs from the raw update's.
  EXPECT_EQ(on.model.params, avg[on.training.best_epoch - 1]);
  EXPECT_NE(on.model.params, off.model.params);
  EXPECT_NE(on.model.info_json.find("\"ema_decay\":0.9"), std::string::npos);
  EXPECT_EQ(off.model.info_json.find("ema_decay"), std::string::npos) << "history unchanged off";
}

// Off (the default) is the update without averaging: the same parameters as the trainer run
// with the update's settings written out here, no key in the history or the effective config.
TEST(NemoUpdateAveraging, OffIsThePlainUpdate) {
  const OptionCase k = optionCase(61);
  const TrainResult& base = k.base;
  const std::vector<VelocitySample>& b = k.fresh;
  UpdateOptions o = k.options;
  const UpdateResult u = update(base.model, {}, b, o);
  EXPECT_EQ(u.model.params, trainedAsUpdate(base.model, o, b));
  EXPECT_EQ(toYaml(o).find("ema_decay"), std::string::npos) << toYaml(o);
  o.ema_decay = 0.99;
  EXPECT_NE(toYaml(o).find("ema_decay: 0.99"), std::string::npos) << toYaml(o);
  EXPECT_EQ(parseUpdateConfig(toYaml(o), "echo").ema_decay, 0.99);
  EXPECT_NE(update(base.model, {}, b, o).model.params, u.model.params) << "on changes the result";
}

TEST(NemoUpdateWeightDecay, IsTheTrainersDecoupledWeightDecayOnTheUpdate) {
  // update.weight_decay = w is the trainer's training.weight_decay = w on the same rows, started
  // from the model being updated (the same parameters as a hand-built train()); off is left out of
  // the YAML, on round-trips and changes the result; a negative value names the key and the rule.
  const OptionCase k = optionCase(81);
  const TrainResult& base = k.base;
  const std::vector<VelocitySample>& b = k.fresh;
  UpdateOptions o = k.options;
  EXPECT_EQ(toYaml(o).find("weight_decay"), std::string::npos) << toYaml(o);
  const UpdateResult off = update(base.model, {}, b, o);
  o.weight_decay = 0.5;
  const UpdateResult on = update(base.model, {}, b, o);
  EXPECT_NE(on.model.params, off.model.params);
  EXPECT_EQ(on.model.params, trainedAsUpdate(base.model, o, b));
  EXPECT_NE(toYaml(o).find("weight_decay: 0.5"), std::string::npos) << toYaml(o);
  EXPECT_EQ(parseUpdateConfig(toYaml(o), "echo").weight_decay, 0.5);
  try {
    parseUpdateConfig("update:\n  weight_decay: -1\n", "u.yaml");
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("u.yaml:2: update.weight_decay = -1; must be"),
              std::string::npos)
        << e.what();
  }
}

TEST(NemoUpdateSchedule, IsTheTrainersCosineScheduleOverTheUpdatesSteps) {
  // update.lr_schedule = cosine is the trainer's cosine schedule over the update's planned steps,
  // started from the model being updated; constant is left out of the YAML and the history,
  // cosine round-trips, changes the result and is recorded; a bad value names the key.
  const OptionCase k = optionCase(91);
  const TrainResult& base = k.base;
  const std::vector<VelocitySample>& b = k.fresh;
  UpdateOptions o = k.options;
  EXPECT_EQ(toYaml(o).find("lr_schedule"), std::string::npos) << toYaml(o);
  const UpdateResult constant = update(base.model, {}, b, o);
  EXPECT_EQ(constant.history_entry_json.find("lr_schedule"), std::string::npos);
  o.lr_schedule = LrSchedule::kCosine;
  o.lr_min_fraction = 0.1;
  const UpdateResult cosine = update(base.model, {}, b, o);
  EXPECT_NE(cosine.model.params, constant.model.params);
  EXPECT_EQ(cosine.model.params, trainedAsUpdate(base.model, o, b));
  EXPECT_NE(cosine.history_entry_json.find("\"lr_schedule\":\"cosine\""), std::string::npos)
      << cosine.history_entry_json;
  // Killed after its first epoch and resumed: the same schedule, the same parameters.
  const std::string ck = tempPath("cosine.ckpt");
  fs::remove(ck);
  UpdateRunOptions ro;
  ro.checkpoint_path = ck;
  ro.on_epoch = [](const EpochRecord& e, double) {
    if (e.epoch == 1) throw std::runtime_error("killed");
  };
  EXPECT_THROW(update(base.model, {}, b, o, ro), std::runtime_error);
  ro.on_epoch = nullptr;
  ro.resume = true;
  EXPECT_EQ(update(base.model, {}, b, o, ro).model.params, cosine.model.params);
  fs::remove(ck);
  const UpdateOptions back = parseUpdateConfig(toYaml(o), "echo");
  EXPECT_EQ(back.lr_schedule, LrSchedule::kCosine) << toYaml(o);
  EXPECT_EQ(back.lr_min_fraction, 0.1);
  // lr_min_fraction 1 is the constant rate, bit for bit.
  o.lr_min_fraction = 1.0;
  EXPECT_EQ(update(base.model, {}, b, o).model.params, constant.model.params);
  try {
    parseUpdateConfig("update:\n  epochs: 4\n  lr_schedule: linear\n", "u.yaml");
    FAIL();
  } catch (const std::exception& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("u.yaml:3"), std::string::npos) << m;
    EXPECT_NE(m.find("update.lr_schedule"), std::string::npos) << m;
  }
}

TEST(NemoUpdateAveraging, ResumesExactlyAndRefusesACheckpointWithoutTheAverage) {
  const auto a = flow(1200, 71, 0.5, 0, 43200);
  const auto b = flow(1200, 72, 2.0, 43200, 86400, 100000);
  NemoConfig c = tinyConfig();
  c.training.epochs = 3;
  const TrainResult base = train(c, a);
  ReplayBuffer replay;
  replay.capacity = 500;
  replay.add(a, 3);
  UpdateOptions o = fastOptions();
  o.epochs = 6;
  o.ema_decay = 0.97;  // 27 steps per epoch: the switch to 1 − d (step 33) is in epoch 2
  const UpdateResult straight = update(base.model, replay, b, o);
  const std::string ck = tempPath("ema.ckpt");
  fs::remove(ck);
  UpdateRunOptions ro;
  ro.checkpoint_path = ck;
  ro.resume = true;
  UpdateOptions o3 = o;
  o3.epochs = 3;
  update(base.model, replay, b, o3, ro);
  const UpdateResult resumed = update(base.model, replay, b, o, ro);
  EXPECT_EQ(resumed.model.params, straight.model.params);
  EXPECT_EQ(resumed.training.best_epoch, straight.training.best_epoch);
  // A checkpoint of an update without averaging cannot continue one: the message names the key.
  fs::remove(ck);
  o3.ema_decay = 0;
  update(base.model, replay, b, o3, ro);
  try {
    update(base.model, replay, b, o, ro);
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("update.ema_decay = 0 and this run has update.ema_decay = 0.97"),
              std::string::npos)
        << m;
    EXPECT_EQ(m.find("training.ema_decay"), std::string::npos) << m;
  }
  fs::remove(ck);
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
  // As training.learning_rate: at most 1 (1e30 ran the update and then refused it as diverged).
  EXPECT_NE(message("update:\n  learning_rate: 1e30\n")
                .find("update.learning_rate = 1e+30; must be in (0, 1]"),
            std::string::npos)
      << message("update:\n  learning_rate: 1e30\n");
  EXPECT_NE(message("update:\n  replay: 5\n").find("unknown key"), std::string::npos);
  EXPECT_NE(message("update:\n  linear_time: stretch\n").find("must be one of refuse, clamp"),
            std::string::npos)
      << message("update:\n  linear_time: stretch\n");
  EXPECT_NE(message("update:\n  penalty_weight: -0.5\n").find("update.penalty_weight = -0.5"),
            std::string::npos);
  EXPECT_EQ(d.ema_decay, 0.0) << "off by default";
  EXPECT_NE(message("update:\n  epochs: 2\n  ema_decay: 1\n")
                .find("u.yaml:3: update.ema_decay = 1; must be in [0, 1)"),
            std::string::npos)
      << message("update:\n  epochs: 2\n  ema_decay: 1\n");
  EXPECT_NE(message("update:\n  ema_decay: -0.1\n").find("update.ema_decay = -0.1"),
            std::string::npos);
  EXPECT_EQ(parseUpdateConfig("update:\n  ema_decay: 0.999\n", "u.yaml").ema_decay, 0.999);
}

}  // namespace
}  // namespace lhmp::nemo
