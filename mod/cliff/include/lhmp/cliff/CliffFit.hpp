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

/// Options of the per-location fit. Defaults are the NeMo paper's / the authors' reference values.
struct CliffFitOptions {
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
std::vector<SufficientStats> eStepStatistics(const std::vector<VelocityPoint>& points,
                                             const std::vector<MixtureComponent>& components,
                                             double* density_sum = nullptr);

}  // namespace lhmp::cliff
