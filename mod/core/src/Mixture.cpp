#include "lhmp/mod/Mixture.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp {
namespace {

constexpr double kLog2Pi = 1.8378770664093453;  // log(2π)

struct Standardised {
  double sr, st, r;
};

Standardised standardise(const Eigen::Matrix2d& cov) {
  const double sr = std::sqrt(std::max(cov(0, 0), DensityFloors::kMinVariance));
  const double st = std::sqrt(std::max(cov(1, 1), DensityFloors::kMinVariance));
  double r = cov(0, 1) / (sr * st);
  r = std::clamp(r, -DensityFloors::kMaxCorrelation, DensityFloors::kMaxCorrelation);
  return {sr, st, r};
}

double logSumExp(const double* v, int n) {
  double m = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) m = std::max(m, v[i]);
  if (!std::isfinite(m)) return m;
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += std::exp(v[i] - m);
  return m + std::log(s);
}

}  // namespace

double semiWrappedLogPdf(const Eigen::Vector2d& mean, const Eigen::Matrix2d& covariance,
                         double speed_mps, double heading_rad) {
  const Standardised s = standardise(covariance);
  const double one_m_r2 = 1.0 - s.r * s.r;
  const double nr = (speed_mps - mean(0)) / s.sr;
  const double d0 = wrapToPi(heading_rad - mean(1));
  const double base = -kLog2Pi - std::log(s.sr * s.st) - 0.5 * std::log(one_m_r2);
  double terms[3];
  for (int k = -1; k <= 1; ++k) {
    const double nt = (d0 + kTwoPi * k) / s.st;
    terms[k + 1] = -0.5 * (nr * nr - 2.0 * s.r * nr * nt + nt * nt) / one_m_r2 + base;
  }
  return logSumExp(terms, 3);
}

Mixture::Mixture(std::vector<MixtureComponent> components) : components_(std::move(components)) {
  if (components_.empty()) throw InvalidArgument("Mixture: needs at least one component");
  double total = 0.0;
  for (std::size_t j = 0; j < components_.size(); ++j) {
    auto& c = components_[j];
    const std::string where = "Mixture component " + std::to_string(j) + ": ";
    if (!std::isfinite(c.weight) || c.weight <= 0.0)
      throw InvalidArgument(where + "weight = " + std::to_string(c.weight) +
                            "; must be finite and > 0");
    if (!c.mean.allFinite()) throw InvalidArgument(where + "mean must be finite");
    if (!c.covariance.allFinite()) throw InvalidArgument(where + "covariance must be finite");
    const double asym = std::abs(c.covariance(0, 1) - c.covariance(1, 0));
    const double scale =
        std::max({std::abs(c.covariance(0, 0)), std::abs(c.covariance(1, 1)), 1e-300});
    if (asym > 1e-9 * scale) throw InvalidArgument(where + "covariance must be symmetric");
    const double off = 0.5 * (c.covariance(0, 1) + c.covariance(1, 0));
    c.covariance(0, 1) = c.covariance(1, 0) = off;
    Eigen::LLT<Eigen::Matrix2d> llt(c.covariance);
    if (llt.info() != Eigen::Success || c.covariance(0, 0) <= 0.0 || c.covariance(1, 1) <= 0.0 ||
        c.covariance.determinant() <= 0.0)
      throw InvalidArgument(where + "covariance must be positive definite");
    c.mean(1) = wrapTo2Pi(c.mean(1));
  }
  for (const auto& c : components_) total += c.weight;
  // Finite weights near 1e308 overflow the sum (every weight became 0): then relative to the
  // largest one (the usual sum is kept bit for bit otherwise).
  double largest = 1.0;
  if (!std::isfinite(total)) {
    largest = 0.0;
    for (const auto& c : components_) largest = std::max(largest, c.weight);
    total = 0.0;
    for (const auto& c : components_) total += c.weight / largest;
  }
  cache_.resize(components_.size());
  for (std::size_t j = 0; j < components_.size(); ++j) {
    auto& c = components_[j];
    c.weight = largest == 1.0 ? c.weight / total : c.weight / largest / total;
    const Standardised s = standardise(c.covariance);
    Cached& k = cache_[j];
    k.inv_sr = 1.0 / s.sr;
    k.inv_st = 1.0 / s.st;
    k.r = s.r;
    const double one_m_r2 = 1.0 - s.r * s.r;
    k.half_inv_1mr2 = 0.5 / one_m_r2;
    k.log_norm = std::log(std::max(c.weight, DensityFloors::kMinWeight)) - kLog2Pi -
                 std::log(s.sr * s.st) - 0.5 * std::log(one_m_r2);
    const Eigen::Matrix2d l = Eigen::LLT<Eigen::Matrix2d>(c.covariance).matrixL();
    k.l00 = l(0, 0);
    k.l10 = l(1, 0);
    k.l11 = l(1, 1);
  }
}

