// Analytic gradients of the NeMo loss and network against central finite differences in double
// precision (docs/math.md, docs/nemo.md).

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Mixture.hpp"
#include "lhmp/nemo/Loss.hpp"
#include "lhmp/nemo/Network.hpp"

namespace lhmp::nemo {
namespace {

// Central differences with h = 1e-6 on O(1) functions: truncation O(h²) ~ 1e-12, rounding
// ~ 1e-16 / 1e-6 = 1e-10; 1e-6 relative (plus 1e-8 absolute) leaves a wide margin.
constexpr double kFdStep = 1e-6;
constexpr double kRelTol = 1e-6;
constexpr double kAbsTol = 1e-8;

template <class F>
double centralDiff(F&& f, double& x) {
  const double x0 = x;
  x = x0 + kFdStep;
  const double fp = f();
  x = x0 - kFdStep;
  const double fm = f();
  x = x0;
  return (fp - fm) / (2.0 * kFdStep);
}

void expectClose(double analytic, double numeric, const std::string& what) {
  EXPECT_NEAR(analytic, numeric,
              kAbsTol + kRelTol * std::max(std::abs(analytic), std::abs(numeric)))
      << what;
}

std::vector<double> randomHead(std::mt19937_64& rng, int J) {
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::vector<double> o(6 * J);
  for (auto& v : o) v = u(rng);
  for (int j = 0; j < J; ++j) o[6 * j + 1] = 0.3 + 0.5 * std::abs(o[6 * j + 1]);  // μ_ρ > 0
  return o;
}

void checkLossGradient(std::vector<double> o, int J, double rho, double theta,
                       const std::string& label) {
  std::vector<double> g(6 * J);
  mixtureNll<double>(o.data(), J, rho, theta, g.data(), 1.0);
  for (int i = 0; i < 6 * J; ++i) {
    const double num =
        centralDiff([&] { return mixtureNll<double>(o.data(), J, rho, theta, nullptr); }, o[i]);
    expectClose(g[i], num, label + " output " + std::to_string(i));
  }
}

TEST(NemoLoss, MatchesTheCoreMixtureDensity) {
  // The loss is −log of the semi-wrapped mixture density (docs/math.md), which lhmp::Mixture
  // implements independently.
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const int J = 1 + trial % 4;
    const auto o = randomHead(rng, J);
    ComponentParams c[kMaxComponents];
    decodeComponents(o.data(), J, c);
    std::vector<MixtureComponent> comps;
    for (int j = 0; j < J; ++j) {
      MixtureComponent m;
      m.weight = c[j].weight;
      m.mean = Eigen::Vector2d(c[j].mu_rho, c[j].mu_theta);
      const double cov = c[j].r * std::sqrt(c[j].var_rho * c[j].var_theta);
      m.covariance << c[j].var_rho, cov, cov, c[j].var_theta;
      comps.push_back(m);
    }
    const Mixture mix(comps);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double rho = 2.0 * u(rng), theta = kTwoPi * u(rng);
    EXPECT_NEAR(mixtureNll<double>(o.data(), J, rho, theta, nullptr), -mix.logPdf(rho, theta),
                1e-10)
        << "trial " << trial << " seed 7";
  }
}

TEST(NemoLoss, HandComputedSingleComponent) {
  // One component, w = 1, μ = (1, 0), σ_ρ² = σ_θ² = 1 (log 0), r = 0, at v = (1, 0):
  // p = Σ_k exp(−(2πk)²/2) / (2π) → NLL = log(2π) − log(1 + 2 e^{−2π²}).
  const double o[6] = {0.3, 1.0, 0.0, 0.0, 0.0, 0.0};
  const double expected = std::log(kTwoPi) - std::log(1.0 + 2.0 * std::exp(-2.0 * kPi * kPi));
  EXPECT_NEAR(mixtureNll<double>(o, 1, 1.0, 0.0, nullptr), expected, 1e-14);
  // μ_θ = 2π + 0.2 wraps: the same as μ_θ = 0.2.
  const double a[6] = {0.0, 1.0, kTwoPi + 0.2, 0.0, 0.0, 0.0};
  const double b[6] = {0.0, 1.0, 0.2, 0.0, 0.0, 0.0};
  EXPECT_NEAR(mixtureNll<double>(a, 1, 1.0, 0.1, nullptr),
              mixtureNll<double>(b, 1, 1.0, 0.1, nullptr), 1e-12);
}

TEST(NemoLoss, GradientMatchesFiniteDifferences) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const int J = 1 + trial % 5;
    checkLossGradient(randomHead(rng, J), J, 2.0 * u(rng), kTwoPi * u(rng),
                      "random trial " + std::to_string(trial) + " seed 11");
  }
}

