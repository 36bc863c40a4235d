#include "lhmp/viz/PredictionFigure.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Validate.hpp"
#include "lhmp/viz/KdeRegion.hpp"

namespace lhmp::viz {
namespace {

Color mix(Color a, Color b, double t) {
  const auto m = [t](std::uint8_t x, std::uint8_t y) {
    return static_cast<std::uint8_t>(std::lround((1.0 - t) * x + t * y));
  };
  return {m(a.r, b.r), m(a.g, b.g), m(a.b, b.b)};
}

constexpr int kMaxKdeCells = 160;           // per side of kdeContours' grid
constexpr int kMaxSmoothCells = 400 * 400;  // of the smooth regions' density grid

}  // namespace

void PredictionFigureOptions::validate() const {
  for (std::size_t i = 0; i < kde_masses.size(); ++i)
    validate::check("kde_masses[" + std::to_string(i) + "]", kde_masses[i], Rule::openClosed(0, 1));
  validate::check("kde_floor_m", kde_floor_m, Rule::positive());
  validate::check("margin_m", margin_m, Rule::nonNegative());
  validate::check("fade", fade, Rule::closedOpen(0, 1));
  validate::check("longest_side_px", longest_side_px, Rule::closed(100, 20000));
  validate::check("kde_level_cells", kde_level_cells, Rule::atLeast(1));
  validate::check("kde_fill_alpha", kde_fill_alpha, Rule::closed(0, 1));
}

Color trajectoryColor(std::size_t i) {
  static constexpr std::size_t kOrder[9] = {0, 1, 2, 3, 4, 9, 6, 5, 8};  // the palette minus grey
  return paletteColor(kOrder[i % 9]);
}

Color modeColor(std::size_t k) {
  // The trajectories' last colours first, then the others but the first trajectory's (the
  // truth's blue) and grey: eight modes in eight colours (K = 6 is the mixture's default).
  static constexpr std::size_t kOrder[8] = {8, 5, 6, 9, 4, 3, 2, 1};
  return paletteColor(kOrder[k % 8]);
}

void dashedPolyline(Canvas& canvas, const std::vector<cv::Point2d>& points_m, Color color,
                    int thickness_px, double dash_m, bool cased) {
  if (!(dash_m > 0.0) || !std::isfinite(dash_m))
    throw InvalidArgument("dashedPolyline: dash_m = " + formatNumber(dash_m) + "; must be > 0");
  // Dashes of dash_m with gaps of half that, continued across the polyline's vertices.
  const double gap_m = 0.5 * dash_m;
  bool on = true;
  double left = dash_m;
  for (std::size_t i = 0; i + 1 < points_m.size(); ++i) {
    cv::Point2d a = points_m[i];
    const cv::Point2d b = points_m[i + 1];
    double len = std::hypot(b.x - a.x, b.y - a.y);
    while (len > 0.0) {
      const double step = std::min(left, len);
      const cv::Point2d q = a + (b - a) * (step / len);
      if (on && cased) canvas.polyline({a, q}, Color::black(), thickness_px + 2);
      if (on) canvas.polyline({a, q}, color, thickness_px);
      a = q;
      len -= step;
      left -= step;
      if (left <= 0.0) {
        on = !on;
        left = on ? dash_m : gap_m;
      }
    }
  }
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

Canvas drawPredictionFigure(const std::vector<PredictedCase>& cases,
                            const occupancy::OccupancyMap* backdrop,
                            const PredictionFigureOptions& options) {
  options.validate();
  CanvasOptions co;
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
    if (!c.modes.empty()) grow(c.point_prediction);  // (pictures without modes as before)
    for (const auto& m : c.modes) {
      grow(m.mean);
      for (const auto& r : m.regions) grow(r);
    }
  }
  const bool crop = backdrop && options.crop_to_cases && w.x_min < w.x_max && w.y_min < w.y_max;
  if (backdrop && !crop) {
    // The map's walkable part and whatever is drawn, not the whole image: the picture is larger.
    const cv::Mat free = backdrop->states() == static_cast<int>(occupancy::CellState::kFree);
    std::vector<cv::Point> free_px;
    cv::findNonZero(free, free_px);
    if (!free_px.empty()) {
      const cv::Rect b = cv::boundingRect(free_px);
      const double res = backdrop->resolution();
      grow({{backdrop->originX() + b.x * res,
             backdrop->originY() + (backdrop->rows() - b.y - b.height) * res},
            {backdrop->originX() + (b.x + b.width) * res,
             backdrop->originY() + (backdrop->rows() - b.y) * res}});
    }
  }
  if (!(w.x_min < w.x_max) || !(w.y_min < w.y_max)) {
    w = backdrop ? WorldRect{backdrop->originX(), backdrop->maxX(), backdrop->originY(),
                             backdrop->maxY()}
                 : WorldRect{0, 1, 0, 1};
  } else {
    w.x_min -= options.margin_m;
    w.x_max += options.margin_m;
    w.y_min -= options.margin_m;
    w.y_max += options.margin_m;
  }
  if (backdrop) {
    w.x_min = std::max(w.x_min, backdrop->originX());
    w.x_max = std::min(w.x_max, backdrop->maxX());
    w.y_min = std::max(w.y_min, backdrop->originY());
    w.y_max = std::min(w.y_max, backdrop->maxY());
    if (!(w.x_min < w.x_max) || !(w.y_min < w.y_max))
      w = {backdrop->originX(), backdrop->maxX(), backdrop->originY(), backdrop->maxY()};
  }
  if (!backdrop || crop) {
    const double longest = std::max(w.x_max - w.x_min, w.y_max - w.y_min);
    co.px_per_m = std::clamp(options.longest_side_px / longest, 1.0, 200.0);
  }
  if (crop) {
    // A strip above the drawing for the legend (about 19 px a line), so that it hides nothing.
    const double legend_px = 19.0 * static_cast<double>(predictionLegend(options).size()) + 30.0;
    for (int pass = 0; pass < 2; ++pass) {
      const double strip_m = legend_px / co.px_per_m;
      const WorldRect t{w.x_min, w.x_max, w.y_min, w.y_max + strip_m};
      co.px_per_m = std::clamp(
          options.longest_side_px / std::max(t.x_max - t.x_min, t.y_max - t.y_min), 1.0, 200.0);
      if (pass == 1) w = t;
    }
  }
  Canvas fig(w, co);
  if (backdrop) fig.drawOccupancy(*backdrop);
  // Regions are clipped to the walkable cells, not shrunk: a wide distribution gets a wide region.
  cv::Mat walkable;
  if (backdrop) walkable = fig.walkableMask(*backdrop);
  const cv::Mat* clip = backdrop ? &walkable : nullptr;
  // Per case and mass (largest mass first, so the smaller regions lie on top) the level set.
  std::vector<double> masses = options.kde_masses;
  std::sort(masses.begin(), masses.end(), std::greater<>());
  std::vector<std::vector<std::vector<std::vector<cv::Point2d>>>> regions(cases.size());
  const double cell_m = 1.0 / fig.options().px_per_m;  // about a pixel, or coarser for a wide KDE
  for (std::size_t i = 0; i < cases.size(); ++i) {
    if (cases[i].final_positions.empty() || masses.empty()) continue;
    const GaussianKde2 kde(cases[i].final_positions, options.kde_floor_m);
    const ScalarGrid grid = kdeDensityGrid(kde, cell_m, kMaxSmoothCells);
    for (const double mass : masses) {
      const double level = kdeRegionLevel(kde, mass, options.kde_level_cells);
      regions[i].push_back(level > 0.0 ? levelSet(grid, level)
                                       : std::vector<std::vector<cv::Point2d>>{});
    }
  }
  for (std::size_t i = 0; i < cases.size(); ++i)
    for (std::size_t k = 0; k < regions[i].size(); ++k)  // the larger regions paler
      fig.fillRegion(regions[i][k], trajectoryColor(i),
                     options.kde_fill_alpha * static_cast<double>(k + 1) /
                         static_cast<double>(regions[i].size()),
                     clip);
  for (std::size_t i = 0; i < cases.size(); ++i)
    for (const auto& r : cases[i].rollouts)
      fadingPolyline(fig, r, trajectoryColor(i), fig.options().background, options.fade, 1);
  for (std::size_t i = 0; i < cases.size(); ++i)
    for (std::size_t k = 0; k < regions[i].size(); ++k)  // the smallest region's outline thickest
      fig.outlineRegion(regions[i][k], trajectoryColor(i), k + 1 == regions[i].size() ? 2 : 1, 1.0,
                        clip);
  const double px_m = 1.0 / fig.options().px_per_m;
  for (const auto& c : cases)
    for (std::size_t k = 0; k < c.modes.size(); ++k) {
      fig.fillRegion(c.modes[k].regions, modeColor(k), 0.12, clip);
      fig.outlineRegion(c.modes[k].regions, modeColor(k), 1, 1.0, clip);
    }
  for (const auto& c : cases)
    for (std::size_t k = 0; k < c.modes.size(); ++k) {
      const DrawnMode& m = c.modes[k];
      const double pi = std::clamp(m.weight, 0.0, 1.0);
      fig.polyline(m.mean, modeColor(k), 1 + static_cast<int>(std::lround(5.0 * pi)));
      if (!m.mean.empty())
        fig.text(m.mean.back().x + 6.0 * px_m, m.mean.back().y + 6.0 * px_m,
                 "pi = " + formatNumber(std::round(100.0 * pi) / 100.0), modeColor(k), 0.5);
    }
  const double dash_m = 14.0 * px_m;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const PredictedCase& c = cases[i];
    fig.polyline(c.truth, Color::black(), 5);
    fig.polyline(c.truth, trajectoryColor(i), 3);
    dashedPolyline(fig, c.point_prediction, trajectoryColor(i), 2, dash_m, /*cased=*/true);
  }
  for (const auto& c : cases) {
    fig.polyline(c.observed, Color::black(), 3);
    if (!c.observed.empty())
      fig.marker(c.observed.back().x, c.observed.back().y, Color::black(), 3);
  }
  fig.title(options.title);
  fig.axes();
  fig.legend(predictionLegend(options));
  return fig;
}

