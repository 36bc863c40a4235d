// The learned MLP forecaster (issue 40): grid resampling and inputs by hand, the masked L1 loss's
// gradient by finite differences, training on a synthetic world (deterministic, resumable, and
// learning the world), the model file's round trip and refusals, the config checks and the peer
// window rule.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "TestFiles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/nn/Mlp.hpp"
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/Forecaster.hpp"
#include "support/AnalyticMaps.hpp"

namespace lhmp::predictor {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path tmp(const std::string& name) { return testing::scratchPath("lhmp_forecaster_", name); }

Trajectory line(std::int64_t id, double t0, double x0, double y0, double vx, double vy, int n,
                double dt = 1.0, double jitter = 0.0, std::uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  Trajectory t;
  t.person_id = id;
  for (int i = 0; i < n; ++i) {
    TrajectoryPoint p;
    p.t_s = t0 + i * dt + (i > 0 ? u(rng) : 0.0);
    p.x_m = x0 + vx * (p.t_s - t0);
    p.y_m = y0 + vy * (p.t_s - t0);
    p.speed_mps = std::hypot(vx, vy);
    t.points.push_back(p);
  }
  return t;
}

TEST(Forecaster, ResampleToGridInterpolatesFromTheFirstPoint) {
  Trajectory t;
  t.person_id = 7;
  t.points = {{100.0, 0, 0, 0, 0}, {100.8, 2, 0, 0, 0}, {102.3, 2, 3, 0, 0}};
  const Trajectory g = resampleToGrid(t, 1.0);
  ASSERT_EQ(g.points.size(), 3u);  // 100, 101, 102 (102.3 is past the last whole step)
  EXPECT_EQ(g.person_id, 7);
  EXPECT_TRUE(g.velocities_from_positions);
  EXPECT_DOUBLE_EQ(g.points[1].t_s, 101.0);
  // 101 lies 0.2 s into the 1.5 s from (2, 0) to (2, 3): y = 3 · 0.2 / 1.5 = 0.4.
  EXPECT_NEAR(g.points[1].x_m, 2.0, 1e-12);
  EXPECT_NEAR(g.points[1].y_m, 0.4, 1e-12);
  EXPECT_NEAR(g.points[2].y_m, 2.4, 1e-12);
  // Central difference at the middle point: ((2, 2.4) − (0, 0)) / 2 s.
  EXPECT_NEAR(g.points[1].speed_mps, std::hypot(1.0, 1.2), 1e-12);
}

TEST(Forecaster, InputIsScaledPositionDisplacementsAndTimeOfDay) {
  ForecasterHeader h;
  h.observe_points = 3;
  h.bounds = Bounds{-60, 80, -40, 20};
  const std::vector<TrajectoryPoint> obs = {{86400.0 * 3 + 21600.0 - 2, 9, 1, 0, 0},
                                            {86400.0 * 3 + 21600.0 - 1, 10, 1.5, 0, 0},
                                            {86400.0 * 3 + 21600.0, 10, 3, 0, 0}};
  std::vector<float> x(h.input_dim());
  ASSERT_EQ(x.size(), 8u);
  forecasterInput(h, obs.data(), x.data());
  EXPECT_NEAR(x[0], 2.0 * 70 / 140 - 1, 1e-6);  // x = 10 → 0
  EXPECT_NEAR(x[1], 2.0 * 43 / 60 - 1, 1e-6);   // y = 3
  EXPECT_NEAR(x[2], 1.0, 1e-6);
  EXPECT_NEAR(x[3], 0.5, 1e-6);
  EXPECT_NEAR(x[4], 0.0, 1e-6);
  EXPECT_NEAR(x[5], 1.5, 1e-6);
  EXPECT_NEAR(x[6], 1.0, 1e-6);  // 06:00: sin(π/2)
  EXPECT_NEAR(x[7], 0.0, 1e-6);
}

TEST(Forecaster, TrainingWindowsStartEveryStrideAndMaskTheUnreachedFuture) {
  ForecasterHeader h;
  h.observe_points = 4;
  h.horizon_steps = 5;
  h.bounds = Bounds{-10, 10, -10, 10};
  // 10 grid points: windows at 0, 3 (6 would leave no future point after its 4 observed).
  const auto w = forecasterWindows(h, {line(1, 0, 0, 0, 1, 0, 10)}, 3);
  ASSERT_EQ(w.n, 2u);
  // Window 2 observes points 3..6 and reaches 7, 8, 9: three of five steps.
  const float* m = w.mask.data() + 10;
  const float* t = w.targets.data() + 10;
  EXPECT_FLOAT_EQ(m[4], 1.f);
  EXPECT_FLOAT_EQ(m[5], 1.f);
  EXPECT_FLOAT_EQ(m[6], 0.f);
  EXPECT_NEAR(t[4], 3.0, 1e-6);  // step 3 along +x at 1 m/s
  EXPECT_NEAR(t[5], 0.0, 1e-6);
}

// The training loss's gradient (Σ mask |y − t| / count) through the MLP, by finite differences
// in double (away from the kinks: no y equals its target).
TEST(Forecaster, MaskedL1LossGradientMatchesFiniteDifferences) {
  const nn::Mlp<double> net({4, 6, 6});
  std::vector<double> p(net.numParams());
  std::mt19937_64 rng(11);
  net.initialise(p.data(), rng);
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(4, 3);
  const Eigen::MatrixXd tg = 3.0 * Eigen::MatrixXd::Random(6, 3);
  Eigen::MatrixXd mask = Eigen::MatrixXd::Ones(6, 3);
  mask(4, 1) = mask(5, 1) = mask(2, 2) = 0;
  const double count = mask.sum();
  auto loss = [&](const std::vector<double>& q) {
    nn::Mlp<double>::Workspace ws;
    const Eigen::MatrixXd y = net.forward(q.data(), x, ws);
    return (mask.array() * (y - tg).array().abs()).sum() / count;
  };
  nn::Mlp<double>::Workspace ws;
  const Eigen::MatrixXd y = net.forward(p.data(), x, ws);
  const Eigen::MatrixXd d = (mask.array() * (y - tg).array().sign()).matrix() / count;
  std::vector<double> grad(p.size(), 0.0);
  net.backward(p.data(), x, ws, d, grad.data());
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::vector<double> a = p, b = p;
    a[i] += 1e-7;
    b[i] -= 1e-7;
    EXPECT_NEAR(grad[i], (loss(a) - loss(b)) / 2e-7, 1e-6) << i;
  }
}

