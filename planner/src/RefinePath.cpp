// The astar_refine planner's refinement of the guide path (PlannerDetail.hpp): the shortest chain
// over the guide's nodes, then coordinate descent on the waypoints.

#include <algorithm>
#include <cmath>
#include <limits>

#include "PlannerDetail.hpp"

namespace lhmp::planner::detail {

RefineOutcome refinePath(const ob::SpaceInformationPtr& si, const FlowObjective& obj,
                         const std::vector<Pose2>& guide, const Pose2& start, const Pose2& goal,
                         const PlannerOptions& o, bool se2, const MotionCheck& motionFree) {
  // The chain over the guide nodes is checked as OMPL checks motions; the descent with a margin.
  const auto chainFree = [&](const ob::State* a, const ob::State* b) {
    return si->checkMotion(a, b);
  };
  RefineOutcome out;
  const std::size_t n = guide.size();
  if (n < 2) return out;
  std::vector<ob::ScopedState<>> nodes;
  nodes.reserve(n);
  std::vector<double> arc(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    Pose2 p = guide[i];
    if (i == 0) {
      p = start;
    } else if (i + 1 == n) {
      p = goal;
    } else {
      const Pose2& a = guide[i >= 2 ? i - 2 : 0];
      const Pose2& b = guide[std::min(n - 1, i + 2)];
      p.yaw_rad = std::atan2(b.y_m - a.y_m, b.x_m - a.x_m);
    }
    if (i > 0) arc[i] = arc[i - 1] + std::hypot(p.x_m - guide[i - 1].x_m, p.y_m - guide[i - 1].y_m);
    ob::ScopedState<> st(si);
    setPose(st.get(), p, se2);
    nodes.push_back(st);
  }
  // The cost of motion a → b starting at arc length arc0 of the path (the people term's time);
  // *len receives its length.
  const auto cost = [&](const ob::State* a, const ob::State* b, double arc0, double* len) {
    ++out.evaluations;
    return obj.motionCostFrom(a, b, arc0, len);
  };
  // Shortest chain over the guide nodes.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> best(n, inf), best_arc(n, 0.0);
  std::vector<std::size_t> prev(n, 0);
  best[0] = 0.0;
  for (std::size_t j = 1; j < n; ++j)
    for (std::size_t i = j; i-- > 0;) {
      if (i + 1 < j && arc[j] - arc[i] > o.refine_span_m) break;
      if (!std::isfinite(best[i])) continue;
      double len = 0.0;
      const double c = best[i] + cost(nodes[i].get(), nodes[j].get(), best_arc[i], &len);
      if (c < best[j] && chainFree(nodes[i].get(), nodes[j].get())) {
        best[j] = c;
        best_arc[j] = best_arc[i] + len;
        prev[j] = i;
      }
    }
  if (!std::isfinite(best[n - 1])) return out;
  std::vector<std::size_t> chain;
  for (std::size_t j = n - 1; j != 0; j = prev[j]) chain.push_back(j);
  chain.push_back(0);
  std::reverse(chain.begin(), chain.end());
  auto& w = out.states;
  const auto& space = si->getStateSpace();
  const double split_m = 2.0 * o.refine_step_m;
  for (std::size_t k = 0; k < chain.size(); ++k) {
    if (k > 0) {
      const ob::State* a = nodes[chain[k - 1]].get();
      const ob::State* b = nodes[chain[k]].get();
      const int parts = static_cast<int>(std::ceil(space->distance(a, b) / split_m));
      for (int m = 1; m < parts; ++m) {
        ob::ScopedState<> mid(si);
        space->interpolate(a, b, static_cast<double>(m) / parts, mid.get());
        w.push_back(mid);
      }
    }
    w.push_back(nodes[chain[k]]);
  }
  // Motion costs; splitting a valid motion along its own curve keeps it valid, but check anyway.
  std::vector<double> seg(w.size() - 1);
  for (std::size_t i = 0; i + 1 < w.size(); ++i) {
    if (!chainFree(w[i].get(), w[i + 1].get())) {  // should not happen: keep the chain
      w.clear();
      for (std::size_t k : chain) w.push_back(nodes[k]);
      seg.assign(w.size() - 1, 0.0);
      break;
    }
  }
  // seg[i]: cost of motion i; at[i]: arc length up to waypoint i (the people term's time).
  std::vector<double> at(w.size(), 0.0);
  const auto rescore = [&] {
    seg.resize(w.size() - 1);
    at.assign(w.size(), 0.0);
    for (std::size_t i = 0; i + 1 < w.size(); ++i) {
      double len = 0.0;
      seg[i] = cost(w[i].get(), w[i + 1].get(), at[i], &len);
      at[i + 1] = at[i] + len;
    }
  };
  rescore();
  const auto total = [&] {
    double t = 0.0;
    for (double c : seg) t += c;
    return t;
  };
  out.curve.emplace_back(0, total());
  ob::ScopedState<> cand(si);
  for (int round = 0; round < o.refine_rounds; ++round) {
    const double step = o.refine_step_m / std::pow(2.0, round);
    const double moves[6][3] = {{step, 0, 0},  {-step, 0, 0}, {0, step, 0},
                                {0, -step, 0}, {0, 0, step},  {0, 0, -step}};
    const int n_moves = se2 ? 6 : 4;
    for (int pass = 0; pass < 50; ++pass) {
      bool changed = false;
      for (std::size_t i = 1; i + 1 < w.size();) {
        const double here = seg[i - 1] + seg[i];
        const double tol = 1e-9 * std::max(1.0, here);
        // Drop the waypoint if the joined motion is cheaper.
        const double joined = cost(w[i - 1].get(), w[i + 1].get(), at[i - 1], nullptr);
        if (joined < here - tol && motionFree(w[i - 1].get(), w[i + 1].get())) {
          w.erase(w.begin() + static_cast<std::ptrdiff_t>(i));
          seg.erase(seg.begin() + static_cast<std::ptrdiff_t>(i));
          at.erase(at.begin() + static_cast<std::ptrdiff_t>(i));
          seg[i - 1] = joined;
          changed = true;
          continue;
        }
        Pose2 p;
        if (se2) {
          const auto* st = w[i]->as<ob::SE2StateSpace::StateType>();
          p = {st->getX(), st->getY(), st->getYaw()};
        } else {
          const auto* st = w[i]->as<ob::RealVectorStateSpace::StateType>();
          p = {st->values[0], st->values[1], 0.0};
        }
        for (int m = 0; m < n_moves; ++m) {
          for (int repeat = 0; repeat < 16; ++repeat) {  // keep going while it helps
            const Pose2 q{p.x_m + moves[m][0], p.y_m + moves[m][1], p.yaw_rad + moves[m][2]};
            setPose(cand.get(), q, se2);
            if (!si->isValid(cand.get())) break;
            double len1 = 0.0;
            const double c1 = cost(w[i - 1].get(), cand.get(), at[i - 1], &len1);
            const double c2 = cost(cand.get(), w[i + 1].get(), at[i - 1] + len1, nullptr);
            const double now = seg[i - 1] + seg[i];
            if (!(c1 + c2 < now - 1e-9 * std::max(1.0, now))) break;
            if (!motionFree(w[i - 1].get(), cand.get()) || !motionFree(cand.get(), w[i + 1].get()))
              break;
            si->copyState(w[i].get(), cand.get());
            seg[i - 1] = c1, seg[i] = c2;
            at[i] = at[i - 1] + len1;
            p = q;
            changed = true;
          }
        }
        ++i;
      }
      // Later motions' times moved with the lengths changed (people term): score them anew.
      if (obj.options().hasPeople()) rescore();
      if (!changed) break;
    }
    out.curve.emplace_back(round + 1, total());
  }
  return out;
}

}  // namespace lhmp::planner::detail
