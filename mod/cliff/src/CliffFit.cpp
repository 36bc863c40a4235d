#include "lhmp/cliff/CliffFit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <utility>

#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::cliff {
namespace {

constexpr double kLog2Pi = 1.8378770664093453;
constexpr double kMinStd = 1e-3;
// log of machine epsilon: densities below it count as 0 under zero_below_eps.
const double kLogEps = std::log(std::numeric_limits<double>::epsilon());
// Standard deviation of a heading uniform on the circle (2π/√12).
constexpr double kMaxHeadingStd = 1.8137993642342178;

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

// A weighted point of the binned mean-shift data.
struct WeightedPoint {
  double rho = 0.0, theta = 0.0, weight = 0.0;
};

// Bins points into cells of the given width; each bin becomes the weighted mean of its members
// (headings averaged as residuals about the first member, so a bin never straddles 0/2π wrongly).
std::vector<WeightedPoint> binPoints(const std::vector<WeightedPoint>& in, double w_rho,
                                     double w_theta, std::vector<int>* bin_of_input) {
  std::map<std::pair<long long, long long>, int> index;
  std::vector<WeightedPoint> out;
  std::vector<double> ref;
  if (bin_of_input) bin_of_input->assign(in.size(), 0);
  for (std::size_t i = 0; i < in.size(); ++i) {
    const auto key = std::make_pair(static_cast<long long>(std::floor(in[i].rho / w_rho)),
                                    static_cast<long long>(std::floor(in[i].theta / w_theta)));
    auto [it, inserted] = index.emplace(key, static_cast<int>(out.size()));
    if (inserted) {
      out.push_back({0.0, 0.0, 0.0});
      ref.push_back(in[i].theta);
    }
    const int b = it->second;
    WeightedPoint& p = out[b];
    p.rho += in[i].weight * in[i].rho;
    p.theta += in[i].weight * wrapToPi(in[i].theta - ref[b]);
    p.weight += in[i].weight;
    if (bin_of_input) (*bin_of_input)[i] = b;
  }
  for (std::size_t b = 0; b < out.size(); ++b) {
    out[b].rho /= out[b].weight;
    out[b].theta = wrapTo2Pi(ref[b] + out[b].theta / out[b].weight);
  }
  return out;
}

// wrapToPi(a − b) for a, b already in [0, 2π): one compare instead of an fmod.
inline double headingDiff(double a, double b) {
  double d = a - b;
  if (d >= kPi) d -= kTwoPi;
  if (d < -kPi) d += kTwoPi;
  return d;
}

double scaledDistance2(double dr, double dt, const Eigen::Vector2d& h) {
  const double a = dr / h(0), b = wrapToPi(dt) / h(1);
  return a * a + b * b;
}

// Neighbour grid over weighted (ρ, θ) points: cells one bandwidth wide (heading cells wrap around),
// points sorted by cell. forNear(mr, mt, visit) calls visit(p, q, δ) for every point within
// `cutoff` bandwidths of (mr, mt): q is the scaled squared distance, δ = headingDiff(p.θ, mt).
class NeighbourGrid {
 public:
  NeighbourGrid(const std::vector<WeightedPoint>& data, const Eigen::Vector2d& h, int cutoff)
      : h_(h), cutoff_(cutoff), cutoff2_(static_cast<double>(cutoff) * cutoff) {
    n_t_ = std::max(1, static_cast<int>(std::ceil(kTwoPi / h(1))));
    rho_min_ = data[0].rho;
    double rho_max = data[0].rho;
    for (const auto& p : data) {
      rho_min_ = std::min(rho_min_, p.rho);
      rho_max = std::max(rho_max, p.rho);
    }
    n_r_ = static_cast<int>(std::floor((rho_max - rho_min_) / h(0))) + 1;
    offsets_.assign(static_cast<std::size_t>(n_r_) * n_t_ + 1, 0);
    for (const auto& p : data) ++offsets_[cellOf(p) + 1];
    for (std::size_t c = 1; c < offsets_.size(); ++c) offsets_[c] += offsets_[c - 1];
    sorted_.resize(data.size());
    std::vector<int> fill(offsets_.begin(), offsets_.end() - 1);
    for (const auto& p : data) sorted_[fill[cellOf(p)]++] = p;
    all_t_ = n_t_ <= 2 * cutoff_ + 1;
    inv_r_ = 1.0 / h(0);
    inv_t_ = 1.0 / h(1);
  }

