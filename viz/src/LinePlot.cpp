#include "lhmp/viz/LinePlot.hpp"

#include <algorithm>
#include <cmath>

#include "lhmp/mod/Error.hpp"
#include "lhmp/viz/Canvas.hpp"

namespace lhmp::viz {

void saveLinePlot(const std::vector<PlotSeries>& series, const LinePlotOptions& options,
                  const std::string& png_path) {
  if (series.empty()) throw InvalidArgument("saveLinePlot: no series to draw");
  if (!(options.width_px >= 50 && options.width_px <= 10000))
    throw InvalidArgument("saveLinePlot: width_px = " + std::to_string(options.width_px) +
                          "; must be in [50, 10000]");
  if (!(options.height_fraction > 0 && options.height_fraction <= 4))
    throw InvalidArgument("saveLinePlot: height_fraction = " +
                          std::to_string(options.height_fraction) + "; must be in (0, 4]");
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
  // Room on the right for the legend, so it does not hide the right end of the curves. The y
  // axis has a scale of its own (CanvasOptions::y_unit_scale): the data area is
  // height_fraction × its width whatever the values' range (one scale for both made a 10 km ADE
  // curve 113 884 px tall, and a range of 0.01 a strip of a few pixels).
  const double span_x = x1 - x0, span_y = y1 - y0;
  const double wx = 1.45 * span_x, ys = options.height_fraction * wx / (1.1 * span_y);
  WorldRect w{x0, x1 + 0.45 * span_x, y0 * ys, (y1 + 0.1 * span_y) * ys};
  CanvasOptions co;
  co.px_per_m = options.width_px / (w.x_max - w.x_min);
  co.y_unit_scale = ys;
  co.margin_right_px = 40;
  Canvas canvas(w, co);
  std::vector<LegendEntry> legend;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const auto color = paletteColor(i);
    std::vector<cv::Point2d> drawn = series[i].points;
    for (auto& p : drawn) p.y *= ys;
    canvas.polyline(drawn, color, 2);
    if (series[i].markers)
      for (const auto& p : drawn) canvas.marker(p.x, p.y, color, 3);
    legend.push_back({series[i].label, color});
  }
  canvas.title(options.title);
  canvas.axes(0.0, options.x_label, options.y_label);
  canvas.legend(legend);
  canvas.savePng(png_path);
}

}  // namespace lhmp::viz
