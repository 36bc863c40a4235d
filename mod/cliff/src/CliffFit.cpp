#include "lhmp/cliff/CliffFit.hpp"

// The CLiFF-map fit of one location (CliffFit.hpp): its options, EM refinement of the mean-shift
// modes (MeanShift.cpp), the whole fit and the E-step statistics of the online map.

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <utility>

#include "CliffFitDetail.hpp"
#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::cliff {
namespace {

using detail::headingDiff;

constexpr double kLog2Pi = 1.8378770664093453;
// log of machine epsilon: densities below it count as 0 under zero_below_eps.
const double kLogEps = std::log(std::numeric_limits<double>::epsilon());

// A component's density constants with the evaluation floors (σ² ≥ 1e−12, |r| ≤ 0.999).
struct Evaluator {
  double log_base = 0.0;  // log w − log(2π σ_ρ σ_θ) − ½ log(1 − r²)
  double mean_speed = 0.0, mean_heading = 0.0;
  double inv_sr = 1.0, inv_st = 1.0, r = 0.0, half_inv = 0.5;

  explicit Evaluator(const MixtureComponent& c) {
    const double sr = std::sqrt(std::max(c.covariance(0, 0), DensityFloors::kMinVariance));
    const double st = std::sqrt(std::max(c.covariance(1, 1), DensityFloors::kMinVariance));
    r = std::clamp(c.covariance(0, 1) / (sr * st), -DensityFloors::kMaxCorrelation,
                   DensityFloors::kMaxCorrelation);
    const double one_m_r2 = 1.0 - r * r;
    half_inv = 0.5 / one_m_r2;
    inv_sr = 1.0 / sr;
    inv_st = 1.0 / st;
    mean_speed = c.mean(0);
    mean_heading = c.mean(1);
    log_base = std::log(std::max(c.weight, DensityFloors::kMinWeight)) - kLog2Pi -
               std::log(sr * st) - 0.5 * std::log(one_m_r2);
  }
  // log(w N) at speed ρ and angular residual δ (already unwrapped for one winding).
  double logTerm(double rho, double delta) const {
    const double nr = (rho - mean_speed) * inv_sr;
    const double nt = delta * inv_st;
    return log_base - half_inv * (nr * nr - 2.0 * r * nr * nt + nt * nt);
  }
};

double conditionNumber(const Eigen::Matrix2d& c) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(c, Eigen::EigenvaluesOnly);
  const double lo = es.eigenvalues()(0), hi = es.eigenvalues()(1);
  if (!(lo > 0.0)) return std::numeric_limits<double>::infinity();
  return hi / lo;
}

bool keepComponent(const MixtureComponent& c, const CliffFitOptions& o) {
  if (!(c.weight > 0.0) || !c.mean.allFinite() || !c.covariance.allFinite()) return false;
  if (c.covariance(0, 0) < o.min_variance || c.covariance(1, 1) < o.min_variance) return false;
  return conditionNumber(c.covariance) <= o.max_condition;
}

void renormalise(std::vector<MixtureComponent>& comps) {
  double total = 0.0;
  for (const auto& c : comps) total += c.weight;
  if (total > 0.0)
    for (auto& c : comps) c.weight /= total;
}

}  // namespace

