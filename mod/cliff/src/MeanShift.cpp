#include "lhmp/cliff/CliffFit.hpp"

// The first stage of the CLiFF-map fit (CliffFit.hpp): the kernel bandwidth and mean shift over
// (speed, heading) points, with binned data and a neighbour grid; CliffFit.cpp refines the modes
// by EM.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "CliffFitDetail.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::cliff {
namespace {

using detail::headingDiff;

constexpr double kMinStd = 1e-3;
// Standard deviation of a heading uniform on the circle (2π/√12).
constexpr double kMaxHeadingStd = 1.8137993642342178;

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

}  // namespace lhmp::cliff
