#pragma once
// A map of dynamics given at discrete locations (CLiFF-map, online CLiFF-map, published map files),
// looked up as "nearest valid location within radius r" (docs/math.md,
// "NLL evaluation protocol").

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "lhmp/mod/MapOfDynamics.hpp"

namespace lhmp {

/// One component row as stored in a map file, kept exactly as read so that files round-trip.
/// It need not be a valid mixture component (weight ≤ 0, covariance not positive definite, heading
/// beyond 2π all occur in published files). Covariance is in (ρ, θ) order; the two off-diagonal
/// entries are kept separately as read.
struct RawComponent {
  double weight = 0.0;
  double mean_speed_mps = 0.0;
  double mean_heading_rad = 0.0;
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();
  /// The per-row ratio/count columns of the source format, NaN where the format has none:
  /// cliff-matlab-csv: columns 10 and 11; cliff-python-csv: column 10 and NaN; cliff-xml: NaN, NaN.
  double extra[2] = {std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::quiet_NaN()};
};

/// One map location with its component rows and ratios.
struct MapLocation {
  double x_m = 0.0;
  double y_m = 0.0;
  /// Motion ratio p (observed-motion intensity); NaN if unknown.
  double motion_ratio = std::numeric_limits<double>::quiet_NaN();
  /// Observation ratio q; NaN if unknown.
  double observation_ratio = std::numeric_limits<double>::quiet_NaN();
  std::vector<RawComponent> components;
};

/// Options of the discrete lookup.
struct DiscreteMapOptions {
  double radius_m = 1.0;  ///< a location answers queries within this distance (inclusive)
  void validate() const;
};

/// The usable mixture of one location (docs/math.md, "NLL evaluation protocol"): drop rows with
/// weight ≤ 0 (or not finite), a failed Cholesky or det Σ < 1e−6, wrap headings, renormalise.
/// std::nullopt if no row survives.
std::optional<Mixture> usableMixture(const std::vector<RawComponent>& rows);

class DiscreteMap final : public MapOfDynamics {
 public:
  /// Builds the lookup over the locations in the given order (ties go to the earlier location).
  /// Locations without a usable mixture are kept (they round-trip) but never answer a query.
  explicit DiscreteMap(std::vector<MapLocation> locations, DiscreteMapOptions options = {});

  const std::vector<MapLocation>& locations() const { return locations_; }
  const DiscreteMapOptions& options() const { return options_; }
  /// The usable mixture of location i (std::nullopt if it has none).
  const std::optional<Mixture>& mixtureAt(std::size_t i) const { return mixtures_[i]; }
  /// Number of locations with a usable mixture.
  std::size_t validLocationCount() const { return valid_count_; }

  /// Index of the nearest valid location within radius (inclusive, exact ties to the lower index),
  /// or std::nullopt.
  std::optional<std::size_t> nearestLocation(double x_m, double y_m) const;

  /// Indices of all valid locations within radius r [m] of (x, y), in location order.
  std::vector<std::size_t> locationsWithin(double x_m, double y_m, double r_m) const;

  std::string typeName() const override { return "discrete"; }
  bool hasDiscreteLocations() const override { return true; }
  /// True if some location with a usable mixture has a finite motion ratio p.
  bool hasIntensity() const override;

 private:
  std::vector<CandidateLocation> doCandidateLocations(double x_m, double y_m, double t_s,
                                                      double r_m) const override;
  std::optional<Mixture> doQuery(double x_m, double y_m, double t_s) const override;
  std::optional<double> doIntensity(double x_m, double y_m, double t_s) const override;
  std::optional<double> doLogLikelihood(double x_m, double y_m, double t_s,
                                        const Velocity& v) const override;

  template <class Visit>
  void forEachCandidate(double x_m, double y_m, double r_m, Visit&& visit) const;

  std::vector<MapLocation> locations_;
  DiscreteMapOptions options_;
  std::vector<std::optional<Mixture>> mixtures_;
  std::size_t valid_count_ = 0;
  // Uniform grid over the valid locations, cell size = radius.
  double cell_m_ = 1.0;
  std::unordered_map<long long, std::vector<std::size_t>> cells_;
  // Cell indices are clamped to ±1e9 (monotone, so lookups stay exact for far-away coordinates)
  // and packed into one 64-bit key without signed shifts.
  long long cellIndex(double v) const;
  static long long cellKey(long long ix, long long iy) {
    return static_cast<long long>((static_cast<unsigned long long>(ix) << 32) ^
                                  (static_cast<unsigned long long>(iy) & 0xffffffffULL));
  }
};

}  // namespace lhmp
