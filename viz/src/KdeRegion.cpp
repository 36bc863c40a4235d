#include "lhmp/viz/KdeRegion.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>

#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Validate.hpp"

namespace lhmp::viz {

GaussianKde2::GaussianKde2(std::vector<cv::Point2d> samples, double floor_m)
    : samples_(std::move(samples)) {
  validate::check("floor_m", floor_m, Rule::positive());
  const std::size_t m = samples_.size();
  if (m == 0) throw InvalidArgument("GaussianKde2: no sample");
  for (const auto& s : samples_)
    if (!std::isfinite(s.x) || !std::isfinite(s.y))
      throw InvalidArgument("GaussianKde2: a sample is not finite");
  double mx = 0.0, my = 0.0;
  for (const auto& s : samples_) {
    mx += s.x;
    my += s.y;
  }
  mx /= static_cast<double>(m);
  my /= static_cast<double>(m);
  double sxx = 0.0, syy = 0.0, sxy = 0.0;
  if (m > 1) {
    for (const auto& s : samples_) {
      sxx += (s.x - mx) * (s.x - mx);
      syy += (s.y - my) * (s.y - my);
      sxy += (s.x - mx) * (s.y - my);
    }
    sxx /= static_cast<double>(m - 1);
    syy /= static_cast<double>(m - 1);
    sxy /= static_cast<double>(m - 1);
  }
  const double f = std::pow(static_cast<double>(m), -1.0 / 3.0);
  hxx_ = f * sxx + floor_m * floor_m;
  hyy_ = f * syy + floor_m * floor_m;
  hxy_ = f * sxy;
  const double det = hxx_ * hyy_ - hxy_ * hxy_;
  ixx_ = hyy_ / det;
  iyy_ = hxx_ / det;
  ixy_ = -hxy_ / det;
}

double GaussianKde2::density(double x_m, double y_m) const {
  double d = 0.0;
  for (const auto& s : samples_) {
    const double dx = x_m - s.x, dy = y_m - s.y;
    d += std::exp(-0.5 * (ixx_ * dx * dx + 2.0 * ixy_ * dx * dy + iyy_ * dy * dy));
  }
  return d;
}

WorldRect GaussianKde2::extent() const {
  WorldRect w{INFINITY, -INFINITY, INFINITY, -INFINITY};
  for (const auto& s : samples_) {
    w.x_min = std::min(w.x_min, s.x);
    w.x_max = std::max(w.x_max, s.x);
    w.y_min = std::min(w.y_min, s.y);
    w.y_max = std::max(w.y_max, s.y);
  }
  const double bx = 4.0 * std::sqrt(hxx_), by = 4.0 * std::sqrt(hyy_);
  w.x_min -= bx;
  w.x_max += bx;
  w.y_min -= by;
  w.y_max += by;
  return w;
}

double kdeRegionLevel(const GaussianKde2& kde, double mass, int cells) {
  validate::check("mass", mass, Rule::openClosed(0, 1));
  if (cells < 1)
    throw InvalidArgument("kdeRegionLevel: cells = " + std::to_string(cells) + "; must be >= 1");
  // The grid of predictor::kdeScore: square cells, `cells` along the longer side, densities at
  // the cell centres.
  const WorldRect w = kde.extent();
  const double cell = std::max(w.x_max - w.x_min, w.y_max - w.y_min) / cells;
  const int nx = std::max(1, static_cast<int>(std::ceil((w.x_max - w.x_min) / cell - 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::ceil((w.y_max - w.y_min) / cell - 1e-9)));
  std::vector<double> d;
  d.reserve(static_cast<std::size_t>(nx) * ny);
  for (int r = 0; r < ny; ++r)
    for (int c = 0; c < nx; ++c)
      d.push_back(kde.density(w.x_min + (c + 0.5) * cell, w.y_min + (r + 0.5) * cell));
  std::sort(d.begin(), d.end(), std::greater<>());
  const double total = std::accumulate(d.begin(), d.end(), 0.0);
  if (!(total > 0.0)) return 0.0;
  double acc = 0.0;
  for (const double v : d) {
    acc += v;
    if (acc >= mass * total) return v;
  }
  return d.back();
}

ScalarGrid kdeDensityGrid(const GaussianKde2& kde, double cell_m, int max_cells) {
  validate::check("cell_m", cell_m, Rule::positive());
  if (max_cells < 4)
    throw InvalidArgument("kdeDensityGrid: max_cells = " + std::to_string(max_cells) +
                          "; must be >= 4");
  const WorldRect w = kde.extent();
  ScalarGrid g;
  const double area = (w.x_max - w.x_min) * (w.y_max - w.y_min);
  g.cell_m = std::max(cell_m, std::sqrt(area / max_cells));
  g.x0_m = w.x_min;
  g.y0_m = w.y_min;
  g.nx = static_cast<int>(std::ceil((w.x_max - w.x_min) / g.cell_m - 1e-9)) + 1;
  g.ny = static_cast<int>(std::ceil((w.y_max - w.y_min) / g.cell_m - 1e-9)) + 1;
  g.values.resize(static_cast<std::size_t>(g.nx) * g.ny);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      g.values[static_cast<std::size_t>(j) * g.nx + i] =
          kde.density(g.x0_m + i * g.cell_m, g.y0_m + j * g.cell_m);
  return g;
}

std::vector<std::vector<cv::Point2d>> levelSet(const ScalarGrid& g, double level) {
  if (g.nx < 0 || g.ny < 0 || g.values.size() != static_cast<std::size_t>(g.nx) * g.ny)
    throw InvalidArgument("levelSet: a grid of " + std::to_string(g.nx) + " x " +
                          std::to_string(g.ny) + " nodes holds " + std::to_string(g.values.size()) +
                          " values");
  if (!std::isfinite(level)) throw InvalidArgument("levelSet: the level is not finite");
  std::vector<std::vector<cv::Point2d>> out;
  if (g.values.empty() || *std::max_element(g.values.begin(), g.values.end()) < level) return out;
  // The ring one cell outside the grid lies below the level: the grid's lowest value where that is
  // below, so crossings towards the ring sit where the field would fall through the level.
  const double low = *std::min_element(g.values.begin(), g.values.end());
  const double pad = low < level ? low : level - 1.0 - std::abs(level);
  // Padded node indices: i ∈ [−1, nx], j ∈ [−1, ny].
  const int W = g.nx + 2, H = g.ny + 2;
  const auto value = [&](int i, int j) {
    return (i < 0 || j < 0 || i >= g.nx || j >= g.ny) ? pad : g.at(i, j);
  };
  const auto node = [&](int i, int j) { return (j + 1) * W + (i + 1); };
  // Edge ids: 2·node for the edge (i, j)–(i + 1, j), 2·node + 1 for (i, j)–(i, j + 1).
  const std::size_t n_edges = static_cast<std::size_t>(W) * H * 2;
  std::vector<int> nb0(n_edges, -1), nb1(n_edges, -1);
  std::vector<cv::Point2d> point(n_edges);
  const auto crossing = [&](int e, int ia, int ja, int ib, int jb) {
    const double a = value(ia, ja), b = value(ib, jb);
    const double t = (level - a) / (b - a);  // a and b lie on either side: b ≠ a
    point[e] = {g.x0_m + (ia + t * (ib - ia)) * g.cell_m, g.y0_m + (ja + t * (jb - ja)) * g.cell_m};
    return e;
  };
  const auto link = [&](int a, int b) {
    (nb0[a] < 0 ? nb0[a] : nb1[a]) = b;
    (nb0[b] < 0 ? nb0[b] : nb1[b]) = a;
  };
  for (int j = -1; j < g.ny; ++j)
    for (int i = -1; i < g.nx; ++i) {
      const double bl = value(i, j), br = value(i + 1, j), tr = value(i + 1, j + 1),
                   tl = value(i, j + 1);
      const int c = (bl >= level ? 1 : 0) | (br >= level ? 2 : 0) | (tr >= level ? 4 : 0) |
                    (tl >= level ? 8 : 0);
      if (c == 0 || c == 15) continue;
      const int bottom = 2 * node(i, j), top = 2 * node(i, j + 1);
      const int left = 2 * node(i, j) + 1, right = 2 * node(i + 1, j) + 1;
      const auto B = [&] { return crossing(bottom, i, j, i + 1, j); };
      const auto T = [&] { return crossing(top, i, j + 1, i + 1, j + 1); };
      const auto L = [&] { return crossing(left, i, j, i, j + 1); };
      const auto R = [&] { return crossing(right, i + 1, j, i + 1, j + 1); };
      switch (c) {
        case 1:
        case 14:
          link(L(), B());
          break;
        case 2:
        case 13:
          link(B(), R());
          break;
        case 4:
        case 11:
          link(R(), T());
          break;
        case 8:
        case 7:
          link(T(), L());
          break;
        case 3:
        case 12:
          link(L(), R());
          break;
        case 6:
        case 9:
          link(B(), T());
          break;
        case 5:
        case 10: {
          // A saddle: the mean of the four nodes decides whether the inside corners connect.
          const bool centre_in = 0.25 * (bl + br + tr + tl) >= level;
          if ((c == 5) == centre_in) {  // cut off the bottom-right and top-left corners
            link(B(), R());
            link(T(), L());
          } else {  // cut off the bottom-left and top-right corners
            link(L(), B());
            link(R(), T());
          }
          break;
        }
        default:
          break;
      }
    }
  // Every crossing edge borders two cells that both cross it: the segments form closed cycles.
  std::vector<char> seen(n_edges, 0);
  for (std::size_t e0 = 0; e0 < n_edges; ++e0) {
    if (nb0[e0] < 0 || seen[e0]) continue;
    std::vector<cv::Point2d> line;
    int prev = -1, e = static_cast<int>(e0);
    while (e >= 0 && !seen[e]) {
      seen[e] = 1;
      line.push_back(point[e]);
      const int next = nb0[e] != prev ? nb0[e] : nb1[e];
      prev = e;
      e = next;
    }
    line.push_back(line.front());
    out.push_back(std::move(line));
  }
  return out;
}

}  // namespace lhmp::viz