std::vector<LegendEntry> predictionLegend(const PredictionFigureOptions& options) {
  std::vector<double> masses = options.kde_masses;
  std::sort(masses.begin(), masses.end());
  std::string list;
  for (std::size_t i = 0; i < masses.size(); ++i)
    list += (i ? (i + 1 == masses.size() ? " and " : ", ") : "") + formatNumber(100.0 * masses[i]);
  const Color c = trajectoryColor(0);
  std::vector<LegendEntry> legend;
  legend.push_back({"observed", Color::black()});
  legend.push_back({"ground truth (black-edged)", c, 3, false, true});
  legend.push_back({options.point_label + ", dashed", c, 2, true, true});
  if (options.modes_legend) {
    const std::string what = "mean paths (width by weight pi), " + options.mode_region_label;
    if (options.mode_weights.empty()) {
      legend.push_back({"modes: " + what, modeColor(0), 3});
      legend.push_back({"each trajectory in its own colour", c, 0, false, false, 0.0});
    } else {
      for (std::size_t k = 0; k < options.mode_weights.size(); ++k)
        legend.push_back({"mode " + std::to_string(k + 1) + ": pi = " +
                              formatNumber(std::round(100.0 * options.mode_weights[k]) / 100.0),
                          modeColor(k),
                          1 + static_cast<int>(std::lround(
                                  5.0 * std::clamp(options.mode_weights[k], 0.0, 1.0)))});
      legend.push_back({"modes: " + what, modeColor(0), 0, false, false, 0.0});
    }
    return legend;
  }
  legend.push_back({"rollouts, fading with time", c, 1});
  if (!masses.empty())
    legend.push_back({"KDE " + list + " % regions at the title's horizon (the " +
                          formatNumber(100.0 * masses.front()) + " % one darker, outlined thicker)",
                      c, 1, false, false, 1.5 * options.kde_fill_alpha});
  legend.push_back({"each trajectory in its own colour", c, 0, false, false, 0.0});
  return legend;
}

void savePredictionFigure(const std::vector<PredictedCase>& cases,
                          const occupancy::OccupancyMap* backdrop,
                          const PredictionFigureOptions& options, const std::string& png_path) {
  drawPredictionFigure(cases, backdrop, options).savePng(png_path);
}

}  // namespace lhmp::viz
