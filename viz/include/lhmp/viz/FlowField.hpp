#pragma once
// Drawing a map of dynamics as arrows (docs/viz.md).

#include <vector>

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

/// One arrow of a flow-field picture (lhmp render): a mixture component's mean speed and heading,
/// its weight, and whether it is the cell's heaviest (dominant) component.
struct FlowArrow {
  double speed_mps = 0.0;
  double heading_rad = 0.0;
  double weight = 0.0;
  bool dominant = false;
};

/// The weight below which lhmp render draws no component but a cell's heaviest
/// (--others-min-weight): a second direction shows where it carries at least a quarter of the
/// motion.
inline constexpr double kDefaultOthersMinWeight = 0.25;

/// The arrows of one cell: its heaviest component (the first of equal weights) if its weight is at
/// least min_weight, then every other component whose weight is at least both min_weight and
/// others_min_weight, heaviest first. No components give no arrows. Throws InvalidArgument for a
/// threshold outside [0, 1] (naming it).
std::vector<FlowArrow> cellArrows(const std::vector<MixtureComponent>& components,
                                  double min_weight, double others_min_weight);

/// The key of a flow picture drawn with cellArrows (lhmp render): what the bold arrows are (the
/// heaviest component per cell, or heading bin for heading-only maps) and from which weight the
/// others are drawn (the larger of the two thresholds). Throws like cellArrows.
std::vector<LegendEntry> flowLegend(double min_weight, double others_min_weight, bool mixtures);

/// Draws, at each grid point of the canvas' world rectangle where the map answers (and, if mask is
/// given, the cell is free), an arrow along the mean heading of the heaviest mixture component,
/// coloured by heading (headingColor). Maps without mixtures (heading-only) draw the most probable
/// of 8 headings (logLikelihood at θ_k = kπ/4, speed 1 m/s). Returns the number of arrows drawn.
/// Throws InvalidArgument if spacing_m ≤ 0.
std::size_t drawFlowField(Canvas& canvas, const MapOfDynamics& map, double t_s,
                          const FlowFieldStyle& style = {},
                          const occupancy::OccupancyMap* mask = nullptr);

}  // namespace lhmp::viz
