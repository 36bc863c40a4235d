#include "lhmp/viz/FlowField.hpp"

#include <cmath>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::viz {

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
