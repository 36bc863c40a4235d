#include "lhmp/viz/FlowField.hpp"

#include <algorithm>
#include <cmath>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Validate.hpp"

namespace lhmp::viz {

std::vector<FlowArrow> cellArrows(const std::vector<MixtureComponent>& components,
                                  double min_weight, double others_min_weight) {
  validate::check("min_weight", min_weight, Rule::closed(0, 1));
  validate::check("others_min_weight", others_min_weight, Rule::closed(0, 1));
  std::vector<FlowArrow> out;
  if (components.empty()) return out;
  std::size_t top = 0;
  for (std::size_t k = 1; k < components.size(); ++k)
    if (components[k].weight > components[top].weight) top = k;
  const auto arrow = [&](std::size_t k) {
    const auto& c = components[k];
    return FlowArrow{c.mean(0), c.mean(1), c.weight, k == top};
  };
  if (components[top].weight >= min_weight) out.push_back(arrow(top));
  const double others = std::max(min_weight, others_min_weight);
  std::vector<std::size_t> rest;
  for (std::size_t k = 0; k < components.size(); ++k)
    if (k != top && components[k].weight >= others) rest.push_back(k);
  std::stable_sort(rest.begin(), rest.end(), [&](std::size_t a, std::size_t b) {
    return components[a].weight > components[b].weight;
  });
  for (const std::size_t k : rest) out.push_back(arrow(k));
  return out;
}

std::vector<LegendEntry> flowLegend(double min_weight, double others_min_weight, bool mixtures) {
  validate::check("min_weight", min_weight, Rule::closed(0, 1));
  validate::check("others_min_weight", others_min_weight, Rule::closed(0, 1));
  const std::string what = mixtures ? "component" : "heading bin";
  const double others = std::max(min_weight, others_min_weight);
  std::vector<LegendEntry> l;
  l.push_back({"per cell: heaviest " + what + " (full colour = heading" +
                   (mixtures ? ", length = speed)" : ")"),
               Color::grey(60), 2});
  l.push_back({others >= 1.0
                   ? "no other " + what + " drawn"
                   : "other " + what + "s (paler) only with weight >= " + formatNumber(others),
               Color::grey(170), 1});
  return l;
}

std::size_t drawFlowField(Canvas& canvas, const MapOfDynamics& map, double t_s,
                          const FlowFieldStyle& style, const occupancy::OccupancyMap* mask) {
  if (!(std::isfinite(style.spacing_m) && style.spacing_m > 0.0))
    throw InvalidArgument("viz: flow field spacing_m must be > 0");
  const double arrow = style.arrow_m > 0.0 ? style.arrow_m : 0.8 * style.spacing_m;
  const WorldRect& w = canvas.world();
  std::size_t drawn = 0;
  for (double y = w.y_min + 0.5 * style.spacing_m; y < w.y_max; y += style.spacing_m)
    for (double x = w.x_min + 0.5 * style.spacing_m; x < w.x_max; x += style.spacing_m) {
      if (mask && !mask->isFree(x, y)) continue;
      double heading = 0.0, weight = 1.0;
      if (map.hasMixtures()) {
        const auto m = map.query(x, y, t_s);
        if (!m || m->empty()) continue;
        const auto& c = m->components()[m->heaviest()];
        heading = c.mean(1);
        weight = c.weight;
      } else {
        double best = -1e300;
        bool any = false;
        for (int k = 0; k < 8; ++k) {
          const auto ll = map.logLikelihood(x, y, t_s, Velocity{1.0, k * kPi / 4});
          if (ll && *ll > best) best = *ll, heading = k * kPi / 4, any = true;
        }
        if (!any) continue;
      }
      const double len = style.scale_by_weight ? arrow * std::max(0.25, weight) : arrow;
      canvas.headingArrow(x - 0.5 * len * std::cos(heading), y - 0.5 * len * std::sin(heading),
                          heading, len, style.thickness_px);
      ++drawn;
    }
  return drawn;
}

}  // namespace lhmp::viz
