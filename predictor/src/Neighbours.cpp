#include "lhmp/predictor/Neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <unordered_map>

#include "lhmp/mod/Angles.hpp"

namespace lhmp::predictor {

std::optional<std::pair<double, double>> observedVelocity(const Trajectory& trajectory,
                                                          std::size_t k) {
  const auto& p = trajectory.points;
  if (!trajectory.velocities_from_positions)
    return std::make_pair(p[k].speed_mps * std::cos(p[k].heading_rad),
                          p[k].speed_mps * std::sin(p[k].heading_rad));
  if (k == 0) return std::nullopt;
  const double dt = p[k].t_s - p[k - 1].t_s;
  if (!(dt > 0.0)) return std::nullopt;
  return std::make_pair((p[k].x_m - p[k - 1].x_m) / dt, (p[k].y_m - p[k - 1].y_m) / dt);
}

NeighbourIndex::NeighbourIndex(const std::vector<Trajectory>& trajectories) {
  for (const auto& tr : trajectories)
    for (std::size_t k = 0; k < tr.points.size(); ++k)
      if (const auto v = observedVelocity(tr, k)) {
        const auto& q = tr.points[k];
        entries_.push_back({tr.source, tr.person_id, q.t_s, q.x_m, q.y_m, v->first, v->second});
      }
  std::sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) {
    return std::tie(a.source, a.t_s) < std::tie(b.source, b.t_s);
  });
}

std::vector<NeighbourIndex::Entry> NeighbourIndex::near(std::uint32_t source,
                                                        std::int64_t person_id, double t_s,
                                                        double x_m, double y_m, double radius_m,
                                                        double tolerance_s) const {
  const auto lo =
      std::lower_bound(entries_.begin(), entries_.end(), std::make_pair(source, t_s - tolerance_s),
                       [](const Entry& e, const std::pair<std::uint32_t, double>& k) {
                         return std::tie(e.source, e.t_s) < std::tie(k.first, k.second);
                       });
  // Per person the latest point at or before t_s (never one after: that would be the future of
  // the prediction), moved to t_s with its velocity.
  std::unordered_map<std::int64_t, Entry> best;
  for (auto it = lo; it != entries_.end() && it->source == source && it->t_s <= t_s; ++it) {
    if (it->person_id == person_id) continue;
    auto [b, fresh] = best.emplace(it->person_id, *it);
    if (!fresh && it->t_s >= b->second.t_s) b->second = *it;
  }
  std::vector<Entry> out;
  for (auto& [id, e] : best) {
    e.x_m += e.vx_mps * (t_s - e.t_s);
    e.y_m += e.vy_mps * (t_s - e.t_s);
    e.t_s = t_s;
    const double dx = e.x_m - x_m, dy = e.y_m - y_m;
    if (dx * dx + dy * dy <= radius_m * radius_m) out.push_back(e);
  }
  std::sort(out.begin(), out.end(),
            [](const Entry& a, const Entry& b) { return a.person_id < b.person_id; });
  return out;
}

StartState groupStart(const StartState& start, const Trajectory& who, const NeighbourIndex& index,
                      const PredictorOptions& options, double tolerance_s, std::size_t* used) {
  if (used) *used = 0;
  if (!(options.group_radius_m > 0.0) || start.speed_mps < options.group_min_speed_mps)
    return start;
  const double vx = start.speed_mps * std::cos(start.heading_rad);
  const double vy = start.speed_mps * std::sin(start.heading_rad);
  double mx = 0.0, my = 0.0;
  std::size_t n = 0;
  for (const auto& e : index.near(who.source, who.person_id, start.t_s, start.x_m, start.y_m,
                                  options.group_radius_m, tolerance_s)) {
    if (std::hypot(e.vx_mps - vx, e.vy_mps - vy) >= options.group_speed_difference_mps) continue;
    if (std::hypot(e.vx_mps, e.vy_mps) < options.group_min_speed_mps) continue;
    mx += e.vx_mps;
    my += e.vy_mps;
    ++n;
  }
  if (used) *used = n;
  if (n == 0) return start;
  const double w = options.group_weight;
  const double gx = (1.0 - w) * vx + w * mx / static_cast<double>(n);
  const double gy = (1.0 - w) * vy + w * my / static_cast<double>(n);
  StartState out = start;
  out.speed_mps = std::hypot(gx, gy);
  if (out.speed_mps > 0.0) out.heading_rad = wrapTo2Pi(std::atan2(gy, gx));
  return out;
}

}  // namespace lhmp::predictor