TEST(NemoLoss, GradientNearTheWrapAtPlusMinusPi) {
  // θ − μ_θ just inside ±π: the winding k = ∓1 term dominates or competes.
  std::mt19937_64 rng(13);
  for (double off : {kPi - 1e-3, -kPi + 1e-3, kPi - 1e-2, -kPi + 0.05}) {
    for (double mu : {0.0, 1.0, 5.5, -0.7}) {
      auto o = randomHead(rng, 2);
      o[2] = mu;
      o[8] = mu + 0.1;
      o[4] = 0.5;  // wide angular variance so that windings matter
      checkLossGradient(o, 2, 0.8, mu + off, "wrap offset " + std::to_string(off));
    }
  }
}

TEST(NemoLoss, GradientInClampedAndRectifiedRegions) {
  std::mt19937_64 rng(17);
  auto o = randomHead(rng, 2);
  o[1] = -0.4;    // μ_ρ = max(0, ·) inactive: zero gradient
  o[3] = 12.0;    // log σ_ρ² clamped at +10
  o[10] = -11.0;  // component 1 log σ_θ² clamped at −10
  o[5] = 3.0;     // correlation logit in the tanh tail
  std::vector<double> g(12);
  mixtureNll<double>(o.data(), 2, 1.1, 0.3, g.data(), 1.0);
  EXPECT_EQ(g[1], 0.0);
  EXPECT_EQ(g[3], 0.0);
  EXPECT_EQ(g[10], 0.0);
  checkLossGradient(o, 2, 1.1, 0.3, "clamped");
}

// --- Network ----------------------------------------------------------------------------------

NetworkConfig smallConfig() {
  NetworkConfig c;
  c.grid_height = 3;
  c.grid_width = 4;
  c.grid_features = 3;
  c.spatial_hidden = 6;
  c.spatial_out = 5;
  c.siren_hidden = 7;
  c.siren_omega_first = 3.0;  // smaller than 30 so that h = 1e−6 stays in the linear regime
  c.components = 2;
  c.time_grid_bins = 5;
  c.time_grid_features = 2;
  c.fourier_frequencies = 2;
  return c;
}

struct GradCase {
  std::vector<double> x, y, tau, rho, theta, masks;
};

GradCase makeCase(std::mt19937_64& rng, int n, bool with_masks) {
  GradCase c;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < n; ++i) {
    c.x.push_back(u(rng));
    c.y.push_back(u(rng));
    c.tau.push_back(0.5 * (u(rng) + 1.0));
    c.rho.push_back(1.0 + 0.5 * u(rng));
    c.theta.push_back(kPi * (u(rng) + 1.0));
  }
  // Points outside the bounds and on the last cell: clamped lower index, extrapolated fraction.
  c.x[0] = -1.3;
  c.y[0] = 1.25;
  c.x[1] = 1.0;
  c.y[1] = -1.0;
  c.x[2] = 1.4;
  c.tau[3] = 0.999;  // wraps around in the time grid
  if (with_masks) {
    std::bernoulli_distribution keep(0.5);
    for (int s = 0; s < kDropoutSites * n; ++s) c.masks.push_back(keep(rng) ? 2.0 : 0.0);
  }
  return c;
}

double batchLoss(const Network<double>& net, const std::vector<double>& p, const GradCase& gc,
                 std::vector<double>* grad) {
  const int n = static_cast<int>(gc.x.size());
  Network<double>::Workspace ws;
  Network<double>::Batch b{gc.x.data(),
                           gc.y.data(),
                           n,
                           gc.tau.data(),
                           n,
                           nullptr,
                           gc.masks.empty() ? nullptr : gc.masks.data()};
  net.forward(p.data(), b, ws);
  const int D = net.outputDim();
  std::vector<double> d_out(static_cast<std::size_t>(D) * n);
  double loss = 0.0;
  for (int i = 0; i < n; ++i)
    loss += mixtureNll<double>(ws.out.col(i).data(), net.config().components, gc.rho[i],
                               gc.theta[i], grad ? d_out.data() + i * D : nullptr, 1.0 / n);
  if (grad) {
    grad->assign(p.size(), 0.0);
    net.backward(p.data(), b, ws, d_out.data(), grad->data());
  }
  return loss / n;
}

