#pragma once
// Curves over a shared x axis (e.g. ADE [m] over the horizon [s]), one colour per series from the
// palette, markers at the data points, the legend to the right (docs/viz.md). Each axis has its
// own scale and ticks: the data area is width_px wide and height_fraction of that tall, whatever
// the values' range.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace lhmp::viz {

struct PlotSeries {
  std::string label;
  std::vector<cv::Point2d> points;  ///< (x, y), in the order drawn
  bool markers = true;              ///< a marker at every point
};

struct LinePlotOptions {
  std::string title;
  std::string x_label = "x";
  std::string y_label = "y";
  bool include_origin = true;     ///< axes start at (0, 0); otherwise at the data's minimum
  double width_px = 900.0;        ///< width of the data area (legend room included)
  double height_fraction = 0.55;  ///< height of the data area / its width, in (0, 4]
};

/// Draws the series and writes the PNG atomically. Throws InvalidArgument without series or
/// with a non-finite point, IoError if the file cannot be written.
void saveLinePlot(const std::vector<PlotSeries>& series, const LinePlotOptions& options,
                  const std::string& png_path);

}  // namespace lhmp::viz
