#pragma once
// Drawing a map of dynamics as arrows (docs/viz.md).

#include "lhmp/mod/MapOfDynamics.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/viz/Canvas.hpp"

namespace lhmp::viz {

struct FlowFieldStyle {
  double spacing_m = 2.0;  ///< grid step of the arrows over the canvas' world rectangle
  double arrow_m = 0.0;    ///< arrow length; 0 = 0.8 · spacing
  int thickness_px = 1;
  bool scale_by_weight = true;  ///< arrow length × the heaviest component's weight
};

/// Draws, at each grid point of the canvas' world rectangle where the map answers (and, if mask is
/// given, the cell is free), an arrow along the mean heading of the heaviest mixture component,
/// coloured by heading (headingColor). Maps without mixtures (heading-only) draw the most probable
/// of 8 headings (logLikelihood at θ_k = kπ/4, speed 1 m/s). Returns the number of arrows drawn.
/// Throws InvalidArgument if spacing_m ≤ 0.
std::size_t drawFlowField(Canvas& canvas, const MapOfDynamics& map, double t_s,
                          const FlowFieldStyle& style = {},
                          const occupancy::OccupancyMap* mask = nullptr);

}  // namespace lhmp::viz