// People walking straight at 1 m/s along +x in the upper half and along −x in the lower half.
std::vector<Trajectory> twoFlows(int people) {
  std::vector<Trajectory> out;
  for (int i = 0; i < people; ++i) {
    const bool up = i % 2 == 0;
    out.push_back(line(i, 1000.0 * i, up ? -20 : 20, up ? 5 + 0.1 * (i % 7) : -5 - 0.1 * (i % 7),
                       up ? 1.0 : -1.0, 0.0, 30));
  }
  return out;
}

ForecasterHeader smallHeader() {
  ForecasterHeader h;
  h.observe_points = 4;
  h.horizon_steps = 10;
  h.bounds = Bounds{-30, 30, -10, 10};
  return h;
}

ForecasterTraining smallTraining() {
  ForecasterTraining t;
  t.hidden_width = 32;
  t.epochs = 30;
  t.batch_size = 16;
  t.threads = 2;
  return t;
}

TEST(Forecaster, MinStepsRaisesTheEpochsOfSmallTrainingsOnly) {
  ForecasterTraining t;                    // 40 epochs, batch 512
  EXPECT_EQ(trainingEpochs(t, 1142), 40);  // off by default
  t.min_steps = 5000;
  EXPECT_EQ(trainingEpochs(t, 168088), 40);  // ATC: 329 batches, 13 160 steps already
  EXPECT_EQ(trainingEpochs(t, 1142), 1667);  // 3 batches: ceil(5000 / 3)
  EXPECT_EQ(trainingEpochs(t, 512), 5000);   // 1 batch
  EXPECT_EQ(trainingEpochs(t, 513), 2500);   // 2 batches
  EXPECT_EQ(trainingEpochs(t, 64000), 40);   // 125 batches: 5000 steps exactly
  EXPECT_EQ(trainingEpochs(t, 64001), 40);   // 126 batches: 40 epochs are more
  t.min_steps = -1;
  try {
    t.validate();
    ADD_FAILURE() << "min_steps -1 accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("forecaster.min_steps = -1"));
  }
  // A training with min_steps runs the raised epochs, and is the training of that many epochs.
  const auto data = twoFlows(20);
  ForecasterTraining small = smallTraining();
  small.epochs = 2;
  const std::size_t windows = forecasterWindows(smallHeader(), data, small.window_stride_steps).n;
  const int batches = static_cast<int>((windows + 15) / 16);
  small.min_steps = 5 * batches + 1;  // 6 epochs
  ASSERT_EQ(trainingEpochs(small, windows), 6);
  int last = 0, of = 0;
  const auto a = trainForecaster(smallHeader(), data, small, {}, [&](int e, int n, double, double) {
    last = e;
    of = n;
  });
  EXPECT_EQ(last, 6);
  EXPECT_EQ(of, 6);
  ForecasterTraining six = smallTraining();
  six.epochs = 6;
  EXPECT_EQ(trainForecaster(smallHeader(), data, six).params, a.params);
}

