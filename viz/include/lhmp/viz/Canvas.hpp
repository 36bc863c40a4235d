#pragma once
// Small drawing helpers for result pictures (docs/viz.md). A Canvas maps a rectangle of the map
// frame [m] to an image with margins for axes, title and legend; +y points up in the picture.
// Colours are RGB here and converted for OpenCV internally. Not thread-safe (one canvas per
// thread).

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "lhmp/occupancy/OccupancyMap.hpp"

namespace lhmp::viz {

/// An 8-bit RGB colour.
struct Color {
  std::uint8_t r = 0, g = 0, b = 0;
  static Color black() { return {0, 0, 0}; }
  static Color white() { return {255, 255, 255}; }
  static Color grey(std::uint8_t v) { return {v, v, v}; }
  static Color red() { return {214, 39, 40}; }
  static Color blue() { return {31, 119, 180}; }
  static Color green() { return {44, 160, 44}; }
  static Color orange() { return {255, 127, 14}; }
  static Color purple() { return {148, 103, 189}; }
};

/// Colour of a heading on a cyclic colour wheel (HSV hue = heading / 2π, full saturation and
/// value): 0 rad red, 2π/3 green, 4π/3 blue, continuous across 2π. Any finite angle is accepted.
Color headingColor(double heading_rad);

/// The i-th colour of a 10-colour qualitative palette (cycles).
Color paletteColor(std::size_t i);

/// A rectangle of the map frame in metres.
struct WorldRect {
  double x_min = 0.0, x_max = 1.0, y_min = 0.0, y_max = 1.0;
  /// Throws InvalidArgument unless finite with x_min < x_max and y_min < y_max.
  void validate() const;
};

struct CanvasOptions {
  double px_per_m = 20.0;   ///< drawing scale, > 0
  int margin_left_px = 70;  ///< room for y tick labels
  int margin_right_px = 20;
  int margin_top_px = 40;     ///< room for the title
  int margin_bottom_px = 50;  ///< room for x tick labels
  /// World y per unit of the y axis's quantity (> 0): 1 for maps (both axes in metres); a line
  /// plot draws its values × this, so that its height does not follow its value range, and
  /// axes() then labels the y ticks in the quantity's own units, on a tick of their own.
  double y_unit_scale = 1.0;
  Color background = Color::white();
  /// Throws InvalidArgument naming the field and the rule.
  void validate() const;
};

struct LegendEntry {
  std::string label;
  Color color;
  /// How the key is drawn: a line of thickness_px (dashed: in dashes; cased: on a black edge
  /// 2 px wider), or, with fill_alpha > 0, a box filled at that opacity and outlined in color;
  /// no key for thickness_px ≤ 0 without a fill (a line of text).
  int thickness_px = 3;
  bool dashed = false;
  bool cased = false;
  double fill_alpha = 0.0;
};

class Canvas {
 public:
  /// A blank canvas showing `world`. Throws InvalidArgument on bad options or a bad rectangle, or
  /// if the image would exceed 20000 px on a side.
  explicit Canvas(const WorldRect& world, const CanvasOptions& options = {});

  /// The constructor's checks without drawing anything: throws as the constructor would for this
  /// rectangle and these options (so a command can refuse a scale before its long work).
  static void checkSize(const WorldRect& world, const CanvasOptions& options);

  /// A canvas showing `world` (default: the whole map) with the occupancy map drawn in: free cells
  /// white, occupied black-ish grey, unknown light grey (raw states, before inflation).
  static Canvas overOccupancy(const occupancy::OccupancyMap& map, const CanvasOptions& options = {},
                              const WorldRect* world = nullptr);

  /// Draws an occupancy map's cells into the plot area (see overOccupancy()).
  void drawOccupancy(const occupancy::OccupancyMap& map, Color free = Color::white(),
                     Color occupied = Color::grey(60), Color unknown = Color::grey(200));

  /// Pixel position (sub-pixel) of a map point; points outside the world rectangle map outside the
  /// plot area.
  cv::Point2d toPixel(double x_m, double y_m) const;

