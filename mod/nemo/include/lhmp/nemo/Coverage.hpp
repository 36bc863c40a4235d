#pragma once
// Where a NeMo map has seen people (docs/nemo.md, "Coverage"): counts of the training samples per
// cell of a grid over the normalisation bounds and per time bin. The network answers everywhere
// inside its bounds, also where nobody walked; the coverage tells such made-up flow from observed
// flow. Its value, count / reference count capped at 1 (the reference is the 95th percentile of
// the non-empty cells' counts, so that a few cells where people stood still do not flatten the
// rest), is the map's intensity() — the analogue of a CLiFF-map's motion ratio p — and
// `predictor.min_coverage` treats values below it as "no information".

#include <cstdint>
#include <optional>
#include <vector>

#include "lhmp/mod/Data.hpp"
#include "lhmp/nemo/NemoConfig.hpp"

namespace lhmp::nemo {

struct Coverage {
  int nx = 0;  ///< cells along x over [x_min, x_max]
  int ny = 0;  ///< cells along y over [y_min, y_max]
  int nt = 1;  ///< time bins over τ ∈ [0, 1] (day: hours of the day for 24; static maps: 1)
  std::vector<float> counts;  ///< nt × ny × nx, index (bin · ny + row) · nx + col
  /// Throws InvalidArgument unless the sizes are positive, counts has nx·ny·nt finite values ≥ 0.
  void validate() const;
  /// min(1, count / reference_count) at (x, y, t), std::nullopt outside the bounds (or for an
  /// all-zero coverage). t goes through the normalisation's τ (linear time outside the training
  /// range is clamped into the first or last bin).
  std::optional<double> value(const Normalization& n, double x_m, double y_m, double t_s) const;
  /// The flat index of (x, y, t), or std::nullopt outside the bounds.
  std::optional<std::size_t> index(const Normalization& n, double x_m, double y_m,
                                   double t_s) const;
  /// 95th percentile (nearest rank) of the positive counts; 0 if none. Set by countCoverage()
  /// and by the model reader (referenceCount()).
  float reference_count = 0.0f;
  /// The 95th percentile (nearest rank) of the positive entries of counts, 0 if none.
  float referenceCount() const;
};

/// Counts `samples` on an nx × ny × nt grid (samples outside the bounds are not counted). Throws
/// InvalidArgument for non-positive sizes. A static time mode always uses one bin.
Coverage countCoverage(const Normalization& n, const std::vector<VelocitySample>& samples, int nx,
                       int ny, int nt);

/// Time bins of a model's coverage (one per hour of the day in day mode; 1 for a static map).
inline constexpr int kCoverageTimeBins = 24;

/// The default grid of a model: the feature grid's cells (grid_width × grid_height) and
/// kCoverageTimeBins time bins, 1 bin for a static map.
Coverage countCoverage(const NetworkConfig& network, const Normalization& n,
                       const std::vector<VelocitySample>& samples);

/// Throws InvalidArgument unless `c` has the default grid of a model of `network` and `n`
/// (countCoverage's): the model file reader's check, so that sizes edited into another order of
/// the same product (nx and nt swapped) are refused.
void checkModelCoverageGrid(const Coverage& c, const NetworkConfig& network,
                            const Normalization& n);

}  // namespace lhmp::nemo
