#include "lhmp/planner/Planner.hpp"

// The planner's guide path (Planner.hpp): A* over a grid of cells (16-connected) with the same
// length, flow and people costs as the objective; the guide sampler's and astar_refine's start.

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace lhmp::planner {

std::vector<Pose2> FlowPlanner::guidePath(const PlanRequest& req) const {
  return guidePath(req, std::min(0.1, 0.5 * options_.guide_cell_m));
}

std::vector<Pose2> FlowPlanner::guidePath(const PlanRequest& req, double check_step) const {
  const double w_c = req.w_c ? *req.w_c : options_.effectiveWc();
  const double w_d = options_.w_d;
  const bool use_mod = flow_ && w_c > 0.0;
  const std::shared_ptr<const CostGrid> grid =
      use_mod ? costTable(req.time_s, req.start.x_m, req.start.y_m) : nullptr;
  const bool fixed = options_.time_mode == TimeMode::kFixed;
  const auto cmod = [&](double x, double y, double alpha) {
    if (grid) return grid->cost(x, y, alpha);
    const double t =
        fixed ? req.time_s
              : req.time_s + std::hypot(x - req.start.x_m, y - req.start.y_m) / flow_->vMax();
    return flow_->cost(x, y, t, alpha);
  };
  const SpaceTimeCost* people =
      req.people && options_.people.weight > 0.0 ? req.people.get() : nullptr;
  const double w_p = options_.people.weight, inv_v = 1.0 / options_.v_max_mps;
  const double g = options_.guide_cell_m;
  const int cols = std::max(1, static_cast<int>(std::ceil((bx1_ - bx0_) / g)));
  const int rows = std::max(1, static_cast<int>(std::ceil((by1_ - by0_) / g)));
  const auto cellOf = [&](double x, double y) {
    const int c = std::clamp(static_cast<int>((x - bx0_) / g), 0, cols - 1);
    const int r = std::clamp(static_cast<int>((y - by0_) / g), 0, rows - 1);
    return r * cols + c;
  };
  const auto cx = [&](int c) { return bx0_ + (c + 0.5) * g; };
  const auto cy = [&](int r) { return by0_ + (r + 0.5) * g; };
  const int start = cellOf(req.start.x_m, req.start.y_m);
  const int goal = cellOf(req.goal.x_m, req.goal.y_m);
  if (start == goal) {
    // One cell: the segment from start to goal (a search would end where it starts, and
    // astar_refine, given one node, would fall back to RRT*; its chain checks the motion).
    std::vector<Pose2> out{req.start, req.goal};
    out[0].yaw_rad = out[1].yaw_rad =
        std::atan2(req.goal.y_m - req.start.y_m, req.goal.x_m - req.start.x_m);
    return out;
  }
  const auto nodeXY = [&](int n, double& x, double& y) {
    if (n == start) {
      x = req.start.x_m, y = req.start.y_m;
    } else if (n == goal) {
      x = req.goal.x_m, y = req.goal.y_m;
    } else {
      x = cx(n % cols), y = cy(n / cols);
    }
  };
  const std::size_t n_nodes = static_cast<std::size_t>(cols) * rows;
  std::vector<double> dist(n_nodes, std::numeric_limits<double>::infinity());
  std::vector<double> arc(people ? n_nodes : 0, 0.0);  // arc length along the tree [m]
  std::vector<int> parent(n_nodes, -1);
  std::vector<char> closed(n_nodes, 0);
  using Item = std::pair<double, int>;  // (f = g + h, node)
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  double gx, gy;
  nodeXY(goal, gx, gy);
  const auto h = [&](double x, double y) { return w_d * std::hypot(gx - x, gy - y); };
  double sx, sy;
  nodeXY(start, sx, sy);
  dist[start] = 0.0;
  open.push({h(sx, sy), start});
  static const int kOff[16][2] = {{1, 0},  {-1, 0},  {0, 1},   {0, -1}, {1, 1},  {1, -1},
                                  {-1, 1}, {-1, -1}, {1, 2},   {2, 1},  {-1, 2}, {-2, 1},
                                  {1, -2}, {2, -1},  {-1, -2}, {-2, -1}};
  while (!open.empty()) {
    const int n = open.top().second;
    open.pop();
    if (closed[n]) continue;
    closed[n] = 1;
    if (n == goal) break;
    double ax, ay;
    nodeXY(n, ax, ay);
    const int c = n % cols, r = n / cols;
    for (const auto& o : kOff) {
      const int c2 = c + o[0], r2 = r + o[1];
      if (c2 < 0 || r2 < 0 || c2 >= cols || r2 >= rows) continue;
      const int m = r2 * cols + c2;
      if (closed[m]) continue;
      double bx, by;
      nodeXY(m, bx, by);
      if (m != goal && !occupancy_.isFree(bx, by)) continue;
      const double dx = bx - ax, dy = by - ay, len = std::hypot(dx, dy);
      if (!(len > 0.0)) continue;
      bool ok = true;
      const int checks = static_cast<int>(std::ceil(len / check_step));
      for (int i = 1; i < checks && ok; ++i) {
        const double f = static_cast<double>(i) / checks;
        ok = occupancy_.isFree(ax + f * dx, ay + f * dy);
      }
      if (!ok) continue;
      double cost = w_d * len;
      if (use_mod) {
        const double alpha = std::atan2(dy, dx);
        const int pieces =
            std::max(1, static_cast<int>(std::ceil(len / options_.cost_resolution_m)));
        double cm = 0.0;
        for (int i = 1; i <= pieces; ++i) {
          const double f = static_cast<double>(i) / pieces;
          cm += cmod(ax + f * dx, ay + f * dy, alpha);
        }
        cost += w_c * cm * (len / pieces);
      }
      if (people) {
        const int pieces =
            std::max(1, static_cast<int>(std::ceil(len / options_.cost_resolution_m)));
        double cp = 0.0;
        for (int i = 1; i <= pieces; ++i) {
          const double f = static_cast<double>(i) / pieces;
          cp += people->cost(ax + f * dx, ay + f * dy, req.time_s + (arc[n] + f * len) * inv_v);
        }
        cost += w_p * cp * (len / pieces);
      }
      if (dist[n] + cost < dist[m]) {
        dist[m] = dist[n] + cost;
        parent[m] = n;
        if (people) arc[m] = arc[n] + len;
        open.push({dist[m] + h(bx, by), m});
      }
    }
  }
  std::vector<Pose2> out;
  if (!closed[goal]) return out;
  std::vector<int> cells;
  for (int n = goal; n != -1; n = parent[n]) cells.push_back(n);
  std::reverse(cells.begin(), cells.end());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    Pose2 p;
    nodeXY(cells[i], p.x_m, p.y_m);
    out.push_back(p);
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Pose2& a = out[i > 0 && i + 1 == out.size() ? i - 1 : i];
    const Pose2& b = out[i + 1 < out.size() ? i + 1 : i];
    out[i].yaw_rad = out.size() > 1 ? std::atan2(b.y_m - a.y_m, b.x_m - a.x_m) : req.goal.yaw_rad;
  }
  return out;
}

}  // namespace lhmp::planner