inline void Mixture::windingTerms(std::size_t j, double speed_mps, double heading_rad,
                                  double* t) const {
  const Cached& k = cache_[j];
  const double nr = (speed_mps - components_[j].mean(0)) * k.inv_sr;
  const double d0 = wrapToPi(heading_rad - components_[j].mean(1));
  for (int w = -1; w <= 1; ++w) {
    const double nt = (d0 + kTwoPi * w) * k.inv_st;
    t[w + 1] = k.log_norm - (nr * nr - 2.0 * k.r * nr * nt + nt * nt) * k.half_inv_1mr2;
  }
}

double Mixture::logPdf(double speed_mps, double heading_rad) const {
  if (components_.empty()) return -std::numeric_limits<double>::infinity();
  // Small fixed buffer for typical J; fall back to a running log-sum-exp for larger mixtures.
  double m = -std::numeric_limits<double>::infinity();
  double terms_small[3 * 8];
  std::vector<double> terms_big;
  double* terms = terms_small;
  const std::size_t n = 3 * components_.size();
  if (n > 3 * 8) {
    terms_big.resize(n);
    terms = terms_big.data();
  }
  for (std::size_t j = 0; j < components_.size(); ++j) {
    double* t = terms + 3 * j;
    windingTerms(j, speed_mps, heading_rad, t);
    m = std::max({m, t[0], t[1], t[2]});
  }
  if (!std::isfinite(m)) return m;
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) s += std::exp(terms[i] - m);
  return m + std::log(s);
}

double Mixture::pdf(double speed_mps, double heading_rad) const {
  constexpr double kSkip = -60.0;
  double s = 0.0;
  for (std::size_t j = 0; j < components_.size(); ++j) {
    double t[3];
    windingTerms(j, speed_mps, heading_rad, t);
    for (double v : t)
      if (v > kSkip) s += std::exp(v);
  }
  return s;
}

std::vector<double> Mixture::responsibilities(double speed_mps, double heading_rad) const {
  std::vector<double> r(components_.size());
  fillResponsibilities(speed_mps, heading_rad, r.data());
  return r;
}

void Mixture::fillResponsibilities(double speed_mps, double heading_rad, double* r) const {
  double m = -std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < components_.size(); ++j) {
    // log Σ_w exp(t_w) over the three windings, as logPdf() sums them.
    double t[3];
    windingTerms(j, speed_mps, heading_rad, t);
    const double tm = std::max({-std::numeric_limits<double>::infinity(), t[0], t[1], t[2]});
    r[j] = std::isfinite(tm)
               ? tm + std::log(std::exp(t[0] - tm) + std::exp(t[1] - tm) + std::exp(t[2] - tm))
               : tm;
    m = std::max(m, r[j]);
  }
  const std::size_t n = components_.size();
  double sum = 0.0;
  if (std::isfinite(m))
    for (std::size_t j = 0; j < n; ++j) sum += (r[j] = std::exp(r[j] - m));
  if (!(sum > 0.0) || !std::isfinite(sum)) {
    for (std::size_t j = 0; j < n; ++j) r[j] = components_[j].weight;
    return;
  }
  for (std::size_t j = 0; j < n; ++j) r[j] /= sum;
}

double Mixture::logPdfFloored(double speed_mps, double heading_rad) const {
  const double lp = logPdf(speed_mps, heading_rad);
  const double floor = -DensityFloors::kMaxNll;
  return (std::isnan(lp) || lp < floor) ? floor : lp;
}

Velocity Mixture::sampleComponent(std::size_t j, double z0, double z1) const {
  const Cached& k = cache_[j];
  const auto& mu = components_[j].mean;
  Velocity v;
  v.speed_mps = mu(0) + k.l00 * z0;
  v.heading_rad = wrapTo2Pi(mu(1) + k.l10 * z0 + k.l11 * z1);
  return v;
}

std::size_t Mixture::heaviest() const {
  std::size_t best = 0;
  for (std::size_t j = 1; j < components_.size(); ++j)
    if (components_[j].weight > components_[best].weight) best = j;
  return best;
}

bool Mixture::isApprox(const Mixture& other, double tol) const {
  if (size() != other.size()) return false;
  for (std::size_t j = 0; j < size(); ++j) {
    const auto& a = components_[j];
    const auto& b = other.components_[j];
    if (std::abs(a.weight - b.weight) > tol) return false;
    if (std::abs(a.mean(0) - b.mean(0)) > tol) return false;
    if (std::abs(wrapToPi(a.mean(1) - b.mean(1))) > tol) return false;
    if (((a.covariance - b.covariance).array().abs() > tol).any()) return false;
  }
  return true;
}

std::ostream& operator<<(std::ostream& os, const Mixture& m) {
  std::ostringstream s;
  s << std::setprecision(6);
  s << "Mixture{" << m.size() << " components";
  for (const auto& c : m.components()) {
    s << "; w=" << c.weight << " mu=(" << c.mean(0) << " m/s, " << c.mean(1) << " rad) cov=["
      << c.covariance(0, 0) << ", " << c.covariance(0, 1) << "; " << c.covariance(1, 0) << ", "
      << c.covariance(1, 1) << "]";
  }
  s << "}";
  return os << s.str();
}

}  // namespace lhmp