  template <class Visit>
  void forNear(double mr, double mt, Visit&& visit) const {
    const int cr = static_cast<int>(std::floor((mr - rho_min_) / h_(0)));
    const int ct = cellT(mt);
    const int r0 = std::max(0, cr - cutoff_), r1 = std::min(n_r_ - 1, cr + cutoff_);
    const int t_lo = all_t_ ? 0 : ct - cutoff_, t_hi = all_t_ ? n_t_ - 1 : ct + cutoff_;
    for (int ir = r0; ir <= r1; ++ir)
      for (int itc = t_lo; itc <= t_hi; ++itc) {
        const int tc = ((itc % n_t_) + n_t_) % n_t_;
        const std::size_t cell = static_cast<std::size_t>(ir) * n_t_ + tc;
        for (int q = offsets_[cell]; q < offsets_[cell + 1]; ++q) {
          const WeightedPoint& p = sorted_[q];
          const double a = (p.rho - mr) * inv_r_;
          const double d = headingDiff(p.theta, mt);
          const double b = d * inv_t_;
          const double qq = a * a + b * b;
          if (qq <= cutoff2_) visit(p, qq, d);
        }
      }
  }

 private:
  int cellT(double theta) const {
    return std::clamp(static_cast<int>(std::floor(theta / h_(1))), 0, n_t_ - 1);
  }
  int cellR(double rho) const {
    return std::clamp(static_cast<int>(std::floor((rho - rho_min_) / h_(0))), 0, n_r_ - 1);
  }
  std::size_t cellOf(const WeightedPoint& p) const {
    return static_cast<std::size_t>(cellR(p.rho)) * n_t_ + cellT(p.theta);
  }

  Eigen::Vector2d h_;
  int cutoff_;
  double cutoff2_;
  int n_t_ = 1, n_r_ = 1;
  double rho_min_ = 0.0;
  bool all_t_ = false;
  double inv_r_ = 1.0, inv_t_ = 1.0;
  std::vector<int> offsets_;
  std::vector<WeightedPoint> sorted_;
};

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

Eigen::Vector2d silvermanBandwidth(const std::vector<VelocityPoint>& points) {
  const double n = static_cast<double>(points.size());
  if (points.empty()) throw InvalidArgument("silvermanBandwidth: needs at least one point");
  double mean = 0.0, c = 0.0, s = 0.0;
  for (const auto& p : points) {
    mean += p(0);
    c += std::cos(p(1));
    s += std::sin(p(1));
  }
  mean /= n;
  double var = 0.0;
  for (const auto& p : points) var += (p(0) - mean) * (p(0) - mean);
  var = points.size() > 1 ? var / (n - 1.0) : 0.0;
  const double s_rho = std::max(std::sqrt(var), kMinStd);
  const double resultant = std::sqrt(c * c + s * s) / n;
  double s_theta =
      resultant > 0.0 ? std::sqrt(std::max(0.0, -2.0 * std::log(resultant))) : kMaxHeadingStd;
  s_theta = std::clamp(s_theta, kMinStd, kMaxHeadingStd);
  // (4 s⁵ / 3n)^{1/5} = s (4 / 3n)^{1/5}
  const double factor = std::pow(4.0 / (3.0 * n), 0.2);
  return {s_rho * factor, s_theta * factor};
}

Eigen::Vector2d originSpreadBandwidth(const std::vector<VelocityPoint>& points) {
  if (points.empty()) throw InvalidArgument("originSpreadBandwidth: needs at least one point");
  const double n = static_cast<double>(points.size());
  double s = 1.0;
  if (points.size() > 1) {
    std::vector<double> d(points.size());
    double mean = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double a = std::abs(wrapToPi(points[i](1)));
      d[i] = std::sqrt(a * a + points[i](0) * points[i](0));
      mean += d[i];
    }
    mean /= n;
    double var = 0.0;
    for (const double v : d) var += (v - mean) * (v - mean);
    s = std::sqrt(var / (n - 1.0));
  }
  double h = std::pow(4.0 * std::pow(s, 5) / (3.0 * n), 0.2);
  if (h < std::numeric_limits<double>::epsilon()) h += 1e-10;
  return {h, h};
}

