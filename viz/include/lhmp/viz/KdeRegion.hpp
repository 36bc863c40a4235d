#pragma once
// Smooth highest-density regions of a 2-D Gaussian KDE for the prediction figure (docs/viz.md):
// the density level of the region of mass α exactly as the KDE-coverage metric of lhmp predict
// ranks its grid (kdeRegionLevel), the density sampled on a fine grid (kdeDensityGrid), and that
// level set traced by marching squares with linear interpolation along the cell edges
// (levelSet), so the outline is a smooth curve through points on the level set instead of a
// staircase of cells. Plain geometry in metres; kdeContours (PredictionFigure.hpp) is unchanged.

#include <opencv2/core.hpp>
#include <vector>

#include "lhmp/viz/Canvas.hpp"

namespace lhmp::viz {

/// A 2-D Gaussian KDE with bandwidth matrix H = m^(−1/3) Σ̂ + floor_m² I (Σ̂ the sample
/// covariance with m − 1, 0 for one sample): Scott's rule plus an isotropic floor, as kdeContours
/// and the KDE-NLL metric (docs/predictor.md).
class GaussianKde2 {
 public:
  /// Throws InvalidArgument for no sample, a non-finite sample or floor_m ≤ 0.
  GaussianKde2(std::vector<cv::Point2d> samples, double floor_m);

  /// Unnormalised density Σ_j exp(−½ d_jᵀ H⁻¹ d_j), d_j = (x, y) − sample j: the ranking of
  /// places is all a highest-density region needs.
  double density(double x_m, double y_m) const;

  /// The samples' bounding box grown by 4 bandwidths (4 √H_xx, 4 √H_yy): the metric's grid.
  WorldRect extent() const;

  const std::vector<cv::Point2d>& samples() const { return samples_; }
  double hxx() const { return hxx_; }
  double hyy() const { return hyy_; }
  double hxy() const { return hxy_; }

 private:
  std::vector<cv::Point2d> samples_;
  double hxx_ = 0.0, hyy_ = 0.0, hxy_ = 0.0;  // H
  double ixx_ = 0.0, iyy_ = 0.0, ixy_ = 0.0;  // H⁻¹
};

/// The density level of the KDE's highest-density region of mass `mass` ∈ (0, 1], ranked as the
/// KDE-coverage metric (predictor::kdeScore, kde_coverage_50/90) ranks it: the density at the
/// centres of square cells over extent(), `cells` along its longer side (the metric uses
/// predictor::kKdeRegionCells), the cells taken highest first; the level is the density of the
/// cell at which their summed density first reaches `mass` of the grid's total. A point lies in
/// the region when density() there is at least the level (0 when every cell underflows). Throws
/// InvalidArgument for mass outside (0, 1] or cells < 1.
double kdeRegionLevel(const GaussianKde2& kde, double mass, int cells);

/// Values on the nodes of a regular grid: node (i, j) at (x0_m + i·cell_m, y0_m + j·cell_m),
/// i ∈ [0, nx), j ∈ [0, ny), stored row by row (values[j·nx + i]).
struct ScalarGrid {
  double x0_m = 0.0, y0_m = 0.0, cell_m = 1.0;
  int nx = 0, ny = 0;
  std::vector<double> values;
  double at(int i, int j) const { return values[static_cast<std::size_t>(j) * nx + i]; }
};

/// density() of the KDE on the nodes of a grid of square cells of cell_m over extent(), coarser
/// where that would take more than max_cells cells (the cell then √(area / max_cells), so a long
/// thin KDE keeps its narrow side resolved). Throws InvalidArgument for cell_m ≤ 0 or
/// max_cells < 4.
ScalarGrid kdeDensityGrid(const GaussianKde2& kde, double cell_m, int max_cells = 160000);

/// The outlines of {v ≥ level} of a grid sampled on its nodes, by marching squares: each crossing
/// lies on a cell edge where the linear interpolation of the two nodes' values equals the level,
/// ambiguous (saddle) cells are split by the mean of their four nodes, and the grid is closed by
/// a ring of values below the level, so every outline is a closed polyline (first point repeated
/// last) in metres. Holes are outlines of their own: fill the result with the even-odd rule.
/// Empty if no node reaches the level. Throws InvalidArgument for a grid whose values do not
/// match nx · ny or a non-finite level.
std::vector<std::vector<cv::Point2d>> levelSet(const ScalarGrid& grid, double level);

}  // namespace lhmp::viz
