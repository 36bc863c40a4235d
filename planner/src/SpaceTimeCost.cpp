#include "lhmp/planner/SpaceTimeCost.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"

namespace lhmp::planner {

TrackCost::TrackCost(std::vector<Track> tracks, double radius_m, double t_end_s, double step_s)
    : tracks_(std::move(tracks)), r_(radius_m), t_end_(t_end_s), step_(step_s) {
  if (!(std::isfinite(r_) && r_ > 0.0))
    throw InvalidArgument("people.radius_m = " + formatNumber(r_) + "; must be finite and > 0");
  if (!(std::isfinite(step_) && step_ > 0.0))
    throw InvalidArgument("TrackCost: step = " + formatNumber(step_) + "; must be > 0");
  if (!std::isfinite(t_end_)) throw InvalidArgument("TrackCost: the end time must be finite");
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0, t0 = x0;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const auto& tr = tracks_[i];
    const std::string where = "TrackCost: track " + std::to_string(i);
    if (tr.points.empty()) throw InvalidArgument(where + " has no points");
    if (!(std::isfinite(tr.weight) && tr.weight >= 0.0))
      throw InvalidArgument(where + ": weight = " + formatNumber(tr.weight) + "; must be >= 0");
    for (std::size_t k = 0; k < tr.points.size(); ++k) {
      const Point& p = tr.points[k];
      if (!(std::isfinite(p.t_s) && std::isfinite(p.x_m) && std::isfinite(p.y_m)))
        throw InvalidArgument(where + ": point " + std::to_string(k) + " is not finite");
      if (k > 0 && !(p.t_s >= tr.points[k - 1].t_s))
        throw InvalidArgument(where + ": times must not decrease (point " + std::to_string(k) +
                              ")");
      x0 = std::min(x0, p.x_m), x1 = std::max(x1, p.x_m);
      y0 = std::min(y0, p.y_m), y1 = std::max(y1, p.y_m);
    }
    t0 = std::min(t0, tr.points.front().t_s);
  }
  if (tracks_.empty() || !(t_end_ >= t0)) {
    tracks_.clear();
    return;
  }
  t0_ = t0;
  x0_ = x0 - r_;
  y0_ = y0 - r_;
  cols_ = std::max(1, static_cast<int>(std::ceil((x1 + r_ - x0_) / r_)));
  rows_ = std::max(1, static_cast<int>(std::ceil((y1 + r_ - y0_) / r_)));
  steps_ = std::max(1, static_cast<int>(std::floor((t_end_ - t0_) / step_)) + 1);
  if (static_cast<double>(steps_) * rows_ * cols_ > 1e9)
    throw InvalidArgument("TrackCost: the tracks span too much space and time for radius " +
                          formatNumber(r_));
  buckets_.assign(static_cast<std::size_t>(steps_), {});
  std::vector<std::vector<std::pair<int, int>>> entries(static_cast<std::size_t>(steps_));
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const auto& pts = tracks_[i].points;
    std::size_t next = 0;  // the first point after the bin's start (bins go forward in time)
    for (int b = 0; b < steps_; ++b) {
      const double ta = t0_ + b * step_, tb = std::min(t_end_, ta + step_);
      while (next < pts.size() && !(pts[next].t_s > ta)) ++next;
      if (tb < pts.front().t_s) continue;
      double bx0 = std::numeric_limits<double>::infinity(), bx1 = -bx0, by0 = bx0, by1 = -bx0;
      const auto add = [&](double x, double y) {
        bx0 = std::min(bx0, x), bx1 = std::max(bx1, x), by0 = std::min(by0, y),
        by1 = std::max(by1, y);
      };
      double x, y;
      if (position(i, std::max(ta, pts.front().t_s), x, y)) add(x, y);
      if (position(i, tb, x, y)) add(x, y);
      for (std::size_t k = next; k < pts.size() && pts[k].t_s < tb; ++k)
        add(pts[k].x_m, pts[k].y_m);
      if (!(bx0 <= bx1)) continue;
      const int c0 = std::max(0, static_cast<int>(std::floor((bx0 - r_ - x0_) / r_)));
      const int c1 = std::min(cols_ - 1, static_cast<int>(std::floor((bx1 + r_ - x0_) / r_)));
      const int r0 = std::max(0, static_cast<int>(std::floor((by0 - r_ - y0_) / r_)));
      const int r1 = std::min(rows_ - 1, static_cast<int>(std::floor((by1 + r_ - y0_) / r_)));
      for (int rr = r0; rr <= r1; ++rr)
        for (int cc = c0; cc <= c1; ++cc)
          entries[static_cast<std::size_t>(b)].push_back({rr * cols_ + cc, static_cast<int>(i)});
    }
  }
  // Per bin: the (cell, track) entries sorted by cell, then track, flattened into buckets_ as
  // [cell, track, cell, track, ...]. The entries of a bin come in increasing track order with each
  // cell at most once per track, so a stable counting sort by cell gives std::sort's order.
  const std::size_t n_cells = static_cast<std::size_t>(rows_) * static_cast<std::size_t>(cols_);
  std::vector<int> count(n_cells <= (std::size_t{1} << 24) ? n_cells : 0, 0);
  for (int b = 0; b < steps_; ++b) {
    auto& e = entries[static_cast<std::size_t>(b)];
    auto& out = buckets_[static_cast<std::size_t>(b)];
    if (e.empty()) continue;
    out.resize(2 * e.size());
    if (count.empty()) {  // a huge grid: sort instead
      std::sort(e.begin(), e.end());
      for (std::size_t k = 0; k < e.size(); ++k)
        out[2 * k] = e[k].first, out[2 * k + 1] = e[k].second;
      continue;
    }
    int lo = std::numeric_limits<int>::max(), hi = -1;
    for (const auto& [cell, track] : e) {
      ++count[static_cast<std::size_t>(cell)];
      lo = std::min(lo, cell), hi = std::max(hi, cell);
    }
    int run = 0;
    for (int c = lo; c <= hi; ++c) {
      const int n = count[static_cast<std::size_t>(c)];
      count[static_cast<std::size_t>(c)] = run;
      run += n;
    }
    for (const auto& [cell, track] : e) {
      const auto k = static_cast<std::size_t>(count[static_cast<std::size_t>(cell)]++);
      out[2 * k] = cell, out[2 * k + 1] = track;
    }
    for (int c = lo; c <= hi; ++c) count[static_cast<std::size_t>(c)] = 0;
  }
}

