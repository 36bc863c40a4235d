// Training on analytic worlds with known answers, determinism and exact resume.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>
#include <string>

#include "NemoFileEdit.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/AutoConfig.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/nemo/Trainer.hpp"
#include "support/NemoWorlds.hpp"

namespace lhmp::nemo {
namespace {

namespace fs = std::filesystem;

NemoConfig tinyConfig() { return testing::tinyTrainingConfig(); }

// Samples of a flow field: heading(x, y, t) with speed 1.2 and small noise, 4 samples per person.
template <class Heading>
std::vector<VelocitySample> world(int n, std::uint64_t seed, Heading heading) {
  return testing::flowWorld(n, seed, heading);
}

// A run of c.training.epochs straight through (checkpoint `name`_full.ckpt) and the same run
// "killed" after epoch 2 and resumed (`name`_part.ckpt); `ro` is left resuming onto the part file.
struct StraightAndResumed {
  TrainResult straight, resumed;
  std::string full, part;
  TrainRunOptions ro;
};
StraightAndResumed trainStraightAndResumed(const NemoConfig& c,
                                           const std::vector<VelocitySample>& data,
                                           const std::string& name) {
  StraightAndResumed r;
  r.full = (fs::temp_directory_path() / (name + "_full.ckpt")).string();
  r.part = (fs::temp_directory_path() / (name + "_part.ckpt")).string();
  fs::remove(r.full);
  fs::remove(r.part);
  r.ro.checkpoint_path = r.full;
  r.straight = train(c, data, r.ro);
  NemoConfig killed = c;
  killed.training.epochs = 2;
  r.ro.checkpoint_path = r.part;
  train(killed, data, r.ro);
  r.ro.resume = true;
  r.resumed = train(c, data, r.ro);
  return r;
}

double heaviestHeading(const Mixture& m) { return m.components()[m.heaviest()].mean(1); }
double circDist(double a, double b) { return std::abs(wrapToPi(a - b)); }

TEST(NemoTrainer, LearnsAUniformFlow) {
  // Optimal NLL = entropy of N(·, 0.05² I) = log(2π · 0.05²) + 1 = −3.30 (per sample).
  const auto data = world(3000, 1, [](double, double, double) { return 0.5; });
  NemoConfig c = tinyConfig();
  const TrainResult r = train(c, data);
  EXPECT_EQ(r.epochs_completed, 30);
  EXPECT_LT(r.best_validation_nll, -2.0) << "seed 1";
  EXPECT_LT(r.history.back().train_nll, r.history.front().train_nll);
  const NemoMap map(r.model, 1);
  const auto m = map.query(5.0, 0.0, 40000.0);
  const auto& top = m->components()[m->heaviest()];
  EXPECT_NEAR(top.mean(0), 1.2, 0.1);
  EXPECT_LT(circDist(top.mean(1), 0.5), 0.1);
}

TEST(NemoTrainer, LearnsATwoWayCorridor) {
  const auto data = world(4000, 2, [](double, double y, double) { return y > 0 ? 0.0 : kPi; });
  const TrainResult r = train(tinyConfig(), data);
  const NemoMap map(r.model, 1);
  EXPECT_LT(circDist(heaviestHeading(*map.query(5.0, 3.0, 1000.0)), 0.0), 0.2);
  EXPECT_LT(circDist(heaviestHeading(*map.query(5.0, -3.0, 1000.0)), kPi), 0.2);
}

TEST(NemoTrainer, LearnsATimeSwitchingFlow) {
  // Day mode: heading 0 before noon, π/2 after; the SIREN time branch must pick this up.
  const auto data = world(4000, 3, [](double, double, double t) {
    return std::fmod(t, 86400.0) < 43200.0 ? 0.0 : kPi / 2;
  });
  NemoConfig c = tinyConfig();
  c.training.epochs = 40;
  const TrainResult r = train(c, data);
  const NemoMap map(r.model, 1);
  EXPECT_LT(circDist(heaviestHeading(*map.query(5.0, 0.0, 20000.0)), 0.0), 0.2);
  EXPECT_LT(circDist(heaviestHeading(*map.query(5.0, 0.0, 65000.0)), kPi / 2), 0.2);
}

TEST(NemoTrainer, DeterministicForSeedAndThreadCount) {
  const auto data = world(1500, 4, [](double x, double, double) { return 0.1 * x; });
  NemoConfig c = tinyConfig();
  c.training.epochs = 3;
  const TrainResult a = train(c, data), b = train(c, data);
  EXPECT_EQ(a.model.params, b.model.params);
  EXPECT_EQ(a.best_validation_nll, b.best_validation_nll);
  c.training.seed = 4;
  EXPECT_NE(train(c, data).model.params, a.model.params);
}

TEST(NemoTrainer, PersonSplitKeepsEachPersonOnOneSide) {
  const auto data = world(2000, 5, [](double, double, double) { return 1.0; });
  NemoConfig c = tinyConfig();
  c.training.epochs = 0;
  const TrainResult r = train(c, data);
  EXPECT_EQ(r.train_persons + r.validation_persons, 500u);
  EXPECT_EQ(r.validation_persons, 50u);
  EXPECT_EQ(r.validation_samples, 200u);  // 4 samples per person
  c.training.split = SplitMode::kRow;
  EXPECT_EQ(train(c, data).validation_samples, 200u);
}

TEST(NemoTrainer, ResumeReproducesTheUninterruptedRun) {
  const auto data = world(1500, 6, [](double, double y, double) { return 0.3 * y; });
  NemoConfig c = tinyConfig();
  c.training.epochs = 4;
  c.network.dropout = 0.5;  // the dropout masks must resume too
  c.network.layer_norm = true;
  StraightAndResumed r = trainStraightAndResumed(c, data, "lhmp_nemo");
  const TrainResult &a = r.straight, &b = r.resumed;
  const std::string &full = r.full, &part = r.part;
  TrainRunOptions& ro = r.ro;
  EXPECT_EQ(b.epochs_completed, 4);
  EXPECT_EQ(b.history.size(), 4u);
  EXPECT_EQ(a.model.params, b.model.params);
  EXPECT_EQ(a.best_epoch, b.best_epoch);
  // The checkpoint's final parameters agree too, and it loads as a model (best parameters).
  EXPECT_EQ(loadModel(full).params, loadModel(part).params);

  // A checkpoint of another run is refused with a clear message.
  NemoConfig other = c;
  other.training.seed = 99;
  EXPECT_THROW(train(other, data, ro), InvalidArgument);
  fs::remove(full);
  fs::remove(part);
}

// The same run twice writes the same model file, byte for byte: the wall-clock fields stay in
// the training log (they made every model file differ, so a forecaster's content hash of its map
// refused a map retrained with the same seed and threads).
TEST(NemoTrainer, TheSameRunWritesTheSameModelBytes) {
  const auto data = world(800, 6, [](double, double y, double) { return 0.3 * y; });
  NemoConfig c = tinyConfig();
  c.training.epochs = 3;
  const fs::path d = fs::temp_directory_path() / "lhmp_nemo_bytes";
  fs::create_directories(d);
  saveModel((d / "a.nemo").string(), train(c, data).model);
  saveModel((d / "b.nemo").string(), train(c, data).model);
  const auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_TRUE(bytes(d / "a.nemo") == bytes(d / "b.nemo"));
  // The history keeps the epochs' NLLs, not their seconds.
  const std::string text = bytes(d / "a.nemo");
  EXPECT_NE(text.find("\"validation_nll\""), std::string::npos);
  EXPECT_EQ(text.find("\"samples_per_s\""), std::string::npos);
  fs::remove_all(d);
}

// A checkpoint of 3 epochs: resumed by a shorter run, with another ω0 or UTC offset, or edited
// (checksum recomputed) to a counter out of range or disagreeing with its history, or a field
// missing or mistyped: each refused naming the file and the rule or field (before: "checkpoint
// already holds all 2 epochs; best epoch 3", exit 0; the counters were trusted; nlohmann's text).
TEST(NemoTrainer, ResumeRefusesAShorterRunOtherSettingsAndEditedCounters) {
  const auto data = world(600, 21, [](double, double, double) { return 1.0; });
  NemoConfig c = tinyConfig();
  c.training.epochs = 3;
  const std::string ck = (fs::temp_directory_path() / "lhmp_nemo_edited.ckpt").string();
  fs::remove(ck);
  TrainRunOptions ro;
  ro.checkpoint_path = ck;
  train(c, data, ro);
  ro.resume = true;
  std::string good;
  {
    std::ifstream in(ck, std::ios::binary);
    good.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto expectRefused = [&](const NemoConfig& cfg, const std::string& needle) {
    try {
      train(cfg, data, ro);
      ADD_FAILURE() << "expected a refusal containing '" << needle << "'";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(ck), std::string::npos) << e.what();
    }
  };
  using Json = nlohmann::json;
  const auto expectEdit = [&](const std::function<void(Json&)>& edit, const std::string& needle) {
    std::ofstream(ck, std::ios::binary | std::ios::trunc) << good;
    testing::editNemoHeader(ck, edit);
    expectRefused(c, needle);
  };
  NemoConfig shorter = c;
  shorter.training.epochs = 2;
  expectRefused(shorter,
                "cannot resume: the checkpoint holds 3 epochs, this run trains 2; give at least "
                "as many, or train from the first epoch without --resume");
  NemoConfig omega = c;
  omega.network.siren_omega_first = 20;
  expectRefused(omega, "architecture or normalisation differ");
  NemoConfig utc = c;
  utc.normalization.utc_offset_s = 3600;
  expectRefused(utc,
                "the checkpoint was trained with normalization.utc_offset_s = 0 and this run has "
                "3600");
  expectEdit([](Json& h) { h["extra"]["epochs_completed"] = -5; },
             "NeMo header field 'extra.epochs_completed' = -5; must be an integer in [0, 1000000]");
  expectEdit([](Json& h) { h["extra"]["epochs_completed"] = std::int64_t{1} << 40; },
             "'extra.epochs_completed'");
  expectEdit([](Json& h) { h["extra"]["epochs_completed"] = 1e9; }, "'extra.epochs_completed'");
  expectEdit([](Json& h) { h["extra"]["epochs_completed"] = 2; },
             "'extra.step'");  // 2 epochs, but 3 epochs' steps
  expectEdit([](Json& h) { h["extra"]["step"] = -100; }, "'extra.step' = -100");
  expectEdit([](Json& h) { h["extra"]["step"] = std::int64_t{1} << 62; },
             "must be the checkpoint's 3 epochs × ");
  expectEdit([](Json& h) { h["extra"]["best_epoch"] = 99; }, "'extra.best_epoch' = 99");
  expectEdit([](Json& h) { h["extra"]["best_validation_nll"] = -1e300; },
             "'extra.best_validation_nll' = -1e+300");
  expectEdit([](Json& h) { h["extra"].erase("training"); },
             "NeMo header has no field 'extra.training'");
  expectEdit([](Json& h) { h["extra"]["data_fingerprint"] = "x"; },
             "'extra.data_fingerprint' = \"x\"; must be an integer");
  expectEdit([](Json& h) { h["extra"]["history"][1].erase("train_nll"); },
             "no field 'extra.history[1].train_nll'");
  expectEdit([](Json& h) { h["extra"]["history"] = 5; }, "'extra.history' = 5; must be an array");
  // The unedited checkpoint (the helper's round trip) still resumes: nothing left to do.
  std::ofstream(ck, std::ios::binary | std::ios::trunc) << good;
  testing::editNemoHeader(ck, [](Json&) {});
  EXPECT_EQ(train(c, data, ro).status, TrainResult::Status::kNothingToDo);
  fs::remove(ck);
}

// A time-block split that leaves no sample for validation is refused naming the keys (before:
// the training NLL was reported and chosen on as the "validation NLL").
TEST(NemoTrainer, ATimeBlockSplitWithoutValidationSamplesIsRefused) {
  const auto data = testing::flowWorld(
      400, 22, [](double, double, double) { return 1.0; }, 0, 3000);
  NemoConfig c = tinyConfig();
  c.training.epochs = 1;
  c.training.split = SplitMode::kTimeBlocks;
  c.training.block_s = 3600;  // all data in block 0; validation is block 3 mod 4
  c.training.block_modulus = 4;
  try {
    train(c, data);
    ADD_FAILURE() << "expected a refusal";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("training.split = time_blocks: no sample falls in a "
                                         "validation block (training.block_s = 3600 s"),
              std::string::npos)
        << e.what();
  }
  c.training.block_s = 1e-9;
  EXPECT_THROW(c.training.validate(), InvalidArgument);  // below 1 ms
}

TEST(NemoTrainer, LinearTimeModeUsesTheDataRange) {
  auto data = world(400, 7, [](double, double, double) { return 1.0; });
  NemoConfig c = tinyConfig();
  c.training.epochs = 1;
  c.normalization.time_mode = TimeMode::kLinear;
  const TrainResult r = train(c, data);
  double lo = 1e300, hi = -1e300;
  for (const auto& s : data) lo = std::min(lo, s.t_s), hi = std::max(hi, s.t_s);
  EXPECT_EQ(r.model.normalization.t_min, lo);
  EXPECT_EQ(r.model.normalization.t_max, hi);
  for (auto& s : data) s.t_s = 5.0;
  EXPECT_THROW(train(c, data), InvalidArgument);
  EXPECT_THROW(train(c, {}), InvalidArgument);
}

TEST(NemoTrainer, TimeBlockSplitHoldsOutWholeBlocks) {
  const auto data = world(2000, 8, [](double, double, double) { return 1.0; });
  NemoConfig c = tinyConfig();
  c.training.epochs = 0;
  c.training.split = SplitMode::kTimeBlocks;
  c.training.block_s = 3600;
  c.training.block_modulus = 4;
  // Hand count: hours 3, 7, 11, 15, 19, 23 of the uniform day are validation.
  std::size_t expect = 0;
  for (const auto& s : data)
    if (static_cast<long long>(std::floor(s.t_s / 3600)) % 4 == 3) ++expect;
  ASSERT_GT(expect, 300u);
  const TrainResult r = train(c, data);
  EXPECT_EQ(r.validation_samples, expect);
  EXPECT_EQ(r.train_samples + r.validation_samples, data.size());
  EXPECT_TRUE(isValidationBlock(3 * 3600 + 1, 3600, 4));
  EXPECT_FALSE(isValidationBlock(4 * 3600 + 1, 3600, 4));
  EXPECT_TRUE(isValidationBlock(-1, 3600, 4));  // block −1 ≡ 3 (mod 4)
  EXPECT_EQ(parseSplitMode("time_blocks"), SplitMode::kTimeBlocks);
}

// The feature-grid penalty and its gradient against a hand-computed value and central differences.
TEST(NemoRegularisation, GridSmoothnessMatchesHandValueAndFiniteDifferences) {
  // 1 × 2 grid, 1 feature: R = λ/2 (a − b)².
  double g2[2] = {0, 0};
  const double v2[2] = {3.0, 1.0};
  EXPECT_DOUBLE_EQ(gridSmoothnessPenalty<double>(v2, 1, 2, 1, 0.5, g2), 0.25 * 4.0);
  EXPECT_DOUBLE_EQ(g2[0], 1.0);
  EXPECT_DOUBLE_EQ(g2[1], -1.0);
  const int H = 3, W = 4, C = 2;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01;
  std::vector<double> g(H * W * C), grad(H * W * C, 0.0);
  for (auto& v : g) v = n01(rng);
  const double lambda = 0.7;
  gridSmoothnessPenalty<double>(g.data(), H, W, C, lambda, grad.data());
  // Independent: sum over all 4-neighbour edges.
  auto value = [&](const std::vector<double>& p) {
    double r = 0;
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u)
        for (int c = 0; c < C; ++c) {
          const double a = p[(v * W + u) * C + c];
          if (u + 1 < W) r += (a - p[(v * W + u + 1) * C + c]) * (a - p[(v * W + u + 1) * C + c]);
          if (v + 1 < H)
            r += (a - p[((v + 1) * W + u) * C + c]) * (a - p[((v + 1) * W + u) * C + c]);
        }
    return 0.5 * lambda * r;
  };
  EXPECT_NEAR(gridSmoothnessPenalty<double>(g.data(), H, W, C, lambda, nullptr), value(g), 1e-12);
  for (std::size_t i = 0; i < g.size(); ++i) {
    auto p = g, m = g;
    p[i] += 1e-6;
    m[i] -= 1e-6;
    EXPECT_NEAR(grad[i], (value(p) - value(m)) / 2e-6, 1e-6) << i;
  }
}

