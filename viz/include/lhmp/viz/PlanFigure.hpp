#pragma once
// The picture of flow-aware planning (lhmp plan --png, docs/planner.md): the occupancy map cropped
// to its walkable area, the flow field at the query time, and one or more paths drawn piece by
// piece in one colour where they go along the flow and another where they go against it.

#include <string>
#include <vector>

#include "lhmp/mod/MapOfDynamics.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/viz/Canvas.hpp"

namespace lhmp::viz {

/// One piece of a drawn path and how it goes: 1 against the flow, 0 along, −1 where the map has no
/// information (as the planner's against_flow_fraction counts it).
struct PathPiece {
  double x0_m = 0.0, y0_m = 0.0, x1_m = 0.0, y1_m = 0.0;
  int against = -1;
};

struct PlanFigurePath {
  std::string label;              ///< legend prefix, e.g. "flow-aware"
  std::vector<PathPiece> pieces;  ///< drawn coloured by `against`
  std::vector<cv::Point2d> line;  ///< drawn in `along` when pieces is empty
  int thickness_px = 3;
  Color along = Color::blue();
  Color against = Color::red();
  Color unknown = Color::grey(120);
};

struct PlanFigure {
  const occupancy::OccupancyMap* occupancy = nullptr;  ///< required (inflated or raw)
  const MapOfDynamics* map = nullptr;                  ///< flow field drawn if set
  double time_s = 0.0;                                 ///< the flow field's time
  std::vector<PlanFigurePath> paths;                   ///< drawn in order (last on top)
  double start_x_m = 0.0, start_y_m = 0.0, goal_x_m = 0.0, goal_y_m = 0.0;
  std::string title;
  double px_per_m = 10.0;
  double arrow_spacing_m = 2.0;
};

/// The usual pair: the flow-aware path (thick; blue along, red against) over the shortest path
/// (thin; light blue along, orange against).
PlanFigurePath awarePathStyle(std::string label, std::vector<PathPiece> pieces);
PlanFigurePath shortestPathStyle(std::string label, std::vector<PathPiece> pieces);

/// The world rectangle a plan figure of `occ` shows: the walkable cells' bounding box plus 2 m,
/// within the map.
WorldRect planFigureWorld(const occupancy::OccupancyMap& occ);

/// Throws the InvalidArgument drawPlanFigure would for this scale (a canvas over 20000 px a side),
/// without drawing: lhmp plan checks --png-px-per-m before it plans.
void checkPlanFigureScale(const occupancy::OccupancyMap& occ, double px_per_m);

/// Draws the figure and writes it as PNG (atomically). Throws InvalidArgument without an
/// occupancy map, IoError if the file cannot be written.
void drawPlanFigure(const PlanFigure& figure, const std::string& png_path);

/// One person of a prediction-aware plan (issue #36): what was observed up to T, the predicted
/// rollouts (the fan) and, when the recording holds it, where they actually went after T.
struct PersonFan {
  std::vector<cv::Point2d> observed;
  std::vector<std::vector<cv::Point2d>> rollouts;
  std::vector<cv::Point2d> actual;  ///< empty if unknown
};

/// A time tick on the robot's path: its position at T + `seconds_after_t`.
struct TimeTick {
  double x_m = 0.0, y_m = 0.0;
  double seconds_after_t = 0.0;
};

/// The plan figure with people: everything of drawPlanFigure, plus each person's predicted fan
/// (thin lines, one colour per person), their observed track (thick, same colour), their actual
/// future (dashed black-edged, same colour) and the robot path's time ticks labelled in seconds
/// after T. Throws like drawPlanFigure.
void drawPeoplePlanFigure(const PlanFigure& figure, const std::vector<PersonFan>& people,
                          const std::vector<TimeTick>& ticks, const std::string& png_path);

}  // namespace lhmp::viz