TEST(Forecaster, CosineScheduleDecaysFromTheRateToNearlyZeroAndResumesBitwise) {
  ForecasterTraining t;                        // lr 1e-3
  EXPECT_EQ(learningRateAt(t, 1, 100), 1e-3);  // constant by default
  EXPECT_EQ(learningRateAt(t, 100, 100), 1e-3);
  t.lr_schedule = "cosine";
  // Hand-computed: lr * (1 + cos(pi (t - 1) / T)) / 2.
  EXPECT_DOUBLE_EQ(learningRateAt(t, 1, 100), 1e-3);
  EXPECT_NEAR(learningRateAt(t, 51, 100), 0.5e-3, 1e-15);
  EXPECT_NEAR(learningRateAt(t, 26, 100), 1e-3 * (1 + std::sqrt(0.5)) / 2, 1e-15);
  EXPECT_NEAR(learningRateAt(t, 100, 100), 1e-3 * (1 + std::cos(3.14159265358979323846 * 0.99)) / 2,
              1e-15);
  EXPECT_LT(learningRateAt(t, 100, 100), 3e-7);
  t.lr_schedule = "linear";
  try {
    t.validate();
    ADD_FAILURE() << "lr_schedule linear accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("forecaster.lr_schedule = 'linear'; must be one of: "
                                    "constant, cosine"));
  }
  // A cosine training differs from the constant one, is deterministic, and an interrupted run
  // resumed from its checkpoint gives bitwise the uninterrupted model (the schedule's length is
  // the whole run's, so the checkpoint of a finished shorter run is refused).
  const auto data = twoFlows(20);
  ForecasterTraining cos = smallTraining();
  cos.lr_schedule = "cosine";
  const auto a = trainForecaster(smallHeader(), data, cos);
  EXPECT_EQ(trainForecaster(smallHeader(), data, cos).params, a.params);
  EXPECT_NE(trainForecaster(smallHeader(), data, smallTraining()).params, a.params);
  ForecasterCheckpoint ck{tmp("cosine.ckpt").string(), false, 0.0};
  fs::remove(ck.path);
  struct Interrupted {};
  try {
    trainForecaster(smallHeader(), data, cos, ck, [](int e, int, double, double) {
      if (e == 12) throw Interrupted{};
    });
    ADD_FAILURE() << "not interrupted";
  } catch (const Interrupted&) {
  }
  ck.resume = true;
  int first_epoch = 0;
  const auto c = trainForecaster(smallHeader(), data, cos, ck, [&](int e, int, double, double) {
    if (!first_epoch) first_epoch = e;
  });
  EXPECT_EQ(first_epoch, 13);
  EXPECT_EQ(c.params, a.params);
  ForecasterTraining shorter = cos;
  shorter.epochs = 12;
  ForecasterCheckpoint done{tmp("cosine_short.ckpt").string(), false};
  fs::remove(done.path);
  trainForecaster(smallHeader(), data, shorter, done);
  done.resume = true;
  try {
    trainForecaster(smallHeader(), data, cos, done);
    ADD_FAILURE() << "a finished 12-epoch cosine run resumed as a 30-epoch one";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot resume"));
  }
}

// --weight-decay λ: AdamW's decoupled decay, p ← p (1 − lr λ) before each Adam step. One epoch of
// one batch from the same start: with λ the parameters are those without λ, each first scaled by
// (1 − lr λ) (Adam's step is the same: the gradient is taken before the decay), to float
// rounding; a negative λ is refused and a checkpoint of another λ is not resumed.
TEST(Forecaster, WeightDecayShrinksEachStepAndIsPartOfTheCheckpoint) {
  const auto data = twoFlows(20);
  ForecasterTraining one = smallTraining();
  one.epochs = 1;
  one.batch_size = 1 << 20;  // one step
  one.threads = 1;
  const auto plain = trainForecaster(smallHeader(), data, one);
  ForecasterTraining wd = one;
  wd.weight_decay = 50.0;  // lr λ = 0.05: visible against Adam's step of about lr
  const auto decayed = trainForecaster(smallHeader(), data, wd);
  // The same start p0 and step u: p1 = p0 − u, with decay p1' = p0 (1 − lr λ) − u.
  ASSERT_EQ(plain.params.size(), decayed.params.size());
  // p1' − p1 = −lr λ p0, and p0 = p1 + step where |step| ≤ lr (Adam's first step is ±lr for a
  // nonzero gradient): check |p1' − p1 + lr λ p1| ≤ lr λ · lr + float rounding.
  const double lr_l = 1e-3 * 50.0;
  double worst = 0;
  for (std::size_t i = 0; i < plain.params.size(); ++i)
    worst = std::max(worst, std::abs(static_cast<double>(decayed.params[i]) - plain.params[i] +
                                     lr_l * plain.params[i]));
  EXPECT_LE(worst, lr_l * 1.001e-3 + 1e-6);
  EXPECT_NE(decayed.params, plain.params);
  ForecasterTraining heavy = one;
  heavy.point_head_weight = 0;
  try {
    heavy.validate();
    ADD_FAILURE() << "point_head_weight 0 accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("forecaster.point_head_weight = 0"));
  }
  ForecasterTraining bad = one;
  bad.weight_decay = -1;
  try {
    bad.validate();
    ADD_FAILURE() << "weight_decay -1 accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("forecaster.weight_decay = -1"));
  }
  ForecasterCheckpoint ck{tmp("wd.ckpt").string(), false};
  fs::remove(ck.path);
  trainForecaster(smallHeader(), data, one, ck);
  ck.resume = true;
  try {
    trainForecaster(smallHeader(), data, wd, ck);
    ADD_FAILURE() << "resumed onto another weight decay";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot resume"));
  }
}

