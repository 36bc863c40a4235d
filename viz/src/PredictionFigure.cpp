#include "lhmp/viz/PredictionFigure.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Validate.hpp"

namespace lhmp::viz {
namespace {

Color mix(Color a, Color b, double t) {
  const auto m = [t](std::uint8_t x, std::uint8_t y) {
    return static_cast<std::uint8_t>(std::lround((1.0 - t) * x + t * y));
  };
  return {m(a.r, b.r), m(a.g, b.g), m(a.b, b.b)};
}

constexpr Color kRollout{110, 160, 215};
constexpr Color kContour{148, 103, 189};
constexpr int kMaxKdeCells = 160;  // per side of the KDE grid

}  // namespace

void PredictionFigureOptions::validate() const {
  for (std::size_t i = 0; i < kde_masses.size(); ++i)
    validate::check("kde_masses[" + std::to_string(i) + "]", kde_masses[i], Rule::openClosed(0, 1));
  validate::check("kde_floor_m", kde_floor_m, Rule::positive());
  validate::check("margin_m", margin_m, Rule::nonNegative());
  validate::check("fade", fade, Rule::closedOpen(0, 1));
  validate::check("longest_side_px", longest_side_px, Rule::closed(100, 20000));
}

void fadingPolyline(Canvas& canvas, const std::vector<cv::Point2d>& points_m, Color color,
                    Color towards, double fade, int thickness_px) {
  const std::size_t n = points_m.size();
  if (n < 2) return;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double t = n > 2 ? fade * static_cast<double>(i) / static_cast<double>(n - 2) : 0.0;
    canvas.polyline({points_m[i], points_m[i + 1]}, mix(color, towards, t), thickness_px);
  }
}

std::vector<std::vector<cv::Point2d>> kdeContours(const std::vector<cv::Point2d>& samples,
                                                  double floor_m, double mass, double cell_m) {
  validate::check("mass", mass, Rule::openClosed(0, 1));
  validate::check("floor_m", floor_m, Rule::positive());
  validate::check("cell_m", cell_m, Rule::positive());
  std::vector<std::vector<cv::Point2d>> out;
  const std::size_t m = samples.size();
  if (m == 0) return out;
  for (const auto& s : samples)
    if (!std::isfinite(s.x) || !std::isfinite(s.y))
      throw InvalidArgument("kdeContours: a sample is not finite");
  // Sample covariance (m − 1), then H = m^(−1/3) Σ̂ + floor² I.
  double mx = 0, my = 0;
  for (const auto& s : samples) {
    mx += s.x;
    my += s.y;
  }
  mx /= m;
  my /= m;
  double sxx = 0, syy = 0, sxy = 0;
  if (m > 1) {
    for (const auto& s : samples) {
      sxx += (s.x - mx) * (s.x - mx);
      syy += (s.y - my) * (s.y - my);
      sxy += (s.x - mx) * (s.y - my);
    }
    sxx /= (m - 1);
    syy /= (m - 1);
    sxy /= (m - 1);
  }
  const double f = std::pow(static_cast<double>(m), -1.0 / 3.0);
  const double hxx = f * sxx + floor_m * floor_m, hyy = f * syy + floor_m * floor_m, hxy = f * sxy;
  const double det = hxx * hyy - hxy * hxy;
  const double ixx = hyy / det, iyy = hxx / det, ixy = -hxy / det;
  // Grid over the samples ± 4 bandwidths.
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& s : samples) {
    x0 = std::min(x0, s.x);
    x1 = std::max(x1, s.x);
    y0 = std::min(y0, s.y);
    y1 = std::max(y1, s.y);
  }
  x0 -= 4.0 * std::sqrt(hxx);
  x1 += 4.0 * std::sqrt(hxx);
  y0 -= 4.0 * std::sqrt(hyy);
  y1 += 4.0 * std::sqrt(hyy);
  const double cell = std::max({cell_m, (x1 - x0) / kMaxKdeCells, (y1 - y0) / kMaxKdeCells});
  const int nx = std::max(1, static_cast<int>(std::ceil((x1 - x0) / cell)));
  const int ny = std::max(1, static_cast<int>(std::ceil((y1 - y0) / cell)));
  cv::Mat density(ny, nx, CV_64F);
  for (int r = 0; r < ny; ++r)
    for (int c = 0; c < nx; ++c) {
      const double x = x0 + (c + 0.5) * cell, y = y0 + (r + 0.5) * cell;
      double d = 0.0;
      for (const auto& s : samples) {
        const double dx = x - s.x, dy = y - s.y;
        d += std::exp(-0.5 * (ixx * dx * dx + 2.0 * ixy * dx * dy + iyy * dy * dy));
      }
      density.at<double>(r, c) = d;  // unnormalised: the threshold only needs the ranking
    }
  std::vector<double> sorted(density.begin<double>(), density.end<double>());
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  const double total = std::accumulate(sorted.begin(), sorted.end(), 0.0);
  double acc = 0.0, threshold = sorted.front();
  for (const double d : sorted) {
    acc += d;
    threshold = d;
    if (acc >= mass * total) break;
  }
  cv::Mat mask = density >= threshold;  // CV_8U, 255 inside
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  for (const auto& c : contours) {
    std::vector<cv::Point2d> line;
    for (const auto& p : c) line.emplace_back(x0 + (p.x + 0.5) * cell, y0 + (p.y + 0.5) * cell);
    if (!line.empty()) line.push_back(line.front());
    out.push_back(std::move(line));
  }
  return out;
}