TEST(NemoRegularisation, OffByDefaultAndEachOptionChangesTheRun) {
  const auto data = world(1200, 9, [](double x, double, double) { return 0.2 * x; });
  NemoConfig c = tinyConfig();
  c.training.epochs = 2;
  const TrainResult base = train(c, data);
  NemoConfig wd = c;
  wd.training.weight_decay = 0.1;
  const TrainResult a = train(wd, data);
  EXPECT_NE(a.model.params, base.model.params);
  // Decoupled decay shrinks the parameters: the grid's squared norm ends smaller.
  auto sq = [](const std::vector<float>& p, std::size_t n) {
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) s += double(p[i]) * p[i];
    return s;
  };
  const std::size_t grid_n = 4 * 4 * 4;  // the feature grid comes first in the buffer
  EXPECT_LT(sq(a.model.params, grid_n), sq(base.model.params, grid_n));
  NemoConfig sm = c;
  sm.training.grid_smoothness = 1.0;
  const TrainResult b = train(sm, data);
  EXPECT_NE(b.model.params, base.model.params);
  EXPECT_LT(gridSmoothnessPenalty<float>(b.model.params.data(), 4, 4, 4, 1.f, nullptr),
            gridSmoothnessPenalty<float>(base.model.params.data(), 4, 4, 4, 1.f, nullptr));
}