  /// Connected line through the points [m]. Fewer than two points draws nothing.
  void polyline(const std::vector<cv::Point2d>& points_m, Color color, int thickness_px = 2);
  /// An arrow from (x, y) [m] along heading [rad] with the given length [m].
  void arrow(double x_m, double y_m, double heading_rad, double length_m, Color color,
             int thickness_px = 1, double tip_fraction = 0.3);
  /// arrow() coloured by headingColor(heading_rad).
  void headingArrow(double x_m, double y_m, double heading_rad, double length_m,
                    int thickness_px = 1);
  /// A dot of radius_px at (x, y) [m].
  void marker(double x_m, double y_m, Color color, int radius_px = 4, bool filled = true);
  /// Text with its lower-left corner at (x, y) [m].
  void text(double x_m, double y_m, const std::string& label, Color color = Color::black(),
            double scale = 0.45);

  /// Fills the area inside the closed rings [m] at opacity alpha ∈ [0, 1], anti-aliased, by the
  /// even-odd rule (a ring inside another is a hole). Only the plot area is touched, and where
  /// `clip` is given (CV_8U, the image's size, e.g. walkableMask()) each pixel's opacity is scaled
  /// by clip / 255: a region drawn over the map stops at its walls.
  void fillRegion(const std::vector<std::vector<cv::Point2d>>& rings_m, Color color, double alpha,
                  const cv::Mat* clip = nullptr);
  /// The rings' outlines (closed), anti-aliased, at opacity alpha, clipped like fillRegion().
  void outlineRegion(const std::vector<std::vector<cv::Point2d>>& rings_m, Color color,
                     int thickness_px = 1, double alpha = 1.0, const cv::Mat* clip = nullptr);
  /// A mask of the image's size (CV_8U): 255 on the plot pixels whose centre lies on a free cell
  /// of `map` (the walkable area, sampled as drawOccupancy() samples it), 0 elsewhere.
  cv::Mat walkableMask(const occupancy::OccupancyMap& map) const;

  /// Title centred above the plot area.
  void title(const std::string& text);
  /// A frame around the plot area with ticks and labels in metres every tick_m (0 = automatic:
  /// 1, 2 or 5 × 10^k giving about 8 ticks along the longer side).
  void axes(double tick_m = 0.0, const std::string& x_label = "x [m]",
            const std::string& y_label = "y [m]");
  /// A boxed legend in the top-right corner of the plot area.
  void legend(const std::vector<LegendEntry>& entries);
  /// A small heading colour wheel (radius_px) in the bottom-right corner of the plot area with
  /// the 0 rad direction marked, as the key for headingArrow().
  void headingWheel(int radius_px = 28);

  const WorldRect& world() const { return world_; }
  const CanvasOptions& options() const { return options_; }
  /// The image (CV_8UC3, BGR as OpenCV stores it).
  const cv::Mat& image() const { return image_; }
  cv::Mat& image() { return image_; }

  /// Encodes the image as PNG and writes it atomically (temp file in the same folder + rename).
  /// Throws IoError naming the path.
  void savePng(const std::string& path) const;

 private:
  cv::Scalar bgr(Color c) const { return cv::Scalar(c.b, c.g, c.r); }
  // Blends colour into the image by coverage (CV_8U over roi) · alpha · clip / 255.
  void blendCoverage(const cv::Mat& coverage, const cv::Rect& roi, Color color, double alpha,
                     const cv::Mat* clip);
  std::vector<std::vector<cv::Point>> toFixedPoint(
      const std::vector<std::vector<cv::Point2d>>& rings_m, cv::Rect& bounds) const;
  // fillRegion (outline_px 0) and outlineRegion (outline_px > 0); what names the caller in errors.
  void drawRegion(const std::vector<std::vector<cv::Point2d>>& rings_m, Color color, double alpha,
                  const cv::Mat* clip, int outline_px, const char* what);
  cv::Rect plotRect() const;
  WorldRect world_;
  CanvasOptions options_;
  int plot_w_ = 0, plot_h_ = 0;
  cv::Mat image_;
};

/// Writes bytes to path atomically (temporary file in the same folder, flushed, renamed over the
/// destination). Throws IoError; the destination is untouched on failure.
void writeBytesAtomically(const std::string& path, const std::vector<std::uint8_t>& bytes);

}  // namespace lhmp::viz
