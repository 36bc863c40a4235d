// Golden densities of the semi-wrapped mixture (docs/math.md); normalisation by quadrature,
// sampling against the density, validation and printing.

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/MapOfDynamics.hpp"
#include "lhmp/mod/Mixture.hpp"

namespace lhmp {
namespace {

// Golden values: the formula of docs/math.md evaluated independently (Python, double precision,
// windings −1, 0, 1 after one wrap of the residual); absolute tolerance for double round-off.
constexpr double kGoldenTol = 1e-12;

MixtureComponent comp(double w, double mr, double mt, double srr, double stt, double r) {
  MixtureComponent c;
  c.weight = w;
  c.mean << mr, mt;
  const double off = r * std::sqrt(srr * stt);
  c.covariance << srr, off, off, stt;
  return c;
}

TEST(Mixture, SingleUncorrelatedComponentAtItsMeanMatchesClosedForm) {
  const Mixture m({comp(1.0, 1.0, 0.0, 0.25, 0.04, 0.0)});
  // At the mean: 1 / (2π σρ σθ) = 1 / (2π · 0.5 · 0.2); the other windings add e^(−493).
  EXPECT_NEAR(m.logPdf(1.0, 0.0), -std::log(kTwoPi * 0.5 * 0.2), kGoldenTol);
  EXPECT_NEAR(m.logPdf(1.0, kTwoPi - 1e-9), -std::log(kTwoPi * 0.5 * 0.2), 1e-9);
}

// Weights are relative: two equal weights of 1e308 (their sum overflows) are 0.5 each, as two of 1
// (every weight became 0 and the density the floor).
TEST(Mixture, HugeFiniteWeightsNormaliseLikeSmallOnes) {
  const Mixture big(
      {comp(1e308, 1.0, 0.0, 0.25, 0.04, 0.0), comp(1e308, 1.0, 0.0, 0.25, 0.04, 0.0)});
  const Mixture one({comp(1.0, 1.0, 0.0, 0.25, 0.04, 0.0)});
  EXPECT_DOUBLE_EQ(big.components()[0].weight, 0.5);
  EXPECT_NEAR(big.logPdf(1.0, 0.0), one.logPdf(1.0, 0.0), 1e-12);
}

TEST(Mixture, CorrelatedWideComponentSumsThreeWindings) {
  const Mixture m({comp(1.0, 1.0, 0.1, 0.25, 1.0, 0.5)});
  EXPECT_NEAR(m.logPdf(1.2, 0.3), -1.08088884961608, kGoldenTol);
}

TEST(Mixture, PdfIsTheDensityOfTheGoldenValues) {
  // The same golden values as logPdf, without the log: three windings, and mass across 0 / 2π.
  const Mixture wide({comp(1.0, 1.0, 0.1, 0.25, 1.0, 0.5)});
  EXPECT_NEAR(wide.pdf(1.2, 0.3), std::exp(-1.08088884961608), 1e-12);
  const Mixture two({comp(0.6, 1.0, 6.2, 0.1, 0.09, 0.0), comp(0.4, 1.5, 0.2, 0.2, 0.16, -0.3)});
  EXPECT_NEAR(two.pdf(1.0, 0.05), std::exp(0.061517231726541), 1e-12);
  EXPECT_NEAR(two.pdf(1.0, kTwoPi - 1e-9), std::exp(0.0995810073083964), 1e-9);
  // Far from every component (log-density about −2000) the skipped terms leave exactly 0.
  ASSERT_LT(two.logPdf(10.0, 3.0), -60.0);
  EXPECT_EQ(two.pdf(10.0, 3.0), 0.0);
}

TEST(Mixture, MassStraddlingZeroAndTwoPi) {
  const Mixture m({comp(0.6, 1.0, 6.2, 0.1, 0.09, 0.0), comp(0.4, 1.5, 0.2, 0.2, 0.16, -0.3)});
  EXPECT_NEAR(m.logPdf(1.0, 0.05), 0.061517231726541, kGoldenTol);
  EXPECT_NEAR(m.logPdf(1.0, kTwoPi - 1e-9), 0.0995810073083964, 1e-9);
  // A heading given as −0.05 rad or 2π + 0.05 is the same direction as 0.05.
  EXPECT_NEAR(m.logPdf(1.0, 0.05 - kTwoPi), m.logPdf(1.0, 0.05), 1e-12);
  EXPECT_NEAR(m.logPdf(1.0, 0.05 + kTwoPi), m.logPdf(1.0, 0.05), 1e-12);
}

TEST(Mixture, HeadingAtPiAndResidualOfExactlyMinusPi) {
  EXPECT_NEAR(Mixture({comp(1.0, 1.0, 0.0, 0.3, 4.0, 0.2)}).logPdf(0.8, kPi), -2.56288194830366,
              kGoldenTol);
  EXPECT_NEAR(Mixture({comp(1.0, 1.0, kPi, 0.3, 2.0, 0.0)}).logPdf(0.0, 0.0), -5.02338483956777,
              kGoldenTol);
}

TEST(Mixture, FreeFunctionAgreesWithMixtureOfOne) {
  const auto c = comp(1.0, 0.7, 3.0, 0.2, 0.5, 0.3);
  const Mixture m({c});
  for (double th : {0.0, 1e-5, kPi, kTwoPi - 1e-9, 10.0})
    EXPECT_NEAR(semiWrappedLogPdf(c.mean, c.covariance, 0.9, th), m.logPdf(0.9, th), 1e-12) << th;
}

TEST(Mixture, FloorCapsNllAt27631) {
  const Mixture m({comp(1.0, 1.0, 0.0, 0.01, 0.01, 0.0)});
  EXPECT_LT(m.logPdf(50.0, kPi), -1000.0);
  EXPECT_DOUBLE_EQ(m.logPdfFloored(50.0, kPi), -DensityFloors::kMaxNll);
  EXPECT_NEAR(DensityFloors::kMaxNll, -std::log(1e-12), 1e-12);
}

TEST(Mixture, DensityIntegratesToOneByQuadrature) {
  const Mixture m({comp(0.5, 1.2, 0.3, 0.09, 0.25, 0.4), comp(0.3, 0.6, 6.0, 0.04, 0.36, -0.5),
                   comp(0.2, 1.5, kPi, 0.2, 0.8, 0.0)});
  // Midpoint rule over ρ ∈ [−4, 6] (the density lives on ρ ∈ ℝ), θ ∈ [0, 2π).
  const int nr = 800, nt = 800;
  const double r0 = -4.0, r1 = 6.0;
  const double dr = (r1 - r0) / nr, dt = kTwoPi / nt;
  double sum = 0.0;
  for (int i = 0; i < nr; ++i)
    for (int j = 0; j < nt; ++j) sum += std::exp(m.logPdf(r0 + (i + 0.5) * dr, (j + 0.5) * dt));
  EXPECT_NEAR(sum * dr * dt, 1.0, 1e-4);
}

TEST(Mixture, WeightsAreNormalisedAndHeadingsWrapped) {
  const Mixture m({comp(2.0, 1.0, -0.5, 0.1, 0.1, 0.0), comp(6.0, 1.0, 7.0, 0.1, 0.1, 0.0)});
  EXPECT_DOUBLE_EQ(m.components()[0].weight, 0.25);
  EXPECT_DOUBLE_EQ(m.components()[1].weight, 0.75);
  EXPECT_NEAR(m.components()[0].mean(1), kTwoPi - 0.5, 1e-12);
  EXPECT_NEAR(m.components()[1].mean(1), 7.0 - kTwoPi, 1e-12);
  EXPECT_EQ(m.heaviest(), 1u);
}

TEST(Mixture, RejectsInvalidComponents) {
  EXPECT_THROW(Mixture(std::vector<MixtureComponent>{}), InvalidArgument);
  EXPECT_THROW(Mixture({comp(0.0, 1, 0, 0.1, 0.1, 0)}), InvalidArgument);
  EXPECT_THROW(Mixture({comp(-1.0, 1, 0, 0.1, 0.1, 0)}), InvalidArgument);
  EXPECT_THROW(Mixture({comp(NAN, 1, 0, 0.1, 0.1, 0)}), InvalidArgument);
  EXPECT_THROW(Mixture({comp(1.0, 1, 0, -0.1, 0.1, 0)}), InvalidArgument);
  auto c = comp(1.0, 1, 0, 0.1, 0.1, 0);
  c.covariance(0, 1) = 0.2;  // |r| > 1: not positive definite, and asymmetric
  EXPECT_THROW(Mixture({c}), InvalidArgument);
  c.covariance(1, 0) = 0.2;
  EXPECT_THROW(Mixture({c}), InvalidArgument);
}

TEST(Mixture, SamplesMatchTheDensity) {
  const Mixture m({comp(0.7, 1.2, 0.2, 0.04, 0.09, 0.3), comp(0.3, 0.8, 6.1, 0.02, 0.16, -0.2)});
  Rng rng(1234);
  // Compare the histogram over a 12×12 grid of (ρ, θ) with the density integrated per cell.
  const int n = 200000, bins = 12;
  const double r0 = 0.0, r1 = 2.0;
  std::vector<double> hist(bins * bins, 0.0);
  int outside = 0;
  for (int i = 0; i < n; ++i) {
    const Velocity v = m.sample(rng);
    ASSERT_GE(v.heading_rad, 0.0);
    ASSERT_LT(v.heading_rad, kTwoPi);
    ASSERT_GE(v.speed_mps, 0.0);
    const int bi = static_cast<int>((v.speed_mps - r0) / (r1 - r0) * bins);
    const int bj = static_cast<int>(v.heading_rad / kTwoPi * bins);
    if (bi < 0 || bi >= bins) {
      ++outside;
      continue;
    }
    hist[bi * bins + bj] += 1.0 / n;
  }
  double max_err = 0.0;
  for (int i = 0; i < bins; ++i)
    for (int j = 0; j < bins; ++j) {
      double p = 0.0;
      const int sub = 10;
      const double dr = (r1 - r0) / bins / sub, dt = kTwoPi / bins / sub;
      for (int a = 0; a < sub; ++a)
        for (int b = 0; b < sub; ++b)
          p += std::exp(m.logPdf(r0 + i * (r1 - r0) / bins + (a + 0.5) * dr,
                                 j * kTwoPi / bins + (b + 0.5) * dt)) *
               dr * dt;
      max_err = std::max(max_err, std::abs(p - hist[i * bins + j]));
    }
  // Binomial standard error per cell is at most sqrt(0.25 / n) ≈ 0.0011; allow ~4 of them.
  EXPECT_LT(max_err, 0.0045) << "seed 1234";
  EXPECT_LT(outside, n / 100);
}

TEST(Mixture, NegativeSpeedsAreRedrawnThenClampedToZero) {
  // Mean speed far below zero: every draw is negative, so after the redraws the speed is 0.
  const Mixture m({comp(1.0, -5.0, 1.0, 0.01, 0.01, 0.0)});
  Rng rng(7);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(m.sample(rng).speed_mps, 0.0);
}

TEST(Mixture, SamplingIsDeterministicForASeed) {
  const Mixture m({comp(0.5, 1.0, 1.0, 0.1, 0.1, 0.0), comp(0.5, 2.0, 4.0, 0.1, 0.1, 0.0)});
  Rng a(99), b(99);
  for (int i = 0; i < 50; ++i) {
    const auto va = m.sample(a), vb = m.sample(b);
    EXPECT_EQ(va.speed_mps, vb.speed_mps);
    EXPECT_EQ(va.heading_rad, vb.heading_rad);
  }
}

TEST(Mixture, ResponsibilitiesAreTheComponentPosteriorsByHand) {
  // r_j = w_j N_j(v) / Σ_i w_i N_i(v), with N_j from the free function (its three windings).
  const MixtureComponent a = comp(0.3, 1.0, 0.2, 0.04, 0.09, 0.3);
  const MixtureComponent b = comp(0.7, 1.4, 6.0, 0.09, 0.25, -0.2);  // straddles 0 / 2π
  const Mixture m({a, b});
  for (const auto& [rho, th] : {std::pair{1.1, 0.1}, {1.3, 6.2}, {0.2, 3.0}}) {
    const double la = std::log(0.3) + semiWrappedLogPdf(a.mean, a.covariance, rho, th);
    const double lb = std::log(0.7) + semiWrappedLogPdf(b.mean, b.covariance, rho, th);
    const double ra = 1.0 / (1.0 + std::exp(lb - la));
    const auto r = m.responsibilities(rho, th);
    ASSERT_EQ(r.size(), 2u);
    EXPECT_NEAR(r[0], ra, 1e-12) << rho << " " << th;
    EXPECT_NEAR(r[0] + r[1], 1.0, 1e-15);
  }
  // Equidistant from two mirror-image components with the same covariance: r = the weights.
  const Mixture sym(
      {comp(0.25, 1.0, 0.5, 0.01, 0.04, 0.0), comp(0.75, 1.0, kTwoPi - 0.5, 0.01, 0.04, 0.0)});
  const auto rs = sym.responsibilities(1.0, 0.0);
  EXPECT_NEAR(rs[0], 0.25, 1e-12);
  EXPECT_NEAR(rs[1], 0.75, 1e-12);
  // Far from two tight components and equidistant from them, where each density is about
  // exp(−1000) and underflows to 0 in double: computed in logs, still the posterior (the weights).
  const Mixture tight(
      {comp(0.4, 1.0, 0.0, 0.01, 0.001125, 0.0), comp(0.6, 1.0, 3.0, 0.01, 0.001125, 0.0)});
  ASSERT_EQ(std::exp(tight.logPdf(1.0, 1.5)), 0.0);
  const auto rf = tight.responsibilities(1.0, 1.5);
  EXPECT_NEAR(rf[0], 0.4, 1e-9);
  EXPECT_NEAR(rf[1], 0.6, 1e-9);
  // A velocity that is not a number: the weights.
  const auto rn = tight.responsibilities(std::nan(""), 1.5);
  EXPECT_NEAR(rn[0], 0.4, 1e-15);
  EXPECT_NEAR(rn[1], 0.6, 1e-15);
}

TEST(Mixture, SampleFromDrawsOneComponentAndSampleIsAUniformThenThat) {
  const Mixture m({comp(0.5, 1.0, 1.0, 0.01, 0.01, 0.0), comp(0.5, 2.0, 4.0, 0.04, 0.01, 0.0)});
  Rng rng(5);
  double sr = 0.0, st = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const auto v = m.sampleFrom(1, rng);
    sr += v.speed_mps;
    st += v.heading_rad;
  }
  EXPECT_NEAR(sr / n, 2.0, 4 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(st / n, 4.0, 4 * 0.1 / std::sqrt(n));
  // sample() = one uniform number for the component, then sampleFrom(j) on the same stream.
  Rng a(11), b(11);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    const auto va = m.sample(a);
    const std::size_t j = uni(b) < 0.5 ? 0 : 1;
    const auto vb = m.sampleFrom(j, b);
    EXPECT_EQ(va.speed_mps, vb.speed_mps);
    EXPECT_EQ(va.heading_rad, vb.heading_rad);
  }
  EXPECT_THROW(m.sampleFrom(2, rng), InvalidArgument);
  // sampleGiven() draws j from the responsibilities instead. Midway between two mirror-image
  // components they are the weights, so it draws what sample() draws; at one component's mean
  // (the other 1 rad = 10 σ_θ away) it always draws that one.
  const Mixture sym(
      {comp(0.3, 1.0, 0.5, 0.01, 0.01, 0.0), comp(0.7, 1.0, kTwoPi - 0.5, 0.01, 0.01, 0.0)});
  Rng c(12), d(12);
  for (int i = 0; i < 50; ++i) {
    const auto vc = sym.sample(c), vd = sym.sampleGiven(1.0, 0.0, d);
    EXPECT_EQ(vc.speed_mps, vd.speed_mps);
    EXPECT_EQ(vc.heading_rad, vd.heading_rad);
  }
  for (int i = 0; i < 200; ++i) EXPECT_NEAR(sym.sampleGiven(1.0, 0.5, c).heading_rad, 0.5, 0.6);
  // More components than sampleGiven's stack buffer (an ensemble of ten five-component maps has
  // 50, the largest allowed far more): 70 headings 2π/70 apart, σ_θ = 0.005.
  std::vector<MixtureComponent> many;
  for (int j = 0; j < 70; ++j) many.push_back(comp(1.0, 1.0, j * kTwoPi / 70, 0.01, 2.5e-5, 0.0));
  const Mixture wide(many);
  const double h33 = 33 * kTwoPi / 70;
  const auto r = wide.responsibilities(1.0, h33);
  EXPECT_NEAR(r[33], 1.0, 1e-12);
  for (int i = 0; i < 200; ++i) EXPECT_NEAR(wide.sampleGiven(1.0, h33, c).heading_rad, h33, 0.03);
}

TEST(Mixture, ApproxComparisonAndPrinting) {
  const Mixture a({comp(1.0, 1.0, 1e-12, 0.1, 0.1, 0.0)});
  const Mixture b({comp(1.0, 1.0, kTwoPi - 1e-12, 0.1, 0.1, 0.0)});
  EXPECT_TRUE(a.isApprox(b, 1e-9));  // headings compared on the circle
  const Mixture c({comp(1.0, 1.1, 0.0, 0.1, 0.1, 0.0)});
  EXPECT_FALSE(a.isApprox(c, 1e-3));
  std::ostringstream s;
  s << a;
  EXPECT_NE(s.str().find("1 components"), std::string::npos);
}

TEST(Angles, WrapEdgeCases) {
  EXPECT_DOUBLE_EQ(wrapTo2Pi(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrapTo2Pi(1e-5), 1e-5);
  EXPECT_DOUBLE_EQ(wrapTo2Pi(kPi), kPi);
  EXPECT_LT(wrapTo2Pi(kTwoPi - 1e-9), kTwoPi);
  EXPECT_DOUBLE_EQ(wrapTo2Pi(kTwoPi), 0.0);
  EXPECT_NEAR(wrapTo2Pi(10.0), 10.0 - kTwoPi, 1e-15);
  EXPECT_NEAR(wrapTo2Pi(-1e-5), kTwoPi - 1e-5, 1e-15);
  EXPECT_GE(wrapTo2Pi(-1e-20), 0.0);
  EXPECT_LT(wrapTo2Pi(-1e-20), kTwoPi);
  EXPECT_NEAR(wrapToPi(kPi + 0.1), -kPi + 0.1, 1e-15);
  EXPECT_NEAR(wrapToPi(-kPi - 0.1), kPi - 0.1, 1e-15);
}

}  // namespace
}  // namespace lhmp
