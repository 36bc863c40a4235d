#pragma once
// STeF-map (Molina et al., 2022) with FreMEn (Krajník et al., T-RO 2017; docs/classical.md): per
// grid cell and time interval, headings are counted into 8 bins centred on multiples of 45°; each
// (cell, bin) series of max-scaled counts is a FreMEn model; a query predicts the 8 values at time
// t and normalises them. Heading only: the density is P_bin / (2π/8) over heading.

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <unordered_map>
#include <vector>

#include "lhmp/mod/Data.hpp"
#include "lhmp/mod/MapOfDynamics.hpp"

namespace lhmp::io {
template <class S>
class Fields;
}

namespace lhmp::stef {

inline constexpr int kBins = 8;

/// Options of a STeF-map build.
struct StefOptions {
  double cell_size_m = 1.0;    ///< cells centred on integer multiples of the size [m]
  double interval_s = 3600.0;  ///< histogram interval [s]; each interval's state is at its midpoint
  double origin_s = 0.0;       ///< intervals are [origin + k·interval, origin + (k+1)·interval)
  int order = 2;               ///< FreMEn order m: number of periodic components used
  int num_periods = 100;       ///< candidate periods T_i = longest_period_s / i, i = 1..num_periods
  double longest_period_s = 604800.0;
  /// A period is usable only if min_duration_factor · T ≤ the series' observed duration.
  double min_duration_factor = 1.5;
  double radius_m = 1.0;  ///< query lookup: nearest cell centre within this distance (inclusive)
  /// Intervals without data at a cell (between the first and the last interval with data
  /// anywhere): kUnknown leaves them out of the cell's series (ours); kZero feeds a state of 0
  /// for every bin (stefmap_ros sends the whole grid at every update).
  enum class MissingIntervals { kUnknown, kZero } missing_intervals = MissingIntervals::kUnknown;
  /// The duration of the usable-period rule: kPerCell = the span of the cell's own series (ours);
  /// kGlobal = the span of all intervals with data, one for every cell (one FreMEn array).
  enum class Duration { kPerCell, kGlobal } duration = Duration::kPerCell;
  /// Predictions are truncated to whole percent (floor(100 p) / 100) before normalising the bins.
  bool truncate_percent = false;
  /// Throws InvalidArgument "stef.key = value; rule".
  void validate() const;
  /// The `stef:` section's keys, docs and rules (lhmp/io/ConfigBinding.hpp).
  static const io::Fields<StefOptions>& fields();
};

/// One periodic component of a FreMEn model.
struct FremenComponent {
  double period_s = 0.0;
  double amplitude = 0.0;
  double phase_rad = 0.0;
};

/// A fitted FreMEn model: p(t) = ḡ + Σ 2 A_i cos(2π t / T_i − φ_i), clipped to [0, 1].
struct FremenModel {
  double mean = 0.0;
  std::vector<FremenComponent> components;  ///< the strongest `order` usable periods
  double predict(double t_s) const;
};

/// Fits a FreMEn model to states s_k ∈ [0, 1] observed at times t_k (any order): mean ḡ, and for
/// every candidate period usable under the duration rule the amplitude A = |Σ (s_k − ḡ)
/// e^{iωt_k}|/M and phase φ = arg of that sum; keeps the `order` largest amplitudes (ties: longer
/// period first).
FremenModel fitFremen(const std::vector<double>& times_s, const std::vector<double>& states,
                      const StefOptions& options);

/// The heading bin of θ: bin j covers [j·45° − 22.5°, j·45° + 22.5°).
int headingBin(double heading_rad);

/// One cell of the map: its centre and one model per heading bin.
struct StefCell {
  double x_m = 0.0;
  double y_m = 0.0;
  std::array<FremenModel, kBins> bins;
};

class StefMap final : public MapOfDynamics {
 public:
  /// Cells in the given order (exact distance ties go to the earlier cell).
  StefMap(std::vector<StefCell> cells, double cell_size_m, int order, double radius_m,
          bool truncate_percent = false);

  const std::vector<StefCell>& cells() const { return cells_; }
  double cellSize() const { return cell_size_m_; }
  int order() const { return order_; }
  bool truncatesPercent() const { return truncate_percent_; }
  double radius() const { return radius_m_; }

  /// Index of the nearest cell centre within radius (inclusive), or std::nullopt.
  std::optional<std::size_t> nearestCell(double x_m, double y_m) const;

  /// The 8 bin probabilities of cell i at time t: predicted values normalised to sum 1 (uniform if
  /// every prediction is 0).
  std::array<double, kBins> binProbabilities(std::size_t i, double t_s) const;

  bool hasMixtures() const override { return false; }
  std::string typeName() const override { return "stef"; }

 private:
  std::optional<Mixture> doQuery(double, double, double) const override { return std::nullopt; }
  std::optional<double> doLogLikelihood(double x_m, double y_m, double t_s,
                                        const Velocity& v) const override;
  std::optional<Velocity> doSample(double x_m, double y_m, double t_s, Rng& rng) const override;

  std::vector<StefCell> cells_;
  double cell_size_m_;
  int order_;
  double radius_m_;
  bool truncate_percent_ = false;
  std::unordered_map<long long, std::size_t> index_;  // cell key → index
  // Unsigned packing: a signed shift of a negative index is undefined behaviour.
  static long long key(long long ix, long long iy) {
    return static_cast<long long>((static_cast<unsigned long long>(ix) << 32) ^
                                  (static_cast<unsigned long long>(iy) & 0xffffffffULL));
  }
  /// Cell index of a coordinate, clamped to ±1e9 (monotone, so lookups stay exact).
  long long cellIndex(double v) const {
    const double c = std::round(v / cell_size_m_);
    return static_cast<long long>(c < -1e9 ? -1e9 : (c > 1e9 ? 1e9 : c));
  }
};

/// Progress: done of total units.
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

/// Builds a STeF-map from samples (all of them): cells with at least one sample; per cell and
/// interval with data, the 8-bin histogram scaled to a largest bin of 1 (100 %); intervals without
/// data at a cell are unknown (no measurement). Uses `threads` workers; deterministic.
StefMap buildStefMap(const std::vector<VelocitySample>& samples, const StefOptions& options,
                     int threads, const ProgressFn& progress = {});

/// Our STeF file format `lhmp-stef` (docs/classical.md); written atomically.
void writeStef(const std::string& path, const StefMap& map);
/// Reads an lhmp-stef file; ParseError names file and line. radius_m is the lookup radius.
StefMap readStef(const std::string& path, double radius_m = 1.0);

/// Registers the `lhmp-stef` map format with lhmp::io (detected by its first line). Safe to call
/// more than once.
void registerMapFormats();

}  // namespace lhmp::stef