const io::Fields<CliffFitOptions>& CliffFitOptions::fields() {
  using O = CliffFitOptions;
  static const auto f =
      io::Fields<O>("cliff")
          .choice("bandwidth", &O::bandwidth,
                  "silverman: per-dimension Silverman; origin_spread: one isotropic bandwidth "
                  "from the spread of the distances to (0, 0)",
                  io::Choices<BandwidthRule>{{"silverman", BandwidthRule::kSilverman},
                                             {"origin_spread", BandwidthRule::kOriginSpread}})
          .field("min_cluster_size", &O::min_cluster_size,
                 "mean-shift clusters with fewer points are dropped", Rule::atLeast(1))
          .field("min_variance", &O::min_variance,
                 "components with a variance below this are removed", Rule::nonNegative())
          .field("max_condition", &O::max_condition,
                 "components whose covariance condition number exceeds this are removed",
                 Rule::greaterThan(1).orInfinite())
          .group(io::Fields<O>("mean_shift")
                     .choice("mode_merge", &O::mode_merge,
                             "valley: seed bins, merge_distance and valley_ratio; absolute: every "
                             "point a seed, centres within group_distance merge",
                             io::Choices<ModeMerge>{{"valley", ModeMerge::kValley},
                                                    {"absolute", ModeMerge::kAbsolute}})
                     .field("group_distance", &O::group_distance,
                            "absolute: centres closer than this joint distance merge [m/s, rad]",
                            Rule::nonNegative())
                     .field("tolerance", &O::mean_shift_tolerance,
                            "stop when a mode moves less than this", Rule::positive())
                     .field("max_iterations", &O::mean_shift_max_iterations, "per seed",
                            Rule::atLeast(1))
                     .field("merge_distance", &O::mode_merge_distance,
                            "modes closer than this (bandwidth units) are merged",
                            Rule::nonNegative())
                     .field("valley_ratio", &O::mode_valley_ratio,
                            "a weaker mode without a valley below this fraction joins (0: off)",
                            Rule::closed(0, 1))
                     .field("bin_fraction", &O::bin_fraction,
                            "data bins of this fraction of the bandwidth (0: no binning)",
                            Rule::closed(0, 1))
                     .field("seed_bin_width", &O::seed_bin_width, "seed bins [bandwidths]",
                            Rule::openClosed(0, 10)))
          .group(
              io::Fields<O>("em")
                  .field("tolerance", &O::em_tolerance,
                         "stop when the log-likelihood (see stop) changes less than this",
                         Rule::positive())
                  .field("max_iterations", &O::em_max_iterations, "EM iterations", Rule::atLeast(1))
                  .choice("stop", &O::em_stop,
                          "mean: the change of the mean log-likelihood; sum: of the sum",
                          io::Choices<EmStop>{{"mean", EmStop::kMean}, {"sum", EmStop::kSum}})
                  .choice("init", &O::em_init,
                          "cluster: cluster mean and covariance; mode_decade: mean-shift centre "
                          "and diag(10^(floor(log10 var) - 1))",
                          io::Choices<EmInit>{{"cluster", EmInit::kCluster},
                                              {"mode_decade", EmInit::kModeDecade}})
                  .choice(
                      "data", &O::em_data,
                      "all: every point; clustered: the points of the kept clusters",
                      io::Choices<EmData>{{"all", EmData::kAll}, {"clustered", EmData::kClustered}})
                  .field("zero_below_eps", &O::zero_below_eps,
                         "densities below machine epsilon count as 0 in the E-step"));
  return f;
}

void CliffFitOptions::validate() const { fields().check(*this); }

