#include "lhmp/planner/Planner.hpp"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/StateSampler.h>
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
#include <limits>
#include <opencv2/core.hpp>
#include <queue>
#include <sstream>
#include <tuple>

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

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Samples near a guide path with probability `bias` (position: a guide point drawn uniformly
// along its length plus N(0, σ²) per axis; yaw: the guide's heading there plus N(0, 0.3²)), else
// from the space's default sampler. Near/Gaussian sampling is the default sampler's.
class GuidedSampler : public ob::StateSampler {
 public:
  GuidedSampler(const ob::StateSpace* space, std::shared_ptr<const std::vector<Pose2>> guide,
                double bias, double sigma_m, bool se2)
      : ob::StateSampler(space),
        base_(space->allocDefaultStateSampler()),
        guide_(std::move(guide)),
        bias_(bias),
        sigma_(sigma_m),
        se2_(se2) {}

  void sampleUniform(ob::State* state) override {
    if (guide_->empty() || rng_.uniform01() >= bias_) {
      base_->sampleUniform(state);
      return;
    }
    const auto& g = (*guide_)[static_cast<std::size_t>(
        rng_.uniformInt(0, static_cast<int>(guide_->size()) - 1))];
    const double x = g.x_m + rng_.gaussian(0.0, sigma_), y = g.y_m + rng_.gaussian(0.0, sigma_);
    if (se2_) {
      auto* st = state->as<ob::SE2StateSpace::StateType>();
      st->setXY(x, y);
      st->setYaw(wrapToPi(g.yaw_rad + rng_.gaussian(0.0, 0.3)));
    } else {
      auto* st = state->as<ob::RealVectorStateSpace::StateType>();
      st->values[0] = x;
      st->values[1] = y;
    }
    space_->enforceBounds(state);
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    base_->sampleUniformNear(state, near, distance);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double std_dev) override {
    base_->sampleGaussian(state, mean, std_dev);
  }

 private:
  ob::StateSamplerPtr base_;
  std::shared_ptr<const std::vector<Pose2>> guide_;
  double bias_, sigma_;
  bool se2_;
};

}  // namespace

std::string toString(SamplerKind kind) {
  return kind == SamplerKind::kUniform ? "uniform" : "guide_path";
}

struct FlowPlanner::Impl {
  ob::StateSpacePtr space;
  ob::SpaceInformationPtr si;
  bool se2 = false;
  using Key = std::tuple<double, double, double>;
  std::vector<std::pair<Key, std::shared_ptr<const CostGrid>>> tables;  // oldest first
};

FlowPlanner::~FlowPlanner() = default;

