#pragma once
// The one interface every map of dynamics implements (docs/math.md). Non-virtual-interface
// form: the public methods check their input and call the private virtuals. All const methods are
// thread-safe: a loaded map may be queried from many threads at once.

#include <optional>
#include <random>
#include <string>
#include <vector>

#include "lhmp/mod/Mixture.hpp"

namespace lhmp {

/// The random generator used across the project. Always passed in by the caller.
using Rng = std::mt19937_64;

/// A query point: position [m] in the map frame and time [s] in the data's time base.
struct QueryPoint {
  double x_m = 0.0;
  double y_m = 0.0;
  double t_s = 0.0;
};

/// One location of a discrete map near a query: where it is, its motion ratio p (NaN if unknown)
/// and its usable mixture (owned by the map: valid while the map lives).
struct CandidateLocation {
  double x_m = 0.0;
  double y_m = 0.0;
  double motion_ratio = 0.0;
  const Mixture* mixture = nullptr;
};

class MapOfDynamics {
 public:
  virtual ~MapOfDynamics() = default;

  /// The velocity distribution at (x, y, t), or std::nullopt where the map has no information
  /// (for a discrete map: no valid location within its lookup radius). Throws InvalidArgument if
  /// x, y or t is not finite. Backends whose density is not a mixture (STeF) return std::nullopt
  /// everywhere; use logLikelihood() and sample() for them.
  std::optional<Mixture> query(double x_m, double y_m, double t_s) const;

  /// query() for many points; out[i] answers points[i]. Same contract as query().
  std::vector<std::optional<Mixture>> queryBatch(const std::vector<QueryPoint>& points) const;

  /// log max(p(v | x, y, t), 1e−12) (docs/math.md), or std::nullopt where the map has no
  /// information.
  std::optional<double> logLikelihood(double x_m, double y_m, double t_s, const Velocity& v) const;

  /// Draws one velocity from the map at (x, y, t) with the caller's generator, or std::nullopt
  /// where the map has no information. For heading-only backends (STeF) the speed is NaN: callers
  /// keep their own speed.
  std::optional<Velocity> sample(double x_m, double y_m, double t_s, Rng& rng) const;

  /// Observed-motion intensity at (x, y, t) (CLiFF's motion ratio p), or std::nullopt where the map
  /// has none (the backend does not model it, or no information there).
  std::optional<double> intensity(double x_m, double y_m, double t_s) const;

  /// True if the map has an intensity at all (intensity() can answer somewhere): a NeMo model with
  /// its coverage, a CLiFF-map with motion ratios, a sequence of such maps only. False for STeF, a
  /// NeMo model without coverage (imported from torch, or older than coverage) and a CLiFF-map
  /// without p; predictor.min_coverage > 0 needs it.
  virtual bool hasIntensity() const { return false; }

  /// True if the backend answers query() with mixtures (NeMo, CLiFF, online CLiFF); false for
  /// heading-only backends.
  virtual bool hasMixtures() const { return true; }

  /// True if t falls in a time the map was built for; a time-indexed sequence returns false for a
  /// time it answers with the map of the nearest interval instead. Static maps cover every time.
  virtual bool coversTime(double /*t_s*/) const { return true; }

  /// The backend's type name as used in configs and the registry (e.g. "discrete", "sequence").
  virtual std::string typeName() const = 0;

  /// True if the map answers from discrete locations (a CLiFF-map, or a sequence of them only), so
  /// that candidateLocations() answers everywhere; false for continuous backends (NeMo, STeF).
  virtual bool hasDiscreteLocations() const { return false; }

  /// The valid locations within r [m] of (x, y) of the map answering time t, in the map's location
  /// order (for the published lookups: the largest motion ratio within r, or the nearest). Empty
  /// where none is within r, and for maps without discrete locations (hasDiscreteLocations()
  /// false). Throws InvalidArgument if x, y or t is not finite or r is not > 0.
  std::vector<CandidateLocation> candidateLocations(double x_m, double y_m, double t_s,
                                                    double r_m) const;

 private:
  virtual std::optional<Mixture> doQuery(double x_m, double y_m, double t_s) const = 0;
  virtual std::vector<std::optional<Mixture>> doQueryBatch(
      const std::vector<QueryPoint>& points) const;
  virtual std::optional<double> doLogLikelihood(double x_m, double y_m, double t_s,
                                                const Velocity& v) const;
  virtual std::optional<Velocity> doSample(double x_m, double y_m, double t_s, Rng& rng) const;
  virtual std::optional<double> doIntensity(double /*x_m*/, double /*y_m*/, double /*t_s*/) const {
    return std::nullopt;
  }
  virtual std::vector<CandidateLocation> doCandidateLocations(double /*x_m*/, double /*y_m*/,
                                                              double /*t_s*/,
                                                              double /*r_m*/) const {
    return {};
  }
};

}  // namespace lhmp
