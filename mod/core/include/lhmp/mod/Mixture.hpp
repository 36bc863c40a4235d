#pragma once
// Semi-wrapped Gaussian mixtures over velocity v = (speed ρ [m/s], heading θ [rad])
// (docs/math.md, "Semi-wrapped normal mixtures").

#include <Eigen/Core>
#include <iosfwd>
#include <random>
#include <string>
#include <vector>

#include "lhmp/mod/Error.hpp"

namespace lhmp {

/// Velocity in the code's order: speed first, then heading.
struct Velocity {
  double speed_mps = 0.0;
  double heading_rad = 0.0;
};

/// One semi-wrapped normal component. Covariance is in (ρ, θ) order.
struct MixtureComponent {
  double weight = 0.0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();            ///< (μ_ρ [m/s], μ_θ [rad])
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();  ///< [[σ_ρ², ·], [·, σ_θ²]]
};

/// Numerical floors of the published evaluation (docs/math.md, "Semi-wrapped normal mixtures").
struct DensityFloors {
  static constexpr double kMinWeight = 1e-12;
  static constexpr double kMinVariance = 1e-12;
  static constexpr double kMaxCorrelation = 0.999;
  static constexpr double kMinDensity = 1e-12;
  /// −ln(kMinDensity): the NLL of one sample where the density is floored or the map has no answer.
  static constexpr double kMaxNll = 27.631021115928547;
};

/// log N_SW for one component and one winding-truncated evaluation, exactly as docs/math.md: the
/// angular residual is wrapped once into [−π, π], then k ∈ {−1, 0, 1} windings are added without
/// re-wrapping. Uses the floors σ² ≥ 1e−12 and |r| ≤ 0.999. Returns the log-density of the
/// semi-wrapped normal.
double semiWrappedLogPdf(const Eigen::Vector2d& mean, const Eigen::Matrix2d& covariance,
                         double speed_mps, double heading_rad);

/// A validated semi-wrapped Gaussian mixture: weights positive and summing to 1, covariances
/// symmetric positive definite, mean headings in [0, 2π), at least one component. A value type;
/// cheap to copy for small J. There is no default constructor: "no information" is
/// std::optional<Mixture>'s empty state, never an empty mixture.
class Mixture {
 public:
  /// Builds a mixture, normalising the weights and wrapping mean headings into [0, 2π).
  /// Throws InvalidArgument if there is no component, a weight is ≤ 0 or not finite, a mean is not
  /// finite, or a covariance is not symmetric positive definite.
  explicit Mixture(std::vector<MixtureComponent> components);

  const std::vector<MixtureComponent>& components() const { return components_; }
  std::size_t size() const { return components_.size(); }
  bool empty() const { return components_.empty(); }

  /// Mixture log-density at v as in docs/math.md: log-sum-exp over components j and windings k of
  /// log max(w_j, 1e−12) + log N. Not floored; see logPdfFloored().
  double logPdf(double speed_mps, double heading_rad) const;
  double logPdf(const Velocity& v) const { return logPdf(v.speed_mps, v.heading_rad); }

  /// The density itself, exp(logPdf) without the log-sum-exp: the terms whose exponent is below
  /// −60 (each under 1e−26) are left out without calling exp, so scoring a velocity under many
  /// mixtures (a pooled lookup) costs about one exp per component that is near it.
  double pdf(double speed_mps, double heading_rad) const;

  /// log max(p(v), 1e−12): the published evaluation's floored log-density.
  double logPdfFloored(double speed_mps, double heading_rad) const;

  /// Draws one velocity: component j with probability w_j, then (ρ, θ) from its bivariate normal,
  /// θ wrapped into [0, 2π). A negative speed is redrawn up to kMaxSpeedRedraws times, then set to
  /// 0.
  template <class Generator>
  Velocity sample(Generator& gen) const;

  /// Draws (ρ, θ) from component j alone, with sample()'s rule for negative speeds. sample() is
  /// one uniform number for the component, then this. Throws InvalidArgument if j >= size().
  template <class Generator>
  Velocity sampleFrom(std::size_t j, Generator& gen) const;

