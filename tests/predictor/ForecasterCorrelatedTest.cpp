// The mixture forecaster's correlated mode density (issue 40, `--density correlated`): per mode
// and draw one shared latent offset a ~ N(0, I) with a learned loading b per step, y_i = μ_i +
// b_i a + s_i ε_i. Its NLL against a dense covariance (Eigen LLT) and its gradient by finite
// differences, the Gaussian density as its b = 0 case, the draws' covariance between steps, the
// exact NLL at a step (the marginal N(μ, (b² + s²) I)), the modes' served spreads, and the model
// file's `density` field.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "TestFiles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/nn/Mlp.hpp"
#include "lhmp/predictor/Forecaster.hpp"

namespace lhmp::predictor {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr auto kCorrelated = ForecasterDensity::kCorrelated;
constexpr double kLog2Pi = 1.8378770664093453;

fs::path tmp(const std::string& name) { return testing::scratchPath("lhmp_correlated_", name); }

double softplus(double u) { return std::log1p(std::exp(u)); }

// A mixture output with a gap (a point head's 2H values) between the logits and the loadings, so
// that the loadings' offset is exercised: K modes × 3H, K logits, 2H head, K·H loadings.
struct Layout {
  int K, H;
  int logits() const { return 3 * H * K; }
  int head() const { return logits() + K; }
  int loads() const { return head() + 2 * H; }
  int size() const { return loads() + K * H; }
};

// The NLL by an independent dense computation: per mode, per coordinate the covariance
// C = b bᵀ + diag(s²) over the reached steps, its Cholesky factor, the Gaussian log-density of the
// residual; then the log-sum-exp over the modes with the softmax weights.
double denseNll(const std::vector<double>& out, const Layout& L, const std::vector<float>& tg,
                const std::vector<float>& mk) {
  std::vector<int> reached;
  for (int i = 0; i < L.H; ++i)
    if (mk[2 * i] > 0) reached.push_back(i);
  const int n = static_cast<int>(reached.size());
  double zl = 0;
  for (int k = 0; k < L.K; ++k) zl += std::exp(out[L.logits() + k]);
  std::vector<double> lk(L.K);
  for (int k = 0; k < L.K; ++k) {
    Eigen::MatrixXd C(n, n);
    Eigen::VectorXd b(n);
    for (int a = 0; a < n; ++a) b(a) = out[L.loads() + k * L.H + reached[a]];
    C = b * b.transpose();
    for (int a = 0; a < n; ++a) {
      const double s = kMinSpread + softplus(out[3 * L.H * k + 2 * L.H + reached[a]]);
      C(a, a) += s * s;
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(C);
    EXPECT_EQ(llt.info(), Eigen::Success);
    const double logdet = 2 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
    double l = std::log(std::exp(out[L.logits() + k]) / zl);
    for (int c = 0; c < 2; ++c) {
      Eigen::VectorXd r(n);
      for (int a = 0; a < n; ++a) {
        const int i = reached[a];
        r(a) = tg[2 * i + c] - out[3 * L.H * k + 2 * i + c];
      }
      l += -0.5 * n * kLog2Pi - 0.5 * logdet - 0.5 * r.dot(llt.solve(r));
    }
    lk[k] = l;
  }
  double m = lk[0];
  for (const double v : lk) m = std::max(m, v);
  double z = 0;
  for (const double v : lk) z += std::exp(v - m);
  return -(m + std::log(z));
}

struct Window {
  Layout L;
  std::vector<double> out;
  std::vector<float> tg, mk;
};

Window randomWindow(std::uint64_t seed) {
  Window w{{3, 5}, {}, {}, {}};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  w.out.resize(w.L.size());
  for (auto& v : w.out) v = u(rng);
  for (int i = 0; i < w.L.K * w.L.H; ++i) w.out[w.L.loads() + i] *= 2.0;  // loadings up to ±2 m
  for (int i = 0; i < 2 * w.L.H; ++i) w.tg.push_back(static_cast<float>(2 * u(rng)));
  w.mk = {1, 1, 1, 1, 1, 1, 1, 1, 0, 0};  // the fifth step not reached
  return w;
}

TEST(ForecasterCorrelated, NllMatchesADenseCovarianceComputation) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const Window w = randomWindow(seed);
    const double nll = mixtureNll<double>(w.out.data(), w.tg.data(), w.mk.data(), w.L.K, w.L.H,
                                          nullptr, kCorrelated, w.L.loads());
    EXPECT_NEAR(nll, denseNll(w.out, w.L, w.tg, w.mk), 1e-10) << seed;
    // The float instantiation (the trainer's) agrees to float precision.
    const std::vector<float> of(w.out.begin(), w.out.end());
    const float nf = mixtureNll<float>(of.data(), w.tg.data(), w.mk.data(), w.L.K, w.L.H, nullptr,
                                       kCorrelated, w.L.loads());
    EXPECT_NEAR(nf, nll, 1e-4 * std::max(1.0, std::abs(nll))) << seed;
    // Not the Gaussian's value (the loadings are really read).
    EXPECT_GT(std::abs(nll - mixtureNll<double>(w.out.data(), w.tg.data(), w.mk.data(), w.L.K,
                                                w.L.H, nullptr)),
              1e-3);
  }
}

