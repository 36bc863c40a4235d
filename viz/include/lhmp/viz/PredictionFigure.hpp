#pragma once
// Pictures of long-term predictions (docs/viz.md): per shown trajectory its observed window, the
// ground truth, the k rollouts as a fan that fades with time, the point prediction and the
// highest-density regions of a Gaussian KDE of the rollouts' positions at the last horizon, filled
// translucent with a crisp smooth outline in the trajectory's own colour (KdeRegion.hpp) and, over
// an occupancy map, clipped to its walkable cells. Plain geometry in metres: the predictor's
// results are turned into PredictedCase by its report layer (lhmp_predictor_report).

#include <string>
#include <vector>

#include "lhmp/viz/Canvas.hpp"

namespace lhmp::viz {

/// One mode of a mixture forecast as drawn: its mean path, a line whose width grows with its
/// weight, labelled "π = W" at its end, and its 50 % regions at a few steps.
struct DrawnMode {
  std::vector<cv::Point2d> mean;  ///< from the last observed point on [m]
  double weight = 0.0;            ///< π_k ∈ [0, 1]
  /// The 50 % regions, each a closed ring [m] (a circle of radius 1.1774 σ for an isotropic
  /// Gaussian, a square |dx| + |dy| ≤ 1.6783 b for per-axis Laplace densities).
  std::vector<std::vector<cv::Point2d>> regions;
};

/// One predicted trajectory, every point in the map frame [m].
struct PredictedCase {
  std::vector<cv::Point2d> observed;  ///< the observed window, oldest first
  std::vector<cv::Point2d> truth;     ///< ground truth from the last observed point on
  /// Each rollout's positions, starting at the last observed point.
  std::vector<std::vector<cv::Point2d>> rollouts;
  std::vector<cv::Point2d> point_prediction;  ///< the scored point estimate, from the start
  std::vector<cv::Point2d> final_positions;   ///< rollouts' positions at the last horizon (KDE)
  std::vector<DrawnMode> modes;  ///< a mixture's modes, each in modeColor(its index); may be empty
};

/// The colour of a mixture's k-th mode: eight distinct colours (the palette's last ones first),
/// none of them the first trajectory's or grey; they repeat from the ninth mode on.
Color modeColor(std::size_t k);

struct PredictionFigureOptions {
  std::string title;
  std::string point_label = "point prediction";
  /// Probability masses whose highest-density regions are drawn (each in (0, 1]).
  std::vector<double> kde_masses = {0.5, 0.9};
  double kde_floor_m = 0.1;  ///< isotropic bandwidth floor [m], as the KDE-NLL metric's
  /// Cells along the longer side of the grid the regions' density levels are ranked on
  /// (kdeRegionLevel): 64 = predictor::kKdeRegionCells, so a truth lies inside a drawn region
  /// exactly when the KDE-coverage metric counts it inside (≥ 1).
  int kde_level_cells = 64;
  /// Opacity of the smallest region's fill; the k-th smallest of n is filled at (n − k + 1) / n of
  /// it, and each lies on the larger ones, so the inner regions show darker.
  double kde_fill_alpha = 0.14;
  double margin_m = 2.0;  ///< around the drawn geometry when there is no backdrop
  /// How far a rollout fades towards the background at its end (0: no fade, < 1).
  double fade = 0.8;
  /// Longest side of the picture without a backdrop [px] (the scale follows).
  double longest_side_px = 2000.0;
  /// With a backdrop: show only the drawn geometry ± margin_m at longest_side_px (false: the
  /// whole walkable area at the map's scale).
  bool crop_to_cases = false;
  /// The legend describes the modes (DrawnMode) instead of rollouts and KDE regions; with
  /// mode_weights given (one case), one entry "mode k: π = W" per mode.
  bool modes_legend = false;
  std::vector<double> mode_weights;
  std::string mode_region_label = "50 % regions";  ///< the legend's words for DrawnMode::regions
  /// Throws InvalidArgument naming the field and the rule.
  void validate() const;
};

/// The colour of the i-th shown trajectory (its truth, point prediction, rollouts and KDE
/// regions): the qualitative palette without its grey, the map's colour (cycles after 9).
Color trajectoryColor(std::size_t i);

/// Draws `cases` (over `backdrop` if given, otherwise over their own extent) and returns the
/// canvas. Back to front: the KDE regions' translucent fills, the rollouts, the regions' outlines
/// (each case in trajectoryColor(its index); over a backdrop, fill and outline only on its free
/// cells), then the modes (regions, then mean paths with their weight labels), truths, point
/// predictions and observed windows. Only cases given get regions; a
/// case with no final position gets none. Throws InvalidArgument for bad options.
Canvas drawPredictionFigure(const std::vector<PredictedCase>& cases,
                            const occupancy::OccupancyMap* backdrop,
                            const PredictionFigureOptions& options);

/// The legend drawPredictionFigure() puts in the picture's corner, top to bottom.
std::vector<LegendEntry> predictionLegend(const PredictionFigureOptions& options);

/// Draws `cases` (drawPredictionFigure) and writes the PNG atomically. Throws InvalidArgument for
/// bad options, IoError if the file cannot be written.
void savePredictionFigure(const std::vector<PredictedCase>& cases,
                          const occupancy::OccupancyMap* backdrop,
                          const PredictionFigureOptions& options, const std::string& png_path);

/// A polyline whose colour moves from `color` at its first point to `fade` of the way towards
/// `towards` at its last (segment by segment).
void fadingPolyline(Canvas& canvas, const std::vector<cv::Point2d>& points_m, Color color,
                    Color towards, double fade, int thickness_px = 1);

/// A polyline in dashes of dash_m [m] with gaps of half that, the pattern running on across its
/// vertices; cased: each dash on a black one 2 px wider. Fewer than two points draw nothing.
/// Throws InvalidArgument for dash_m ≤ 0.
void dashedPolyline(Canvas& canvas, const std::vector<cv::Point2d>& points_m, Color color,
                    int thickness_px, double dash_m, bool cased = false);

/// Highest-density-region outlines of a 2-D Gaussian KDE of `samples` as cell staircases (the
/// figure draws smooth ones: KdeRegion.hpp): bandwidth matrix
/// H = m^(−1/3) Σ̂ + floor_m² I (Scott's rule plus an isotropic floor, as the KDE-NLL metric),
/// the density evaluated on a grid of `cell_m` cells covering the samples ± 4 bandwidths; the
/// region is the set of cells of highest density whose mass reaches `mass` ∈ (0, 1]. Returns the
/// region's outlines as closed polylines in metres (empty for no samples). Throws
/// InvalidArgument for mass outside (0, 1], floor_m ≤ 0 or cell_m ≤ 0.
std::vector<std::vector<cv::Point2d>> kdeContours(const std::vector<cv::Point2d>& samples,
                                                  double floor_m, double mass, double cell_m);

}  // namespace lhmp::viz
