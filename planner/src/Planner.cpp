#include "lhmp/planner/Planner.hpp"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/core.hpp>
#include <sstream>

#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace lhmp::planner {
namespace {

std::string fmtPoint(const Pose2& p) {
  std::ostringstream os;
  os << "(" << p.x_m << ", " << p.y_m << ")";
  return os.str();
}

}  // namespace

FlowPlanner::FlowPlanner(const occupancy::OccupancyMap& occupancy,
                         std::shared_ptr<const MapOfDynamics> map, const PlannerOptions& options)
    : occupancy_(occupancy.inflated(options.robot_radius_m)), options_(options) {
  options_.validate();
  if (map) {
    flow_ = std::make_shared<FlowCost>(std::move(map), options_.cost, options_.v_max_mps,
                                       options_.dtc_cap);
  } else if (options_.effectiveWc() > 0.0) {
    throw InvalidArgument("planner: w_c = " + std::to_string(options_.effectiveWc()) +
                          " needs a map of dynamics");
  }
  std::vector<cv::Point> free_px;
  cv::findNonZero(occupancy_.freeMask(), free_px);
  if (free_px.empty())
    throw InvalidArgument("planner: occupancy map '" + occupancy.source() +
                          "' has no free cell for robot radius " +
                          std::to_string(options_.robot_radius_m) + " m");
  int c0 = free_px[0].x, c1 = c0, r0 = free_px[0].y, r1 = r0;
  for (const auto& q : free_px) {
    c0 = std::min(c0, q.x), c1 = std::max(c1, q.x), r0 = std::min(r0, q.y), r1 = std::max(r1, q.y);
  }
  const cv::Rect box(c0, r0, c1 - c0 + 1, r1 - r0 + 1);
  const double res = occupancy_.resolution();
  bx0_ = occupancy_.originX() + box.x * res;
  bx1_ = occupancy_.originX() + (box.x + box.width) * res;
  by1_ = occupancy_.originY() + (occupancy_.rows() - box.y) * res;
  by0_ = occupancy_.originY() + (occupancy_.rows() - box.y - box.height) * res;
}