void checkNetworkGradient(const NetworkConfig& cfg, bool with_masks, std::uint64_t seed) {
  const Network<double> net(cfg);
  std::mt19937_64 rng(seed);
  std::vector<double> p(net.numParams());
  net.initialise(p.data(), rng);
  // Perturb the zero-initialised SIREN biases and LayerNorm parameters so their gradients matter.
  std::normal_distribution<double> noise(0.0, 0.1);
  for (auto& v : p) v += noise(rng);
  const GradCase gc = makeCase(rng, 9, with_masks);
  std::vector<double> g;
  batchLoss(net, p, gc, &g);
  const ParamLayout& L = net.layout();
  int checked_grid_nonzero = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double num = centralDiff([&] { return batchLoss(net, p, gc, nullptr); }, p[i]);
    expectClose(g[i], num,
                "param " + std::to_string(i) + " of " + std::to_string(p.size()) + " (seed " +
                    std::to_string(seed) + ")");
    if (i >= L.grid && i < L.grid + L.grid_size && g[i] != 0.0) ++checked_grid_nonzero;
  }
  EXPECT_GT(checked_grid_nonzero, 5);
}

TEST(NemoNetwork, MainModelGradientMatchesFiniteDifferences) {
  checkNetworkGradient(smallConfig(), false, 21);
}

TEST(NemoNetwork, EthUcyVariantGradientWithDropoutMasksAndLayerNorm) {
  NetworkConfig c = smallConfig();
  c.dropout = 0.5;
  c.layer_norm = true;
  checkNetworkGradient(c, true, 22);
  checkNetworkGradient(c, false, 23);
}

TEST(NemoNetwork, TimeGridAblationGradient) {
  NetworkConfig c = smallConfig();
  c.time_encoding = TimeEncoding::kGrid;
  checkNetworkGradient(c, false, 24);
}

TEST(NemoNetwork, FourierAblationGradient) {
  NetworkConfig c = smallConfig();
  c.time_encoding = TimeEncoding::kFourier;
  checkNetworkGradient(c, false, 25);
}

TEST(NemoNetwork, StaticFeatureModelGradient) {
  // time_encoding none (MoDGMMFeatureModel): [x̂, ŷ, f_s] → LayerNorm MLP → head; unit lookup,
  // whose x̂ < 0 half extrapolates (the case's points reach x̂ = −1.3).
  NetworkConfig c = smallConfig();
  c.time_encoding = TimeEncoding::kNone;
  c.layer_norm = true;
  c.dropout = 0.5;
  c.grid_index = GridIndex::kUnit;
  checkNetworkGradient(c, false, 27);
  // With masks a sample reaches the grid only if it survives both dropout sites (1 in 4); seed
  // 29 leaves some (seed 27 drops all nine).
  checkNetworkGradient(c, true, 29);
}

TEST(NemoNetwork, StaticNetworkIgnoresTime) {
  NetworkConfig c = smallConfig();
  c.time_encoding = TimeEncoding::kNone;
  const Network<double> net(c);
  EXPECT_EQ(net.layout().input_dim, 2 + c.grid_features);
  std::mt19937_64 rng(5);
  std::vector<double> p(net.numParams());
  net.initialise(p.data(), rng);
  const std::vector<double> xs = {-0.7, 0.1, 0.9}, ys = {0.4, -0.6, 0.0};
  std::vector<double> t1 = {0.0, 0.3, 0.9}, t2 = {0.5, 0.99, 0.01};
  Network<double>::Workspace a, b;
  net.forward(p.data(), {xs.data(), ys.data(), 3, t1.data(), 3, nullptr, nullptr}, a);
  net.forward(p.data(), {xs.data(), ys.data(), 3, t2.data(), 3, nullptr, nullptr}, b);
  EXPECT_EQ(a.out, b.out);
}

