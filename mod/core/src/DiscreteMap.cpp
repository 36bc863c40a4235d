#include "lhmp/mod/DiscreteMap.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "lhmp/mod/Error.hpp"

namespace lhmp {

void DiscreteMapOptions::validate() const {
  if (!(std::isfinite(radius_m) && radius_m > 0.0))
    throw InvalidArgument("radius_m = " + std::to_string(radius_m) + "; must be finite and > 0");
}

std::optional<Mixture> usableMixture(const std::vector<RawComponent>& rows) {
  std::vector<MixtureComponent> kept;
  for (const auto& r : rows) {
    if (!std::isfinite(r.weight) || r.weight <= 0.0) continue;
    if (!std::isfinite(r.mean_speed_mps) || !std::isfinite(r.mean_heading_rad)) continue;
    if (!r.covariance.allFinite()) continue;
    MixtureComponent c;
    c.weight = r.weight;
    c.mean << r.mean_speed_mps, r.mean_heading_rad;
    // The reference evaluator factorises with Cholesky, which reads one triangle: symmetrise from
    // the lower one.
    c.covariance = r.covariance;
    c.covariance(0, 1) = c.covariance(1, 0);
    if (c.covariance.determinant() < 1e-6) continue;
    Eigen::LLT<Eigen::Matrix2d> llt(c.covariance);
    if (llt.info() != Eigen::Success) continue;
    kept.push_back(c);
  }
  if (kept.empty()) return std::nullopt;
  return Mixture(std::move(kept));
}

DiscreteMap::DiscreteMap(std::vector<MapLocation> locations, DiscreteMapOptions options)
    : locations_(std::move(locations)), options_(options) {
  options_.validate();
  cell_m_ = options_.radius_m;
  mixtures_.reserve(locations_.size());
  for (std::size_t i = 0; i < locations_.size(); ++i) {
    const auto& loc = locations_[i];
    if (!std::isfinite(loc.x_m) || !std::isfinite(loc.y_m))
      throw InvalidArgument("DiscreteMap: location " + std::to_string(i) +
                            " has a non-finite position");
    mixtures_.push_back(usableMixture(loc.components));
    if (!mixtures_.back()) continue;
    ++valid_count_;
    cells_[cellKey(cellIndex(loc.x_m), cellIndex(loc.y_m))].push_back(i);
  }
}

long long DiscreteMap::cellIndex(double v) const {
  return static_cast<long long>(std::clamp(std::floor(v / cell_m_), -1e9, 1e9));
}

template <class Visit>
void DiscreteMap::forEachCandidate(double x_m, double y_m, double r_m, Visit&& visit) const {
  const double span_d = std::ceil(r_m / cell_m_);
  if (!(span_d <= 1000)) {
    // Huge radius: scan everything rather than iterate over millions of empty cells.
    for (std::size_t i = 0; i < locations_.size(); ++i)
      if (mixtures_[i]) visit(i);
    return;
  }
  const auto span = static_cast<long long>(span_d);
  const long long cx = cellIndex(x_m);
  const long long cy = cellIndex(y_m);
  for (long long ix = cx - span; ix <= cx + span; ++ix)
    for (long long iy = cy - span; iy <= cy + span; ++iy) {
      const auto it = cells_.find(cellKey(ix, iy));
      if (it == cells_.end()) continue;
      for (const std::size_t i : it->second) visit(i);
    }
}

std::optional<std::size_t> DiscreteMap::nearestLocation(double x_m, double y_m) const {
  if (!std::isfinite(x_m) || !std::isfinite(y_m)) return std::nullopt;
  const double r2 = options_.radius_m * options_.radius_m;
  std::optional<std::size_t> best;
  double best_d2 = 0.0;
  forEachCandidate(x_m, y_m, options_.radius_m, [&](std::size_t i) {
    const double dx = locations_[i].x_m - x_m;
    const double dy = locations_[i].y_m - y_m;
    const double d2 = dx * dx + dy * dy;
    if (d2 > r2) return;
    if (!best || d2 < best_d2 || (d2 == best_d2 && i < *best)) {
      best = i;
      best_d2 = d2;
    }
  });
  return best;
}

std::vector<CandidateLocation> DiscreteMap::doCandidateLocations(double x_m, double y_m,
                                                                 double /*t_s*/, double r_m) const {
  std::vector<CandidateLocation> out;
  for (const std::size_t i : locationsWithin(x_m, y_m, r_m))
    out.push_back(
        {locations_[i].x_m, locations_[i].y_m, locations_[i].motion_ratio, &*mixtures_[i]});
  return out;
}

std::vector<std::size_t> DiscreteMap::locationsWithin(double x_m, double y_m, double r_m) const {
  std::vector<std::size_t> out;
  if (!std::isfinite(x_m) || !std::isfinite(y_m) || !(r_m >= 0.0)) return out;
  const double r2 = r_m * r_m;
  forEachCandidate(x_m, y_m, r_m, [&](std::size_t i) {
    const double dx = locations_[i].x_m - x_m;
    const double dy = locations_[i].y_m - y_m;
    if (dx * dx + dy * dy <= r2) out.push_back(i);
  });
  std::sort(out.begin(), out.end());
  return out;
}

std::optional<Mixture> DiscreteMap::doQuery(double x_m, double y_m, double /*t_s*/) const {
  const auto i = nearestLocation(x_m, y_m);
  if (!i) return std::nullopt;
  return mixtures_[*i];
}

std::optional<double> DiscreteMap::doLogLikelihood(double x_m, double y_m, double /*t_s*/,
                                                   const Velocity& v) const {
  const auto i = nearestLocation(x_m, y_m);
  if (!i) return std::nullopt;
  return mixtures_[*i]->logPdfFloored(v.speed_mps, v.heading_rad);
}

bool DiscreteMap::hasIntensity() const {
  for (std::size_t i = 0; i < locations_.size(); ++i)
    if (mixtures_[i] && std::isfinite(locations_[i].motion_ratio)) return true;
  return false;
}

std::optional<double> DiscreteMap::doIntensity(double x_m, double y_m, double /*t_s*/) const {
  const auto i = nearestLocation(x_m, y_m);
  if (!i || !std::isfinite(locations_[*i].motion_ratio)) return std::nullopt;
  return locations_[*i].motion_ratio;
}

}  // namespace lhmp