TEST(NemoRegularisation, PatienceStopsEarlyAndResumeKeepsTheStop) {
  // Validation on a different flow than training: it gets worse after the first epochs.
  auto data = world(1500, 10, [](double, double, double) { return 0.0; });
  NemoConfig c = tinyConfig();
  c.training.epochs = 40;
  c.training.patience = 2;
  c.training.split = SplitMode::kTimeBlocks;
  c.training.block_s = 21600;
  c.training.block_modulus = 4;  // 18:00–24:00 is validation
  for (auto& s : data)
    if (isValidationBlock(s.t_s, 21600, 4)) s.heading_rad = wrapTo2Pi(s.heading_rad + 2.0);
  const TrainResult r = train(c, data);
  EXPECT_TRUE(r.stopped_early);
  EXPECT_EQ(r.epochs_completed, r.best_epoch + 2);
  EXPECT_LT(r.epochs_completed, 40);
  const std::string ck = (fs::temp_directory_path() / "lhmp_nemo_patience.ckpt").string();
  fs::remove(ck);
  TrainRunOptions ro;
  ro.checkpoint_path = ck;
  train(c, data, ro);
  ro.resume = true;
  const TrainResult again = train(c, data, ro);
  EXPECT_EQ(again.status, TrainResult::Status::kNothingToDo);
  EXPECT_EQ(again.model.params, r.model.params);
  fs::remove(ck);
}