TEST(NemoNetwork, UnitGridIndexReadsXHatTimesWidthAndExtrapolatesBelowZero) {
  // grid_index unit (MoDGMMFeatureModel): u = x̂ (W − 1), v = ŷ (H − 1); for x̂ < 0 the lower
  // cell is clamped to 0 and the fraction is negative, so the first two columns extrapolate.
  NetworkConfig c = smallConfig();
  c.time_encoding = TimeEncoding::kNone;
  c.grid_index = GridIndex::kUnit;
  const Network<double> net(c);
  std::vector<double> p(net.numParams(), 0.0);
  const ParamLayout& L = net.layout();
  for (int j = 0; j < c.grid_height; ++j)
    for (int i = 0; i < c.grid_width; ++i) {
      p[L.grid + (j * c.grid_width + i) * c.grid_features + 0] = i;
      p[L.grid + (j * c.grid_width + i) * c.grid_features + 1] = j * j;  // not linear in v
    }
  const std::vector<double> xs = {-1.0, -0.2, 0.5, 1.0}, ys = {-1.0, -0.25, 0.5, 1.0};
  const std::vector<double> taus(xs.size(), 0.5);
  Network<double>::Workspace ws;
  net.forward(p.data(), {xs.data(), ys.data(), 4, taus.data(), 4, nullptr, nullptr}, ws);
  const int fs0 = L.input_dim - c.grid_features;
  EXPECT_EQ(fs0, 2);
  // H = 3: v = 2ŷ. Rows 0, 1, 4 (j²); lower row clamped to [0, 1].
  const double v_expected[] = {0 + (-2.0) * (1 - 0),  // v = −2: row 0 + (−2)·(row 1 − row 0)
                               0 + (-0.5) * (1 - 0),  // v = −0.5
                               1.0 * 1,               // v = 1: row 1 exactly
                               1 + 1.0 * (4 - 1)};    // v = 2: lower row 1, fraction 1
  for (std::size_t k = 0; k < xs.size(); ++k) {
    EXPECT_NEAR(ws.x0(fs0 + 0, k), xs[k] * (c.grid_width - 1), 1e-12) << k;
    EXPECT_NEAR(ws.x0(fs0 + 1, k), v_expected[k], 1e-12) << k;
  }
}

TEST(NemoNetwork, PublishedOmegaThirtyGradient) {
  // ω0 = 30 as published: derivatives are 30× steeper; checked on a few samples only.
  NetworkConfig c = smallConfig();
  c.siren_omega_first = 30.0;
  checkNetworkGradient(c, false, 26);
}

TEST(NemoNetwork, BilinearLookupIsExactAtCellCornersAndExtrapolatesOutside) {
  NetworkConfig c = smallConfig();
  const Network<double> net(c);
  std::vector<double> p(net.numParams(), 0.0);
  // Grid feature 0 = column index i, feature 1 = row index j: bilinear reproduces (u, v) exactly,
  // also beyond the clamped cells (the fraction is not clamped).
  const ParamLayout& L = net.layout();
  for (int j = 0; j < c.grid_height; ++j)
    for (int i = 0; i < c.grid_width; ++i) {
      p[L.grid + (j * c.grid_width + i) * c.grid_features + 0] = i;
      p[L.grid + (j * c.grid_width + i) * c.grid_features + 1] = j;
    }
  const std::vector<double> xs = {-1.0, -0.2, 1.0, 1.5, -1.7}, ys = {-1.0, 0.3, 1.0, -1.4, 2.0};
  const std::vector<double> taus(xs.size(), 0.5);
  Network<double>::Workspace ws;
  Network<double>::Batch b{
      xs.data(), ys.data(), static_cast<int>(xs.size()), taus.data(), static_cast<int>(xs.size()),
      nullptr,   nullptr};
  net.forward(p.data(), b, ws);
  const int fs0 = L.input_dim - c.grid_features;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    EXPECT_NEAR(ws.x0(fs0 + 0, k), (xs[k] + 1) / 2 * (c.grid_width - 1), 1e-12) << k;
    EXPECT_NEAR(ws.x0(fs0 + 1, k), (ys[k] + 1) / 2 * (c.grid_height - 1), 1e-12) << k;
  }
}

