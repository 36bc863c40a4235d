// The mixture forecaster's Laplace mode density (issue 40, `--density laplace`): its NLL by hand
// and its gradient by finite differences, the peer's L1 loss as its K = 1 case, the fit's mode mean
// at the median of a skewed target (where the Gaussian fit sits at the mean), its draws, the exact
// NLL at a step, and the model file's optional `density` field; the auxiliary L1 point head
// (`--point-head`): its loss and gradient, its fit at the median beside Gaussian modes, and its
// file field.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "ForecasterTestUtil.hpp"
#include "TestFiles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Forecaster.hpp"

namespace lhmp::predictor {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path tmp(const std::string& name) { return testing::scratchPath("lhmp_laplace_", name); }

constexpr auto kLaplace = ForecasterDensity::kLaplace;

TEST(ForecasterLaplace, NllAndItsGradientMatchClosedFormAndFiniteDifferences) {
  const int K = 2, H = 3;
  std::vector<double> out(K * 3 * H + K);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& v : out) v = u(rng);
  const std::vector<float> tg = {0.5f, -0.2f, 1.0f, 0.3f, 2.0f, -1.0f};
  const std::vector<float> mk = {1, 1, 1, 1, 0, 0};  // the third step not reached
  std::vector<double> grad(out.size(), 0.0);
  const double nll =
      mixtureNll<double>(out.data(), tg.data(), mk.data(), K, H, grad.data(), kLaplace);
  // Closed form by hand: −log Σ_k π_k Π_{i<2} Π_{c ∈ x, y} exp(−|y_ic − μ_kic| / b_ki) / (2 b_ki).
  double lik = 0;
  const double z = std::exp(out[18]) + std::exp(out[19]);
  for (int k = 0; k < K; ++k) {
    double l = std::exp(out[18 + k]) / z;
    for (int i = 0; i < 2; ++i) {
      const double b = kMinSpread + std::log1p(std::exp(out[9 * k + 6 + i]));
      for (int c = 0; c < 2; ++c)
        l *= std::exp(-std::abs(tg[2 * i + c] - out[9 * k + 2 * i + c]) / b) / (2 * b);
    }
    lik += l;
  }
  EXPECT_NEAR(nll, -std::log(lik), 1e-10);
  // Not the Gaussian's value (the density is really switched).
  EXPECT_GT(std::abs(nll - mixtureNll<double>(out.data(), tg.data(), mk.data(), K, H, nullptr)),
            1e-3);
  for (std::size_t i = 0; i < out.size(); ++i) {
    std::vector<double> a = out, b = out;
    a[i] += 1e-6;
    b[i] -= 1e-6;
    const double fd =
        (mixtureNll<double>(a.data(), tg.data(), mk.data(), K, H, nullptr, kLaplace) -
         mixtureNll<double>(b.data(), tg.data(), mk.data(), K, H, nullptr, kLaplace)) /
        2e-6;
    EXPECT_NEAR(grad[i], fd, 1e-6) << i;
  }
  EXPECT_EQ(grad[4], 0.0);  // the unreached step has no gradient
  EXPECT_EQ(grad[8], 0.0);
  // The decoded forecast's NLL at one step is the 2-D mixture density there.
  const std::vector<float> of(out.begin(), out.end());
  const MixtureForecast f = decodeMixture(of.data(), K, H, kLaplace);
  const Eigen::Vector2d y(1.0, 0.3);
  double p = 0;
  for (int k = 0; k < K; ++k) {
    const double b = f.spreads[k][1];
    p += f.weights[k] * std::exp(-(y - f.means[k][1]).lpNorm<1>() / b) / (4 * b * b);
  }
  EXPECT_NEAR(f.nllAt(1, y), -std::log(p), 1e-9);
  EXPECT_GT(std::abs(f.nllAt(1, y) - decodeMixture(of.data(), K, H).nllAt(1, y)), 1e-3);
}