TEST(NemoRegularisation, CosineScheduleEndsAtTheFloorAndResumes) {
  const auto data = world(1200, 12, [](double x, double, double) { return 0.2 * x; });
  NemoConfig c = tinyConfig();
  c.training.epochs = 4;
  c.training.weight_decay = 0.01;  // the decay follows the schedule
  const TrainResult constant = train(c, data);
  // A floor of 1 is the constant rate, bit for bit (the factor is exactly 1).
  c.training.lr_schedule = LrSchedule::kCosine;
  c.training.lr_min_fraction = 1.0;
  EXPECT_EQ(train(c, data).model.params, constant.model.params);
  // Decaying to 0 moves the parameters less than the constant rate does, from the same start.
  c.training.lr_min_fraction = 0.0;
  const TrainResult cosine = train(c, data);
  EXPECT_NE(cosine.model.params, constant.model.params);
  const double rate = c.training.learning_rate;
  c.training.epochs = 1;  // about the initial parameters: one epoch at a negligible rate
  c.training.learning_rate = 1e-12;
  const TrainResult start = train(c, data);
  auto dist = [&](const std::vector<float>& p) {
    double d = 0;
    for (std::size_t i = 0; i < p.size(); ++i) d += std::pow(p[i] - start.model.params[i], 2);
    return d;
  };
  EXPECT_LT(dist(cosine.model.params), dist(constant.model.params));
  // An interrupted cosine run resumes on the same schedule (the step counter is restored).
  c.training.epochs = 4;
  c.training.learning_rate = rate;
  const std::string ck = (fs::temp_directory_path() / "lhmp_nemo_cosine.ckpt").string();
  fs::remove(ck);
  TrainRunOptions ro;
  ro.checkpoint_path = ck;
  ro.on_epoch = [](const EpochRecord& e, double) {
    if (e.epoch == 2) throw std::runtime_error("killed");
  };
  EXPECT_THROW(train(c, data, ro), std::runtime_error);
  ro.on_epoch = nullptr;
  ro.resume = true;
  EXPECT_EQ(train(c, data, ro).model.params, cosine.model.params);
  fs::remove(ck);
  // A finished shorter cosine run is not continued as a longer one (its rate was planned over 2
  // epochs; before, the 4-epoch resume ran on and gave another model than a straight run).
  c.training.epochs = 2;
  ro.resume = false;
  train(c, data, ro);
  ASSERT_TRUE(fs::exists(ck));
  c.training.epochs = 4;
  ro.resume = true;
  try {
    train(c, data, ro);
    ADD_FAILURE() << "a 2-epoch cosine checkpoint resumed as a 4-epoch run";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(
        std::string(e.what()).find("cannot resume: the checkpoint is of a run of 2 epochs with "
                                   "training.lr_schedule = cosine, and this run trains 4"),
        std::string::npos)
        << e.what();
  }
  c.training.epochs = 2;  // the same length resumes (nothing left to train)
  EXPECT_NO_THROW(train(c, data, ro));
  fs::remove(ck);
  // Bad values name the key.
  c.training.lr_min_fraction = 1.5;
  try {
    c.validate();
    ADD_FAILURE() << "lr_min_fraction 1.5 accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("training.lr_min_fraction"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(parseLrSchedule("linear"), InvalidArgument);
}

TEST(NemoAveraging, WeightAndUpdateMatchHandValues) {
  // d = 0.75: the plain mean of the first 1/(1 − d) = 4 steps (weights 1, 1/2, 1/3, 1/4), then
  // 1 − d = 0.25.
  EXPECT_EQ(emaWeight(0.75, 1), 1.0);
  EXPECT_DOUBLE_EQ(emaWeight(0.75, 2), 0.5);
  EXPECT_DOUBLE_EQ(emaWeight(0.75, 3), 1.0 / 3);
  EXPECT_DOUBLE_EQ(emaWeight(0.75, 4), 0.25);
  EXPECT_DOUBLE_EQ(emaWeight(0.75, 1000), 0.25);
  EXPECT_NEAR(emaWeight(0.999, 10), 0.1, 1e-15);
  EXPECT_NEAR(emaWeight(0.999, 5000), 0.001, 1e-15);
  // Parameters 4, 8, 2, 6, 10 at steps 1..5: 4, 6, 14/3 (their mean), then
  // 14/3 + (6 − 14/3)/4 = 5 and 5 + (10 − 5)/4 = 6.25; a second value follows its own sequence.
  std::vector<float> avg = {100.f, -7.f};  // step 1 overwrites whatever was there
  const float seq[5][2] = {{4, 1}, {8, 1}, {2, 4}, {6, 0}, {10, 2}};
  const double want[5][2] = {{4, 1}, {6, 1}, {14.0 / 3, 2}, {5, 1.5}, {6.25, 1.625}};
  for (int t = 0; t < 5; ++t) {
    emaUpdate(avg.data(), seq[t], 2, 0.75, t + 1);
    EXPECT_NEAR(avg[0], want[t][0], 1e-6) << "step " << t + 1;
    EXPECT_NEAR(avg[1], want[t][1], 1e-6) << "step " << t + 1;
  }
}

// One Adam step per epoch, so the checkpoint after each epoch holds the raw parameters θ_t and
// the average A_t of every step: A_t must be the recursion over the θ_t of a run without
// averaging (written out here in double, not with emaUpdate), and the raw training must not change.
TEST(NemoAveraging, TheAverageIsTheRecursionOverTheRawParameters) {
  const auto data = world(400, 13, [](double x, double, double) { return 0.2 * x; });
  NemoConfig c = tinyConfig();
  c.training.epochs = 8;
  c.training.batch_size = 512;  // ≥ the 360 training rows: one step per epoch
  c.network.dropout = 0.2;      // the averaging must not disturb the masks' random stream
  const std::string ck = (fs::temp_directory_path() / "lhmp_nemo_ema_rec.ckpt").string();
  auto record = [&](const NemoConfig& cfg, std::vector<std::vector<float>>& raw,
                    std::vector<std::vector<float>>& avg) {
    fs::remove(ck);
    TrainRunOptions ro;
    ro.checkpoint_path = ck;
    ro.on_epoch = [&](const EpochRecord&, double) {
      const NemoFile f = readNemoFile(ck);
      raw.push_back(f.array("params", ck));
      if (cfg.training.ema_decay > 0)
        avg.push_back(f.array("ema", ck));
      else
        EXPECT_EQ(f.arrays.size(), 4u) << "no average stored when off";
    };
    return train(cfg, data, ro);
  };
  std::vector<std::vector<float>> raw0, none, raw, avg;
  const TrainResult off = record(c, raw0, none);
  c.training.ema_decay = 0.8;  // 1/(1 − d) = 5: steps 1–5 averaged equally, 6–8 with 0.2
  const TrainResult on = record(c, raw, avg);
  fs::remove(ck);
  ASSERT_EQ(raw.size(), 8u);
  ASSERT_EQ(avg.size(), 8u);
  EXPECT_EQ(raw, raw0) << "averaging changed the raw training";
  const std::size_t P = raw[0].size();
  std::vector<double> a(P);
  double max_gap = 0.0;
  for (int t = 1; t <= 8; ++t) {
    const double w = t <= 5 ? 1.0 / t : 0.2;
    for (std::size_t i = 0; i < P; ++i) {
      a[i] += w * (raw[t - 1][i] - a[i]);
      ASSERT_NEAR(avg[t - 1][i], a[i], 1e-6) << "step " << t << ", parameter " << i;
      max_gap = std::max(max_gap, std::abs(a[i] - raw[t - 1][i]));
    }
    EXPECT_EQ(on.history[t - 1].train_nll, off.history[t - 1].train_nll) << "epoch " << t;
  }
  EXPECT_GT(max_gap, 1e-3) << "the average should differ from the last iterate";
  // Validation scores the average: the same as the raw run after step 1 (A_1 = θ_1), then not.
  EXPECT_EQ(on.history[0].validation_nll, off.history[0].validation_nll);
  EXPECT_NE(on.history.back().validation_nll, off.history.back().validation_nll);
  // The model holds the average of the best epoch.
  EXPECT_EQ(on.model.params, avg[on.best_epoch - 1]);
  EXPECT_EQ(off.model.params, raw0[off.best_epoch - 1]);
}

TEST(NemoAveraging, ResumeReproducesTheUninterruptedRunAndOldCheckpointsAreRefused) {
  const auto data = world(1500, 14, [](double, double y, double) { return 0.3 * y; });
  NemoConfig c = tinyConfig();
  c.training.epochs = 4;
  c.training.ema_decay = 0.97;  // 22 steps per epoch: the switch to 1 − d (step 34) is in epoch 2
  StraightAndResumed r = trainStraightAndResumed(c, data, "lhmp_nemo_ema");
  const TrainResult &a = r.straight, &b = r.resumed;
  const std::string &full = r.full, &part = r.part;
  TrainRunOptions& ro = r.ro;
  NemoConfig c2 = c;
  c2.training.epochs = 2;
  EXPECT_EQ(b.epochs_completed, 4);
  EXPECT_EQ(a.model.params, b.model.params);
  EXPECT_EQ(a.best_epoch, b.best_epoch);
  for (int e = 0; e < 4; ++e)
    EXPECT_EQ(a.history[e].validation_nll, b.history[e].validation_nll) << "epoch " << e + 1;
  EXPECT_EQ(readNemoFile(full).array("ema", full), readNemoFile(part).array("ema", part));
  EXPECT_EQ(loadModel(full).params, loadModel(part).params);
  EXPECT_NE(a.model.info_json.find("\"ema_decay\":0.97"), std::string::npos) << a.model.info_json;

  // A checkpoint without an average (ema_decay 0, as every older run) cannot continue one, and
  // the reverse; the message names the key and both values.
  auto message = [&](const NemoConfig& cfg) -> std::string {
    try {
      train(cfg, data, ro);
    } catch (const InvalidArgument& e) {
      return e.what();
    }
    return "(no error)";
  };
  NemoConfig plain = c2;
  plain.training.ema_decay = 0;
  fs::remove(part);
  ro.resume = false;
  const TrainResult p = train(plain, data, ro);
  EXPECT_EQ(p.model.info_json.find("ema_decay"), std::string::npos) << "JSON unchanged when off";
  ro.resume = true;
  EXPECT_EQ(message(c),
            part +
                ": cannot resume: the checkpoint was trained with training.ema_decay = 0 and "
                "this run has training.ema_decay = 0.97 (the checkpoint holds no parameter "
                "average to continue); use the checkpoint's value or start a new run without "
                "--resume");
  fs::remove(part);
  ro.resume = false;
  train(c2, data, ro);
  ro.resume = true;
  plain.training.epochs = 4;
  EXPECT_EQ(message(plain),
            part +
                ": cannot resume: the checkpoint was trained with training.ema_decay = 0.97 "
                "and this run has training.ema_decay = 0; use the checkpoint's value or "
                "start a new run without --resume");
  NemoConfig other = c;
  other.training.ema_decay = 0.99;
  EXPECT_NE(message(other).find("training options"), std::string::npos) << message(other);
  fs::remove(full);
  fs::remove(part);
}

TEST(NemoTrainer, StaticTimeModeIgnoresTime) {
  const auto data = world(800, 12, [](double, double, double) { return 1.0; });
  NemoConfig c = tinyConfig();
  c.training.epochs = 1;
  c.normalization.time_mode = TimeMode::kStatic;
  const TrainResult r = train(c, data);
  const NemoMap map(r.model, 1);
  const auto a = map.query(5.0, 0.0, 100.0), b = map.query(5.0, 0.0, 70000.0);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->components()[0].mean(1), b->components()[0].mean(1));
  EXPECT_EQ(r.model.normalization.tau(1e9), 0.5);
}

