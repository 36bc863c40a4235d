#include "lhmp/viz/LinePlot.hpp"

#include <algorithm>
#include <cmath>

#include "lhmp/mod/Error.hpp"
#include "lhmp/viz/Canvas.hpp"

namespace lhmp::viz {

void saveLinePlot(const std::vector<PlotSeries>& series, const LinePlotOptions& options,
                  const std::string& png_path) {
  if (series.empty()) throw InvalidArgument("saveLinePlot: no series to draw");
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& s : series)
    for (const auto& p : s.points) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y))
        throw InvalidArgument("saveLinePlot: series '" + s.label + "' has a non-finite point");
      x0 = std::min(x0, p.x);
      x1 = std::max(x1, p.x);
      y0 = std::min(y0, p.y);
      y1 = std::max(y1, p.y);
    }
  if (!(x0 <= x1)) x0 = 0.0, x1 = 1.0, y0 = 0.0, y1 = 1.0;  // no points at all
  if (options.include_origin) {
    x0 = std::min(x0, 0.0);
    y0 = std::min(y0, 0.0);
  }
  if (!(x1 > x0)) x1 = x0 + 1.0;
  if (!(y1 > y0)) y1 = y0 + 1.0;
  // Room on the right for the legend, so it does not hide the right end of the curves.
  const double span_x = x1 - x0, span_y = y1 - y0;
  WorldRect w{x0, x1 + 0.45 * span_x, y0, y1 + 0.1 * span_y};
  CanvasOptions co;
  co.px_per_m = options.width_px / (w.x_max - w.x_min);  // one scale for both axes' units
  co.margin_right_px = 40;
  Canvas canvas(w, co);
  std::vector<LegendEntry> legend;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const auto color = paletteColor(i);
    canvas.polyline(series[i].points, color, 2);
    if (series[i].markers)
      for (const auto& p : series[i].points) canvas.marker(p.x, p.y, color, 3);
    legend.push_back({series[i].label, color});
  }
  canvas.title(options.title);
  canvas.axes(0.0, options.x_label, options.y_label);
  canvas.legend(legend);
  canvas.savePng(png_path);
}

}  // namespace lhmp::viz