// With one mode, the gradient of the offsets is the peer's L1 gradient sign(μ − y) scaled by 1/b:
// for a fixed b the Laplace NLL is the L1 loss / b plus a constant.
TEST(ForecasterLaplace, OneModeIsTheL1LossOverTheScale) {
  const int H = 2;
  std::vector<double> out = {0.3, -0.4, 2.0, 1.0, 0.2, -0.1, 0.0};  // μ (4), u (2), logit
  const std::vector<float> tg = {0.5f, -0.9f, 1.0f, 1.5f};
  const std::vector<float> mk = {1, 1, 1, 1};
  std::vector<double> g(out.size(), 0.0);
  const double nll = mixtureNll<double>(out.data(), tg.data(), mk.data(), 1, H, g.data(), kLaplace);
  double expect = 0;
  for (int i = 0; i < H; ++i) {
    const double b = kMinSpread + std::log1p(std::exp(out[4 + i]));
    const double l1 = std::abs(tg[2 * i] - out[2 * i]) + std::abs(tg[2 * i + 1] - out[2 * i + 1]);
    expect += 2 * std::log(2 * b) + l1 / b;
    for (int c = 0; c < 2; ++c) {
      const double d = out[2 * i + c] - tg[2 * i + c];
      EXPECT_NEAR(g[2 * i + c], (d > 0 ? 1.0 : -1.0) / b, 1e-12);
    }
  }
  EXPECT_NEAR(nll, expect, 1e-12);
  EXPECT_NEAR(g[6], 0.0, 1e-12);  // one mode: its weight has no gradient
}

// A skewed target: everyone observed alike (walking +x at 1 m/s), then drifting sideways by an
// exponentially distributed amount c (deterministic quantiles; mean 3 m, median 3 ln 2 = 2.08 m)
// that nothing in the input tells. One mode: the L1-like Laplace fit puts its mean at the median,
// the Gaussian fit at the mean (0.92 m apart), so the test fails if the density is not switched.
std::vector<Trajectory> skewedDrift(int people) {
  std::vector<Trajectory> data;
  for (int i = 0; i < people; ++i) {
    const double c = -3.0 * std::log(1.0 - (i + 0.5) / people);
    Trajectory t;
    t.person_id = i;
    for (int k = 0; k < 14; ++k) {
      TrajectoryPoint p;
      p.t_s = 5000.0 + k;
      p.x_m = k;
      p.y_m = k <= 3 ? 0.0 : c * (k - 3) / 10.0;
      t.points.push_back(p);
    }
    data.push_back(t);
  }
  return data;
}

TEST(ForecasterPointHead, L1LossAndGradientMatchFiniteDifferences) {
  const int H = 3;
  const std::vector<double> point = {0.3, -0.4, 2.0, 1.0, 0.2, -0.1};
  const std::vector<float> tg = {0.5f, -0.9f, 1.0f, 1.5f, 7.0f, 7.0f};
  const std::vector<float> mk = {1, 1, 1, 1, 0, 0};  // the third step not reached
  std::vector<double> g(point.size(), 0.0);
  const double l = pointHeadL1<double>(point.data(), tg.data(), mk.data(), H, 2.0, g.data());
  EXPECT_NEAR(l, 2.0 * (0.2 + 0.5 + 1.0 + 0.5), 1e-6);
  for (std::size_t i = 0; i < point.size(); ++i) {
    std::vector<double> a = point, b = point;
    a[i] += 1e-6;
    b[i] -= 1e-6;
    const double fd = (pointHeadL1<double>(a.data(), tg.data(), mk.data(), H, 2.0, nullptr) -
                       pointHeadL1<double>(b.data(), tg.data(), mk.data(), H, 2.0, nullptr)) /
                      2e-6;
    EXPECT_NEAR(g[i], fd, 1e-6) << i;
  }
  EXPECT_EQ(g[4], 0.0);
  EXPECT_EQ(g[5], 0.0);
}

ForecasterHeader oneModeHeader(const std::string& density) {
  ForecasterHeader h;
  h.kind = "mixture";
  h.modes = 1;
  h.observe_points = 4;
  h.horizon_steps = 10;
  h.map_times_s = {0.0};
  h.map_zero = true;
  h.density = density;
  h.bounds = Bounds{-5, 20, -10, 40};
  return h;
}

ForecasterTraining smallFit() {
  ForecasterTraining tr;
  tr.hidden_width = 16;
  tr.epochs = 1500;
  tr.batch_size = 200;
  tr.window_stride_steps = 100;  // one window per person
  tr.learning_rate = 3e-3;
  tr.threads = 1;
  return tr;
}

