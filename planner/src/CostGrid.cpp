#include "lhmp/planner/CostGrid.hpp"

#include <algorithm>
#include <cmath>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Parallel.hpp"

namespace lhmp::planner {

CostGrid::CostGrid(const FlowCost& flow, double x0, double x1, double y0, double y1, double cell_m,
                   int heading_bins, const std::function<double(double, double)>& time_of,
                   int threads)
    : x0_(x0), y0_(y0), cell_m_(cell_m), bins_(heading_bins) {
  if (!(std::isfinite(x0) && std::isfinite(x1) && std::isfinite(y0) && std::isfinite(y1) &&
        x0 < x1 && y0 < y1))
    throw InvalidArgument("cost grid: empty or non-finite rectangle");
  if (!(std::isfinite(cell_m) && cell_m > 0.0))
    throw InvalidArgument("cost_cache_m = " + std::to_string(cell_m) + "; must be > 0");
  if (heading_bins < 4)
    throw InvalidArgument("cost grid heading bins = " + std::to_string(heading_bins) +
                          "; must be >= 4");
  cols_ = static_cast<int>(std::ceil((x1 - x0) / cell_m));
  rows_ = static_cast<int>(std::ceil((y1 - y0) / cell_m));
  const double entries = static_cast<double>(cols_) * rows_ * bins_;
  if (entries > static_cast<double>(1 << 28))
    throw InvalidArgument("cost grid of " + std::to_string(entries) +
                          " entries is too large; raise cost_cache_m");
  table_.assign(static_cast<std::size_t>(entries), 0.0f);
  const std::size_t cells = static_cast<std::size_t>(cols_) * rows_;
  std::vector<double> headings(bins_);
  for (int k = 0; k < bins_; ++k) headings[k] = kTwoPi * k / bins_;
  parallelChunks(cells, threads, [&](std::size_t b, std::size_t e, int) {
    std::vector<double> tmp(bins_);
    for (std::size_t i = b; i < e; ++i) {
      const int r = static_cast<int>(i / cols_), c = static_cast<int>(i % cols_);
      const double x = x0_ + (c + 0.5) * cell_m_, y = y0_ + (r + 0.5) * cell_m_;
      const double t = time_of(x, y);
      float* out = &table_[i * bins_];
      flow.costs(x, y, t, headings.data(), bins_, tmp.data());
      for (int k = 0; k < bins_; ++k) out[k] = static_cast<float>(tmp[k]);
    }
  });
}

double CostGrid::cost(double x_m, double y_m, double heading_rad) const {
  const double fc = (x_m - x0_) / cell_m_, fr = (y_m - y0_) / cell_m_;
  if (!(fc >= 0.0 && fr >= 0.0 && fc < cols_ && fr < rows_)) return 0.0;
  const std::size_t i = static_cast<std::size_t>(fr) * cols_ + static_cast<std::size_t>(fc);
  const float* v = &table_[i * bins_];
  const double u = wrapTo2Pi(heading_rad) / kTwoPi * bins_;
  const int k0 = static_cast<int>(u) % bins_;
  const int k1 = (k0 + 1) % bins_;
  const double f = u - std::floor(u);
  return (1.0 - f) * v[k0] + f * v[k1];
}

double CostGrid::costBilinear(double x_m, double y_m, double heading_rad) const {
  const double fc = (x_m - x0_) / cell_m_, fr = (y_m - y0_) / cell_m_;
  if (!(fc >= 0.0 && fr >= 0.0 && fc < cols_ && fr < rows_)) return 0.0;
  const double gc = fc - 0.5, gr = fr - 0.5;  // in cell-centre coordinates
  const int c0 = static_cast<int>(std::floor(gc)), r0 = static_cast<int>(std::floor(gr));
  const double wc = gc - c0, wr = gr - r0;
  const double u = wrapTo2Pi(heading_rad) / kTwoPi * bins_;
  const int k0 = static_cast<int>(u) % bins_;
  const int k1 = (k0 + 1) % bins_;
  const double f = u - std::floor(u);
  const auto at = [&](int r, int c) {
    r = std::clamp(r, 0, rows_ - 1), c = std::clamp(c, 0, cols_ - 1);
    const float* v = &table_[(static_cast<std::size_t>(r) * cols_ + c) * bins_];
    return (1.0 - f) * v[k0] + f * v[k1];
  };
  return (1.0 - wr) * ((1.0 - wc) * at(r0, c0) + wc * at(r0, c0 + 1)) +
         wr * ((1.0 - wc) * at(r0 + 1, c0) + wc * at(r0 + 1, c0 + 1));
}

}  // namespace lhmp::planner