  /// Draws from the components' posterior given a velocity v: component j with probability
  /// responsibilities(v)[j], then sampleFrom(j); one uniform number, then sampleFrom's, as
  /// sample().
  template <class Generator>
  Velocity sampleGiven(double speed_mps, double heading_rad, Generator& gen) const;

  /// The posterior probabilities of the components given a velocity v, r_j = w_j N_j(v) / p(v)
  /// (each N_j summed over the windings of logPdf()), computed in logs so that they stay defined
  /// where every density underflows; they sum to 1. For a velocity that is not finite: the weights.
  std::vector<double> responsibilities(double speed_mps, double heading_rad) const;

  /// The index of the heaviest component (first on ties). Requires a non-empty mixture.
  std::size_t heaviest() const;

  /// True if both mixtures have the same components in the same order, within tol on every number
  /// (mean headings compared on the circle).
  bool isApprox(const Mixture& other, double tol = 1e-9) const;

  static constexpr int kMaxSpeedRedraws = 16;

 private:
  // Per-component constants of the density, computed once at construction.
  struct Cached {
    double log_norm = 0.0;  // log max(w, 1e-12) − log(2π σ_ρ σ_θ) − ½ log(1 − r²)
    double inv_sr = 1.0, inv_st = 1.0, r = 0.0, half_inv_1mr2 = 0.5;
    double l00 = 1.0, l10 = 0.0, l11 = 1.0;  // Cholesky factor of Σ for sampling
  };
  Velocity sampleComponent(std::size_t j, double z0, double z1) const;
  // t[0..2]: log w_j + log N_j at (speed, heading + 2πk) for the windings k = −1, 0, 1.
  void windingTerms(std::size_t j, double speed_mps, double heading_rad, double* t) const;
  // responsibilities() into r[0 .. size()).
  void fillResponsibilities(double speed_mps, double heading_rad, double* r) const;
  // The first j with u < p_0 + … + p_j (the last one if rounding leaves u above the sum).
  template <class Probability>
  std::size_t pick(double u, Probability p) const;
  std::vector<MixtureComponent> components_;
  std::vector<Cached> cache_;
};

std::ostream& operator<<(std::ostream& os, const Mixture& m);

template <class Probability>
std::size_t Mixture::pick(double u, Probability p) const {
  double acc = 0.0;
  for (std::size_t i = 0; i < components_.size(); ++i) {
    acc += p(i);
    if (u < acc) return i;
  }
  return components_.size() - 1;
}

template <class Generator>
Velocity Mixture::sample(Generator& gen) const {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double u = uni(gen);
  return sampleFrom(pick(u, [this](std::size_t i) { return components_[i].weight; }), gen);
}

template <class Generator>
Velocity Mixture::sampleGiven(double speed_mps, double heading_rad, Generator& gen) const {
  // On the stack for up to 64 components (a per-step call in the predictor allocates nothing).
  double small[64];
  std::vector<double> big;
  double* r = small;
  if (components_.size() > 64) {
    big.resize(components_.size());
    r = big.data();
  }
  fillResponsibilities(speed_mps, heading_rad, r);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double u = uni(gen);
  return sampleFrom(pick(u, [r](std::size_t i) { return r[i]; }), gen);
}

template <class Generator>
Velocity Mixture::sampleFrom(std::size_t j, Generator& gen) const {
  if (j >= components_.size())
    throw InvalidArgument("Mixture::sampleFrom: component " + std::to_string(j) + " of " +
                          std::to_string(components_.size()));
  std::normal_distribution<double> normal(0.0, 1.0);
  Velocity v;
  for (int attempt = 0; attempt <= kMaxSpeedRedraws; ++attempt) {
    const double z0 = normal(gen);
    const double z1 = normal(gen);
    v = sampleComponent(j, z0, z1);
    if (v.speed_mps >= 0.0) return v;
  }
  v.speed_mps = 0.0;
  return v;
}

}  // namespace lhmp