// The fitted mode's last-step offset, its spread, and a prediction of 2000 draws.
struct OneModeFit {
  Eigen::Vector2d mean;
  double spread = 0;
  Prediction prediction;
};

OneModeFit fitOneMode(const std::string& density) {
  const auto data = skewedDrift(200);
  const ForecasterHeader h = oneModeHeader(density);
  const auto model = std::make_shared<ForecasterModel>(trainForecaster(h, data, smallFit()));
  EXPECT_EQ(model->header.density, density);
  Observation o;
  o.observed.assign(data[0].points.begin(), data[0].points.begin() + 4);
  o.start.t_s = o.observed[3].t_s;
  const Eigen::MatrixXf y = testing::rawForecast(*model, o);
  const MixtureForecast f = decodeMixture(
      y.data(), 1, h.horizon_steps,
      density == "laplace" ? ForecasterDensity::kLaplace : ForecasterDensity::kGaussian);
  OneModeFit r{f.means[0][9], f.spreads[0][9], {}};
  ForecasterPredictor pred(model, nullptr, 2000);
  Rng rng(4);
  r.prediction = pred.predictObserved(o, rng);
  return r;
}

TEST(ForecasterLaplace, OneModeFitsTheMedianOfASkewedTargetWhereTheGaussianFitsTheMean) {
  const double median = 3.0 * std::log(2.0), mean = 3.0;
  const OneModeFit lap = fitOneMode("laplace");
  const OneModeFit gau = fitOneMode("gaussian");
  std::printf("      laplace: step 10 at (%.3f, %.3f), b %.3f; gaussian: (%.3f, %.3f), σ %.3f\n",
              lap.mean.x(), lap.mean.y(), lap.spread, gau.mean.x(), gau.mean.y(), gau.spread);
  EXPECT_NEAR(lap.mean.x(), 10.0, 0.1);
  EXPECT_NEAR(lap.mean.y(), median, 0.25);
  EXPECT_NEAR(gau.mean.y(), mean, 0.25);
  // The Laplace scale of |c − median| (its ML estimate: the mean absolute deviation about the
  // median, here 3 ln 2 ≈ 2.08 m, shared by x and y whose deviation is 0: about 1.04 m).
  EXPECT_GT(lap.spread, 0.6);
  EXPECT_LT(lap.spread, 1.5);
  // The draws: about half of them on either side of the mode's mean in y, and the spread of their
  // x (pure Laplace noise of scale b about 10 m) a mean absolute deviation of about b.
  const Prediction& p = lap.prediction;
  ASSERT_EQ(p.rollouts.size(), 2000u);
  int above = 0;
  double mad_x = 0;
  const double x0 = 3.0;  // the last observed x
  for (const auto& r : p.rollouts) {
    above += r.points.back().y_m > lap.mean.y();
    mad_x += std::abs(r.points.back().x_m - x0 - lap.mean.x()) / 2000.0;
  }
  EXPECT_NEAR(above / 2000.0, 0.5, 0.05);
  EXPECT_NEAR(mad_x, lap.spread, 0.1 * lap.spread);
  // Gaussian draws of the same spread have a mean absolute deviation of σ √(2/π) ≈ 0.80 σ.
  double mad_gx = 0;
  for (const auto& r : gau.prediction.rollouts)
    mad_gx += std::abs(r.points.back().x_m - x0 - gau.mean.x()) / 2000.0;
  EXPECT_NEAR(mad_gx, gau.spread * std::sqrt(2.0 / M_PI), 0.1 * gau.spread);
  // The served exact NLL is the Laplace one at the horizon.
  ASSERT_TRUE(p.nll_at);
  const double b = lap.spread;
  const Eigen::Vector2d at(13.0, 4.0);
  EXPECT_NEAR(p.nll_at(9, at.x(), at.y()),
              2 * std::log(2 * b) +
                  (std::abs(at.x() - x0 - lap.mean.x()) + std::abs(at.y() - lap.mean.y())) / b,
              1e-4);
}