FlowPlanner::FlowPlanner(const occupancy::OccupancyMap& occupancy,
                         std::shared_ptr<const MapOfDynamics> map, const PlannerOptions& options)
    : occupancy_(occupancy.inflated(options.robot_radius_m)),
      options_(options),
      impl_(std::make_unique<Impl>()) {
  options_.validate();
  if (map) {
    flow_ = std::make_shared<FlowCost>(std::move(map), options_.cost, options_.v_max_mps,
                                       options_.dtc_cap, options_.dtc_trust);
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

  // The state space and its validity checking, kept for every query.
  ob::RealVectorBounds b(2);
  b.setLow(0, bx0_), b.setHigh(0, bx1_), b.setLow(1, by0_), b.setHigh(1, by1_);
  impl_->se2 = options_.state_space == StateSpaceKind::kReedsShepp;
  if (impl_->se2) {
    auto rs = std::make_shared<ob::ReedsSheppStateSpace>(options_.turning_radius_m);
    rs->setBounds(b);
    impl_->space = rs;
  } else {
    auto r2 = std::make_shared<ob::RealVectorStateSpace>(2);
    r2->setBounds(b);
    impl_->space = r2;
  }
  auto si = std::make_shared<ob::SpaceInformation>(impl_->space);
  ob::StateSpace* raw_space = impl_->space.get();
  const bool se2 = impl_->se2;
  const occupancy::OccupancyMap* occ = &occupancy_;
  si->setStateValidityChecker([occ, se2, raw_space](const ob::State* s) {
    double x, y;
    if (se2) {
      x = s->as<ob::SE2StateSpace::StateType>()->getX();
      y = s->as<ob::SE2StateSpace::StateType>()->getY();
    } else {
      x = s->as<ob::RealVectorStateSpace::StateType>()->values[0];
      y = s->as<ob::RealVectorStateSpace::StateType>()->values[1];
    }
    return raw_space->satisfiesBounds(s) && occ->isFree(x, y);
  });
  if (se2) si->setMotionValidator(std::make_shared<ob::ReedsSheppMotionValidator>(si.get()));
  si->setStateValidityCheckingResolution(options_.collision_resolution_m /
                                         impl_->space->getMaximumExtent());
  si->setup();
  impl_->si = si;
}

std::shared_ptr<const CostGrid> FlowPlanner::costTable(double time_s, double start_x_m,
                                                       double start_y_m, double* build_s) const {
  if (build_s) *build_s = 0.0;
  if (!flow_ || !(options_.cost_cache_m > 0.0)) return nullptr;
  const bool fixed = options_.time_mode == TimeMode::kFixed;
  const Impl::Key key{time_s, fixed ? 0.0 : start_x_m, fixed ? 0.0 : start_y_m};
  for (const auto& [k, grid] : impl_->tables)
    if (k == key) return grid;
  const auto t0 = std::chrono::steady_clock::now();
  const double v = flow_->vMax();
  auto grid = std::make_shared<const CostGrid>(
      *flow_, bx0_, bx1_, by0_, by1_, options_.cost_cache_m, options_.cost_cache_heading_bins,
      [=](double x, double y) {
        return fixed ? time_s : time_s + std::hypot(x - start_x_m, y - start_y_m) / v;
      },
      options_.threads);
  if (build_s) *build_s = seconds(t0);
  if (impl_->tables.size() >= kMaxTables) impl_->tables.erase(impl_->tables.begin());
  impl_->tables.emplace_back(key, grid);
  return grid;
}

std::vector<Pose2> FlowPlanner::guidePath(const PlanRequest& req) const {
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
  const double check_step = std::min(0.1, 0.5 * g);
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
      if (dist[n] + cost < dist[m]) {
        dist[m] = dist[n] + cost;
        parent[m] = n;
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
  const double w_c = req.w_c ? *req.w_c : options_.effectiveWc();
  if (!(std::isfinite(w_c) && w_c >= 0.0))
    throw InvalidArgument("w_c = " + std::to_string(w_c) + "; must be >= 0");
  if (w_c > 0.0 && !flow_) throw InvalidArgument("planner: w_c > 0 needs a map of dynamics");
  if (w_c == 0.0 && options_.w_d == 0.0)
    throw InvalidArgument("w_d = 0 and w_c = 0; the objective would be empty");

  // Seed before anything that owns an ompl::RNG is created. OMPL reports an error when the seed is
  // set after generators exist (a second plan in one process); the reseed still takes effect, so
  // silence that message.
  {
    const auto level = ompl::msg::getLogLevel();
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ompl::RNG::setSeed(options_.seed);
    ompl::msg::setLogLevel(level);
  }

  const ob::StateSpacePtr& space = impl_->space;
  const ob::SpaceInformationPtr& si = impl_->si;
  const bool se2 = impl_->se2;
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
  oo.w_c = w_c;
  oo.cost_resolution_m = options_.cost_resolution_m;
  oo.time_mode = options_.time_mode;
  oo.time_s = req.time_s;
  oo.start_x_m = req.start.x_m;
  oo.start_y_m = req.start.y_m;
  auto objective = std::make_shared<FlowObjective>(si, flow_, oo);
  pdef->setOptimizationObjective(objective);

  PlanResult result;
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&t0] { return seconds(t0); };
  if (flow_ && w_c > 0.0 && options_.cost_cache_m > 0.0)
    objective->setCostGrid(
        costTable(req.time_s, req.start.x_m, req.start.y_m, &result.cost_grid_s));

  std::shared_ptr<const std::vector<Pose2>> guide;
  const bool guided =
      options_.sampler == SamplerKind::kGuidePath && options_.planner == PlannerKind::kRrtStar;
  if (guided) {
    const auto tg = std::chrono::steady_clock::now();
    PlanRequest greq = req;
    greq.w_c = w_c;
    auto pts = guidePath(greq);
    result.guide_s = seconds(tg);
    for (std::size_t i = 1; i < pts.size(); ++i)
      result.guide_length_m += std::hypot(pts[i].x_m - pts[i - 1].x_m, pts[i].y_m - pts[i - 1].y_m);
    guide = std::make_shared<const std::vector<Pose2>>(std::move(pts));
    const double bias = options_.sampler_bias, sigma = options_.guide_sigma_m;
    space->setStateSamplerAllocator([guide, bias, sigma, se2](const ob::StateSpace* sp) {
      return std::make_shared<GuidedSampler>(sp, guide, bias, sigma, se2);
    });
  } else {
    space->clearStateSamplerAllocator();
  }
  struct ClearAllocator {  // the kept space must not hold this query's guide afterwards
    ob::StateSpace* s;
    ~ClearAllocator() { s->clearStateSamplerAllocator(); }
  } clear_allocator{space.get()};
  const double search_t0 = elapsed();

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
        if (result.cost_curve.empty() || cost.value() < result.cost_curve.back().second)
          result.cost_curve.emplace_back(planner->numIterations(), cost.value());
      });
  const unsigned max_iter = options_.iterations;
  const double max_time = options_.time_limit_s;
  ob::PlannerTerminationCondition ptc([&] {
    return (max_iter > 0 && planner->numIterations() >= max_iter) ||
           (max_time > 0.0 && elapsed() >= max_time);
  });
  const ob::PlannerStatus status = rrt->solve(ptc);
  result.time_s = elapsed();
  result.search_s = result.time_s - search_t0;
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

  // The same pieces again: time along the path, the intensity-weighted share, the pieces' flags.
  if (flow_) {
    double arc = 0.0, w_sum = 0.0, w_against = 0.0;
    for (std::size_t i = 0; i + 1 < path->getStateCount(); ++i)
      objective->pieces(path->getState(i), path->getState(i + 1),
                        [&](double ax, double ay, double, double bx, double by, double) {
                          const double len = std::hypot(bx - ax, by - ay);
                          arc += len;
                          if (!(len > 0.0)) return;
                          const double alpha = std::atan2(by - ay, bx - ax);
                          const double t = objective->timeAt(bx, by);
                          const double t_timed = req.time_s + arc / flow_->vMax();
                          result.mod_cost_timed += flow_->cost(bx, by, t_timed, alpha) * len;
                          const auto dom = flow_->dominantHeading(bx, by, t);
                          const int against =
                              !dom ? -1 : (std::abs(wrapToPi(alpha - *dom)) > 0.5 * kPi ? 1 : 0);
                          const double w = flow_->intensityWeight(bx, by, t) * len;
                          w_sum += w;
                          if (against == 1) w_against += w;
                          result.pieces.push_back({ax, ay, bx, by, against});
                        });
    result.against_flow_fraction_weighted = w_sum > 0.0 ? w_against / w_sum : 0.0;
  }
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