bool TrackCost::position(std::size_t i, double t, double& x, double& y) const {
  const auto& pts = tracks_[i].points;
  if (t < pts.front().t_s || t > t_end_) return false;
  if (t >= pts.back().t_s) {
    x = pts.back().x_m, y = pts.back().y_m;
    return true;
  }
  const auto it = std::upper_bound(pts.begin(), pts.end(), t,
                                   [](double v, const Point& p) { return v < p.t_s; });
  const Point& b = *it;
  const Point& a = *(it - 1);
  const double f = b.t_s > a.t_s ? (t - a.t_s) / (b.t_s - a.t_s) : 1.0;
  x = a.x_m + f * (b.x_m - a.x_m);
  y = a.y_m + f * (b.y_m - a.y_m);
  return true;
}

double TrackCost::cost(double x, double y, double t) const {
  if (tracks_.empty() || !(t >= t0_) || t > t_end_) return 0.0;
  const int b = std::min(steps_ - 1, static_cast<int>(std::floor((t - t0_) / step_)));
  const int c = static_cast<int>(std::floor((x - x0_) / r_));
  const int r = static_cast<int>(std::floor((y - y0_) / r_));
  if (c < 0 || r < 0 || c >= cols_ || r >= rows_) return 0.0;
  const int cell = r * cols_ + c;
  const auto& e = buckets_[static_cast<std::size_t>(b)];
  // Binary search over the (cell, track) pairs for the first entry of this cell.
  std::size_t lo = 0, hi = e.size() / 2;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (e[2 * mid] < cell)
      lo = mid + 1;
    else
      hi = mid;
  }
  const double r2 = r_ * r_;
  double sum = 0.0;
  for (std::size_t k = lo; k < e.size() / 2 && e[2 * k] == cell; ++k) {
    const auto i = static_cast<std::size_t>(e[2 * k + 1]);
    double px, py;
    if (!position(i, t, px, py)) continue;
    const double d2 = (x - px) * (x - px) + (y - py) * (y - py);
    if (d2 >= r2) continue;
    const double u = 1.0 - d2 / r2;
    sum += tracks_[i].weight * u * u;
  }
  return sum;
}

}  // namespace lhmp::planner
