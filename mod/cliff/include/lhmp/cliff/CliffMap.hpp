#pragma once
// Building CLiFF-maps from velocity samples (docs/classical.md): a regular grid of locations, each
// fitting a semi-wrapped mixture to the samples within its radius; hourly (or any fixed-interval)
// sequences of such maps; and the Online CLiFF-map (stochastic EM fed one interval at a time).

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "lhmp/cliff/CliffFit.hpp"
#include "lhmp/mod/Data.hpp"
#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/MapSequence.hpp"

namespace lhmp::cliff {

/// Which grid locations exist (`cliff.grid_extent`).
enum class GridExtent {
  kRadius,       ///< every multiple of the step within radius_m of a sample (ours)
  kBoundingBox,  ///< only multiples k·step with k in [floor(min/step), ceil(max/step)) per axis of
                 ///< the data seen so far (the row and column at ceil(max) are not locations)
};

/// Options of a batch CLiFF-map.
struct CliffMapOptions {
  double grid_step_m = 1.0;  ///< grid locations at integer multiples of the step [m]
  double radius_m = 1.0;     ///< a location collects every sample within this distance (inclusive)
  int min_samples = 3;       ///< a location needs at least this many samples ("more than 2")
  GridExtent grid_extent = GridExtent::kRadius;
  /// Headings (wrapped into [0, 2π)) are rounded to this many decimals before fitting; −1: not.
  int heading_decimals = -1;
  CliffFitOptions fit;
  void validate() const;
  /// The `cliff:` section: these keys and those of `fit` (lhmp/io/ConfigBinding.hpp).
  static const io::Fields<CliffMapOptions>& fields();
};

/// Progress of a long build: `done` of `total` units finished. Called from one thread at a time;
/// with several threads a count may arrive after a larger one (the last call is total, total).
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

/// Grid locations with the indices (into the sample vector) of the samples within the radius,
/// ordered by (x, y) grid index; only locations with at least one sample.
struct GridGather {
  std::vector<std::pair<long long, long long>> cells;  ///< grid index (ix, iy): x = ix · step
  std::vector<std::vector<std::size_t>> members;
};

/// Grid index bounds [ix0, ix1) × [iy0, iy1) of GridExtent::kBoundingBox.
struct GridBounds {
  long long ix0 = 0, ix1 = 0, iy0 = 0, iy1 = 0;
  bool valid = false;
  /// Grows the bounds to cover the samples listed in `subset` (all if null).
  void cover(const std::vector<VelocitySample>& samples, const std::vector<std::size_t>* subset,
             double step_m);
};

/// Gathers the samples listed in `subset` (all samples if null) onto the grid; with `bounds`,
/// only locations inside them.
GridGather gatherOnGrid(const std::vector<VelocitySample>& samples,
                        const std::vector<std::size_t>* subset, double step_m, double radius_m,
                        const GridBounds* bounds = nullptr);

/// A batch CLiFF-map of the samples in `subset` (all if null): every grid location with at least
/// min_samples samples and a non-empty fit, ordered by (x, y); motion ratio p = the location's
/// sample count / the largest count of the map, observation ratio q = 1. Uses `threads` workers
/// (0 = all cores); the output does not depend on the thread count.
std::vector<MapLocation> buildCliffMap(const std::vector<VelocitySample>& samples,
                                       const CliffMapOptions& options, int threads,
                                       const std::vector<std::size_t>* subset = nullptr,
                                       const ProgressFn& progress = {});

/// How samples are cut into time intervals for a sequence of maps.
struct SequenceOptions {
  /// kHourOfDay: intervals of interval_s within the local day (local = UTC + utc_offset_h), so
  /// samples of different days at the same hour share a map; kAbsolute: intervals
  /// [origin_s + k·interval_s, origin_s + (k+1)·interval_s) of the data's clock.
  TimeBase time_base = TimeBase::kHourOfDay;
  double utc_offset_h = 0.0;
  double interval_s = 3600.0;  ///< for kHourOfDay it must divide 86400
  double origin_s = 0.0;       ///< kAbsolute only
  void validate() const;
  static const io::Fields<SequenceOptions>& fields();  ///< the `sequence:` section
};

/// One interval with data: [start, end) in hours (kHourOfDay) or seconds (kAbsolute), and the
/// indices of its samples.
struct TimeInterval {
  double start = 0.0, end = 0.0;
  std::vector<std::size_t> samples;
};

/// The non-empty intervals, in time order.
std::vector<TimeInterval> splitIntoIntervals(const std::vector<VelocitySample>& samples,
                                             const SequenceOptions& options);

/// One map of a sequence.
struct SequenceMap {
  double start = 0.0, end = 0.0;  ///< as in TimeInterval
  std::vector<MapLocation> locations;
};

/// Hourly (interval) CLiFF-maps: one batch map per non-empty interval, built from its samples.
/// An interval without data has no map (the sequence answers it with the nearest one).
/// progress(done, total) counts intervals.
std::vector<SequenceMap> buildCliffSequence(const std::vector<VelocitySample>& samples,
                                            const CliffMapOptions& map_options,
                                            const SequenceOptions& sequence, int threads,
                                            const ProgressFn& progress = {});

/// Options of the Online CLiFF-map (Zhu et al. ICRA 2025; docs/classical.md).
struct OnlineCliffOptions {
  CliffMapOptions map;             ///< grid, radius, minimum samples and the batch fits
  double decay = 0.5;              ///< λ: importance s ← λ s before each batch
  double novelty_threshold = 0.1;  ///< η on Σ_i Σ_k Σ_j w_j N(x_ik) over a location's batch
  /// Eigenvalues of Σ are kept ≥ this after each update (Σ positive definite) [units of Σ].
  double min_eigenvalue = 1e-6;
  /// After a fit (first batch or novelty): kStatistics re-derives the parameters from the
  /// sufficient statistics and a novelty fit blends the old statistics with the fresh fit's
  /// (ours); kParameters keeps the fitted parameters and sets the statistics to the batch E-step
  /// of the kept mixture.
  enum class FitState { kStatistics, kParameters } fit_state = FitState::kStatistics;
  /// A location whose fit found no component: kDrop forgets it (the next batch is a first batch);
  /// kKeep keeps its importance (the next batch decays it and fits again).
  enum class EmptyCells { kDrop, kKeep } empty_cells = EmptyCells::kDrop;
  /// Component parameters are rounded to this many decimals after every update (the state the
  /// next batch starts from); −1: not rounded.
  int state_decimals = -1;
  /// Motion ratio p of the map: kImportance = s / max s (ours); kCount = the location's cumulative
  /// sample count / the largest such count.
  enum class MotionRatio { kImportance, kCount } motion_ratio = MotionRatio::kImportance;
  void validate() const;
  /// The `online:` section (decay, novelty_threshold, min_eigenvalue; `map` is the `cliff:` one).
  static const io::Fields<OnlineCliffOptions>& fields();
};

/// What one online update did, counted over locations.
struct OnlineUpdateSummary {
  std::size_t created = 0;  ///< first batch at a location: full CLiFF fit
  std::size_t updated = 0;  ///< stochastic-EM update of the existing components
  std::size_t novel = 0;    ///< novelty test fired: a fresh fit was appended
  std::size_t decayed = 0;  ///< existing locations without new data (importance decay only)
  std::size_t too_few = 0;  ///< locations whose batch was below min_samples (decay only)
};

/// The online CLiFF-map state: per grid location its mixture, per-component sufficient statistics
/// and importance s. Feed batches in time order with update(); read the map with locations().
class OnlineCliffMap {
 public:
  explicit OnlineCliffMap(OnlineCliffOptions options);

