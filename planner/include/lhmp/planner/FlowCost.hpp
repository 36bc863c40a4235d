#pragma once
// The MoD costs of flow-aware planning (docs/planner.md; Palmieri et al. ICRA 2017, Swaminathan et
// al. Frontiers 2022): how much moving at (x, y, t) in direction α goes against the observed flow.
// All costs are ≥ 0 and 0 where the map has no information.

#include <memory>
#include <optional>
#include <string>

#include "lhmp/mod/MapOfDynamics.hpp"

namespace lhmp::planner {

enum class FlowCostKind { kDtc, kUpstream, kIntensity };

/// "dtc" | "upstream" | "intensity".
std::string toString(FlowCostKind kind);

/// The factor DTC's sum is multiplied by (docs/planner.md, "Costs and their sources"):
/// kNone: 1; kPq: the location's trust p·q (motion ratio × observation ratio), as in the CLiFF
/// planners of ksatyaki/ompl_planners; kIntensity: the observed-motion intensity at the point, as
/// in the DTC objective of the ROS mod planners (OrebroUniversity/mod, "DownTheCLiFF-q").
enum class DtcTrust { kNone, kPq, kIntensity };
/// "none" | "pq" | "intensity".
std::string toString(DtcTrust trust);

/// p·q of the discrete location answering (x, y, t): a DiscreteMap's nearest valid location, or
/// that of the sequence entry answering t; std::nullopt where there is none or p or q is unknown.
std::optional<double> trustPq(const MapOfDynamics& map, double x_m, double y_m, double t_s);
/// True if the map can answer trustPq (a DiscreteMap with at least one finite p·q, or a
/// MapSequence of such maps).
bool mapHasTrustPq(const MapOfDynamics& map);
/// Parses a cost name; throws InvalidArgument "cost = X; must be one of dtc, upstream, intensity".
FlowCostKind parseFlowCostKind(const std::string& name);

/// Default MoD weight w_c per cost, for the length-weighted objective (docs/planner.md): chosen so
/// that the strongest penalty per metre roughly equals the length cost (dtc ≤ 10 → 0.1,
/// upstream ≤ 2 → 0.5, intensity ≤ 1 → 1.0).
double defaultFlowWeight(FlowCostKind kind);

/// DTC ("down the CLiFF"): Σ_j w_j · min(√((V − μ_j)ᵀ Σ_j⁻¹ (V − μ_j)), cap) with V = (v_max, α),
/// the angular difference wrapped into [−π, π] (the reference code does not wrap).
double dtcCost(const Mixture& mixture, double v_max_mps, double heading_rad, double cap = 10.0);

/// Upstream: Σ_j w_j (1 − cos(μ_θ,j − α)), in [0, 2].
double upstreamCost(const Mixture& mixture, double heading_rad);

/// Upstream over a heading histogram (STeF): Σ_i p_i (1 − cos(θ_i − α)) with θ_i = 2π i / n and
/// p normalised to sum 1 (the STeF variant of Swaminathan et al.). All-zero p gives 0.
double upstreamCostBins(const double* probabilities, int n_bins, double heading_rad);

/// True if the map answers intensity(): a DiscreteMap with at least one finite motion ratio, or a
/// MapSequence whose entries all have one. Other backends (NeMo, STeF) have none.
bool mapHasIntensity(const MapOfDynamics& map);

/// A MoD cost bound to a map. Const and thread-safe as the map is.
class FlowCost {
 public:
  /// Throws InvalidArgument for a pairing the map cannot answer: dtc needs a mixture map;
  /// upstream a mixture or heading-only map; intensity a map with an intensity (mapHasIntensity).
  /// Also if map is null, v_max ≤ 0 or cap ≤ 0, or for a DTC trust the map cannot answer (pq:
  /// mapHasTrustPq; intensity: mapHasIntensity). The trust only applies to cost = dtc.
  FlowCost(std::shared_ptr<const MapOfDynamics> map, FlowCostKind kind, double v_max_mps = 0.5,
           double dtc_cap = 10.0, DtcTrust trust = DtcTrust::kNone);

  /// c_mod at (x, y, t) for moving in direction heading_rad; 0 where the map has no information.
  double cost(double x_m, double y_m, double t_s, double heading_rad) const;

  /// cost() for n headings at one point: out[k] = cost(x, y, t, headings[k]). Queries the map once.
  void costs(double x_m, double y_m, double t_s, const double* headings_rad, int n,
             double* out) const;

  /// The mean heading of the heaviest mixture component at (x, y, t) (for heading-only maps: the
  /// centre of the most probable of 8 bins), or std::nullopt where the map has no information.
  std::optional<double> dominantHeading(double x_m, double y_m, double t_s) const;

  /// Observed-motion intensity at (x, y, t) for weighting (intensity() where the map has one and
  /// it is finite, else 1 where the map has information, else 0).
  double intensityWeight(double x_m, double y_m, double t_s) const;

  FlowCostKind kind() const { return kind_; }
  DtcTrust trust() const { return trust_; }
  const MapOfDynamics& map() const { return *map_; }
  double vMax() const { return v_max_mps_; }

  static constexpr int kHeadingBins = 8;

 private:
  // Bin probabilities of a heading-only map; false where it has no information.
  bool headingBins(double x_m, double y_m, double t_s, double* p) const;
  // The DTC trust factor at (x, y, t) (1 for kNone; 0 where the factor is unknown).
  double trustFactor(double x_m, double y_m, double t_s) const;
  std::shared_ptr<const MapOfDynamics> map_;
  FlowCostKind kind_;
  double v_max_mps_;
  double dtc_cap_;
  DtcTrust trust_;
};

}  // namespace lhmp::planner