TEST(Forecaster, ResumeRefusesOtherDataAFinishedLongerRunAndAnEditedStep) {
  const auto data = twoFlows(6);
  ForecasterTraining four = smallTraining();
  four.epochs = 4;
  ForecasterCheckpoint ck{tmp("r4.ckpt").string(), false};
  fs::remove(ck.path);
  trainForecaster(smallHeader(), data, four, ck);
  ck.resume = true;
  const auto refused = [&](const std::vector<Trajectory>& d, const ForecasterTraining& t,
                           const std::string& what) {
    try {
      trainForecaster(smallHeader(), d, t, ck);
      ADD_FAILURE() << "resumed: " << what;
    } catch (const InvalidArgument& e) {
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
  };
  // The same tracks half a metre east: the window count and bounds are the checkpoint's.
  auto shifted = data;
  for (auto& t : shifted)
    for (auto& p : t.points) p.x_m += 0.5;
  refused(shifted, four, "cannot resume: the checkpoint's settings or data differ");
  // A finished run of 4 epochs is not served as a run of 2.
  ForecasterTraining two = four;
  two.epochs = 2;
  refused(data, two, "the checkpoint holds 4 epochs, this run trains 2");
  // More epochs continue it (a constant schedule's length is not in the fingerprint).
  ForecasterTraining six = four;
  six.epochs = 6;
  int first = 0;
  trainForecaster(smallHeader(), data, six, ck, [&](int e, int, double, double) {
    if (!first) first = e;
  });
  EXPECT_EQ(first, 5);
  // An edited step (outside the parameters' checksum) is refused.
  std::ifstream in(ck.path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  in.close();
  std::string b = ss.str();
  const auto at = b.find("\"step\":");
  ASSERT_NE(at, std::string::npos);
  b.replace(at, 7, "\"step\":1");  // step 1NNN: no longer 6 epochs of its batches
  std::ofstream(ck.path, std::ios::binary | std::ios::trunc) << b;
  refused(data, six, "is not its 6 epochs of");
}

TEST(Forecaster, HorizonMustBeAWholeNumberOfSteps) {
  EXPECT_EQ(forecasterHorizonSteps(1.0, 60.0), 60);
  EXPECT_EQ(forecasterHorizonSteps(0.4, 12.0), 30);
  EXPECT_EQ(forecasterHorizonSteps(0.4, 4.8), 12);
  for (const double h : {0.5, 1.5, 0.0}) {
    try {
      forecasterHorizonSteps(1.0, h);
      ADD_FAILURE() << h;
    } catch (const InvalidArgument& e) {
      EXPECT_THAT(e.what(), HasSubstr("; must be a whole number of predictor.dt_s = 1"));
    }
  }
}

TEST(Forecaster, LearnsTwoFlowsDeterministicallyAndResumesToTheSameModel) {
  const auto data = twoFlows(20);
  const auto a = trainForecaster(smallHeader(), data, smallTraining());
  const auto b = trainForecaster(smallHeader(), data, smallTraining());
  EXPECT_EQ(a.params, b.params);
  // Interrupted after 12 epochs, then resumed: the very same parameters.
  ForecasterTraining part = smallTraining();
  part.epochs = 12;
  ForecasterCheckpoint ck{tmp("resume.ckpt").string(), false};
  fs::remove(ck.path);
  trainForecaster(smallHeader(), data, part, ck);
  ck.resume = true;
  int first_epoch = 0;
  const auto c =
      trainForecaster(smallHeader(), data, smallTraining(), ck, [&](int e, int, double, double) {
        if (!first_epoch) first_epoch = e;
      });
  EXPECT_EQ(first_epoch, 13);
  EXPECT_EQ(a.params, c.params);
  // A checkpoint of other settings is refused.
  ForecasterTraining other = smallTraining();
  other.hidden_width = 16;
  try {
    trainForecaster(smallHeader(), data, other, ck);
    ADD_FAILURE() << "resumed onto other settings";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot resume"));
  }

  // The model learned both flows: 10 s ahead of a new walker within 1.5 m (CVM-perfect world;
  // the flows differ in direction, so the MLP must read the displacements).
  ForecasterPredictor pred(std::make_shared<ForecasterModel>(a));
  for (const bool up : {true, false}) {
    const Trajectory t = line(99, 5000, up ? -10 : 10, up ? 5.3 : -5.3, up ? 1 : -1, 0, 20);
    Observation o;
    o.observed.assign(t.points.begin(), t.points.begin() + 4);
    o.start.t_s = o.observed.back().t_s;
    Rng rng(1);
    const Prediction p = pred.predictObserved(o, rng);
    ASSERT_EQ(p.rollouts.size(), 1u);
    ASSERT_EQ(p.rollouts[0].points.size(), 10u);
    const auto& q = p.rollouts[0].points.back();
    EXPECT_NEAR(q.x_m, t.points[13].x_m, 1.5) << up;
    EXPECT_NEAR(q.y_m, t.points[13].y_m, 1.5) << up;
    EXPECT_DOUBLE_EQ(q.t_s, o.start.t_s + 10);
  }
  Rng rng(1);
  EXPECT_THROW(pred.predict(StartState{}, rng), InvalidArgument);
}

// Guards "the speed-ups changed nothing the forecaster learns": tiny deterministic trainings whose
// parameters were hashed before the training loop was restructured (one hand-over per batch,
// balanced chunks, Adam on the calling thread, the masks' shared row, the mixture's spreads kept
// for its gradient). The parameter bytes are checked where the build has the vector instruction
// set of the machine that recorded them (Eigen's float sums depend on the vector width); the last
// epoch's mean loss everywhere (to 1e-3 where the width differs).
// A small world of straight walkers with hand-rolled draws (no <random> distributions, whose
// algorithms are the library's): tracks of 8-40 points on a 1 s grid with jittered times, so the
// windows have every reached length and the batches end with a partial one.
std::vector<Trajectory> goldenWorld() {
  std::uint64_t s = 12345;
  auto u = [&] {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(s >> 11) * 0x1.0p-53;
  };
  std::vector<Trajectory> out;
  for (int p = 0; p < 60; ++p) {
    Trajectory t;
    t.person_id = 100 + p;
    const int n = 8 + static_cast<int>(32 * u());
    const double th = 6.283185307179586 * u(), v = 0.5 + u();
    const double x0 = -20 + 40 * u(), y0 = -10 + 20 * u(), t0 = 36000 + 7200 * u();
    for (int i = 0; i < n; ++i) {
      TrajectoryPoint q;
      q.t_s = t0 + i + (i > 0 ? 0.2 * (u() - 0.5) : 0.0);
      q.x_m = x0 + v * std::cos(th) * (q.t_s - t0) + 0.05 * (u() - 0.5);
      q.y_m = y0 + v * std::sin(th) * (q.t_s - t0) + 0.05 * (u() - 0.5);
      q.speed_mps = v;
      q.heading_rad = th;
      t.points.push_back(q);
    }
    out.push_back(t);
  }
  return out;
}

std::uint64_t goldenHash(const std::vector<float>& p) {
  std::uint64_t h = 1469598103934665603ull;
  const auto* b = reinterpret_cast<const unsigned char*>(p.data());
  for (std::size_t i = 0; i < p.size() * sizeof(float); ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

struct GoldenRun {
  std::uint64_t hash = 0;
  double last_loss = 0;
};

GoldenRun goldenTrain(const std::string& kind, int threads) {
  ForecasterHeader h;
  h.kind = kind;
  h.horizon_steps = 12;
  h.bounds = Bounds{-40, 40, -30, 30};
  if (h.mixture()) {
    h.modes = 3;
    h.map_times_s = {0, 3, 6};
    h.map_zero = true;
  }
  ForecasterTraining t;
  t.hidden_width = 32;
  t.epochs = 6;
  t.batch_size = 64;
  t.window_stride_steps = 2;
  t.seed = 7;
  t.threads = threads;
  t.mode_anchors = false;  // recorded before the mixture's anchors (the loop is what is guarded)
  GoldenRun r;
  const ForecasterModel m = trainForecaster(
      h, goldenWorld(), t, {}, [&](int, int, double loss, double) { r.last_loss = loss; });
  r.hash = goldenHash(m.params);
  return r;
}

#if defined(__AVX512F__)
constexpr bool kRecordedIsa = true;  // recorded with -march=native on AVX-512
#else
constexpr bool kRecordedIsa = false;
#endif

TEST(Forecaster, TinyTrainingsAreTheOnesRecordedBeforeTheFasterLoop) {
  struct Golden {
    const char* kind;
    int threads;
    std::uint64_t hash;
    double loss;
  };
  const Golden golden[] = {
      {"mlp", 1, 0x0b32600944534ecbull, 3.620006023873044},
      {"mlp", 2, 0xd982368de7f37c70ull, 3.6200060259630615},
      {"mlp", 3, 0x6fdc7d7ce59bd80bull, 3.6200060660675284},
      {"mixture", 1, 0xf3c9542cb72b02acull, 28.93778434733084},
      {"mixture", 2, 0x5cc34303321a0e4aull, 28.937784253683606},
      {"mixture", 3, 0x090672e52d38524eull, 28.93778406448584},
  };
  for (const auto& g : golden) {
    const GoldenRun r = goldenTrain(g.kind, g.threads);
    std::printf("      {\"%s\", %d, 0x%016llxull, %.17g},\n", g.kind, g.threads,
                static_cast<unsigned long long>(r.hash), r.last_loss);
    // The loss is summed in another order than before (it is only reported): 1e-7 relative.
    EXPECT_NEAR(r.last_loss, g.loss, (kRecordedIsa ? 1e-7 : 1e-3) * g.loss)
        << g.kind << " " << g.threads;
    if (kRecordedIsa) EXPECT_EQ(r.hash, g.hash) << g.kind << " " << g.threads << " thread(s)";
  }
}

TEST(Forecaster, ModelFileRoundTripsAndRefusesBrokenFiles) {
  ForecasterTraining t = smallTraining();
  t.epochs = 1;
  ForecasterModel m = trainForecaster(smallHeader(), twoFlows(4), t);
  const fs::path p = tmp("m.lhmpf");
  saveForecaster(m, p.string());
  const ForecasterModel r = loadForecaster(p.string());
  EXPECT_EQ(r.params, m.params);
  EXPECT_EQ(r.header.widths, m.header.widths);
  EXPECT_EQ(r.header.horizon_steps, 10);
  EXPECT_DOUBLE_EQ(r.header.bounds.x_min, -30);

  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string good = ss.str();
  auto expectRefused = [&](const std::string& bytes, const std::string& what) {
    const fs::path q = tmp("bad.lhmpf");
    std::ofstream(q, std::ios::binary) << bytes;
    try {
      loadForecaster(q.string());
      ADD_FAILURE() << "accepted: " << what;
    } catch (const ParseError& e) {
      EXPECT_THAT(e.what(), HasSubstr(q.string())) << what;
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
  };
  expectRefused("hello\n", "line 1: not an lhmp forecaster file");
  expectRefused("", "line 1: not an lhmp forecaster file");
  // An endless stream is refused on its first bytes (it was read to the memory limit first).
  if (fs::exists("/dev/zero")) {
    try {
      loadForecaster("/dev/zero");
      ADD_FAILURE() << "/dev/zero loaded";
    } catch (const ParseError& e) {
      EXPECT_THAT(e.what(), HasSubstr("/dev/zero: line 1: not an lhmp forecaster file"));
    }
  }
  std::string v = good;
  v.replace(v.find("version 1"), 9, "version 9");
  expectRefused(v, "line 2: field 'version'");
  expectRefused(good.substr(0, good.size() - 5), "truncated or padded");
  std::string c = good;
  c[c.size() - 3] ^= 0x55;
  expectRefused(c, "checksum");
  std::string k = good;
  k.replace(k.find("\"kind\":\"mlp\""), 12, "\"kind\":\"xyz\"");
  expectRefused(k, "line 3: field 'kind' = 'xyz'");
  std::string d = good;
  d.replace(d.find("\"dt_s\":1.0"), 10, "\"dt_s\":-1.0");
  expectRefused(d, "line 3: field 'dt_s'");
  expectRefused(std::string("lhmp-forecaster\nversion 1\n{\"file\":\"model\"}\n"),
                "field 'kind' is missing");
  EXPECT_THROW(loadForecaster(tmp("missing.lhmpf").string()), IoError);
}

TEST(Forecaster, HeaderFieldsOutsideTheirRulesAreRefusedNamingTheField) {
  // Fields a hand edit (or a fuzzer: tests/fuzz/corpus/forecaster_files/regression_*) can put in a
  // header whose parameters still match their checksum. Before the rules: 3.7 observed points
  // read as 3, 1e30 as -2147483648 (undefined), bounds 1e-300 wide and a step of 1e-300 s gave
  // NaN forecasts, and a checkpoint claiming 2^62 parameters sized its blocks before reading.
  ForecasterTraining t = smallTraining();
  t.epochs = 1;
  const ForecasterModel m = trainForecaster(smallHeader(), twoFlows(4), t);
  const fs::path p = tmp("h.lhmpf");
  saveForecaster(m, p.string());
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string good = ss.str();
  const auto edited = [&](const std::string& from, const std::string& to) {
    std::string b = good;
    const auto at = b.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) b.replace(at, from.size(), to);
    const fs::path q = tmp("edited.lhmpf");
    std::ofstream(q, std::ios::binary) << b;
    try {
      loadForecaster(q.string());
    } catch (const ParseError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_THAT(edited("\"observe_points\":4", "\"observe_points\":3.7"),
              HasSubstr("line 3: field 'observe_points' = 3.7; must be an integer"));
  EXPECT_THAT(edited("\"observe_points\":4", "\"observe_points\":1e30"),
              HasSubstr("field 'observe_points' = 1e+30; must be an integer"));
  EXPECT_THAT(
      edited("\"horizon_steps\":10", "\"horizon_steps\":4294967306"),
      HasSubstr("field 'horizon_steps' = 4294967306; must be in [-2147483648, 2147483647]"));
  EXPECT_THAT(edited("\"params\":", "\"params\":-1,\"x\":"),
              HasSubstr("field 'params' = -1; must be in [0, "));
  EXPECT_THAT(edited("\"dt_s\":1.0", "\"dt_s\":1e-300"),
              HasSubstr("field 'dt_s' = 1e-300; the grid step must be in [0.001, 3600] s"));
  EXPECT_THAT(edited("\"bounds\":[-30.0,30.0,", "\"bounds\":[0.0,1e-300,"),
              HasSubstr("field 'bounds' = [0, 1e-300, -10, 10]; must be finite"));
  EXPECT_THAT(edited("\"widths\":[", "\"widths\":[1.5,"),
              HasSubstr("field 'widths[0]' = 1.5; must be an integer"));
  EXPECT_EQ(edited("\"dt_s\":1.0", "\"dt_s\":2.0"), "accepted");  // in range: still a model

  // Training checks the same rules before its first epoch: an output layer no build would load.
  ForecasterHeader wide = smallHeader();
  wide.horizon_steps = 9000;  // the MLP's 2 × 9000 outputs > 16384 units
  try {
    trainForecaster(wide, twoFlows(4), t);
    ADD_FAILURE() << "trained a model with an 18000-unit output layer";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("forecaster: widths holds 18000 units in layer 3; every "
                                    "layer must have 1 to 16384 (the output: 9000 steps"));
  }
  ForecasterHeader flat = smallHeader();
  flat.bounds = Bounds{0, 0.0001, -30, 30};
  EXPECT_THROW(trainForecaster(flat, twoFlows(4), t), InvalidArgument);

  // A window whose inputs overflow the float network is refused, not forecast as NaN; a far but
  // representable one is still served.
  const ForecasterPredictor pred(std::make_shared<ForecasterModel>(m));
  for (const double x0 : {1e300, 1e4}) {
    const Trajectory far = line(99, 5000, x0, 0, 1, 0, 6);
    Observation o;
    o.observed.assign(far.points.begin(), far.points.begin() + 4);
    o.start.t_s = o.observed.back().t_s;
    Rng rng(1);
    if (x0 > 1e100) {
      try {
        pred.predictObserved(o, rng);
        ADD_FAILURE() << "forecast a window at x = 1e300 m";
      } catch (const InvalidArgument& e) {
        EXPECT_THAT(e.what(), HasSubstr("no finite forecast for the window ending at (1e+300, 0)"));
      }
    } else {
      EXPECT_TRUE(std::isfinite(pred.predictObserved(o, rng).rollouts[0].points.back().x_m));
    }
  }
}

TEST(Forecaster, ConfigMustAgreeWithTheModel) {
  const ForecasterHeader h = smallHeader();  // dt 1, 4 observed, 10 steps
  EXPECT_NO_THROW(checkForecasterConfig(h, 1.0, 10.0, 4, "m"));
  auto msg = [&](double dt, double hz, int obs) {
    try {
      checkForecasterConfig(h, dt, hz, obs, "m.lhmpf");
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(msg(0.4, 10, 4), HasSubstr("predictor.dt_s = 0.4; must be the model's 1"));
  EXPECT_THAT(msg(1, 60, 4), HasSubstr("predictor.horizon_s = 60; must be the model's 10"));
  EXPECT_THAT(msg(1, 10, 8), HasSubstr("evaluation.observe_points = 8; must be the model's 4"));
}

TEST(Forecaster, PeerWindowRuleScoresOnTheExactGrid) {
  // A jittered 1 Hz walker; the peer rule resamples it, so the constant-velocity floor is exact.
  const Trajectory t = line(1, 0, 0, 0, 1.2, 0.0, 40, 1.0, 0.05, 3);
  PredictorOptions po;
  po.horizon_s = 20;
  po.velocity_sigma_steps = 0.5;
  ConstantVelocityPredictor cvm(po);
  EvaluationOptions eo;
  eo.horizons_s = {10, 20};
  eo.window_rule = WindowRule::kPeer;
  const auto run = evaluatePredictor(cvm, {t}, eo, 1, 1);
  ASSERT_TRUE(run.windowed);
  ASSERT_EQ(run.windows.size(), 1u);
  EXPECT_DOUBLE_EQ(run.windows[0].points[5].t_s, 5.0);
  ASSERT_EQ(run.horizons.size(), 2u);
  EXPECT_EQ(run.horizons[0].n, 1u);
  EXPECT_LT(run.horizons[1].ade_mean, 1e-9);
  // One window per trajectory: a stride is refused.
  eo.start_stride_s = 1.0;
  EXPECT_THROW(evaluatePredictor(cvm, {t}, eo, 1, 1), InvalidArgument);
  EXPECT_EQ(parseWindowRule("peer"), WindowRule::kPeer);
  EXPECT_THROW(parseWindowRule("grid"), InvalidArgument);
}

// ---- The map-conditioned mixture kind ----

TEST(ForecasterMixture, MapFeaturesEncodeTheAnswersAlongTheConstantVelocityLine) {
  ForecasterHeader h;
  h.kind = "mixture";
  h.modes = 2;
  h.observe_points = 2;
  h.map_times_s = {0.0, 10.0};
  // Two components where x < 15 (weights 0.25 / 0.75: the heavier first), nothing beyond.
  const lhmp::test::FunctionMap map([](double x, double, double) -> std::optional<Mixture> {
    if (x >= 15) return std::nullopt;
    MixtureComponent a, b;
    a.weight = 0.25;
    a.mean = Eigen::Vector2d(2.0, 0.0);
    a.covariance = Eigen::Matrix2d::Identity() * 0.1;
    b.weight = 0.75;
    b.mean = Eigen::Vector2d(1.0, 3.14159265358979323846 / 2);
    b.covariance = Eigen::Matrix2d::Identity() * 0.1;
    return Mixture({a, b});
  });
  const std::vector<TrajectoryPoint> obs = {{0, 0, 0, 0, 0}, {1, 1, 0, 0, 0}};  // 1 m/s along +x
  std::vector<float> f(2 * kMapFeatures);
  mapFeatures(h, &map, obs.data(), f.data());
  EXPECT_FLOAT_EQ(f[0], 1.f);
  EXPECT_NEAR(f[1], 0.25 * 2.0, 1e-6);  // Σ w ρ cos θ
  EXPECT_NEAR(f[2], 0.75 * 1.0, 1e-6);  // Σ w ρ sin θ
  EXPECT_NEAR(f[3], 0.75, 1e-6);        // heaviest first
  EXPECT_NEAR(f[4], 0.0, 1e-6);
  EXPECT_NEAR(f[5], 1.0, 1e-6);
  EXPECT_NEAR(f[6], 0.25, 1e-6);
  EXPECT_NEAR(f[7], 2.0, 1e-6);
  // 10 s ahead the line is at x = 11 (answered); with τ = 20 it would be 21 (no answer: zeros).
  EXPECT_FLOAT_EQ(f[kMapFeatures], 1.f);
  h.map_times_s = {20.0};
  std::vector<float> g(kMapFeatures, 7.f);
  mapFeatures(h, &map, obs.data(), g.data());
  for (const float v : g) EXPECT_EQ(v, 0.f);
  h.map_zero = true;
  h.map_times_s = {0.0};
  mapFeatures(h, &map, obs.data(), g.data());
  for (const float v : g) EXPECT_EQ(v, 0.f);
}

TEST(ForecasterMixture, NllAndItsGradientMatchClosedFormAndFiniteDifferences) {
  const int K = 2, H = 3;
  std::vector<double> out(K * 3 * H + K);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& v : out) v = u(rng);
  const std::vector<float> tg = {0.5f, -0.2f, 1.0f, 0.3f, 2.0f, -1.0f};
  const std::vector<float> mk = {1, 1, 1, 1, 0, 0};  // the third step not reached
  std::vector<double> grad(out.size(), 0.0);
  const double nll = mixtureNll<double>(out.data(), tg.data(), mk.data(), K, H, grad.data());
  // Closed form by hand: −log Σ_k π_k Π_{i<2} N(y_i; μ_ki, σ_ki² I).
  double lik = 0;
  const double z = std::exp(out[18]) + std::exp(out[19]);
  for (int k = 0; k < K; ++k) {
    double l = std::exp(out[18 + k]) / z;
    for (int i = 0; i < 2; ++i) {
      const double s = kMinSpread + std::log1p(std::exp(out[9 * k + 6 + i]));
      const double dx = tg[2 * i] - out[9 * k + 2 * i], dy = tg[2 * i + 1] - out[9 * k + 2 * i + 1];
      l *= std::exp(-(dx * dx + dy * dy) / (2 * s * s)) / (2 * 3.14159265358979323846 * s * s);
    }
    lik += l;
  }
  EXPECT_NEAR(nll, -std::log(lik), 1e-10);
  for (std::size_t i = 0; i < out.size(); ++i) {
    std::vector<double> a = out, b = out;
    a[i] += 1e-6;
    b[i] -= 1e-6;
    const double fd = (mixtureNll<double>(a.data(), tg.data(), mk.data(), K, H, nullptr) -
                       mixtureNll<double>(b.data(), tg.data(), mk.data(), K, H, nullptr)) /
                      2e-6;
    EXPECT_NEAR(grad[i], fd, 1e-6) << i;
  }
  // The unreached step has no gradient.
  EXPECT_EQ(grad[4], 0.0);
  EXPECT_EQ(grad[8], 0.0);
  // The decoded forecast's NLL at one step is the 2-D mixture density there.
  std::vector<float> of(out.begin(), out.end());
  const MixtureForecast f = decodeMixture(of.data(), K, H);
  EXPECT_NEAR(f.weights[0] + f.weights[1], 1.0, 1e-12);
  double p = 0;
  for (int k = 0; k < K; ++k) {
    const double s = f.spreads[k][1];
    p += f.weights[k] *
         std::exp(-(Eigen::Vector2d(1.0, 0.3) - f.means[k][1]).squaredNorm() / (2 * s * s)) /
         (2 * 3.14159265358979323846 * s * s);
  }
  EXPECT_NEAR(f.nllAt(1, Eigen::Vector2d(1.0, 0.3)), -std::log(p), 1e-9);
}

TEST(ForecasterMixture, ModelFileKeepsTheMixtureFields) {
  ForecasterHeader h = smallHeader();
  h.kind = "mixture";
  h.modes = 3;
  h.map_times_s = {0, 4};
  h.map_zero = true;
  ForecasterTraining t = smallTraining();
  t.epochs = 1;
  const ForecasterModel m = trainForecaster(h, twoFlows(4), t);
  EXPECT_EQ(m.header.widths.back(), 3 * 3 * 10 + 3);
  const fs::path p = tmp("mix.lhmpf");
  saveForecaster(m, p.string());
  const ForecasterModel r = loadForecaster(p.string());
  EXPECT_EQ(r.header.modes, 3);
  EXPECT_EQ(r.header.map_times_s, (std::vector<double>{0, 4}));
  EXPECT_TRUE(r.header.map_zero);
  EXPECT_EQ(r.params, m.params);
  // Without a map (and not the zero-map ablation) training and serving are refused.
  h.map_zero = false;
  EXPECT_THROW(trainForecaster(h, twoFlows(4), t), InvalidArgument);
  auto needs_map = std::make_shared<ForecasterModel>(m);
  needs_map->header.map_zero = false;
  EXPECT_THROW(ForecasterPredictor(needs_map, nullptr, 5), InvalidArgument);
}

}  // namespace
}  // namespace lhmp::predictor