  /// Feeds one batch (the samples listed in subset, all if null). Locations with no (or too few)
  /// samples only decay. Deterministic for any thread count.
  OnlineUpdateSummary update(const std::vector<VelocitySample>& samples,
                             const std::vector<std::size_t>* subset, int threads);

  /// The current map: every location with components, ordered by (x, y); motion ratio p = s / the
  /// largest s, q = 1.
  std::vector<MapLocation> locations() const;

  const OnlineCliffOptions& options() const { return options_; }

  /// Per-location state, public for tests.
  struct Cell {
    std::vector<MixtureComponent> components;
    std::vector<SufficientStats> stats;
    double importance = 0.0;
    double count = 0.0;  ///< samples seen so far
    bool seen = false;   ///< has had a batch (kept without components under EmptyCells::kKeep)
  };
  const std::map<std::pair<long long, long long>, Cell>& cells() const { return cells_; }

  /// One stochastic-EM step on one location's batch (exposed for tests): decays, tests novelty,
  /// then appends a fresh fit or updates the statistics; re-wraps μ_θ and keeps Σ PD.
  /// Returns true if the novelty test fired and a fresh fit was appended.
  static bool updateCell(Cell& cell, const std::vector<VelocityPoint>& batch,
                         const OnlineCliffOptions& options);

 private:
  OnlineCliffOptions options_;
  std::map<std::pair<long long, long long>, Cell> cells_;
  GridBounds bounds_;
};

/// The online CLiFF-map fed one interval at a time; entry i is the map after batch i.
std::vector<SequenceMap> buildOnlineCliffSequence(const std::vector<VelocitySample>& samples,
                                                  const OnlineCliffOptions& options,
                                                  const SequenceOptions& sequence, int threads,
                                                  const ProgressFn& progress = {});

/// Writes a sequence as a YAML manifest at `manifest_path` plus one lhmp-discrete file per map
/// next to it (`<stem>.<i>.lhmp`), each written atomically (maps first, manifest last).
void writeDiscreteSequence(const std::string& manifest_path, const SequenceOptions& sequence,
                           const std::vector<SequenceMap>& maps);

}  // namespace lhmp::cliff
