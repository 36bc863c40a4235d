#include "lhmp/planner/FlowObjective.hpp"

#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>

#include <cmath>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"

namespace ob = ompl::base;

namespace lhmp::planner {

std::string toString(TimeMode mode) { return mode == TimeMode::kFixed ? "fixed" : "straight_line"; }

TimeMode parseTimeMode(const std::string& name) {
  if (name == "fixed") return TimeMode::kFixed;
  if (name == "straight_line") return TimeMode::kStraightLine;
  throw InvalidArgument("time_mode = " + name + "; must be fixed or straight_line");
}

void ObjectiveOptions::validate() const {
  const auto nonneg = [](const char* k, double v) {
    if (!(std::isfinite(v) && v >= 0.0))
      throw InvalidArgument(std::string(k) + " = " + std::to_string(v) + "; must be >= 0");
  };
  nonneg("w_d", w_d);
  nonneg("w_q", w_q);
  nonneg("w_c", w_c);
  if (!(std::isfinite(cost_resolution_m) && cost_resolution_m > 0.0))
    throw InvalidArgument("cost_resolution_m = " + std::to_string(cost_resolution_m) +
                          "; must be > 0");
  if (!std::isfinite(time_s)) throw InvalidArgument("time must be finite");
  nonneg("people.weight", people_weight);
  if (!(std::isfinite(v_max_mps) && v_max_mps > 0.0))
    throw InvalidArgument("v_max_mps = " + std::to_string(v_max_mps) + "; must be > 0");
}

CostBreakdown& CostBreakdown::operator+=(const CostBreakdown& o) {
  length_m += o.length_m;
  yaw_term += o.yaw_term;
  mod_cost += o.mod_cost;
  against_length_m += o.against_length_m;
  people_cost += o.people_cost;
  total += o.total;
  return *this;
}

FlowObjective::FlowObjective(const ob::SpaceInformationPtr& si,
                             std::shared_ptr<const FlowCost> flow, const ObjectiveOptions& options)
    : ob::OptimizationObjective(si), flow_(std::move(flow)), options_(options) {
  options_.validate();
  if (!flow_ && options_.w_c > 0.0)
    throw InvalidArgument("planner: w_c > 0 needs a map of dynamics");
  const auto& space = si->getStateSpace();
  if (space->getType() == ob::STATE_SPACE_SE2) {
    se2_ = true;
    const auto* rs = dynamic_cast<const ob::ReedsSheppStateSpace*>(space.get());
    reeds_shepp_ = rs != nullptr;
    if (rs) {
      // The turning radius is protected in OMPL 1.5.2: recover it from a unit straight motion.
      ob::ScopedState<ob::SE2StateSpace> a(space), b(space);
      a->setXY(0, 0), a->setYaw(0), b->setXY(1, 0), b->setYaw(0);
      rs_turning_radius_ = 1.0 / rs->reedsShepp(a.get(), b.get()).length();
    }
  } else if (space->getType() == ob::STATE_SPACE_REAL_VECTOR && space->getDimension() == 2) {
    se2_ = false;
  } else {
    throw InvalidArgument("planner: the state space must be SE(2) or R^2");
  }
  description_ = "lhmp flow objective";
  // Cost-to-go for informed sampling / pruning: w_d · straight-line distance to the goal state.
  setCostToGoHeuristic([this](const ob::State* s, const ob::Goal* goal) {
    const auto* gs = dynamic_cast<const ob::GoalState*>(goal);
    if (!gs) return identityCost();
    return motionCostHeuristic(s, gs->getState());
  });
}

void FlowObjective::pose(const ob::State* s, double& x, double& y, double& yaw) const {
  if (se2_) {
    const auto* st = s->as<ob::SE2StateSpace::StateType>();
    x = st->getX();
    y = st->getY();
    yaw = st->getYaw();
  } else {
    const auto* st = s->as<ob::RealVectorStateSpace::StateType>();
    x = st->values[0];
    y = st->values[1];
    yaw = 0.0;
  }
}

double FlowObjective::timeAt(double x, double y) const {
  if (options_.time_mode == TimeMode::kFixed || !flow_) return options_.time_s;
  return options_.time_s +
         std::hypot(x - options_.start_x_m, y - options_.start_y_m) / flow_->vMax();
}

template <class Visit>
void FlowObjective::forEachPiece(const ob::State* s1, const ob::State* s2, Visit&& visit) const {
  const auto& space = si_->getStateSpace();
  const auto* rs =
      reeds_shepp_ ? static_cast<const ob::ReedsSheppStateSpace*>(space.get()) : nullptr;
  // One Reeds–Shepp path per motion: its length gives the piece count and it is reused for every
  // interpolation (distance() and the plain interpolate() would each recompute it).
  ob::ReedsSheppStateSpace::ReedsSheppPath rs_path;
  double d;
  if (rs) {
    rs_path = rs->reedsShepp(s1, s2);
    d = rs_turning_radius_ * rs_path.length();
  } else {
    d = space->distance(s1, s2);
  }
  const int n = std::max(1, static_cast<int>(std::ceil(d / options_.cost_resolution_m)));
  double ax, ay, ayaw;
  pose(s1, ax, ay, ayaw);
  if (n == 1) {
    double bx, by, byaw;
    pose(s2, bx, by, byaw);
    visit(ax, ay, ayaw, bx, by, byaw);
    return;
  }
  ob::ScopedState<> tmp_state(si_);  // freed on every exit, also if visit() throws
  ob::State* tmp = tmp_state.get();
  bool first = false;  // the path is given
  for (int i = 1; i <= n; ++i) {
    double bx, by, byaw;
    if (i == n) {
      pose(s2, bx, by, byaw);
    } else {
      const double t = static_cast<double>(i) / n;
      if (rs)
        rs->interpolate(s1, s2, t, first, rs_path, tmp);
      else
        space->interpolate(s1, s2, t, tmp);
      pose(tmp, bx, by, byaw);
    }
    visit(ax, ay, ayaw, bx, by, byaw);
    ax = bx;
    ay = by;
    ayaw = byaw;
  }
}

ob::Cost FlowObjective::motionCost(const ob::State* s1, const ob::State* s2) const {
  return ob::Cost(cost(s1, s2, -1.0, nullptr));
}

double FlowObjective::motionCostFrom(const ob::State* s1, const ob::State* s2, double arc0,
                                     double* length) const {
  return cost(s1, s2, std::max(0.0, arc0), length);
}

double FlowObjective::cost(const ob::State* s1, const ob::State* s2, double arc0,
                           double* length) const {
  const bool use_mod = options_.w_c > 0.0 && flow_;
  const bool people = options_.hasPeople();
  if (people && arc0 < 0.0) {
    double x, y, yaw;
    pose(s1, x, y, yaw);
    arc0 = std::hypot(x - options_.start_x_m, y - options_.start_y_m);
  }
  const double inv_v = 1.0 / options_.v_max_mps;
  if (!se2_) {
    // R²: one straight piece direction; skip OMPL's interpolation and the trigonometry per piece.
    const double* a = s1->as<ob::RealVectorStateSpace::StateType>()->values;
    const double* b = s2->as<ob::RealVectorStateSpace::StateType>()->values;
    const double dx = b[0] - a[0], dy = b[1] - a[1];
    const double len = std::sqrt(dx * dx + dy * dy);
    if (length) *length = len;
    double total = options_.w_d * len;
    if ((use_mod || people) && len > 0.0) {
      const double alpha = std::atan2(dy, dx);
      const int n = std::max(1, static_cast<int>(std::ceil(len / options_.cost_resolution_m)));
      double c = 0.0, p = 0.0;
      for (int i = 1; i <= n; ++i) {
        const double f = static_cast<double>(i) / n;
        const double x = a[0] + f * dx, y = a[1] + f * dy;
        if (use_mod) c += grid_ ? gridCost(x, y, alpha) : flow_->cost(x, y, timeAt(x, y), alpha);
        if (people) p += options_.people->cost(x, y, options_.time_s + (arc0 + f * len) * inv_v);
      }
      total += options_.w_c * c * (len / n) + options_.people_weight * p * (len / n);
    }
    return total;
  }
  double total = 0.0, arc = arc0;
  forEachPiece(s1, s2, [&](double ax, double ay, double ayaw, double bx, double by, double byaw) {
    const double dx = bx - ax, dy = by - ay;
    const double len = std::sqrt(dx * dx + dy * dy);
    const double s = std::sin(0.5 * wrapToPi(byaw - ayaw));
    total += options_.w_d * len + options_.w_q * s * s;
    arc += len;
    if (use_mod && len > 0.0) {
      const double alpha = std::atan2(dy, dx);
      const double c = grid_ ? gridCost(bx, by, alpha) : flow_->cost(bx, by, timeAt(bx, by), alpha);
      total += options_.w_c * c * len;
    }
    if (people && len > 0.0)
      total += options_.people_weight *
               options_.people->cost(bx, by, options_.time_s + arc * inv_v) * len;
  });
  if (length) *length = arc - arc0;
  return total;
}

CostBreakdown FlowObjective::breakdown(const ob::State* s1, const ob::State* s2) const {
  double x, y, yaw;
  pose(s1, x, y, yaw);
  return breakdown(s1, s2, std::hypot(x - options_.start_x_m, y - options_.start_y_m));
}

CostBreakdown FlowObjective::breakdown(const ob::State* s1, const ob::State* s2,
                                       double arc0) const {
  CostBreakdown b;
  const bool people = options_.hasPeople();
  forEachPiece(s1, s2, [&](double ax, double ay, double ayaw, double bx, double by, double byaw) {
    const double len = std::hypot(bx - ax, by - ay);
    const double s = std::sin(0.5 * wrapToPi(byaw - ayaw));
    b.length_m += len;
    if (people && len > 0.0)
      b.people_cost += options_.people->cost(
                           bx, by, options_.time_s + (arc0 + b.length_m) / options_.v_max_mps) *
                       len;
    b.yaw_term += s * s;
    if (flow_ && len > 0.0) {
      const double alpha = std::atan2(by - ay, bx - ax);
      const double t = timeAt(bx, by);
      b.mod_cost += flow_->cost(bx, by, t, alpha) * len;
      const auto dom = flow_->dominantHeading(bx, by, t);
      if (dom && std::abs(wrapToPi(alpha - *dom)) > 0.5 * kPi) b.against_length_m += len;
    }
  });
  b.total = options_.w_d * b.length_m + options_.w_q * b.yaw_term + options_.w_c * b.mod_cost;
  if (people) b.total += options_.people_weight * b.people_cost;
  return b;
}

void FlowObjective::pieces(
    const ob::State* s1, const ob::State* s2,
    const std::function<void(double, double, double, double, double, double)>& visit) const {
  forEachPiece(s1, s2, visit);
}

ob::Cost FlowObjective::motionCostHeuristic(const ob::State* s1, const ob::State* s2) const {
  double x1, y1, t1, x2, y2, t2;
  pose(s1, x1, y1, t1);
  pose(s2, x2, y2, t2);
  return ob::Cost(options_.w_d * std::hypot(x2 - x1, y2 - y1));
}

}  // namespace lhmp::planner