TEST(NemoNetwork, PublishedInitialisation) {
  const NetworkConfig c;  // the published main model
  const Network<double> net(c);
  std::mt19937_64 rng(42);
  std::vector<double> p(net.numParams());
  net.initialise(p.data(), rng);
  const ParamLayout& L = net.layout();
  EXPECT_EQ(L.grid_size, 64u * 64u * 32u);
  double mean = 0, sq = 0;
  for (std::size_t i = 0; i < L.grid_size; ++i)
    mean += p[L.grid + i], sq += p[L.grid + i] * p[L.grid + i];
  mean /= L.grid_size;
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(sq / L.grid_size, 1.0, 0.02);
  for (int i = 0; i < L.siren1.out; ++i) {
    EXPECT_LE(std::abs(p[L.siren1.w + i]), 1.0);
    EXPECT_EQ(p[L.siren1.b + i], 0.0);
  }
  double max2 = 0;
  for (int i = 0; i < L.siren2.out * L.siren2.in; ++i)
    max2 = std::max(max2, std::abs(p[L.siren2.w + i]));
  EXPECT_LE(max2, std::sqrt(6.0 / 128.0));
  EXPECT_GT(max2, 0.9 * std::sqrt(6.0 / 128.0));
  for (int j = 0; j < 3; ++j) {
    EXPECT_DOUBLE_EQ(p[L.head.b + 6 * j + 0], 0.0);
    EXPECT_DOUBLE_EQ(p[L.head.b + 6 * j + 1], static_cast<double>(0.1));
    EXPECT_DOUBLE_EQ(p[L.head.b + 6 * j + 3], -1.386);
    EXPECT_DOUBLE_EQ(p[L.head.b + 6 * j + 4], -1.386);
    EXPECT_DOUBLE_EQ(p[L.head.b + 6 * j + 5], 0.0);
  }
  double maxw = 0;
  for (int i = 0; i < L.sp1.out * L.sp1.in; ++i) maxw = std::max(maxw, std::abs(p[L.sp1.w + i]));
  EXPECT_LE(maxw, 1.0 / std::sqrt(34.0));
  EXPECT_EQ(L.sp1.in, 34);
  EXPECT_EQ(L.head.out, 18);
}

// The official time-grid and Fourier ablation models keep PyTorch's default head bias
// U(±1/√64); only the SIREN/FiLM model sets [0, 0.1, 0, -1.386, -1.386, 0].
TEST(NemoNetwork, AblationHeadsKeepTheDefaultBias) {
  for (const TimeEncoding enc : {TimeEncoding::kGrid, TimeEncoding::kFourier}) {
    NetworkConfig c;
    c.time_encoding = enc;
    const Network<double> net(c);
    std::mt19937_64 rng(42);
    std::vector<double> p(net.numParams());
    net.initialise(p.data(), rng);
    const ParamLayout& L = net.layout();
    const double bound = 1.0 / std::sqrt(static_cast<double>(L.head.in));
    EXPECT_EQ(L.head.in, 64);
    int at_published = 0;
    double max_abs = 0;
    for (int j = 0; j < L.head.out; ++j) {
      const double b = p[L.head.b + j];
      EXPECT_LE(std::abs(b), bound) << j;
      max_abs = std::max(max_abs, std::abs(b));
      if (b == -1.386 || b == 0.1) ++at_published;
    }
    EXPECT_EQ(at_published, 0);
    EXPECT_GT(max_abs, 0.5 * bound);  // drawn, not zero
  }
}

TEST(NemoNetwork, FloatForwardAgreesWithDouble) {
  const NetworkConfig c;
  const Network<double> nd(c);
  const Network<float> nf(c);
  std::mt19937_64 rng(5);
  std::vector<double> pd(nd.numParams());
  nd.initialise(pd.data(), rng);
  std::vector<float> pf(pd.begin(), pd.end());
  std::vector<double> x = {0.1, -0.5}, y = {0.7, -0.9}, t = {0.3, 0.8};
  std::vector<float> xf(x.begin(), x.end()), yf(y.begin(), y.end()), tf(t.begin(), t.end());
  Network<double>::Workspace wd;
  Network<float>::Workspace wf;
  nd.forward(pd.data(), {x.data(), y.data(), 2, t.data(), 2, nullptr, nullptr}, wd);
  nf.forward(pf.data(), {xf.data(), yf.data(), 2, tf.data(), 2, nullptr, nullptr}, wf);
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 18; ++k) EXPECT_NEAR(wd.out(k, i), wf.out(k, i), 1e-4);
}

TEST(NemoNetwork, SharedTimeColumnsEqualPerSampleTimes) {
  const NetworkConfig c = smallConfig();
  const Network<double> net(c);
  std::mt19937_64 rng(9);
  std::vector<double> p(net.numParams());
  net.initialise(p.data(), rng);
  const std::vector<double> x = {0.1, -0.4, 0.9, 0.2}, y = {0.0, 0.5, -0.3, 0.8};
  const std::vector<double> per = {0.2, 0.2, 0.7, 0.7}, uniq = {0.2, 0.7};
  const std::vector<int> idx = {0, 0, 1, 1};
  Network<double>::Workspace a, b;
  net.forward(p.data(), {x.data(), y.data(), 4, per.data(), 4, nullptr, nullptr}, a);
  net.forward(p.data(), {x.data(), y.data(), 4, uniq.data(), 2, idx.data(), nullptr}, b);
  EXPECT_LT((a.out - b.out).cwiseAbs().maxCoeff(), 1e-14);
}

}  // namespace
}  // namespace lhmp::nemo
