#pragma once
// Pictures of long-term predictions (docs/viz.md): per shown trajectory its observed window, the
// ground truth, the k rollouts as a fan that fades with time, the point prediction and contours
// of a Gaussian KDE of the rollouts' positions at the last horizon. Plain geometry in metres: the
// predictor's results are turned into PredictedCase by its report layer (lhmp_predictor_report).

#include <string>
#include <vector>

#include "lhmp/viz/Canvas.hpp"

namespace lhmp::viz {

/// One predicted trajectory, every point in the map frame [m].
struct PredictedCase {
  std::vector<cv::Point2d> observed;  ///< the observed window, oldest first
  std::vector<cv::Point2d> truth;     ///< ground truth from the last observed point on
  /// Each rollout's positions, starting at the last observed point.
  std::vector<std::vector<cv::Point2d>> rollouts;
  std::vector<cv::Point2d> point_prediction;  ///< the scored point estimate, from the start
  std::vector<cv::Point2d> final_positions;   ///< rollouts' positions at the last horizon (KDE)
};

struct PredictionFigureOptions {
  std::string title;
  std::string point_label = "point prediction";
  /// Probability masses whose highest-density regions are outlined (each in (0, 1]).
  std::vector<double> kde_masses = {0.5, 0.9};
  double kde_floor_m = 0.1;  ///< isotropic bandwidth floor [m], as the KDE-NLL metric's
  double margin_m = 2.0;     ///< around the drawn geometry when there is no backdrop
  /// How far a rollout fades towards the background at its end (0: no fade, < 1).
  double fade = 0.8;
  /// Longest side of the picture without a backdrop [px] (the scale follows).
  double longest_side_px = 2000.0;
  /// Throws InvalidArgument naming the field and the rule.
  void validate() const;
};

/// Draws `cases` (over `backdrop` if given, otherwise over their own extent) and writes the PNG
/// atomically. Throws InvalidArgument for bad options, IoError if the file cannot be written.
void savePredictionFigure(const std::vector<PredictedCase>& cases,
                          const occupancy::OccupancyMap* backdrop,
                          const PredictionFigureOptions& options, const std::string& png_path);

/// A polyline whose colour moves from `color` at its first point to `fade` of the way towards
/// `towards` at its last (segment by segment).
void fadingPolyline(Canvas& canvas, const std::vector<cv::Point2d>& points_m, Color color,
                    Color towards, double fade, int thickness_px = 1);

/// Highest-density-region outlines of a 2-D Gaussian KDE of `samples`: bandwidth matrix
/// H = m^(−1/3) Σ̂ + floor_m² I (Scott's rule plus an isotropic floor, as the KDE-NLL metric),
/// the density evaluated on a grid of `cell_m` cells covering the samples ± 4 bandwidths; the
/// region is the set of cells of highest density whose mass reaches `mass` ∈ (0, 1]. Returns the
/// region's outlines as closed polylines in metres (empty for no samples). Throws
/// InvalidArgument for mass outside (0, 1], floor_m ≤ 0 or cell_m ≤ 0.
std::vector<std::vector<cv::Point2d>> kdeContours(const std::vector<cv::Point2d>& samples,
                                                  double floor_m, double mass, double cell_m);

}  // namespace lhmp::viz