// lhmp train without a config: settings derived from the data, checked by hand.
TEST(NemoAutoConfig, DerivesBoundsTimeModeAndGridFromTheData) {
  std::vector<VelocitySample> d(4000);
  for (std::size_t i = 0; i < d.size(); ++i) {
    d[i].x_m = 10.0 + 20.0 * static_cast<double>(i % 100) / 99.0;  // [10, 30]
    d[i].y_m = -5.0 + 10.0 * static_cast<double>(i / 100) / 39.0;  // [-5, 5]
    d[i].t_s = 1000.0 + static_cast<double>(i) * 0.1;              // 400 s
    d[i].person_id = static_cast<std::int64_t>(i / 20);
    d[i].speed_mps = 1.0;
  }
  AutoConfig a = autoConfig(d);
  const Normalization& n = a.config.normalization;
  // Margin max(1, 5 % of the extent): x 20 m → 1 m, y 10 m → 1 m.
  EXPECT_EQ(n.x_min, 9.0);
  EXPECT_EQ(n.x_max, 31.0);
  EXPECT_EQ(n.y_min, -6.0);
  EXPECT_EQ(n.y_max, 6.0);
  EXPECT_EQ(n.time_mode, TimeMode::kStatic);  // 400 s < 3 h
  // Cell = sqrt(22 · 12 · 20 / 4000) = 1.149 m → 22 / 1.149 + 1 = 20, 12 / 1.149 + 1 = 11.
  EXPECT_EQ(a.config.network.grid_width, 20);
  EXPECT_EQ(a.config.network.grid_height, 11);
  EXPECT_EQ(a.config.training.split, SplitMode::kPerson);
  EXPECT_GT(a.config.training.grid_smoothness, 0.0);
  EXPECT_EQ(a.config.training.weight_decay, 2.0);  // 8000 / 4000 samples
  EXPECT_FALSE(a.choices.empty());
  // Ten hours: time of day, the middle of the recording at τ = 0.5.
  for (std::size_t i = 0; i < d.size(); ++i) d[i].t_s = 1351036800.0 + static_cast<double>(i) * 9.0;
  a = autoConfig(d);
  EXPECT_EQ(a.config.normalization.time_mode, TimeMode::kDay);
  const double mid = 0.5 * (d.front().t_s + d.back().t_s);
  EXPECT_NEAR(a.config.normalization.tau(mid), 0.5, 1e-5);
  EXPECT_GT(a.config.normalization.tau(d.front().t_s), 0.2);  // no wrap inside the recording
  EXPECT_LT(a.config.normalization.tau(d.back().t_s), 0.8);
  EXPECT_EQ(a.config.training.split, SplitMode::kTimeBlocks);
  EXPECT_THROW(autoConfig({}), InvalidArgument);
}

