#include "lhmp/viz/Canvas.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/AtomicFile.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::viz {
namespace {

constexpr int kMaxSidePx = 20000;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

std::string tickLabel(double v) {
  if (std::abs(v) < 1e-9) v = 0.0;
  std::ostringstream os;
  os << v;
  return os.str();
}

double niceTick(double span) {
  const double raw = span / 8.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

}  // namespace

Color headingColor(double heading_rad) {
  const double h = wrapTo2Pi(heading_rad) / kTwoPi * 6.0;  // sector in [0, 6)
  const int i = static_cast<int>(std::floor(h)) % 6;
  const double f = h - std::floor(h);
  const auto u = [](double v) { return static_cast<std::uint8_t>(std::lround(255.0 * v)); };
  switch (i) {
    case 0:
      return {255, u(f), 0};
    case 1:
      return {u(1.0 - f), 255, 0};
    case 2:
      return {0, 255, u(f)};
    case 3:
      return {0, u(1.0 - f), 255};
    case 4:
      return {u(f), 0, 255};
    default:
      return {255, 0, u(1.0 - f)};
  }
}

Color paletteColor(std::size_t i) {
  static const Color kPalette[10] = {
      {31, 119, 180}, {255, 127, 14},  {44, 160, 44},   {214, 39, 40},  {148, 103, 189},
      {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  return kPalette[i % 10];
}

void WorldRect::validate() const {
  if (!(std::isfinite(x_min) && std::isfinite(x_max) && x_min < x_max))
    throw InvalidArgument("viz: world x range [" + num(x_min) + ", " + num(x_max) +
                          "]; must be finite with x_min < x_max");
  if (!(std::isfinite(y_min) && std::isfinite(y_max) && y_min < y_max))
    throw InvalidArgument("viz: world y range [" + num(y_min) + ", " + num(y_max) +
                          "]; must be finite with y_min < y_max");
}

void CanvasOptions::validate() const {
  if (!(std::isfinite(px_per_m) && px_per_m > 0.0))
    throw InvalidArgument("viz: px_per_m = " + num(px_per_m) + "; must be > 0");
  if (!(std::isfinite(y_unit_scale) && y_unit_scale > 0.0))
    throw InvalidArgument("viz: y_unit_scale = " + num(y_unit_scale) + "; must be > 0");
  for (auto [name, v] :
       {std::pair{"margin_left_px", margin_left_px}, std::pair{"margin_right_px", margin_right_px},
        std::pair{"margin_top_px", margin_top_px}, std::pair{"margin_bottom_px", margin_bottom_px}})
    if (v < 0 || v > 2000)
      throw InvalidArgument(std::string("viz: ") + name + " = " + std::to_string(v) +
                            "; must be in [0, 2000]");
}

namespace {

// The plot area and the whole image [px], checked against kMaxSidePx.
struct CanvasSize {
  double w, h, total_w, total_h;
};

CanvasSize measure(const WorldRect& world, const CanvasOptions& options) {
  world.validate();
  options.validate();
  CanvasSize s;
  s.w = std::ceil((world.x_max - world.x_min) * options.px_per_m);
  s.h = std::ceil((world.y_max - world.y_min) * options.px_per_m);
  s.total_w = s.w + options.margin_left_px + options.margin_right_px;
  s.total_h = s.h + options.margin_top_px + options.margin_bottom_px;
  if (s.total_w > kMaxSidePx || s.total_h > kMaxSidePx)
    throw InvalidArgument("viz: canvas of " + num(s.total_w) + " x " + num(s.total_h) +
                          " px exceeds " + std::to_string(kMaxSidePx) +
                          " px a side; lower px_per_m");
  return s;
}

}  // namespace

void Canvas::checkSize(const WorldRect& world, const CanvasOptions& options) {
  measure(world, options);
}

Canvas::Canvas(const WorldRect& world, const CanvasOptions& options)
    : world_(world), options_(options) {
  const auto [w, h, total_w, total_h] = measure(world_, options_);
  plot_w_ = std::max(1, static_cast<int>(w));
  plot_h_ = std::max(1, static_cast<int>(h));
  image_ = cv::Mat(static_cast<int>(total_h), static_cast<int>(total_w), CV_8UC3,
                   bgr(options_.background));
}

Canvas Canvas::overOccupancy(const occupancy::OccupancyMap& map, const CanvasOptions& options,
                             const WorldRect* world) {
  const WorldRect full{map.originX(), map.maxX(), map.originY(), map.maxY()};
  Canvas c(world ? *world : full, options);
  c.drawOccupancy(map);
  return c;
}

cv::Rect Canvas::plotRect() const {
  return {options_.margin_left_px, options_.margin_top_px, plot_w_, plot_h_};
}

cv::Point2d Canvas::toPixel(double x_m, double y_m) const {
  return {options_.margin_left_px + (x_m - world_.x_min) * options_.px_per_m,
          options_.margin_top_px + (world_.y_max - y_m) * options_.px_per_m};
}

void Canvas::drawOccupancy(const occupancy::OccupancyMap& map, Color free, Color occupied,
                           Color unknown) {
  const cv::Rect pr = plotRect();
  const cv::Vec3b colours[3] = {{free.b, free.g, free.r},
                                {occupied.b, occupied.g, occupied.r},
                                {unknown.b, unknown.g, unknown.r}};
  // Sample the map at each plot pixel's centre (nearest cell), so any scale works.
  for (int py = 0; py < pr.height; ++py) {
    const double y = world_.y_max - (py + 0.5) / options_.px_per_m;
    auto* row = image_.ptr<cv::Vec3b>(pr.y + py);
    for (int px = 0; px < pr.width; ++px) {
      const double x = world_.x_min + (px + 0.5) / options_.px_per_m;
      const auto cell = map.cellAt(x, y);
      if (!cell) continue;
      row[pr.x + px] = colours[static_cast<int>(map.state(cell->row, cell->col))];
    }
  }
}

void Canvas::polyline(const std::vector<cv::Point2d>& points_m, Color color, int thickness_px) {
  if (points_m.size() < 2) return;
  constexpr int kShift = 4;  // sub-pixel precision for anti-aliased lines
  std::vector<cv::Point> pts;
  pts.reserve(points_m.size());
  for (const auto& p : points_m) {
    const cv::Point2d q = toPixel(p.x, p.y);
    pts.emplace_back(static_cast<int>(std::lround(q.x * (1 << kShift))),
                     static_cast<int>(std::lround(q.y * (1 << kShift))));
  }
  cv::polylines(image_, std::vector<std::vector<cv::Point>>{pts}, false, bgr(color),
                std::max(1, thickness_px), cv::LINE_AA, kShift);
}

namespace {
constexpr int kShiftBits = 4;  // sub-pixel precision of anti-aliased polygons
}  // namespace

std::vector<std::vector<cv::Point>> Canvas::toFixedPoint(
    const std::vector<std::vector<cv::Point2d>>& rings_m, cv::Rect& bounds) const {
  std::vector<std::vector<cv::Point>> out;
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& ring : rings_m) {
    if (ring.size() < 2) continue;
    std::vector<cv::Point> pts;
    pts.reserve(ring.size());
    for (const auto& p : ring) {
      const cv::Point2d q = toPixel(p.x, p.y);
      // Far outside the image: clamp so fixed-point coordinates cannot overflow.
      const double qx = std::clamp(q.x, -4.0 * image_.cols, 5.0 * image_.cols);
      const double qy = std::clamp(q.y, -4.0 * image_.rows, 5.0 * image_.rows);
      x0 = std::min(x0, qx), x1 = std::max(x1, qx), y0 = std::min(y0, qy), y1 = std::max(y1, qy);
      pts.emplace_back(static_cast<int>(std::lround(qx * (1 << kShiftBits))),
                       static_cast<int>(std::lround(qy * (1 << kShiftBits))));
    }
    out.push_back(std::move(pts));
  }
  bounds = cv::Rect();
  if (out.empty()) return out;
  const cv::Rect pr = plotRect();
  const int bx0 = std::max(pr.x, static_cast<int>(std::floor(x0)) - 3);
  const int by0 = std::max(pr.y, static_cast<int>(std::floor(y0)) - 3);
  const int bx1 = std::min(pr.x + pr.width, static_cast<int>(std::ceil(x1)) + 4);
  const int by1 = std::min(pr.y + pr.height, static_cast<int>(std::ceil(y1)) + 4);
  if (bx1 > bx0 && by1 > by0) bounds = cv::Rect(bx0, by0, bx1 - bx0, by1 - by0);
  return out;
}

void Canvas::blendCoverage(const cv::Mat& coverage, const cv::Rect& roi, Color color, double alpha,
                           const cv::Mat* clip) {
  const double k = std::clamp(alpha, 0.0, 1.0) / 255.0;
  const double cb = color.b, cg = color.g, cr = color.r;
  for (int y = 0; y < roi.height; ++y) {
    const auto* cov = coverage.ptr<std::uint8_t>(y);
    const auto* cl = clip ? clip->ptr<std::uint8_t>(roi.y + y) + roi.x : nullptr;
    auto* px = image_.ptr<cv::Vec3b>(roi.y + y) + roi.x;
    for (int x = 0; x < roi.width; ++x) {
      if (!cov[x] || (cl && !cl[x])) continue;
      const double a = k * cov[x] * (cl ? cl[x] / 255.0 : 1.0);
      px[x][0] = static_cast<std::uint8_t>(std::lround((1.0 - a) * px[x][0] + a * cb));
      px[x][1] = static_cast<std::uint8_t>(std::lround((1.0 - a) * px[x][1] + a * cg));
      px[x][2] = static_cast<std::uint8_t>(std::lround((1.0 - a) * px[x][2] + a * cr));
    }
  }
}

void Canvas::drawRegion(const std::vector<std::vector<cv::Point2d>>& rings_m, Color color,
                        double alpha, const cv::Mat* clip, int outline_px, const char* what) {
  if (clip && (clip->type() != CV_8UC1 || clip->size() != image_.size()))
    throw InvalidArgument(std::string("viz: ") + what +
                          "'s clip mask must be CV_8U of the image's size");
  cv::Rect roi;
  auto rings = toFixedPoint(rings_m, roi);
  if (roi.empty()) return;
  for (auto& ring : rings)
    for (auto& p : ring) p -= cv::Point(roi.x << kShiftBits, roi.y << kShiftBits);
  cv::Mat coverage = cv::Mat::zeros(roi.size(), CV_8UC1);
  if (outline_px > 0)
    cv::polylines(coverage, rings, true, cv::Scalar(255), outline_px, cv::LINE_AA, kShiftBits);
  else
    cv::fillPoly(coverage, rings, cv::Scalar(255), cv::LINE_AA, kShiftBits);
  blendCoverage(coverage, roi, color, alpha, clip);
}

void Canvas::fillRegion(const std::vector<std::vector<cv::Point2d>>& rings_m, Color color,
                        double alpha, const cv::Mat* clip) {
  drawRegion(rings_m, color, alpha, clip, 0, "fillRegion");
}

void Canvas::outlineRegion(const std::vector<std::vector<cv::Point2d>>& rings_m, Color color,
                           int thickness_px, double alpha, const cv::Mat* clip) {
  drawRegion(rings_m, color, alpha, clip, std::max(1, thickness_px), "outlineRegion");
}

cv::Mat Canvas::walkableMask(const occupancy::OccupancyMap& map) const {
  cv::Mat mask = cv::Mat::zeros(image_.size(), CV_8UC1);
  const cv::Rect pr = plotRect();
  for (int py = 0; py < pr.height; ++py) {
    const double y = world_.y_max - (py + 0.5) / options_.px_per_m;
    auto* row = mask.ptr<std::uint8_t>(pr.y + py);
    for (int px = 0; px < pr.width; ++px) {
      const double x = world_.x_min + (px + 0.5) / options_.px_per_m;
      const auto cell = map.cellAt(x, y);
      if (cell && map.state(cell->row, cell->col) == occupancy::CellState::kFree)
        row[pr.x + px] = 255;
    }
  }
  return mask;
}

void Canvas::arrow(double x_m, double y_m, double heading_rad, double length_m, Color color,
                   int thickness_px, double tip_fraction) {
  const cv::Point2d a = toPixel(x_m, y_m);
  const cv::Point2d b =
      toPixel(x_m + length_m * std::cos(heading_rad), y_m + length_m * std::sin(heading_rad));
  cv::arrowedLine(image_, a, b, bgr(color), std::max(1, thickness_px), cv::LINE_AA, 0,
                  tip_fraction);
}

void Canvas::headingArrow(double x_m, double y_m, double heading_rad, double length_m,
                          int thickness_px) {
  arrow(x_m, y_m, heading_rad, length_m, headingColor(heading_rad), thickness_px);
}

void Canvas::marker(double x_m, double y_m, Color color, int radius_px, bool filled) {
  cv::circle(image_, toPixel(x_m, y_m), std::max(1, radius_px), bgr(color), filled ? cv::FILLED : 1,
             cv::LINE_AA);
}

void Canvas::text(double x_m, double y_m, const std::string& label, Color color, double scale) {
  cv::putText(image_, label, toPixel(x_m, y_m), kFont, scale, bgr(color), 1, cv::LINE_AA);
}

void Canvas::title(const std::string& text) {
  int base = 0;
  const double scale = 0.6;
  const cv::Size sz = cv::getTextSize(text, kFont, scale, 1, &base);
  const int x = std::max(2, options_.margin_left_px + (plot_w_ - sz.width) / 2);
  const int y = std::max(sz.height + 2, options_.margin_top_px - 12);
  cv::putText(image_, text, cv::Point(x, y), kFont, scale, bgr(Color::black()), 1, cv::LINE_AA);
}

void Canvas::axes(double tick_m, const std::string& x_label, const std::string& y_label) {
  const cv::Rect pr = plotRect();
  const cv::Scalar ink = bgr(Color::black());
  cv::rectangle(image_, pr, ink, 1);
  if (!(tick_m > 0.0) || !std::isfinite(tick_m))
    tick_m = niceTick(std::max(world_.x_max - world_.x_min, world_.y_max - world_.y_min));
  const double scale = 0.4;
  for (double x = std::ceil(world_.x_min / tick_m) * tick_m; x <= world_.x_max + 1e-9;
       x += tick_m) {
    const int px = static_cast<int>(std::lround(toPixel(x, 0).x));
    cv::line(image_, {px, pr.y + pr.height}, {px, pr.y + pr.height + 5}, ink, 1);
    int base = 0;
    const std::string s = tickLabel(x);
    const cv::Size sz = cv::getTextSize(s, kFont, scale, 1, &base);
    cv::putText(image_, s, {px - sz.width / 2, pr.y + pr.height + 8 + sz.height}, kFont, scale, ink,
                1, cv::LINE_AA);
  }
  // The y ticks in the y quantity's units: the same tick as x for maps (y_unit_scale 1), a tick
  // of their own for a line plot.
  const double ys = options_.y_unit_scale;
  const double tick_y = ys == 1.0 ? tick_m : niceTick((world_.y_max - world_.y_min) / ys);
  for (double v = std::ceil(world_.y_min / ys / tick_y) * tick_y;
       v <= world_.y_max / ys + 1e-9 * std::max(1.0, std::abs(world_.y_max / ys)); v += tick_y) {
    const double y = v * ys;
    const int py = static_cast<int>(std::lround(toPixel(0, y).y));
    cv::line(image_, {pr.x - 5, py}, {pr.x, py}, ink, 1);
    int base = 0;
    const std::string s = tickLabel(v);
    const cv::Size sz = cv::getTextSize(s, kFont, scale, 1, &base);
    cv::putText(image_, s, {pr.x - 8 - sz.width, py + sz.height / 2}, kFont, scale, ink, 1,
                cv::LINE_AA);
  }
  int base = 0;
  const cv::Size xs = cv::getTextSize(x_label, kFont, scale, 1, &base);
  cv::putText(image_, x_label,
              {pr.x + (pr.width - xs.width) / 2,
               std::min(image_.rows - 3, pr.y + pr.height + 20 + 2 * xs.height)},
              kFont, scale, ink, 1, cv::LINE_AA);
  cv::putText(image_, y_label, {2, std::max(xs.height + 2, pr.y - 4)}, kFont, scale, ink, 1,
              cv::LINE_AA);
}

void Canvas::legend(const std::vector<LegendEntry>& entries) {
  if (entries.empty()) return;
  const double scale = 0.45;
  int w = 0, h = 0, base = 0;
  for (const auto& e : entries) {
    const cv::Size sz = cv::getTextSize(e.label, kFont, scale, 1, &base);
    w = std::max(w, sz.width);
    h = std::max(h, sz.height + base);
  }
  const int line_h = h + 6;
  const cv::Rect pr = plotRect();
  const int box_w = w + 40, box_h = line_h * static_cast<int>(entries.size()) + 8;
  const cv::Rect box(std::max(pr.x, pr.x + pr.width - box_w - 8), pr.y + 8, box_w, box_h);
  cv::rectangle(image_, box, bgr(Color::white()), cv::FILLED);
  cv::rectangle(image_, box, bgr(Color::black()), 1);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int cy = box.y + 4 + line_h * static_cast<int>(i) + line_h / 2;
    const LegendEntry& e = entries[i];
    const int t = std::max(1, e.thickness_px);  // a box's outline
    if (e.fill_alpha > 0.0) {
      const cv::Rect key(box.x + 6, cy - h / 2, 20, h);
      const cv::Mat cover(key.size(), CV_8UC1, cv::Scalar(255));
      blendCoverage(cover, key, e.color, e.fill_alpha, nullptr);
      cv::rectangle(image_, key, bgr(e.color), t);
    } else if (e.thickness_px > 0) {
      if (e.cased && !e.dashed)
        cv::line(image_, {box.x + 6, cy}, {box.x + 26, cy}, bgr(Color::black()), t + 2,
                 cv::LINE_AA);
      if (e.dashed)
        for (int x = box.x + 6; x < box.x + 26; x += 11) {
          const cv::Point a{x, cy}, b{std::min(x + 7, box.x + 26), cy};
          if (e.cased) cv::line(image_, a, b, bgr(Color::black()), t + 2, cv::LINE_AA);
          cv::line(image_, a, b, bgr(e.color), t, cv::LINE_AA);
        }
      else
        cv::line(image_, {box.x + 6, cy}, {box.x + 26, cy}, bgr(e.color), t, cv::LINE_AA);
    }
    cv::putText(image_, entries[i].label, {box.x + 32, cy + h / 2 - base / 2}, kFont, scale,
                bgr(Color::black()), 1, cv::LINE_AA);
  }
}

void Canvas::headingWheel(int radius_px) {
  radius_px = std::max(8, radius_px);
  const cv::Rect pr = plotRect();
  const cv::Point c(pr.x + pr.width - radius_px - 12, pr.y + pr.height - radius_px - 12);
  cv::circle(image_, c, radius_px + 3, bgr(Color::white()), cv::FILLED);
  for (int dy = -radius_px; dy <= radius_px; ++dy)
    for (int dx = -radius_px; dx <= radius_px; ++dx) {
      const double r = std::hypot(dx, dy);
      if (r > radius_px || r < radius_px * 0.45) continue;
      const int x = c.x + dx, y = c.y + dy;
      if (x < 0 || y < 0 || x >= image_.cols || y >= image_.rows) continue;
      const Color col = headingColor(std::atan2(-dy, dx));  // image y points down
      image_.at<cv::Vec3b>(y, x) = {col.b, col.g, col.r};
    }
  cv::line(image_, c, {c.x + radius_px + 2, c.y}, bgr(Color::black()), 1, cv::LINE_AA);
  cv::putText(image_, "0", {c.x + radius_px - 6, c.y - 3}, kFont, 0.35, bgr(Color::black()), 1,
              cv::LINE_AA);
}

void Canvas::savePng(const std::string& path) const {
  std::vector<std::uint8_t> buf;
  if (!cv::imencode(".png", image_, buf)) throw IoError("cannot encode PNG for '" + path + "'");
  writeBytesAtomically(path, buf);
}

void writeBytesAtomically(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  writeAtomically(path,
                  std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace lhmp::viz