Eigen::Vector2d fitBandwidth(const std::vector<VelocityPoint>& points, const CliffFitOptions& o) {
  return o.bandwidth == BandwidthRule::kOriginSpread ? originSpreadBandwidth(points)
                                                     : silvermanBandwidth(points);
}

namespace {

// √(circdiff² + Δρ²): the joint distance of the absolute merge and the nearest-centre assignment.
double jointDistance(double r1, double t1, double r2, double t2) {
  const double a = wrapToPi(t1 - t2), b = r1 - r2;
  return std::sqrt(a * a + b * b);
}

// ModeMerge::kAbsolute (docs/classical.md): every distinct point is a seed; each moves to the
// kernel-weighted mean (circular mean of the headings) until it moves less than the tolerance;
// converged points are ranked by the number of points within one bandwidth and deduplicated within
// one bandwidth; centres are rounded to 3 decimals; each point joins its nearest centre (joint
// distance); centres within group_distance merge (later into earlier); small clusters go.
std::vector<MeanShiftCluster> meanShiftAbsolute(const std::vector<VelocityPoint>& points,
                                                const Eigen::Vector2d& h,
                                                const CliffFitOptions& o) {
  const std::size_t n = points.size();
  // Distinct points with multiplicities (the kernel sums are the same).
  std::map<std::pair<double, double>, int> index;
  std::vector<WeightedPoint> data;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = wrapTo2Pi(points[i](1));
    auto [it, inserted] =
        index.emplace(std::make_pair(points[i](0), t), static_cast<int>(data.size()));
    if (inserted) data.push_back({points[i](0), t, 0.0});
    data[it->second].weight += 1.0;
  }
  // Neighbour grid of cells one bandwidth wide; the kernel is cut at 5 bandwidths (weight
  // e^{−12.5} ≈ 4e−6 of the centre's).
  const NeighbourGrid grid(data, h, 5);
  auto forNear = [&](double mr, double mt, auto&& visit) {
    grid.forNear(mr, mt, [&](const WeightedPoint& p, double qq, double) { visit(p, qq); });
  };
  struct Mode {
    double rho, theta;
    double count;  // points within one bandwidth (strictly)
  };
  std::vector<Mode> conv;  // converged modes, one per seed that ran to the end
  std::vector<int> mode_of(data.size(), -1);
  constexpr double kSnap2 = 0.05 * 0.05;  // a path this close to a converged mode ends in it
  for (std::size_t s = 0; s < data.size(); ++s) {
    double mr = data[s].rho, mt = data[s].theta;
    int snapped = -1;
    for (int it = 0; it < o.mean_shift_max_iterations; ++it) {
      double sw = 0.0, sr = 0.0, sc = 0.0, ss = 0.0;
      forNear(mr, mt, [&](const WeightedPoint& p, double qq) {
        const double w = p.weight * std::exp(-0.5 * qq);
        sw += w;
        sr += w * p.rho;
        sc += w * std::cos(p.theta);
        ss += w * std::sin(p.theta);
      });
      if (!(sw > 0.0)) break;
      const double nr = sr / sw, nt = wrapTo2Pi(std::atan2(ss, sc));
      const double moved = jointDistance(nr, nt, mr, mt);
      mr = nr;
      mt = nt;
      if (moved < o.mean_shift_tolerance) break;
      for (std::size_t c = 0; c < conv.size(); ++c)
        if (scaledDistance2(mr - conv[c].rho, mt - conv[c].theta, h) < kSnap2) {
          snapped = static_cast<int>(c);
          break;
        }
      if (snapped >= 0) break;
    }
    if (snapped >= 0) {
      mode_of[s] = snapped;
      continue;
    }
    double count = 0.0;
    forNear(mr, mt, [&](const WeightedPoint& p, double qq) {
      if (qq < 1.0) count += p.weight;
    });
    mode_of[s] = static_cast<int>(conv.size());
    conv.push_back({mr, mt, count});
  }
  // Rank by neighbour count (then by (ρ, θ), both descending); drop modes within one bandwidth of
  // a stronger one; round to 3 decimals.
  std::vector<int> order(conv.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (conv[a].count != conv[b].count) return conv[a].count > conv[b].count;
    if (conv[a].rho != conv[b].rho) return conv[a].rho > conv[b].rho;
    return conv[a].theta > conv[b].theta;
  });
  std::vector<Mode> centres;
  for (const int i : order) {
    bool near = false;
    for (const auto& c : centres)
      if (scaledDistance2(conv[i].rho - c.rho, conv[i].theta - c.theta, h) < 1.0) {
        near = true;
        break;
      }
    if (!near) centres.push_back(conv[i]);
  }
  for (auto& c : centres) {
    c.rho = std::nearbyint(c.rho * 1000.0) / 1000.0;
    c.theta = std::nearbyint(c.theta * 1000.0) / 1000.0;
  }
  // Nearest centre (first on ties), then merges.
  std::vector<int> label(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < centres.size(); ++c) {
      const double d =
          jointDistance(points[i](0), wrapTo2Pi(points[i](1)), centres[c].rho, centres[c].theta);
      if (d < best) {
        best = d;
        label[i] = static_cast<int>(c);
      }
    }
  }
  for (std::size_t i = 0; i < centres.size(); ++i)
    for (std::size_t j = i + 1; j < centres.size(); ++j)
      if (jointDistance(centres[i].rho, centres[i].theta, centres[j].rho, centres[j].theta) <
          o.group_distance)
        for (auto& l : label)
          if (l == static_cast<int>(j)) l = static_cast<int>(i);
  std::vector<MeanShiftCluster> all(centres.size());
  for (std::size_t c = 0; c < centres.size(); ++c) all[c].mode = {centres[c].rho, centres[c].theta};
  for (std::size_t i = 0; i < n; ++i) all[label[i]].members.push_back(static_cast<int>(i));
  std::vector<MeanShiftCluster> clusters;
  for (auto& c : all)
    if (static_cast<int>(c.members.size()) >= o.min_cluster_size) clusters.push_back(std::move(c));
  return clusters;
}

}  // namespace

