// The mixture forecaster's modes on Prediction (issue 40 item 5, `lhmp predict --png-modes`):
// filled by the mixture forecaster with its decoded weights, means (absolute) and spreads, absent
// for the sampler, the constant-velocity floor and the MLP; the picture with modes is written,
// differs from the one without, and is refused for a predictor without modes.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "ForecasterTestUtil.hpp"
#include "TestMaps.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Forecaster.hpp"
#include "lhmp/predictor/ForecasterEnsemble.hpp"
#include "lhmp/predictor/Report.hpp"
#include "lhmp/viz/PredictionFigure.hpp"

namespace lhmp::predictor {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr int kSteps = 60;

// Three groups of walkers at 1 m/s from (0, y0): straight on, turning left, turning right after
// their observed window (70 points at 1 Hz), so that three modes have something to fit.
std::vector<Trajectory> forkingWalkers(int people) {
  std::vector<Trajectory> data;
  for (int i = 0; i < people; ++i) {
    const double turn = 0.03 * ((i % 3) - 1);  // rad per step after the window
    Trajectory t;
    t.person_id = i;
    double x = 0, y = 0.5 * i, h = 0;
    for (int k = 0; k < 70; ++k) {
      TrajectoryPoint p;
      p.t_s = 1000.0 + k;
      p.x_m = x;
      p.y_m = y;
      p.speed_mps = 1.0;
      p.heading_rad = h;
      t.points.push_back(p);
      if (k >= 3) h += turn;
      x += std::cos(h);
      y += std::sin(h);
    }
    data.push_back(t);
  }
  return data;
}

ForecasterTraining quickFit() {
  ForecasterTraining tr;
  tr.hidden_width = 16;
  tr.epochs = 20;
  tr.batch_size = 64;
  tr.window_stride_steps = 100;  // one window per person
  tr.threads = 1;
  return tr;
}

std::shared_ptr<const ForecasterModel> mixtureModel(const std::vector<Trajectory>& data,
                                                    const std::string& density,
                                                    std::uint64_t seed = 0, int horizon = kSteps) {
  ForecasterHeader h;
  h.kind = "mixture";
  h.modes = 3;
  h.observe_points = 4;
  h.horizon_steps = horizon;
  h.map_times_s = {0.0};
  h.map_zero = true;  // no map needed
  h.density = density;
  h.point_head = true;
  h.bounds = Bounds{-10, 80, -60, 80};
  ForecasterTraining tr = quickFit();
  tr.seed = seed;
  return std::make_shared<ForecasterModel>(trainForecaster(h, data, tr));
}

Observation observe(const Trajectory& t) {
  Observation o;
  o.observed.assign(t.points.begin(), t.points.begin() + 4);
  o.start = estimateStartState(o.observed, PredictorOptions{});
  o.start.t_s = o.observed.back().t_s;
  return o;
}

// The modes against decodeMixture on the network's own output for the same window.
void expectModesDecoded(const std::string& density) {
  const auto data = forkingWalkers(30);
  const auto model = mixtureModel(data, density);
  const ForecasterHeader& h = model->header;
  const Observation o = observe(data[4]);
  const Eigen::MatrixXf y = testing::rawForecast(*model, o);
  const bool laplace = density == "laplace";
  const MixtureForecast f = decodeMixture(
      y.data(), 3, kSteps, laplace ? ForecasterDensity::kLaplace : ForecasterDensity::kGaussian);
  const ForecasterPredictor pred(model, nullptr, 5);
  Rng rng(3);
  const Prediction p = pred.predictObserved(o, rng);
  ASSERT_TRUE(p.modes);
  const MixtureModes& m = *p.modes;
  EXPECT_EQ(m.laplace, laplace);
  ASSERT_EQ(m.weights.size(), 3u);
  ASSERT_EQ(m.means.size(), 3u);
  ASSERT_EQ(m.spreads.size(), 3u);
  EXPECT_NEAR(std::accumulate(m.weights.begin(), m.weights.end(), 0.0), 1.0, 1e-9);
  const Eigen::Vector2d last(o.observed.back().x_m, o.observed.back().y_m);
  for (int k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(m.weights[k], f.weights[k]) << k;
    ASSERT_EQ(m.means[k].size(), static_cast<std::size_t>(kSteps));
    ASSERT_EQ(m.spreads[k].size(), static_cast<std::size_t>(kSteps));
    for (int i = 0; i < kSteps; ++i) {
      EXPECT_NEAR((m.means[k][i] - (last + f.means[k][i])).norm(), 0.0, 1e-12) << k << " " << i;
      EXPECT_DOUBLE_EQ(m.spreads[k][i], f.spreads[k][i]) << k << " " << i;
      EXPECT_GT(m.spreads[k][i], 0.0);
    }
  }
  // The served point forecast is the point head, not a mode's mean (so the picture shows both).
  ASSERT_EQ(p.point.size(), static_cast<std::size_t>(kSteps));
  const float* head = y.data() + 3 * kSteps * 3 + 3;
  EXPECT_NEAR(p.point[kSteps - 1].x(), last.x() + head[2 * kSteps - 2], 1e-6);
}

TEST(ForecasterModes, TheMixtureFillsItsDecodedModes) { expectModesDecoded("gaussian"); }
TEST(ForecasterModes, TheLaplaceMixtureFillsItsDecodedModes) { expectModesDecoded("laplace"); }

// The smallest, over p1's modes, mean per-step distance [m] between p2's draw r and p1's draw r
// scaled about that mode's mean by factor(step): 0 where p2 drew the same normal draws as p1 from
// the same mode with every spread times factor.
template <class Factor>
double scaledDrawMismatch(const Prediction& p1, const Prediction& p2, std::size_t r,
                          Factor factor) {
  double best = 1e300;
  for (std::size_t j = 0; j < p1.modes->means.size(); ++j) {
    double d = 0;
    for (int i = 0; i < kSteps; ++i) {
      const Eigen::Vector2d q(p1.rollouts[r].points[i].x_m, p1.rollouts[r].points[i].y_m);
      const Eigen::Vector2d q2(p2.rollouts[r].points[i].x_m, p2.rollouts[r].points[i].y_m);
      d += ((q2 - p1.modes->means[j][i]) - factor(i) * (q - p1.modes->means[j][i])).norm();
    }
    best = std::min(best, d);
  }
  return best / kSteps;
}

// forecaster.spread_scale c: with the same seed every draw's offset from its mode's mean is c
// times the unscaled one (Gaussian: the same normal draws, scaled), the modes' spreads are c
// times theirs and nll_at is the NLL of the tempered density (the per-step mixture with spreads
// c·s, computed here by hand from the unscaled modes); a scale ≤ 0 or not finite is refused.
TEST(ForecasterModes, TheSpreadScaleTempersDrawsNllAndModesAlike) {
  const auto data = forkingWalkers(30);
  const auto model = mixtureModel(data, "gaussian");
  const Observation o = observe(data[7]);
  const ForecasterPredictor base(model, nullptr, 8), half(model, nullptr, 8, 0.5);
  Rng r1(11), r2(11);
  const Prediction p1 = base.predictObserved(o, r1), p2 = half.predictObserved(o, r2);
  ASSERT_TRUE(p1.modes && p2.modes);
  ASSERT_EQ(p1.rollouts.size(), p2.rollouts.size());
  // The draws pick the same modes (the mode draw precedes the step draws): some mode explains
  // each pair exactly.
  for (std::size_t r = 0; r < p1.rollouts.size(); ++r)
    EXPECT_LT(scaledDrawMismatch(p1, p2, r, [](int) { return 0.5; }), 1e-5) << r;
  for (std::size_t k = 0; k < p1.modes->spreads.size(); ++k)
    for (int i = 0; i < kSteps; ++i)
      EXPECT_DOUBLE_EQ(p2.modes->spreads[k][i], 0.5 * p1.modes->spreads[k][i]);
  // nll_at of the tempered density, by hand from the unscaled modes.
  for (const int step : {9, 59}) {
    const double x = p1.point[step].x() + 0.7, y = p1.point[step].y() - 0.4;
    double z = 0;
    for (std::size_t k = 0; k < p1.modes->weights.size(); ++k) {
      const double s = 0.5 * p1.modes->spreads[k][step];
      const double d2 = (Eigen::Vector2d(x, y) - p1.modes->means[k][step]).squaredNorm();
      z += p1.modes->weights[k] * std::exp(-d2 / (2 * s * s)) / (2 * M_PI * s * s);
    }
    EXPECT_NEAR(p2.nll_at(step, x, y), -std::log(z), 1e-6 * std::max(1.0, -std::log(z))) << step;
    EXPECT_NE(p2.nll_at(step, x, y), p1.nll_at(step, x, y));
  }
  for (const double bad : {0.0, -1.0, std::nan("")}) {
    try {
      const ForecasterPredictor refused(model, nullptr, 8, bad);
      ADD_FAILURE() << bad;
    } catch (const InvalidArgument& e) {
      EXPECT_THAT(e.what(), HasSubstr("forecaster.spread_scale"));
    }
  }
}

// forecaster.spread_exponent β: step i's spread is served times c · (i / H)^(−β) (hand-computed
// factors), the draws' offsets from their mode's mean scale by the same factor per step, nll_at
// is that per-step tempered density's, and β outside [−1, 1] or not finite is refused.
// An ensemble of two mixtures (lhmp predict --forecaster A --forecaster B): its point is the
// members' mean, its modes theirs with half the weight, nll_at −log of the members' mean density
// (hand-computed from theirs), and each of its k rollouts is one of the rollouts the members draw
// with the seeds the ensemble draws from the caller's generator, taken in order; members of
// another horizon or kind, and a single member, are refused.
TEST(ForecasterModes, AnEnsembleIsTheEqualWeightMixtureOfItsMembers) {
  const auto data = forkingWalkers(30);
  auto a =
      std::make_shared<const ForecasterPredictor>(mixtureModel(data, "gaussian", 1), nullptr, 8);
  auto b =
      std::make_shared<const ForecasterPredictor>(mixtureModel(data, "gaussian", 2), nullptr, 8);
  ASSERT_NE(a->model().params, b->model().params);
  const ForecasterEnsemble ens({a, b});
  const Observation o = observe(data[7]);
  Rng rng(11);
  const Prediction p = ens.predictObserved(o, rng);
  Rng seeds(11);
  Rng ra(seeds()), rb(seeds());
  const Prediction pa = a->predictObserved(o, ra), pb = b->predictObserved(o, rb);
  ASSERT_EQ(p.point.size(), static_cast<std::size_t>(kSteps));
  for (int i = 0; i < kSteps; ++i)
    EXPECT_LT((p.point[i] - 0.5 * (pa.point[i] + pb.point[i])).norm(), 1e-12) << i;
  ASSERT_TRUE(p.modes);
  ASSERT_EQ(p.modes->weights.size(), 6u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(p.modes->weights[k], 0.5 * pa.modes->weights[k]);
    EXPECT_DOUBLE_EQ(p.modes->weights[3 + k], 0.5 * pb.modes->weights[k]);
    EXPECT_EQ(p.modes->means[3 + k], pb.modes->means[k]);
  }
  for (const int step : {0, 9, 59}) {
    const double x = p.point[step].x() + 0.6, y = p.point[step].y() - 0.3;
    const double want =
        -std::log(0.5 * (std::exp(-pa.nll_at(step, x, y)) + std::exp(-pb.nll_at(step, x, y))));
    EXPECT_NEAR(p.nll_at(step, x, y), want, 1e-9 * std::max(1.0, std::abs(want))) << step;
  }
  ASSERT_EQ(p.rollouts.size(), 8u);
  std::size_t ia = 0, ib = 0;
  for (const Rollout& r : p.rollouts) {
    const bool is_a = ia < pa.rollouts.size() &&
                      r.points.back().x_m == pa.rollouts[ia].points.back().x_m &&
                      r.points.front().y_m == pa.rollouts[ia].points.front().y_m;
    const bool is_b = ib < pb.rollouts.size() &&
                      r.points.back().x_m == pb.rollouts[ib].points.back().x_m &&
                      r.points.front().y_m == pb.rollouts[ib].points.front().y_m;
    ASSERT_TRUE(is_a || is_b);
    if (is_a)
      ++ia;
    else
      ++ib;
  }
  EXPECT_EQ(ia + ib, 8u);
  // Over many windows' draws both members take part about equally.
  std::size_t a_total = 0, n = 0;
  for (int w = 0; w < 30; ++w) {
    Rng r(100 + w), s(100 + w);
    const Prediction q = ens.predictObserved(observe(data[w]), r);
    Rng qa(s());
    const Prediction qa_p = a->predictObserved(observe(data[w]), qa);
    std::size_t next = 0;
    for (const Rollout& ro : q.rollouts) {
      ++n;
      if (next < qa_p.rollouts.size() &&
          ro.points.back().x_m == qa_p.rollouts[next].points.back().x_m)
        ++a_total, ++next;
    }
  }
  EXPECT_GT(a_total, n / 2 - n / 8);
  EXPECT_LT(a_total, n / 2 + n / 8);
  // Refusals.
  const auto refused = [](std::vector<std::shared_ptr<const ForecasterPredictor>> m,
                          const std::string& what) {
    try {
      const ForecasterEnsemble e(std::move(m));
      ADD_FAILURE() << what;
    } catch (const InvalidArgument& e) {
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
  };
  refused({a}, "at least 2 members");
  auto short_h = std::make_shared<const ForecasterPredictor>(mixtureModel(data, "gaussian", 3, 30),
                                                             nullptr, 8);
  refused({a, short_h}, "member 2: kind, dt_s, observe_points and horizon");
  refused({a, std::make_shared<const ForecasterPredictor>(mixtureModel(data, "gaussian", 1),
                                                          nullptr, 4)},
          "different rollout counts");
}

TEST(ForecasterModes, TheSpreadExponentTempersEachStepByItsOwnFactor) {
  const auto data = forkingWalkers(30);
  const auto model = mixtureModel(data, "gaussian");
  const Observation o = observe(data[7]);
  const ForecasterPredictor base(model, nullptr, 8), tempered(model, nullptr, 8, 0.5, 0.25);
  Rng r1(11), r2(11);
  const Prediction p1 = base.predictObserved(o, r1), p2 = tempered.predictObserved(o, r2);
  ASSERT_TRUE(p1.modes && p2.modes);
  const auto factor = [](int step) {  // 0-based step of kSteps
    return 0.5 * std::pow(static_cast<double>(step + 1) / kSteps, -0.25);
  };
  EXPECT_NEAR(factor(kSteps - 1), 0.5, 1e-15);  // spread_scale holds at the horizon
  EXPECT_GT(factor(0), 0.5 * 2.0);              // (1 / 60)^(−1/4) = 2.78
  for (std::size_t k = 0; k < p1.modes->spreads.size(); ++k)
    for (int i = 0; i < kSteps; ++i)
      EXPECT_NEAR(p2.modes->spreads[k][i], factor(i) * p1.modes->spreads[k][i],
                  1e-12 * p1.modes->spreads[k][i]);
  // Same seed, same modes picked: each step's offset from the mode mean is factor(i) times.
  for (std::size_t r = 0; r < p1.rollouts.size(); ++r)
    EXPECT_LT(scaledDrawMismatch(p1, p2, r, factor), 1e-5) << r;
  for (const int step : {0, 9, 59}) {
    const double x = p1.point[step].x() + 0.7, y = p1.point[step].y() - 0.4;
    double z = 0;
    for (std::size_t k = 0; k < p1.modes->weights.size(); ++k) {
      const double s = factor(step) * p1.modes->spreads[k][step];
      const double d2 = (Eigen::Vector2d(x, y) - p1.modes->means[k][step]).squaredNorm();
      z += p1.modes->weights[k] * std::exp(-d2 / (2 * s * s)) / (2 * M_PI * s * s);
    }
    EXPECT_NEAR(p2.nll_at(step, x, y), -std::log(z), 1e-6 * std::max(1.0, -std::log(z))) << step;
  }
  for (const double bad : {1.5, -1.01, std::nan("")}) {
    try {
      const ForecasterPredictor refused(model, nullptr, 8, 1.0, bad);
      ADD_FAILURE() << bad;
    } catch (const InvalidArgument& e) {
      EXPECT_THAT(e.what(), HasSubstr("forecaster.spread_exponent"));
    }
  }
}

TEST(ForecasterModes, TheSamplerTheCvmAndTheMlpHaveNone) {
  PredictorOptions opt;
  const MoDPredictor mod(testing::uniformFlow(1.0, 0.0), opt);
  const ConstantVelocityPredictor cvm(opt);
  Rng rng(1);
  const StartState s = testing::startState(0, 0, 1, 0);
  EXPECT_FALSE(mod.predict(s, rng).modes);
  EXPECT_FALSE(cvm.predict(s, rng).modes);
  const auto data = forkingWalkers(12);
  ForecasterHeader h;  // the MLP
  h.observe_points = 4;
  h.horizon_steps = kSteps;
  h.bounds = Bounds{-10, 80, -60, 80};
  const auto mlp = std::make_shared<ForecasterModel>(trainForecaster(h, data, quickFit()));
  ASSERT_FALSE(mlp->header.mixture());
  const ForecasterPredictor pred(mlp, nullptr, 1);
  const Prediction p = pred.predictObserved(observe(data[0]), rng);
  EXPECT_EQ(p.rollouts.size(), 1u);
  EXPECT_FALSE(p.modes);
}

TEST(ForecasterModes, ThePictureWithModesIsWrittenAndDiffersFromTheDraws) {
  const auto data = forkingWalkers(30);
  const auto model = mixtureModel(data, "gaussian");
  PredictConfig cfg;
  cfg.evaluation.point_prediction = PointPrediction::kModel;
  const ForecasterPredictor pred(model, nullptr, 20);
  const EvaluationRun run = evaluatePredictor(pred, data, cfg.evaluation, 42, 1, true);
  ASSERT_FALSE(run.trajectories.empty());
  ASSERT_TRUE(run.trajectories[0].prediction->modes);
  const auto dir = fs::path(LHMP_BINARY_DIR) / "test_forecaster_modes_tmp";
  fs::create_directories(dir);
  const std::string draws = (dir / "draws.png").string(), modes = (dir / "modes.png").string();
  fs::remove(draws);
  fs::remove(modes);
  writePredictionPng(draws, run, data, cfg, nullptr, "forecaster", 1, std::nullopt, 4);
  writePredictionPng(modes, run, data, cfg, nullptr, "forecaster", 1, std::nullopt, 4, true);
  ASSERT_TRUE(fs::exists(draws));
  ASSERT_TRUE(fs::exists(modes));
  EXPECT_GT(fs::file_size(modes), 1000u);
  EXPECT_NE(io::readWholeFile(draws), io::readWholeFile(modes));
  // Several windows draw their modes too (labelled at the paths' ends, one legend line).
  const std::string several = (dir / "several.png").string();
  writePredictionPng(several, run, data, cfg, nullptr, "forecaster", 3, std::nullopt, std::nullopt,
                     true);
  EXPECT_TRUE(fs::exists(several));
  // A predictor without modes is refused, naming the flag.
  const ConstantVelocityPredictor cvm(cfg.predictor);
  const EvaluationRun cr = evaluatePredictor(cvm, data, cfg.evaluation, 42, 1, true);
  try {
    writePredictionPng((dir / "cvm.png").string(), cr, data, cfg, nullptr, "cvm", 1, std::nullopt,
                       std::nullopt, true);
    ADD_FAILURE() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("--png-modes"));
    EXPECT_THAT(e.what(), HasSubstr("no modes"));
  }
  EXPECT_FALSE(fs::exists(dir / "cvm.png"));
}

// The figure itself: the same case with and without its modes differs, and only the one with
// modes has pixels in the modes' colours (a mode drawn in the trajectory's colour, or not at all,
// fails).
TEST(ForecasterModes, TheFigureDrawsTheModesInTheirColours) {
  viz::PredictedCase c;
  c.observed = {{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  c.truth = {{3, 0}, {8, 0}, {13, 1}};
  c.point_prediction = {{3, 0}, {8, 0.5}, {13, 0.5}};
  for (int k = 0; k < 3; ++k) {
    viz::DrawnMode m;
    m.weight = k == 0 ? 0.6 : 0.2;
    m.mean = {{3, 0}, {8, 3.0 * (k - 1)}, {13, 6.0 * (k - 1)}};
    std::vector<cv::Point2d> ring;
    for (int j = 0; j <= 36; ++j)
      ring.emplace_back(13 + std::cos(j * M_PI / 18), 6.0 * (k - 1) + std::sin(j * M_PI / 18));
    m.regions.push_back(ring);
    c.modes.push_back(m);
  }
  viz::PredictionFigureOptions o;
  o.modes_legend = true;
  o.mode_weights = {0.6, 0.2, 0.2};
  viz::PredictedCase none = c;
  none.modes.clear();
  const cv::Mat with = viz::drawPredictionFigure({c}, nullptr, o).image();
  const cv::Mat without = viz::drawPredictionFigure({none}, nullptr, o).image();
  const auto count = [](const cv::Mat& img, viz::Color col) {
    int n = 0;
    for (int r = 0; r < img.rows; ++r)
      for (int q = 0; q < img.cols; ++q) {
        const cv::Vec3b p = img.at<cv::Vec3b>(r, q);  // BGR
        n += p[2] == col.r && p[1] == col.g && p[0] == col.b;
      }
    return n;
  };
  for (int k = 0; k < 3; ++k) {
    // The legend's keys have the modes' colours in both; the paths add many more pixels.
    EXPECT_GT(count(with, viz::modeColor(k)), count(without, viz::modeColor(k)) + 50) << k;
  }
  // Eight modes, eight colours, none the truth's (the first trajectory's).
  const auto same = [](viz::Color a, viz::Color b) {
    return a.r == b.r && a.g == b.g && a.b == b.b;
  };
  for (int k = 0; k < 8; ++k) {
    EXPECT_FALSE(same(viz::modeColor(k), viz::trajectoryColor(0))) << k;
    for (int j = 0; j < k; ++j) EXPECT_FALSE(same(viz::modeColor(k), viz::modeColor(j))) << j << k;
  }
}

}  // namespace
}  // namespace lhmp::predictor