std::vector<MixtureComponent> emRefine(const std::vector<VelocityPoint>& input,
                                       std::vector<MixtureComponent> comps,
                                       const CliffFitOptions& o) {
  // The E-step's fast residual needs headings in [0, 2π): wrap a copy only if some are not.
  std::vector<VelocityPoint> wrapped;
  const bool need_wrap = std::any_of(input.begin(), input.end(), [](const VelocityPoint& p) {
    return !(p(1) >= 0.0 && p(1) < kTwoPi);
  });
  if (need_wrap) {
    wrapped = input;
    for (auto& p : wrapped) p(1) = wrapTo2Pi(p(1));
  }
  const std::vector<VelocityPoint>& points = need_wrap ? wrapped : input;
  const std::size_t n = points.size();
  if (n == 0) return {};
  for (auto& c : comps) c.mean(1) = wrapTo2Pi(c.mean(1));
  // The decade start is meant to be small (it may lie below min_variance): only the M-steps'
  // components are checked then.
  comps.erase(std::remove_if(comps.begin(), comps.end(),
                             [&](const MixtureComponent& c) {
                               if (o.em_init == EmInit::kModeDecade)
                                 return !(c.weight > 0.0) || !c.mean.allFinite() ||
                                        !c.covariance.allFinite();
                               return !keepComponent(c, o);
                             }),
              comps.end());
  renormalise(comps);
  double prev_ll = -std::numeric_limits<double>::infinity();
  std::vector<double> terms;
  for (int iter = 0; iter < o.em_max_iterations && !comps.empty(); ++iter) {
    const std::size_t J = comps.size();
    std::vector<Evaluator> ev;
    ev.reserve(J);
    for (const auto& c : comps) ev.emplace_back(c);
    // Accumulators per component: N, Σrρ, Σrδ, Σrρ², Σrρδ, Σrδ² (δ about the current mean).
    std::vector<double> acc(6 * J, 0.0);
    terms.assign(3 * J, 0.0);
    std::vector<double> deltas(3 * J);
    double ll = 0.0;
    for (const auto& p : points) {
      double m = -std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < J; ++j) {
        const double d0 = headingDiff(p(1), ev[j].mean_heading);
        for (int k = 0; k < 3; ++k) {
          const double d = d0 + kTwoPi * (k - 1);
          deltas[3 * j + k] = d;
          terms[3 * j + k] = ev[j].logTerm(p(0), d);
          m = std::max(m, terms[3 * j + k]);
        }
      }
      double s = 0.0;
      for (auto& t : terms) {
        t = std::exp(t - m);
        s += t;
      }
      ll += m + std::log(s);
      if (o.zero_below_eps) {
        s = 0.0;
        for (std::size_t q = 0; q < terms.size(); ++q) {
          if (std::log(terms[q]) + m < kLogEps) terms[q] = 0.0;
          s += terms[q];
        }
        if (!(s > 0.0)) continue;
      }
      const double inv_s = 1.0 / s;
      for (std::size_t j = 0; j < J; ++j)
        for (int k = 0; k < 3; ++k) {
          const double r = terms[3 * j + k] * inv_s;
          if (r == 0.0) continue;
          const double d = deltas[3 * j + k];
          double* a = &acc[6 * j];
          a[0] += r;
          a[1] += r * p(0);
          a[2] += r * d;
          a[3] += r * p(0) * p(0);
          a[4] += r * p(0) * d;
          a[5] += r * d * d;
        }
    }
    if (o.em_stop == EmStop::kMean) ll /= static_cast<double>(n);
    // M-step.
    for (std::size_t j = 0; j < J; ++j) {
      const double* a = &acc[6 * j];
      auto& c = comps[j];
      if (!(a[0] > 0.0)) {
        c.weight = 0.0;
        continue;
      }
      const double mr = a[1] / a[0], dt = a[2] / a[0];
      c.weight = a[0] / static_cast<double>(n);
      c.mean(0) = mr;
      c.mean(1) = wrapTo2Pi(c.mean(1) + dt);
      c.covariance(0, 0) = a[3] / a[0] - mr * mr;
      c.covariance(0, 1) = c.covariance(1, 0) = a[4] / a[0] - mr * dt;
      c.covariance(1, 1) = a[5] / a[0] - dt * dt;
    }
    comps.erase(std::remove_if(comps.begin(), comps.end(),
                               [&](const MixtureComponent& c) { return !keepComponent(c, o); }),
                comps.end());
    renormalise(comps);
    if (std::abs(ll - prev_ll) < o.em_tolerance && comps.size() == J) break;
    prev_ll = ll;
  }
  return comps;
}