void savePredictionFigure(const std::vector<PredictedCase>& cases,
                          const occupancy::OccupancyMap* backdrop,
                          const PredictionFigureOptions& options, const std::string& png_path) {
  options.validate();
  CanvasOptions co;
  std::unique_ptr<Canvas> canvas;
  if (backdrop) {
    canvas = std::make_unique<Canvas>(Canvas::overOccupancy(*backdrop, co));
  } else {
    WorldRect w{INFINITY, -INFINITY, INFINITY, -INFINITY};
    const auto grow = [&](const std::vector<cv::Point2d>& pts) {
      for (const auto& p : pts) {
        w.x_min = std::min(w.x_min, p.x);
        w.x_max = std::max(w.x_max, p.x);
        w.y_min = std::min(w.y_min, p.y);
        w.y_max = std::max(w.y_max, p.y);
      }
    };
    for (const auto& c : cases) {
      grow(c.observed);
      grow(c.truth);
      for (const auto& r : c.rollouts) grow(r);
    }
    if (!(w.x_min < w.x_max) || !(w.y_min < w.y_max)) w = {0, 1, 0, 1};
    w.x_min -= options.margin_m;
    w.x_max += options.margin_m;
    w.y_min -= options.margin_m;
    w.y_max += options.margin_m;
    const double longest = std::max(w.x_max - w.x_min, w.y_max - w.y_min);
    co.px_per_m = std::clamp(options.longest_side_px / longest, 1.0, 200.0);
    canvas = std::make_unique<Canvas>(w, co);
  }
  const double cell_m = 1.0 / canvas->options().px_per_m;  // about a pixel
  for (const auto& c : cases) {
    for (const auto& r : c.rollouts)
      fadingPolyline(*canvas, r, kRollout, canvas->options().background, options.fade, 1);
    for (const double mass : options.kde_masses)
      for (const auto& line : kdeContours(c.final_positions, options.kde_floor_m, mass, cell_m))
        canvas->polyline(line, kContour, 1);
    canvas->polyline(c.truth, Color::green(), 2);
    canvas->polyline(c.point_prediction, Color::red(), 2);
    canvas->polyline(c.observed, Color::black(), 3);
    if (!c.observed.empty())
      canvas->marker(c.observed.back().x, c.observed.back().y, Color::black(), 3);
  }
  canvas->title(options.title);
  canvas->axes();
  std::string masses;
  for (std::size_t i = 0; i < options.kde_masses.size(); ++i)
    masses += (i ? ", " : "") + formatNumber(100.0 * options.kde_masses[i]) + " %";
  std::vector<LegendEntry> legend{{"observed", Color::black()},
                                  {"ground truth", Color::green()},
                                  {options.point_label, Color::red()},
                                  {"rollouts (fading with time)", kRollout}};
  if (!options.kde_masses.empty())
    legend.push_back({"KDE regions " + masses + " (last horizon)", kContour});
  canvas->legend(legend);
  canvas->savePng(png_path);
}

}  // namespace lhmp::viz
