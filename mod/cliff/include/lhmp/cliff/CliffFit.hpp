#pragma once
// Fitting one CLiFF-map location: mean shift on circular-linear velocity data finds the number of
// components and their starting points, then EM with windings k ∈ {−1, 0, 1} refines a
// semi-wrapped Gaussian mixture (Kucner et al., RA-L 2017; docs/classical.md).

#include <Eigen/Core>
#include <vector>

#include "lhmp/mod/Mixture.hpp"

namespace lhmp::io {
template <class S>
class Fields;
}

namespace lhmp::cliff {

/// One velocity observation in the code's order (speed ρ [m/s], heading θ [rad] in [0, 2π)).
using VelocityPoint = Eigen::Vector2d;

/// How the mean-shift kernel bandwidth is chosen (`cliff.bandwidth`).
enum class BandwidthRule {
  kSilverman,     ///< per-dimension Silverman bandwidth (silvermanBandwidth; ours)
  kOriginSpread,  ///< one isotropic bandwidth from the spread of the distances to (0, 0)
};
/// How mean-shift modes become clusters (`cliff.mean_shift.mode_merge`).
enum class ModeMerge {
  kValley,    ///< seeds per bin, merge within merge_distance bandwidths or without a valley (ours)
  kAbsolute,  ///< every point a seed; modes within one bandwidth dedup, centres within
              ///< group_distance (absolute) merge, every point joins the nearest centre
};
/// How EM starts from the clusters (`cliff.em.init`).
enum class EmInit {
  kCluster,     ///< the cluster's circular-linear sample mean and covariance (ours)
  kModeDecade,  ///< the mean-shift centre and diag(10^(floor(log10 var) - 1))
};
/// Which points EM runs on (`cliff.em.data`).
enum class EmData {
  kAll,        ///< every point of the location (ours)
  kClustered,  ///< only the points of the clusters kept by mean shift
};
/// EM's stopping rule (`cliff.em.stop`): the change of the mean or of the summed log-likelihood.
enum class EmStop { kMean, kSum };

/// Options of the per-location fit. Defaults are the NeMo paper's / the authors' reference values.
struct CliffFitOptions {
  BandwidthRule bandwidth = BandwidthRule::kSilverman;
  ModeMerge mode_merge = ModeMerge::kValley;
  /// kAbsolute: centres closer than this joint distance √(Δρ² + Δθ²) [m/s, rad] merge.
  double group_distance = 1.0;
  EmInit em_init = EmInit::kCluster;
  EmData em_data = EmData::kAll;
  EmStop em_stop = EmStop::kMean;
  /// Component densities w·N below machine epsilon count as 0 in the E-step (a point far from
  /// every component then takes no responsibility), in EM and in the online statistics.
  bool zero_below_eps = false;
  int min_cluster_size = 5;             ///< mean-shift clusters with fewer points are dropped
  double mean_shift_tolerance = 1e-5;   ///< stop when a mode moves less than this (ρ and θ units)
  int mean_shift_max_iterations = 100;  ///< per seed
  /// Modes closer than this (Euclidean distance in bandwidth units, heading wrapped) are merged.
  double mode_merge_distance = 1.0;
  /// A weaker mode also joins a stronger one when the kernel density on the segment between them
  /// never falls below this fraction of the weaker mode's density (no valley: a bump on the
  /// flank of one hill, which the small Silverman bandwidth produces in the tails). 0 disables.
  double mode_valley_ratio = 0.5;
  /// The mean-shift data are binned into cells of this fraction of the bandwidth per dimension
  /// (each bin a weighted point at its members' mean); seeds are the means of cells one bandwidth
  /// wide. Keeps mean shift near-linear in n. 0 disables binning of the data (seeds stay binned).
  double bin_fraction = 0.125;
  /// Width of the seed bins in bandwidths: mean shift starts once per bin, from its members' mean,
  /// and every point joins the cluster its bin's seed reaches.
  double seed_bin_width = 2.0;
  double em_tolerance = 1e-5;   ///< stop when the mean log-likelihood changes less than this
  int em_max_iterations = 100;  ///< EM iterations
  double min_variance = 1e-4;   ///< components with σ_ρ² or σ_θ² below this are removed
  double max_condition = 1e10;  ///< components whose covariance condition number exceeds it too
  /// Throws InvalidArgument "cliff.key = value; rule".
  void validate() const;
  /// Its keys under `cliff:` (min_cluster_size, ..., mean_shift:, em:), docs and rules.
  static const io::Fields<CliffFitOptions>& fields();
};

/// Per-dimension Silverman bandwidth h = (4 s⁵ / 3n)^{1/5} with s the standard deviation (speed:
/// sample standard deviation; heading: circular standard deviation √(−2 ln R̄), capped at π/√3,
/// the standard deviation of a uniform heading). s is floored at 1e−3 so identical values still
/// give a usable kernel. Requires n ≥ 1.
Eigen::Vector2d silvermanBandwidth(const std::vector<VelocityPoint>& points);

/// One isotropic bandwidth h = (4 s⁵ / 3n)^{1/5} (both entries equal) with s the sample standard
/// deviation (n − 1) of each point's joint distance to the origin √(circdiff(θ, 0)² + ρ²);
/// s = 1 for n ≤ 1, and h < machine epsilon gets 1e−10 added. Requires n ≥ 1.
Eigen::Vector2d originSpreadBandwidth(const std::vector<VelocityPoint>& points);

/// The bandwidth `options.bandwidth` selects.
Eigen::Vector2d fitBandwidth(const std::vector<VelocityPoint>& points,
                             const CliffFitOptions& options);

/// One mean-shift cluster: its mode and the indices of its member points.
struct MeanShiftCluster {
  VelocityPoint mode = VelocityPoint::Zero();
  std::vector<int> members;
};

/// Mean shift with a Gaussian kernel of the given per-dimension bandwidth on (ρ, θ), heading
/// differences wrapped into [−π, π), started from the means of bandwidth-sized bins of the data.
/// Modes are merged (mode_merge_distance, mode_valley_ratio); each point joins the cluster its
/// bin's seed converged to; clusters smaller than min_cluster_size are dropped. Clusters come
/// ordered by decreasing kernel density at the mode. Deterministic.
std::vector<MeanShiftCluster> meanShift(const std::vector<VelocityPoint>& points,
                                        const Eigen::Vector2d& bandwidth,
                                        const CliffFitOptions& options);

/// EM for a semi-wrapped mixture starting from `init`; windings −1, 0, 1; removes components whose
/// variance falls below min_variance or whose condition number exceeds max_condition and
/// renormalises. Returns the refined components (possibly empty if all were removed), mean
/// headings in [0, 2π).
std::vector<MixtureComponent> emRefine(const std::vector<VelocityPoint>& points,
                                       std::vector<MixtureComponent> init,
                                       const CliffFitOptions& options);

/// The full CLiFF fit of one location: bandwidth, mean shift, EM initialised from the clusters
/// (weights = membership fractions, covariance = the cluster's circular-linear sample covariance).
/// Returns no component if no cluster is large enough or EM removes every component.
std::vector<MixtureComponent> fitCliffMixture(const std::vector<VelocityPoint>& points,
                                              const CliffFitOptions& options);

/// Sufficient statistics of one component for stochastic EM (online CLiFF-map, docs/classical.md),
/// averaged over the n samples of a batch: N = Σ r / n, S = Σ r x / n, T = Σ r x xᵀ / n, where x =
/// (ρ, μ_θ + δ) with δ the winding-k angular residual about the component's current mean μ_θ.
struct SufficientStats {
  double n = 0.0;
  Eigen::Vector2d s = Eigen::Vector2d::Zero();
  Eigen::Matrix2d t = Eigen::Matrix2d::Zero();
};

/// One E-step of `components` on `points`: per-component sufficient statistics, and
/// `density_sum` = Σ_i Σ_k Σ_j w_j N(x_ik; μ_j, Σ_j) (the unnormalised density sum of the novelty
/// test).
/// With zero_below_eps, component densities below machine epsilon count as 0 (in the statistics
/// and in the sum), and a point with no density left adds nothing.
std::vector<SufficientStats> eStepStatistics(const std::vector<VelocityPoint>& points,
                                             const std::vector<MixtureComponent>& components,
                                             double* density_sum = nullptr,
                                             bool zero_below_eps = false);

}  // namespace lhmp::cliff