TEST(ForecasterCorrelated, GradientMatchesFiniteDifferencesForEveryOutput) {
  const Window w = randomWindow(7);
  const Layout& L = w.L;
  std::vector<double> grad(w.out.size(), 0.0);
  mixtureNll<double>(w.out.data(), w.tg.data(), w.mk.data(), L.K, L.H, grad.data(), kCorrelated,
                     L.loads());
  const auto f = [&](const std::vector<double>& o) {
    return mixtureNll<double>(o.data(), w.tg.data(), w.mk.data(), L.K, L.H, nullptr, kCorrelated,
                              L.loads());
  };
  for (std::size_t i = 0; i < w.out.size(); ++i) {
    std::vector<double> a = w.out, b = w.out;
    a[i] += 1e-6;
    b[i] -= 1e-6;
    const double fd = (f(a) - f(b)) / 2e-6;
    EXPECT_NEAR(grad[i], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "output " << i;
  }
  for (int k = 0; k < L.K; ++k) {  // the unreached fifth step and the head's slots: no gradient
    EXPECT_EQ(grad[3 * L.H * k + 8], 0.0);
    EXPECT_EQ(grad[3 * L.H * k + 9], 0.0);
    EXPECT_EQ(grad[3 * L.H * k + 2 * L.H + 4], 0.0);
    EXPECT_EQ(grad[L.loads() + k * L.H + 4], 0.0);
  }
  for (int j = L.head(); j < L.loads(); ++j) EXPECT_EQ(grad[j], 0.0) << j;
  // Some gradient on every kind of output (the test sees them all).
  double gmu = 0, gu = 0, gb = 0, gl = 0;
  for (int k = 0; k < L.K; ++k)
    for (int i = 0; i < 4; ++i) {
      gmu += std::abs(grad[3 * L.H * k + 2 * i]);
      gu += std::abs(grad[3 * L.H * k + 2 * L.H + i]);
      gb += std::abs(grad[L.loads() + k * L.H + i]);
      gl += std::abs(grad[L.logits() + k]);
    }
  EXPECT_GT(gmu, 1e-3);
  EXPECT_GT(gu, 1e-3);
  EXPECT_GT(gb, 1e-3);
  EXPECT_GT(gl, 1e-3);
  // The float instantiation's gradient agrees.
  const std::vector<float> of(w.out.begin(), w.out.end());
  std::vector<float> gf(w.out.size(), 0.f);
  mixtureNll<float>(of.data(), w.tg.data(), w.mk.data(), L.K, L.H, gf.data(), kCorrelated,
                    L.loads());
  for (std::size_t i = 0; i < w.out.size(); ++i)
    EXPECT_NEAR(gf[i], grad[i], 1e-4 * std::max(1.0, std::abs(grad[i]))) << i;
}

TEST(ForecasterCorrelated, ZeroLoadingsAreTheGaussianDensity) {
  Window w = randomWindow(5);
  const Layout& L = w.L;
  for (int i = 0; i < L.K * L.H; ++i) w.out[L.loads() + i] = 0.0;
  std::vector<double> gc(w.out.size(), 0.0), gg(w.out.size(), 0.0);
  const double c = mixtureNll<double>(w.out.data(), w.tg.data(), w.mk.data(), L.K, L.H, gc.data(),
                                      kCorrelated, L.loads());
  const double g = mixtureNll<double>(w.out.data(), w.tg.data(), w.mk.data(), L.K, L.H, gg.data());
  EXPECT_NEAR(c, g, 1e-12);
  for (int j = 0; j < L.head(); ++j) EXPECT_NEAR(gc[j], gg[j], 1e-12) << j;
  // At b = 0 the loadings' gradient is 0 (a saddle of the sign symmetry b → −b).
  for (int i = 0; i < L.K * L.H; ++i) EXPECT_NEAR(gc[L.loads() + i], 0.0, 1e-12);
  // Loadings right after the logits (loadings_at < 0, no point head) read the same values.
  std::vector<double> packed(w.out.begin(), w.out.begin() + L.head());
  Window v = randomWindow(5);
  packed.insert(packed.end(), v.out.begin() + L.loads(), v.out.end());
  EXPECT_NEAR(
      mixtureNll<double>(packed.data(), w.tg.data(), w.mk.data(), L.K, L.H, nullptr, kCorrelated),
      [&] {
        std::vector<double> o = w.out;
        std::copy(v.out.begin() + L.loads(), v.out.end(), o.begin() + L.loads());
        return mixtureNll<double>(o.data(), w.tg.data(), w.mk.data(), L.K, L.H, nullptr,
                                  kCorrelated, L.loads());
      }(),
      1e-12);
}

// A model whose network ignores its input: one linear layer, weights 0, the bias the given output
// (the layout of a correlated mixture with a point head, map inputs zero).
std::shared_ptr<ForecasterModel> constantModel(int K, int H, const std::vector<float>& output) {
  auto m = std::make_shared<ForecasterModel>();
  ForecasterHeader& h = m->header;
  h.kind = "mixture";
  h.modes = K;
  h.horizon_steps = H;
  h.observe_points = 4;
  h.map_times_s = {0.0};
  h.map_zero = true;
  h.density = "correlated";
  h.point_head = true;
  h.bounds = Bounds{-10, 10, -10, 10};
  h.widths = {h.input_dim(), h.output_dim()};
  EXPECT_EQ(h.output_dim(), 3 * H * K + K + 2 * H + K * H);
  EXPECT_EQ(h.loadings_offset(), 3 * H * K + K + 2 * H);
  EXPECT_EQ(static_cast<int>(output.size()), h.output_dim());
  const nn::Mlp<float> net(h.widths);
  m->params.assign(net.numParams(), 0.f);
  const nn::LinearSlot& last = net.layers().back();
  for (int j = 0; j < h.output_dim(); ++j) m->params[last.b + j] = output[j];
  return m;
}

Observation standing() {
  Observation o;
  for (int k = 0; k < 4; ++k) {
    TrajectoryPoint p;
    p.t_s = 100.0 + k;
    p.x_m = 1.0;
    p.y_m = -2.0;
    o.observed.push_back(p);
  }
  o.start.t_s = o.observed.back().t_s;
  return o;
}

TEST(ForecasterCorrelated, DrawsShareTheLatentOffsetAcrossSteps) {
  const int K = 2, H = 3;
  const Layout L{K, H};  // the constant model's layout (a point head before the loadings)
  std::vector<float> out(L.size(), 0.f);
  // Mode 0: means (1, 0), (2, 0), (3, 1); u giving s = 0.3, 0.5, 0.4; loadings 1.2, −0.8, 2.0.
  const double s0[3] = {0.3, 0.5, 0.4}, b0[3] = {1.2, -0.8, 2.0};
  const double mx[3] = {1, 2, 3}, my[3] = {0, 0, 1};
  for (int i = 0; i < H; ++i) {
    out[2 * i] = static_cast<float>(mx[i]);
    out[2 * i + 1] = static_cast<float>(my[i]);
    out[2 * H + i] = static_cast<float>(std::log(std::expm1(s0[i] - kMinSpread)));
    out[L.loads() + i] = static_cast<float>(b0[i]);
    out[L.loads() + H + i] = 0.1f;
    out[3 * H + 2 * i] = 50.f;  // mode 1, far away
  }
  out[L.logits()] = 0.f;
  out[L.logits() + 1] = -30.f;  // mode 1 has no weight: every draw is mode 0's
  for (int j = 0; j < 2 * H; ++j) out[L.head() + j] = 0.5f * j;
  const auto model = constantModel(K, H, out);
  const int R = 40000;
  ForecasterPredictor pred(model, nullptr, R);
  Rng rng(17);
  const Observation o = standing();
  const Prediction p = pred.predictObserved(o, rng);
  ASSERT_EQ(p.rollouts.size(), static_cast<std::size_t>(R));
  // The decoded spreads and loadings (float outputs, so compare loosely).
  const double sd[3] = {kMinSpread + softplus(out[2 * H]), kMinSpread + softplus(out[2 * H + 1]),
                        kMinSpread + softplus(out[2 * H + 2])};
  for (int i = 0; i < H; ++i) EXPECT_NEAR(sd[i], s0[i], 1e-6);
  // Empirical means and covariances of the offsets from the last observed point, per coordinate.
  Eigen::MatrixXd X(R, 2 * H);
  for (int r = 0; r < R; ++r)
    for (int i = 0; i < H; ++i) {
      X(r, 2 * i) = p.rollouts[r].points[i].x_m - 1.0;
      X(r, 2 * i + 1) = p.rollouts[r].points[i].y_m + 2.0;
    }
  const Eigen::RowVectorXd mean = X.colwise().mean();
  const Eigen::MatrixXd Xc = X.rowwise() - mean;
  const Eigen::MatrixXd cov = Xc.transpose() * Xc / (R - 1);
  for (int i = 0; i < H; ++i) {
    EXPECT_NEAR(mean(2 * i), mx[i], 0.03) << i;
    EXPECT_NEAR(mean(2 * i + 1), my[i], 0.03) << i;
    for (int j = 0; j < H; ++j)
      for (int c = 0; c < 2; ++c) {
        const double want = b0[i] * b0[j] + (i == j ? sd[i] * sd[i] : 0.0);
        EXPECT_NEAR(cov(2 * i + c, 2 * j + c), want, 0.05 * std::max(1.0, std::abs(want)))
            << i << " " << j << " " << c;
        // x and y independent
        EXPECT_NEAR(cov(2 * i + c, 2 * j + 1 - c), 0.0, 0.05) << i << " " << j << " " << c;
      }
  }
  std::printf("      cov(step 1, step 3) x %.3f (b1 b3 = %.3f), var step 3 %.3f (b² + s² = %.3f)\n",
              cov(0, 4), b0[0] * b0[2], cov(4, 4), b0[2] * b0[2] + sd[2] * sd[2]);
  // The point forecast is the head's; the served modes' spreads and the exact NLL at a step are
  // the marginal N(μ, (b² + s²) I) mixture.
  ASSERT_EQ(p.point.size(), static_cast<std::size_t>(H));
  EXPECT_NEAR(p.point[1].x(), 1.0 + 1.0, 1e-6);
  EXPECT_NEAR(p.point[1].y(), -2.0 + 1.5, 1e-6);
  ASSERT_TRUE(p.modes);
  EXPECT_FALSE(p.modes->laplace);
  const MixtureForecast f = decodeMixture(out.data(), K, H, kCorrelated, L.loads());
  ASSERT_EQ(f.loadings.size(), 2u);
  for (int k = 0; k < K; ++k)
    for (int i = 0; i < H; ++i) {
      const double b = out[L.loads() + k * H + i], s = f.spreads[k][i];
      EXPECT_DOUBLE_EQ(f.loadings[k][i], b);
      EXPECT_NEAR(p.modes->spreads[k][i], std::sqrt(b * b + s * s), 1e-12) << k << " " << i;
      EXPECT_NEAR(f.marginalSpread(k, i), std::sqrt(b * b + s * s), 1e-12);
    }
  ASSERT_TRUE(p.nll_at);
  for (const Eigen::Vector2d at : {Eigen::Vector2d(2.5, -1.0), Eigen::Vector2d(4.0, 0.7)}) {
    const int step = 2;
    double lik = 0;
    for (int k = 0; k < K; ++k) {
      const double v = f.marginalSpread(k, step) * f.marginalSpread(k, step);
      const Eigen::Vector2d d = at - Eigen::Vector2d(1.0, -2.0) - f.means[k][step];
      lik += f.weights[k] * std::exp(-d.squaredNorm() / (2 * v)) / (2 * M_PI * v);
    }
    EXPECT_NEAR(p.nll_at(step, at.x(), at.y()), -std::log(lik), 1e-9);
    EXPECT_NEAR(f.nllAt(step, at - Eigen::Vector2d(1.0, -2.0)), -std::log(lik), 1e-9);
  }
}

TEST(ForecasterCorrelated, NllAtIsTheMarginalMixtureDensityOfTwoModes) {
  const Window w = randomWindow(9);
  const Layout& L = w.L;
  std::vector<float> of(w.out.begin(), w.out.end());
  const MixtureForecast f = decodeMixture(of.data(), L.K, L.H, kCorrelated, L.loads());
  const MixtureForecast g = decodeMixture(of.data(), L.K, L.H);
  const Eigen::Vector2d y(0.4, -0.3);
  for (int step = 0; step < L.H; ++step) {
    double lik = 0;
    for (int k = 0; k < L.K; ++k) {
      const double b = of[L.loads() + k * L.H + step];
      const double s = kMinSpread + softplus(static_cast<double>(of[3 * L.H * k + 2 * L.H + step]));
      const double v = b * b + s * s;
      lik +=
          f.weights[k] * std::exp(-(y - f.means[k][step]).squaredNorm() / (2 * v)) / (2 * M_PI * v);
    }
    EXPECT_NEAR(f.nllAt(step, y), -std::log(lik), 1e-9) << step;
    EXPECT_GT(std::abs(f.nllAt(step, y) - g.nllAt(step, y)), 1e-4) << step;
  }
}

// forecaster.spread_scale c multiplies the served s and b alike: one step's marginal spread is
// c √(b² + s²) and the draws' covariance between steps c² b_i b_j.
TEST(ForecasterCorrelated, SpreadScaleMultipliesSpreadsAndLoadingsAlike) {
  const int K = 1, H = 2;
  const Layout L{K, H};
  std::vector<float> out(L.size(), 0.f);
  out[0] = 1.f;
  out[2] = 2.f;
  out[2 * H] = -1.f;  // s = 0.05 + softplus(−1)
  out[2 * H + 1] = 0.5f;
  out[L.loads()] = 0.7f;
  out[L.loads() + 1] = -1.5f;
  const auto model = constantModel(K, H, out);
  const double c = 2.0;
  const int R = 40000;
  const ForecasterPredictor scaled(model, nullptr, R, c), plain(model, nullptr, 1);
  const Observation o = standing();
  Rng rng(5);
  const Prediction p = scaled.predictObserved(o, rng);
  const Prediction q = plain.predictObserved(o, rng);
  const MixtureForecast f = decodeMixture(out.data(), K, H, kCorrelated, L.loads());
  for (int i = 0; i < H; ++i) {
    EXPECT_NEAR(p.modes->spreads[0][i], c * f.marginalSpread(0, i), 1e-12) << i;
    EXPECT_NEAR(q.modes->spreads[0][i], f.marginalSpread(0, i), 1e-12) << i;
    const double v = c * c * f.marginalSpread(0, i) * f.marginalSpread(0, i);
    const Eigen::Vector2d at(3.0, -1.0), d = at - Eigen::Vector2d(1.0, -2.0) - f.means[0][i];
    EXPECT_NEAR(p.nll_at(i, at.x(), at.y()), std::log(2 * M_PI * v) + d.squaredNorm() / (2 * v),
                1e-9)
        << i;
  }
  double m0 = 0, m1 = 0, c01 = 0;
  for (const auto& r : p.rollouts) {
    m0 += r.points[0].x_m / R;
    m1 += r.points[1].x_m / R;
  }
  for (const auto& r : p.rollouts) c01 += (r.points[0].x_m - m0) * (r.points[1].x_m - m1) / (R - 1);
  const double want = c * c * 0.7 * -1.5;  // −4.2
  EXPECT_NEAR(c01, want, 0.05 * std::abs(want));
}

std::string text(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(ForecasterCorrelated, ModelFileRoundTripsAndRefusesAnUnknownDensity) {
  std::vector<float> out(Layout{2, 3}.size());
  for (std::size_t j = 0; j < out.size(); ++j) out[j] = 0.01f * static_cast<float>(j);
  const auto m = constantModel(2, 3, out);
  const fs::path p = tmp("corr.lhmpf");
  saveForecaster(*m, p.string());
  const ForecasterModel r = loadForecaster(p.string());
  EXPECT_EQ(r.header.density, "correlated");
  EXPECT_TRUE(r.header.correlated());
  EXPECT_TRUE(r.header.point_head);
  EXPECT_EQ(r.header.widths, m->header.widths);
  EXPECT_EQ(r.params, m->params);
  const std::string bytes = text(p);
  EXPECT_THAT(bytes, HasSubstr("\"density\":\"correlated\""));
  // The same file with another density name: refused with the file, the line and the field.
  std::string bad = bytes;
  bad.replace(bad.find("\"correlated\""), 12, "\"cauchyxxxx\"");
  const fs::path q = tmp("bad.lhmpf");
  {
    std::ofstream f(q, std::ios::binary);
    f << bad;
  }
  try {
    loadForecaster(q.string());
    FAIL() << "no ParseError";
  } catch (const ParseError& e) {
    EXPECT_THAT(e.what(), HasSubstr(q.string() + ": line 3: field 'density' = 'cauchyxxxx'; must "
                                                 "be one of: gaussian, laplace, correlated"));
  }
  // A correlated header's widths must include the loadings: the same file read as gaussian has
  // K · H outputs too many.
  std::string gauss = bytes;
  gauss.replace(gauss.find("\"correlated\""), 12, "\"gaussian\"");
  const fs::path g = tmp("gauss.lhmpf");
  {
    std::ofstream f(g, std::ios::binary);
    f << gauss;
  }
  EXPECT_THROW(loadForecaster(g.string()), ParseError);
  // The command-line name.
  EXPECT_EQ(parseForecasterDensity("correlated", "--density"), kCorrelated);
  try {
    parseForecasterDensity("cauchy", "--density");
    FAIL() << "no InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "--density = 'cauchy'; must be one of: gaussian, laplace, correlated");
  }
}

}  // namespace
}  // namespace lhmp::predictor