// The regularisation of the no-config rule: short recordings get weight decay 8000 / samples within
// [1, 3] and no early stopping (all epochs, the best kept); recordings of several hours keep the
// ATC settings.
TEST(NemoAutoConfig, RegularisationOfShortAndLongRecordings) {
  // Sparse: 2000 samples over 40 m x 40 m. Bounds [-2, 42]^2, cell sqrt(44² · 20 / 2000) = 4.4 m
  // → 44 / 4.4 + 1 = 11 cells per axis.
  // Dense: 40000 samples over 10 m x 10 m (students001 has about 60 per m²). Bounds [-1, 11]^2,
  // cell sqrt(144 · 20 / 40000) = 0.27 m → the 0.5 m floor → 12 / 0.5 + 1 = 25 cells per axis.
  auto square = [](std::size_t n, double side, double dt) {
    std::vector<VelocitySample> d(n);
    const std::size_t k = 100;  // k x (n / k) lattice
    for (std::size_t i = 0; i < n; ++i) {
      d[i].x_m = side * static_cast<double>(i % k) / static_cast<double>(k - 1);
      d[i].y_m = side * static_cast<double>(i / k) / static_cast<double>(n / k - 1);
      d[i].t_s = static_cast<double>(i) * dt;
      d[i].person_id = static_cast<std::int64_t>(i / 50);
      d[i].speed_mps = 1.0;
    }
    return d;
  };
  const AutoConfig sparse = autoConfig(square(2000, 40.0, 0.4));
  const AutoConfig dense = autoConfig(square(40000, 10.0, 0.01));  // 400 s
  EXPECT_EQ(sparse.config.network.grid_width, 11);
  EXPECT_EQ(sparse.config.network.grid_height, 11);
  EXPECT_EQ(dense.config.network.grid_width, 25);
  EXPECT_EQ(dense.config.network.grid_height, 25);
  // 8000 / 2000 = 4 → the upper limit 3; 8000 / 40000 = 0.2 → the lower limit 1; in between
  // 8000 / 5000 = 1.6.
  EXPECT_EQ(sparse.config.training.weight_decay, 3.0);
  EXPECT_EQ(dense.config.training.weight_decay, 1.0);
  EXPECT_DOUBLE_EQ(autoConfig(square(5000, 40.0, 0.1)).config.training.weight_decay, 1.6);
  for (const AutoConfig* a : {&sparse, &dense}) {
    const NemoConfig& c = a->config;
    EXPECT_EQ(c.normalization.time_mode, TimeMode::kStatic);
    EXPECT_EQ(c.training.patience, 0);  // no early stopping
    EXPECT_EQ(c.training.ema_decay, 0.99);
    EXPECT_EQ(c.training.ensemble_members, 5);  // a seed ensemble
    EXPECT_EQ(c.training.epochs, 100);
    EXPECT_EQ(c.training.grid_smoothness, 0.1);
    EXPECT_EQ(c.network.dropout, 0.5);
    EXPECT_TRUE(c.network.layer_norm);
    EXPECT_EQ(c.network.grid_features, 32);
    EXPECT_EQ(c.training.split, SplitMode::kPerson);
  }
  // Ten hours (ATC-size): unchanged, weight decay 0.01, patience 20, no dropout.
  const AutoConfig day = autoConfig(square(4000, 40.0, 9.0));
  EXPECT_EQ(day.config.normalization.time_mode, TimeMode::kDay);
  EXPECT_EQ(day.config.training.weight_decay, 0.01);
  EXPECT_EQ(day.config.training.patience, 20);
  EXPECT_EQ(day.config.training.ema_decay, 0.0);
  EXPECT_EQ(day.config.training.ensemble_members, 1);
  EXPECT_EQ(day.config.network.dropout, 0.0);
  EXPECT_FALSE(day.config.network.layer_norm);
  EXPECT_EQ(day.config.training.grid_smoothness, 0.0);
  EXPECT_EQ(day.config.network.grid_features, 32);
}

}  // namespace
}  // namespace lhmp::nemo