std::vector<MeanShiftCluster> meanShift(const std::vector<VelocityPoint>& points,
                                        const Eigen::Vector2d& h, const CliffFitOptions& o) {
  std::vector<MeanShiftCluster> clusters;
  if (points.empty()) return clusters;
  if (o.mode_merge == ModeMerge::kAbsolute) return meanShiftAbsolute(points, h, o);
  std::vector<WeightedPoint> raw(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    raw[i] = {points[i](0), wrapTo2Pi(points[i](1)), 1.0};
  // Kernel data: fine bins (or the raw points). Seeds: bins one bandwidth wide; every point
  // belongs to the basin of its seed bin.
  std::vector<WeightedPoint> data =
      o.bin_fraction > 0.0 ? binPoints(raw, o.bin_fraction * h(0), o.bin_fraction * h(1), nullptr)
                           : raw;
  std::vector<int> seed_of_point;
  const std::vector<WeightedPoint> seeds =
      binPoints(raw, o.seed_bin_width * h(0), o.seed_bin_width * h(1), &seed_of_point);

  // Neighbour grid over the kernel data, cells one bandwidth wide (heading cells wrap around).
  // The Gaussian kernel is truncated at 3 bandwidths (weight e^{−4.5} ≈ 1 %) so each step
  // only visits the 7² surrounding cells.
  const NeighbourGrid grid(data, h, 3);
  struct Mode {
    double rho, theta, density;
  };
  std::vector<Mode> modes;
  modes.reserve(seeds.size());
  // Σ K(x_i − m) over the kernel data, with Σ K ρ_i and Σ K δ_i for the mean-shift step.
  auto kernelSums = [&](double mr, double mt, double& sr, double& sd) {
    double sw = 0.0;
    sr = sd = 0.0;
    grid.forNear(mr, mt, [&](const WeightedPoint& p, double qq, double d) {
      const double w = p.weight * std::exp(-0.5 * qq);
      sw += w;
      sr += w * p.rho;
      sd += w * d;
    });
    return sw;
  };
  // Seeds run in a fixed order. A seed whose path comes within kSnap bandwidths of a mode already
  // converged would end in it (the mode-merge distance is larger): it stops and takes that mode,
  // which skips the slow linear tail of mean-shift convergence for most seeds.
  constexpr double kSnap2 = 0.2 * 0.2;
  std::vector<int> converged;  // indices into modes of seeds that ran to convergence
  for (const auto& seed : seeds) {
    double mr = seed.rho, mt = seed.theta, density = 0.0;
    int snapped = -1;
    for (int it = 0; it < o.mean_shift_max_iterations; ++it) {
      double sr = 0.0, sd = 0.0;
      const double sw = kernelSums(mr, mt, sr, sd);
      density = sw;
      if (!(sw > 0.0)) break;
      const double nr = sr / sw;
      const double step_t = sd / sw;
      const double step_r = nr - mr;
      mr = nr;
      mt = wrapTo2Pi(mt + step_t);
      if (std::abs(step_r) < o.mean_shift_tolerance && std::abs(step_t) < o.mean_shift_tolerance)
        break;
      if (o.mode_merge_distance * o.mode_merge_distance > 4.0 * kSnap2)
        for (const int c : converged)
          if (scaledDistance2(mr - modes[c].rho, mt - modes[c].theta, h) < kSnap2) {
            snapped = c;
            break;
          }
      if (snapped >= 0) break;
    }
    if (snapped >= 0) {
      modes.push_back(modes[snapped]);
    } else {
      converged.push_back(static_cast<int>(modes.size()));
      modes.push_back({mr, mt, density});
    }
  }
  // Two modes belong to one cluster unless the kernel density dips below valley_ratio × the
  // weaker mode's density somewhere on the segment between them (heading along the short way).
  auto sameHill = [&](const Mode& weak, const Mode& strong) {
    if (o.mode_valley_ratio <= 0.0) return false;
    constexpr int kSteps = 16;
    const double dr = strong.rho - weak.rho, dt = wrapToPi(strong.theta - weak.theta);
    for (int k = 1; k < kSteps; ++k) {
      const double f = static_cast<double>(k) / kSteps;
      double sr, sd;
      const double dens = kernelSums(weak.rho + f * dr, wrapTo2Pi(weak.theta + f * dt), sr, sd);
      if (dens < o.mode_valley_ratio * weak.density) return false;
    }
    return true;
  };
  // Merge: strongest modes first (stable order for ties); a mode within the merge distance of one
  // already kept joins it.
  std::vector<int> order(modes.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return modes[a].density > modes[b].density; });
  const double merge2 = o.mode_merge_distance * o.mode_merge_distance;
  std::vector<Mode> kept;
  std::vector<int> cluster_of_seed(modes.size(), -1);
  for (const int i : order) {
    int joined = -1;
    for (std::size_t k = 0; k < kept.size(); ++k)
      if (scaledDistance2(modes[i].rho - kept[k].rho, modes[i].theta - kept[k].theta, h) <=
              merge2 ||
          sameHill(modes[i], kept[k])) {
        joined = static_cast<int>(k);
        break;
      }
    if (joined < 0) {
      joined = static_cast<int>(kept.size());
      kept.push_back(modes[i]);
    }
    cluster_of_seed[i] = joined;
  }
  std::vector<MeanShiftCluster> all(kept.size());
  for (std::size_t j = 0; j < kept.size(); ++j) all[j].mode = {kept[j].rho, kept[j].theta};
  for (std::size_t i = 0; i < points.size(); ++i)
    all[cluster_of_seed[seed_of_point[i]]].members.push_back(static_cast<int>(i));
  for (auto& c : all)
    if (static_cast<int>(c.members.size()) >= o.min_cluster_size) clusters.push_back(std::move(c));
  return clusters;
}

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