// Gaussian modes with a point head on the skewed target: the mode at the mean, the head (L1) at
// the median, and the served point forecast is the head.
TEST(ForecasterPointHead, FitsTheMedianBesideAGaussianModeAtTheMean) {
  const auto data = skewedDrift(200);
  ForecasterHeader h = oneModeHeader("gaussian");
  h.point_head = true;
  const auto model = std::make_shared<ForecasterModel>(trainForecaster(h, data, smallFit()));
  EXPECT_EQ(model->header.widths.back(), 3 * 10 + 1 + 2 * 10);
  Observation o;
  o.observed.assign(data[0].points.begin(), data[0].points.begin() + 4);
  o.start.t_s = o.observed[3].t_s;
  const Eigen::MatrixXf y = testing::rawForecast(*model, o);
  const MixtureForecast f = decodeMixture(y.data(), 1, 10);
  const Eigen::Vector2d head(y(31 + 18, 0), y(31 + 19, 0));
  std::printf("      mode step 10 at (%.3f, %.3f); head (%.3f, %.3f)\n", f.means[0][9].x(),
              f.means[0][9].y(), head.x(), head.y());
  EXPECT_NEAR(f.means[0][9].y(), 3.0, 0.25);
  EXPECT_NEAR(head.y(), 3.0 * std::log(2.0), 0.25);
  EXPECT_NEAR(head.x(), 10.0, 0.1);
  ForecasterPredictor pred(model, nullptr, 5);
  Rng rng(1);
  const Prediction p = pred.predictObserved(o, rng);
  ASSERT_EQ(p.point.size(), 10u);
  EXPECT_NEAR(p.point[9].x(), 3.0 + head.x(), 1e-9);
  EXPECT_NEAR(p.point[9].y(), head.y(), 1e-9);
  // The file keeps the field (written where true only); the MLP refuses it.
  const fs::path path = tmp("head.lhmpf");
  saveForecaster(*model, path.string());
  EXPECT_TRUE(loadForecaster(path.string()).header.point_head);
  ForecasterHeader mlp;
  mlp.point_head = true;
  EXPECT_THROW(trainForecaster(mlp, data, smallFit()), InvalidArgument);
}

TEST(ForecasterLaplace, ModelFileKeepsTheDensityAndGaussianFilesAreUnchanged) {
  ForecasterHeader h = oneModeHeader("laplace");
  ForecasterTraining t = smallFit();
  t.epochs = 1;
  const auto data = skewedDrift(10);
  const ForecasterModel m = trainForecaster(h, data, t);
  const fs::path p = tmp("lap.lhmpf");
  saveForecaster(m, p.string());
  const ForecasterModel r = loadForecaster(p.string());
  EXPECT_EQ(r.header.density, "laplace");
  EXPECT_EQ(r.params, m.params);
  const auto text = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  const std::string lap = text(p);
  EXPECT_THAT(lap, HasSubstr("\"density\":\"laplace\""));
  // A gaussian model's file has no density field (the files of the builds before it), and the same
  // training of it is not the laplace one.
  h.density = "gaussian";
  const ForecasterModel g = trainForecaster(h, data, t);
  const fs::path pg = tmp("gau.lhmpf");
  saveForecaster(g, pg.string());
  EXPECT_EQ(text(pg).find("density"), std::string::npos);
  EXPECT_EQ(text(pg).find("point_head"), std::string::npos);
  EXPECT_EQ(loadForecaster(pg.string()).header.density, "gaussian");
  EXPECT_NE(g.params, m.params);
  // Refusals: an unknown density in training and in the file, and a density on the MLP.
  ForecasterHeader bad = h;
  bad.density = "cauchy";
  try {
    trainForecaster(bad, data, t);
    FAIL() << "trained an unknown density";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("forecaster.density = 'cauchy'; must be one of"));
  }
  std::string broken = lap;
  broken.replace(broken.find("\"laplace\""), 9, "\"cauchy_\"");
  const fs::path pb = tmp("bad.lhmpf");
  std::ofstream(pb, std::ios::binary) << broken;
  try {
    loadForecaster(pb.string());
    FAIL() << "read an unknown density";
  } catch (const ParseError& e) {
    EXPECT_THAT(e.what(), HasSubstr("line 3: field 'density' = 'cauchy_'; must be one of"));
  }
  ForecasterHeader mlp;
  mlp.density = "laplace";
  EXPECT_THROW(trainForecaster(mlp, data, t), InvalidArgument);
  EXPECT_THROW(parseForecasterDensity("normal", "--density"), InvalidArgument);
}

}  // namespace
}  // namespace lhmp::predictor
