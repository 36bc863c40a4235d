#pragma once
// A precomputed table of a FlowCost over a rectangle: c_mod at each cell centre for K headings,
// looked up as nearest cell × linear interpolation in heading (cyclic). It trades exactness for
// speed where a map query is expensive (NeMo evaluates a network per query); for a discrete map a
// query costs about as much (docs/benchmarks/planner.md). The query time of each cell comes from a
// function of position, so the table serves both time modes (fixed T, or T + straight-line distance
// / v_max).

#include <functional>
#include <vector>

#include "lhmp/planner/FlowCost.hpp"

namespace lhmp::planner {

class CostGrid {
 public:
  /// Tabulates flow over [x0, x1] × [y0, y1] with square cells of cell_m and heading_bins headings
  /// θ_k = 2πk/K, querying the map at time time_of(x, y) at each cell centre; threads as
  /// lhmp::parallelChunks. Throws InvalidArgument on a bad rectangle, cell_m ≤ 0, K < 4 or a
  /// table above 2^28 entries.
  CostGrid(const FlowCost& flow, double x0, double x1, double y0, double y1, double cell_m,
           int heading_bins, const std::function<double(double, double)>& time_of, int threads = 0);

  /// c_mod at (x, y) for heading α: the nearest cell's values interpolated linearly between the
  /// two neighbouring tabulated headings. Outside the rectangle: 0 (as "no information").
  double cost(double x_m, double y_m, double heading_rad) const;

  /// cost() interpolated bilinearly between the four nearest cell centres (clamped at the
  /// rectangle's edge; outside it 0): continuous in position, so a local optimiser (astar_refine)
  /// does not settle on a cell edge where the nearest-cell table says "along" but the map does not.
  double costBilinear(double x_m, double y_m, double heading_rad) const;

  int cols() const { return cols_; }
  int rows() const { return rows_; }
  int headingBins() const { return bins_; }
  double cellSize() const { return cell_m_; }

 private:
  double x0_, y0_, cell_m_;
  int cols_, rows_, bins_;
  std::vector<float> table_;  // (row·cols + col)·bins + k
};

}  // namespace lhmp::planner
