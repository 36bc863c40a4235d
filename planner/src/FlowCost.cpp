#include "lhmp/planner/FlowCost.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/MapSequence.hpp"

namespace lhmp::planner {

std::string toString(FlowCostKind kind) {
  switch (kind) {
    case FlowCostKind::kDtc:
      return "dtc";
    case FlowCostKind::kUpstream:
      return "upstream";
    case FlowCostKind::kIntensity:
      return "intensity";
  }
  return "?";
}

std::string toString(DtcTrust trust) {
  switch (trust) {
    case DtcTrust::kNone:
      return "none";
    case DtcTrust::kPq:
      return "pq";
    case DtcTrust::kIntensity:
      return "intensity";
  }
  return "?";
}

std::optional<double> trustPq(const MapOfDynamics& map, double x_m, double y_m, double t_s) {
  if (const auto* d = dynamic_cast<const DiscreteMap*>(&map)) {
    const auto i = d->nearestLocation(x_m, y_m);
    if (!i) return std::nullopt;
    const auto& loc = d->locations()[*i];
    const double pq = loc.motion_ratio * loc.observation_ratio;
    if (!std::isfinite(pq)) return std::nullopt;
    return std::max(pq, 0.0);
  }
  if (const auto* s = dynamic_cast<const MapSequence*>(&map)) {
    const auto& e = s->entries()[s->resolve(t_s).index];
    return e.map ? trustPq(*e.map, x_m, y_m, t_s) : std::nullopt;
  }
  return std::nullopt;
}

bool mapHasTrustPq(const MapOfDynamics& map) {
  if (const auto* d = dynamic_cast<const DiscreteMap*>(&map)) {
    for (const auto& loc : d->locations())
      if (std::isfinite(loc.motion_ratio * loc.observation_ratio)) return true;
    return false;
  }
  if (const auto* s = dynamic_cast<const MapSequence*>(&map)) {
    for (const auto& e : s->entries())
      if (!e.map || !mapHasTrustPq(*e.map)) return false;
    return !s->entries().empty();
  }
  return false;
}

FlowCostKind parseFlowCostKind(const std::string& name) {
  if (name == "dtc") return FlowCostKind::kDtc;
  if (name == "upstream") return FlowCostKind::kUpstream;
  if (name == "intensity") return FlowCostKind::kIntensity;
  throw InvalidArgument("cost = " + name + "; must be one of dtc, upstream, intensity");
}

double defaultFlowWeight(FlowCostKind kind) {
  switch (kind) {
    case FlowCostKind::kDtc:
      return 0.1;
    case FlowCostKind::kUpstream:
      return 0.5;
    case FlowCostKind::kIntensity:
      return 1.0;
  }
  return 0.0;
}

double dtcCost(const Mixture& mixture, double v_max_mps, double heading_rad, double cap) {
  double c = 0.0;
  for (const auto& comp : mixture.components()) {
    const Eigen::Vector2d d(v_max_mps - comp.mean(0), wrapToPi(heading_rad - comp.mean(1)));
    // Σ is SPD (Mixture's invariant), so the LDLT solve is well defined.
    const double m2 = d.dot(comp.covariance.ldlt().solve(d));
    c += comp.weight * std::min(std::sqrt(std::max(m2, 0.0)), cap);
  }
  return c;
}

double upstreamCost(const Mixture& mixture, double heading_rad) {
  double c = 0.0;
  for (const auto& comp : mixture.components())
    c += comp.weight * (1.0 - std::cos(comp.mean(1) - heading_rad));
  return c;
}

double upstreamCostBins(const double* p, int n_bins, double heading_rad) {
  double sum = 0.0, c = 0.0;
  for (int i = 0; i < n_bins; ++i) {
    sum += p[i];
    c += p[i] * (1.0 - std::cos(kTwoPi * i / n_bins - heading_rad));
  }
  return sum > 0.0 ? c / sum : 0.0;
}

bool mapHasIntensity(const MapOfDynamics& map) {
  if (const auto* d = dynamic_cast<const DiscreteMap*>(&map)) {
    for (const auto& loc : d->locations())
      if (std::isfinite(loc.motion_ratio)) return true;
    return false;
  }
  if (const auto* s = dynamic_cast<const MapSequence*>(&map)) {
    for (const auto& e : s->entries())
      if (!e.map || !mapHasIntensity(*e.map)) return false;
    return !s->entries().empty();
  }
  return false;
}

FlowCost::FlowCost(std::shared_ptr<const MapOfDynamics> map, FlowCostKind kind, double v_max_mps,
                   double dtc_cap, DtcTrust trust)
    : map_(std::move(map)),
      kind_(kind),
      v_max_mps_(v_max_mps),
      dtc_cap_(dtc_cap),
      trust_(kind == FlowCostKind::kDtc ? trust : DtcTrust::kNone) {
  if (!map_) throw InvalidArgument("planner: no map of dynamics given");
  if (!(std::isfinite(v_max_mps) && v_max_mps > 0.0))
    throw InvalidArgument("v_max_mps = " + std::to_string(v_max_mps) + "; must be > 0");
  if (!(std::isfinite(dtc_cap) && dtc_cap > 0.0))
    throw InvalidArgument("dtc_cap = " + std::to_string(dtc_cap) + "; must be > 0");
  const std::string type = map_->typeName();
  if (kind_ == FlowCostKind::kDtc && !map_->hasMixtures())
    throw InvalidArgument(
        "cost = dtc needs a map of mixtures (NeMo, CLiFF, online CLiFF); map "
        "type '" +
        type + "' is heading-only (use cost = upstream)");
  if (kind_ == FlowCostKind::kIntensity && !mapHasIntensity(*map_))
    throw InvalidArgument(
        "cost = intensity needs a map with an observed-motion intensity "
        "(CLiFF's motion ratio p); map type '" +
        type + "' has none");
  if (trust_ == DtcTrust::kPq && !mapHasTrustPq(*map_))
    throw InvalidArgument(
        "dtc_trust = pq needs a CLiFF-map with motion ratio p and observation ratio q per "
        "location; map type '" +
        type + "' has none");
  if (trust_ == DtcTrust::kIntensity && !mapHasIntensity(*map_))
    throw InvalidArgument(
        "dtc_trust = intensity needs a map with an observed-motion intensity (CLiFF's motion "
        "ratio p); map type '" +
        type + "' has none");
}

double FlowCost::trustFactor(double x_m, double y_m, double t_s) const {
  switch (trust_) {
    case DtcTrust::kNone:
      return 1.0;
    case DtcTrust::kPq:
      return trustPq(*map_, x_m, y_m, t_s).value_or(0.0);
    case DtcTrust::kIntensity: {
      const auto v = map_->intensity(x_m, y_m, t_s);
      return (v && std::isfinite(*v)) ? std::max(*v, 0.0) : 0.0;
    }
  }
  return 1.0;
}

double FlowCost::intensityWeight(double x_m, double y_m, double t_s) const {
  const auto v = map_->intensity(x_m, y_m, t_s);
  if (v && std::isfinite(*v)) return std::max(*v, 0.0);
  if (map_->hasMixtures()) return map_->query(x_m, y_m, t_s) ? 1.0 : 0.0;
  double p[kHeadingBins];
  return headingBins(x_m, y_m, t_s, p) ? 1.0 : 0.0;
}

bool FlowCost::headingBins(double x_m, double y_m, double t_s, double* p) const {
  double sum = 0.0;
  for (int i = 0; i < kHeadingBins; ++i) {
    const auto ll =
        map_->logLikelihood(x_m, y_m, t_s, Velocity{v_max_mps_, kTwoPi * i / kHeadingBins});
    if (!ll) return false;
    p[i] = std::exp(*ll);
    sum += p[i];
  }
  if (!(sum > 0.0)) return false;
  for (int i = 0; i < kHeadingBins; ++i) p[i] /= sum;
  return true;
}

double FlowCost::cost(double x_m, double y_m, double t_s, double heading_rad) const {
  switch (kind_) {
    case FlowCostKind::kDtc: {
      const auto m = map_->query(x_m, y_m, t_s);
      if (!m) return 0.0;
      const double f = trustFactor(x_m, y_m, t_s);
      return f > 0.0 ? f * dtcCost(*m, v_max_mps_, heading_rad, dtc_cap_) : 0.0;
    }
    case FlowCostKind::kUpstream: {
      if (map_->hasMixtures()) {
        const auto m = map_->query(x_m, y_m, t_s);
        return m ? upstreamCost(*m, heading_rad) : 0.0;
      }
      double p[kHeadingBins];
      return headingBins(x_m, y_m, t_s, p) ? upstreamCostBins(p, kHeadingBins, heading_rad) : 0.0;
    }
    case FlowCostKind::kIntensity: {
      const auto v = map_->intensity(x_m, y_m, t_s);
      return (v && std::isfinite(*v)) ? std::max(*v, 0.0) : 0.0;
    }
  }
  return 0.0;
}

void FlowCost::costs(double x_m, double y_m, double t_s, const double* headings, int n,
                     double* out) const {
  if (kind_ == FlowCostKind::kDtc) {
    const auto m = map_->query(x_m, y_m, t_s);
    if (!m) {
      std::fill(out, out + n, 0.0);
      return;
    }
    const double f = trustFactor(x_m, y_m, t_s);
    // Invert each Σ once for all headings.
    std::vector<Eigen::Matrix2d> inv;
    for (const auto& c : m->components()) inv.push_back(c.covariance.inverse());
    for (int k = 0; k < n; ++k) {
      double c = 0.0;
      for (std::size_t j = 0; j < m->size(); ++j) {
        const auto& comp = m->components()[j];
        const Eigen::Vector2d d(v_max_mps_ - comp.mean(0), wrapToPi(headings[k] - comp.mean(1)));
        c += comp.weight * std::min(std::sqrt(std::max(d.dot(inv[j] * d), 0.0)), dtc_cap_);
      }
      out[k] = f * c;
    }
    return;
  }
  if (kind_ == FlowCostKind::kUpstream && map_->hasMixtures()) {
    const auto m = map_->query(x_m, y_m, t_s);
    for (int k = 0; k < n; ++k) out[k] = m ? upstreamCost(*m, headings[k]) : 0.0;
    return;
  }
  if (kind_ == FlowCostKind::kUpstream) {
    double p[kHeadingBins];
    const bool ok = headingBins(x_m, y_m, t_s, p);
    for (int k = 0; k < n; ++k) out[k] = ok ? upstreamCostBins(p, kHeadingBins, headings[k]) : 0.0;
    return;
  }
  const auto v = map_->intensity(x_m, y_m, t_s);
  const double c = (v && std::isfinite(*v)) ? std::max(*v, 0.0) : 0.0;
  std::fill(out, out + n, c);
}

std::optional<double> FlowCost::dominantHeading(double x_m, double y_m, double t_s) const {
  if (map_->hasMixtures()) {
    const auto m = map_->query(x_m, y_m, t_s);
    if (!m || m->empty()) return std::nullopt;
    return m->components()[m->heaviest()].mean(1);
  }
  double p[kHeadingBins];
  if (!headingBins(x_m, y_m, t_s, p)) return std::nullopt;
  const int best = static_cast<int>(std::max_element(p, p + kHeadingBins) - p);
  return kTwoPi * best / kHeadingBins;
}

}  // namespace lhmp::planner