std::vector<MixtureComponent> fitCliffMixture(const std::vector<VelocityPoint>& points,
                                              const CliffFitOptions& o) {
  if (points.empty()) return {};
  const Eigen::Vector2d h = fitBandwidth(points, o);
  const auto clusters = meanShift(points, h, o);
  if (clusters.empty()) return {};
  std::size_t total = 0;
  for (const auto& c : clusters) total += c.members.size();
  std::vector<MixtureComponent> init;
  std::vector<VelocityPoint> clustered;
  init.reserve(clusters.size());
  const bool sample_cov = o.em_init == EmInit::kModeDecade;  // n − 1 and −2 ln R̄, as online-mod
  for (const auto& cl : clusters) {
    const double m = static_cast<double>(cl.members.size());
    double mr = 0.0, cs = 0.0, sn = 0.0;
    for (const int i : cl.members) {
      mr += points[i](0);
      cs += std::cos(points[i](1));
      sn += std::sin(points[i](1));
    }
    mr /= m;
    const double mt = (cs == 0.0 && sn == 0.0) ? cl.mode(1) : wrapTo2Pi(std::atan2(sn, cs));
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const int i : cl.members) {
      const Eigen::Vector2d d(points[i](0) - mr, wrapToPi(points[i](1) - mt));
      cov += d * d.transpose();
    }
    MixtureComponent c;
    c.weight = m / static_cast<double>(total);
    if (!sample_cov) {
      cov /= m;
      c.mean << mr, mt;
      c.covariance = cov;
    } else {
      // Circular variance −2 ln R̄, the others over n − 1. A cluster whose covariance is not
      // positive definite or has a variance below 1e−10 is dropped (its points leave EM's data
      // too); the others keep their weights (EM normalises).
      const double rbar = std::sqrt(cs * cs + sn * sn) / m;
      cov /= (m - 1.0);
      cov(1, 1) = std::max(0.0, -2.0 * std::log(rbar));
      if (cov(0, 0) < 1e-10 || cov(1, 1) < 1e-10) continue;
      if (Eigen::LLT<Eigen::Matrix2d>(cov).info() != Eigen::Success) continue;
      c.mean = cl.mode;
      c.covariance.setZero();
      for (int d = 0; d < 2; ++d)
        c.covariance(d, d) = std::pow(10.0, std::floor(std::log10(cov(d, d))) - 1.0);
    }
    init.push_back(c);
    if (o.em_data == EmData::kClustered)
      for (const int i : cl.members) clustered.push_back(points[i]);
  }
  if (init.empty()) return {};
  return emRefine(o.em_data == EmData::kClustered ? clustered : points, std::move(init), o);
}

std::vector<SufficientStats> eStepStatistics(const std::vector<VelocityPoint>& points,
                                             const std::vector<MixtureComponent>& comps,
                                             double* density_sum, bool zero_below_eps) {
  const std::size_t J = comps.size();
  std::vector<SufficientStats> out(J);
  if (density_sum) *density_sum = 0.0;
  if (points.empty() || J == 0) return out;
  std::vector<Evaluator> ev;
  ev.reserve(J);
  for (const auto& c : comps) ev.emplace_back(c);
  std::vector<double> terms(3 * J), deltas(3 * J);
  double dens = 0.0;
  for (const auto& p : points) {
    double m = -std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < J; ++j) {
      const double d0 = wrapToPi(p(1) - ev[j].mean_heading);
      for (int k = 0; k < 3; ++k) {
        const double d = d0 + kTwoPi * (k - 1);
        deltas[3 * j + k] = d;
        terms[3 * j + k] = ev[j].logTerm(p(0), d);
        m = std::max(m, terms[3 * j + k]);
      }
    }
    double s = 0.0;
    for (auto& t : terms) {
      t = std::exp(t - m);
      if (zero_below_eps && std::log(t) + m < kLogEps) t = 0.0;
      s += t;
    }
    dens += std::exp(m) * s;
    if (!(s > 0.0) || !std::isfinite(m)) continue;
    for (std::size_t j = 0; j < J; ++j)
      for (int k = 0; k < 3; ++k) {
        const double r = terms[3 * j + k] / s;
        if (r == 0.0) continue;
        const Eigen::Vector2d x(p(0), comps[j].mean(1) + deltas[3 * j + k]);
        out[j].n += r;
        out[j].s += r * x;
        out[j].t += r * x * x.transpose();
      }
  }
  const double inv_n = 1.0 / static_cast<double>(points.size());
  for (auto& st : out) {
    st.n *= inv_n;
    st.s *= inv_n;
    st.t *= inv_n;
  }
  if (density_sum) *density_sum = dens;
  return out;
}

}  // namespace lhmp::cliff
