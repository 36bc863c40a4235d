#pragma once
// Internals of the planner (Planner.hpp) shared by its files: setting a state's pose and the
// astar_refine path refinement (RefinePath.cpp).

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>

#include <functional>
#include <utility>
#include <vector>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/planner/Planner.hpp"

namespace lhmp::planner::detail {

namespace ob = ompl::base;

inline void setPose(ob::State* s, const Pose2& p, bool se2) {
  if (se2) {
    s->as<ob::SE2StateSpace::StateType>()->setXY(p.x_m, p.y_m);
    s->as<ob::SE2StateSpace::StateType>()->setYaw(wrapToPi(p.yaw_rad));
  } else {
    s->as<ob::RealVectorStateSpace::StateType>()->values[0] = p.x_m;
    s->as<ob::RealVectorStateSpace::StateType>()->values[1] = p.y_m;
  }
}

// The astar_refine planner (PlannerKind::kAstarRefine): the guide path's nodes as states (yaw: the
// guide's heading over ±2 nodes; start and goal as requested), a shortest path over them where
// node i links to node j > i by one state-space motion when the guide's arc from i to j is at
// most span_m (the motion's validity checked only where it would improve), motions longer than
// 2·step split at their midpoint, then coordinate descent: per round r (step = step_m / 2^r, the
// yaw step the same in rad) and pass, each interior waypoint is dropped if the joined motion is
// cheaper, else moved by ±step in x, y (and yaw on SE(2)) while that lowers the cost of its two
// motions; a round ends after a pass without change. Returns the waypoints (empty if the guide
// has no valid chain). Deterministic.
struct RefineOutcome {
  std::vector<ob::ScopedState<>> states;
  unsigned evaluations = 0;
  std::vector<std::pair<unsigned, double>> curve;  // (round, cost)
};

using MotionCheck = std::function<bool(const ob::State*, const ob::State*)>;

RefineOutcome refinePath(const ob::SpaceInformationPtr& si, const FlowObjective& obj,
                         const std::vector<Pose2>& guide, const Pose2& start, const Pose2& goal,
                         const PlannerOptions& o, bool se2, const MotionCheck& motionFree);

}  // namespace lhmp::planner::detail