PlanResult FlowPlanner::plan(const PlanRequest& req) const {
  const auto check = [&](const Pose2& p, const char* what) {
    if (!(std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.yaw_rad)))
      throw InvalidArgument(std::string(what) + " " + fmtPoint(p) + " is not finite");
    if (!occupancy_.isInside(p.x_m, p.y_m)) {
      std::ostringstream os;
      os << what << " " << fmtPoint(p) << " is off the occupancy map (x " << occupancy_.originX()
         << ".." << occupancy_.maxX() << ", y " << occupancy_.originY() << ".." << occupancy_.maxY()
         << ")";
      throw InvalidArgument(os.str());
    }
    if (!occupancy_.isFree(p.x_m, p.y_m))
      throw InvalidArgument(
          std::string(what) + " " + fmtPoint(p) +
          " is in an obstacle of the occupancy map (inflated by robot_radius_m = " +
          std::to_string(options_.robot_radius_m) + ")");
  };
  check(req.start, "start");
  check(req.goal, "goal");
  if (!std::isfinite(req.time_s)) throw InvalidArgument("time is not finite");

  // Seed before anything that owns an ompl::RNG is created. OMPL reports an error when the seed is
  // set after generators exist (a second plan in one process); the reseed still takes effect, so
  // silence that message.
  {
    const auto level = ompl::msg::getLogLevel();
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ompl::RNG::setSeed(options_.seed);
    ompl::msg::setLogLevel(level);
  }

  ob::StateSpacePtr space;
  if (options_.state_space == StateSpaceKind::kReedsShepp) {
    auto rs = std::make_shared<ob::ReedsSheppStateSpace>(options_.turning_radius_m);
    ob::RealVectorBounds b(2);
    b.setLow(0, bx0_), b.setHigh(0, bx1_), b.setLow(1, by0_), b.setHigh(1, by1_);
    rs->setBounds(b);
    space = rs;
  } else {
    auto r2 = std::make_shared<ob::RealVectorStateSpace>(2);
    ob::RealVectorBounds b(2);
    b.setLow(0, bx0_), b.setHigh(0, bx1_), b.setLow(1, by0_), b.setHigh(1, by1_);
    r2->setBounds(b);
    space = r2;
  }
  const bool se2 = options_.state_space == StateSpaceKind::kReedsShepp;
  auto si = std::make_shared<ob::SpaceInformation>(space);
  const auto xy = [se2](const ob::State* s, double& x, double& y) {
    if (se2) {
      x = s->as<ob::SE2StateSpace::StateType>()->getX();
      y = s->as<ob::SE2StateSpace::StateType>()->getY();
    } else {
      x = s->as<ob::RealVectorStateSpace::StateType>()->values[0];
      y = s->as<ob::RealVectorStateSpace::StateType>()->values[1];
    }
  };
  ob::StateSpace* raw_space = space.get();
  si->setStateValidityChecker([this, xy, raw_space](const ob::State* s) {
    double x, y;
    xy(s, x, y);
    return raw_space->satisfiesBounds(s) && occupancy_.isFree(x, y);
  });
  if (se2) si->setMotionValidator(std::make_shared<ob::ReedsSheppMotionValidator>(si.get()));
  si->setStateValidityCheckingResolution(options_.collision_resolution_m /
                                         space->getMaximumExtent());
  si->setup();

  const auto makeState = [&](const Pose2& p) {
    ob::ScopedState<> s(space);
    if (se2) {
      s->as<ob::SE2StateSpace::StateType>()->setXY(p.x_m, p.y_m);
      s->as<ob::SE2StateSpace::StateType>()->setYaw(wrapToPi(p.yaw_rad));
    } else {
      s->as<ob::RealVectorStateSpace::StateType>()->values[0] = p.x_m;
      s->as<ob::RealVectorStateSpace::StateType>()->values[1] = p.y_m;
    }
    return s;
  };
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(makeState(req.start), makeState(req.goal), 1e-3);

  ObjectiveOptions oo;
  oo.w_d = options_.w_d;
  oo.w_q = options_.w_q;
  oo.w_c = options_.effectiveWc();
  oo.cost_resolution_m = options_.cost_resolution_m;
  oo.time_mode = options_.time_mode;
  oo.time_s = req.time_s;
  oo.start_x_m = req.start.x_m;
  oo.start_y_m = req.start.y_m;
  auto objective = std::make_shared<FlowObjective>(si, flow_, oo);
  pdef->setOptimizationObjective(objective);

  PlanResult result;
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&t0] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  if (flow_ && oo.w_c > 0.0 && options_.cost_cache_m > 0.0) {
    const FlowObjective* obj = objective.get();
    objective->setCostGrid(std::make_shared<CostGrid>(
        *flow_, bx0_, bx1_, by0_, by1_, options_.cost_cache_m, options_.cost_cache_heading_bins,
        [obj](double x, double y) { return obj->timeAt(x, y); }, options_.threads));
    result.cost_grid_s = elapsed();
  }

  std::shared_ptr<og::RRTstar> rrt;
  if (options_.planner == PlannerKind::kInformedRrtStar)
    rrt = std::make_shared<og::InformedRRTstar>(si);
  else
    rrt = std::make_shared<og::RRTstar>(si);
  rrt->setRange(options_.range_m);
  rrt->setGoalBias(options_.goal_bias);
  rrt->setRewireFactor(options_.rewire_factor);
  rrt->setKNearest(options_.k_nearest);
  rrt->setProblemDefinition(pdef);
  rrt->setup();

  og::RRTstar* planner = rrt.get();
  pdef->setIntermediateSolutionCallback(
      [&result, &elapsed, planner](const ob::Planner*, const std::vector<const ob::State*>&,
                                   const ob::Cost cost) {
        if (result.first_solution_time_s < 0.0) {
          result.first_solution_time_s = elapsed();
          result.first_solution_iteration = planner->numIterations();
          result.first_solution_cost = cost.value();
        }
      });
  const unsigned max_iter = options_.iterations;
  const double max_time = options_.time_limit_s;
  ob::PlannerTerminationCondition ptc([&] {
    return (max_iter > 0 && planner->numIterations() >= max_iter) ||
           (max_time > 0.0 && elapsed() >= max_time);
  });
  const ob::PlannerStatus status = rrt->solve(ptc);
  result.time_s = elapsed();
  result.iterations = rrt->numIterations();
  result.status = status.asString();
  result.solved = status == ob::PlannerStatus::EXACT_SOLUTION;
  if (!pdef->hasSolution()) return result;

  auto path = std::static_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  CostBreakdown sum;
  for (std::size_t i = 0; i + 1 < path->getStateCount(); ++i)
    sum += objective->breakdown(path->getState(i), path->getState(i + 1));
  result.length_m = sum.length_m;
  result.mod_cost = sum.mod_cost;
  result.total_cost = sum.total;
  result.against_flow_fraction = sum.length_m > 0.0 ? sum.against_length_m / sum.length_m : 0.0;
  const auto toPose = [&](const ob::State* s) {
    Pose2 p;
    objective->pose(s, p.x_m, p.y_m, p.yaw_rad);
    return p;
  };
  for (std::size_t i = 0; i < path->getStateCount(); ++i)
    result.waypoints.push_back(toPose(path->getState(i)));
  og::PathGeometric dense(*path);
  const auto count = static_cast<unsigned>(std::max<double>(
      dense.getStateCount(), std::ceil(sum.length_m / options_.output_step_m) + 1));
  dense.interpolate(count);
  result.all_states_free = true;
  for (std::size_t i = 0; i < dense.getStateCount(); ++i) {
    const Pose2 p = toPose(dense.getState(i));
    result.path.push_back(p);
    if (!occupancy_.isFree(p.x_m, p.y_m)) result.all_states_free = false;
  }
  return result;
}

}  // namespace lhmp::planner
