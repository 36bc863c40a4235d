#include "lhmp/planner/Planner.hpp"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/informedtrees/ABITstar.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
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

#include "PlannerDetail.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"
#include "lhmp/mod/Validate.hpp"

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

// A derived number as messages show it: three significant digits, rounded up for a lower bound
// and down for an upper one (so the bound a message states passes its rule). Integer multiples
// of 10^e are divided by 10^-e, not multiplied by 10^e, so the result prints as the decimal.
double to3Digits(double v, bool up) {
  if (!(std::isfinite(v) && v > 0.0)) return v;
  const int e = static_cast<int>(std::floor(std::log10(v))) - 2;
  const double p = std::pow(10.0, std::abs(e));
  const double m = e < 0 ? v * p : v / p;
  const double k = up ? std::ceil(m - 1e-9) : std::floor(m + 1e-9);
  return e < 0 ? k / p : k * p;
}
double upTo3Digits(double v) { return to3Digits(v, true); }
double downTo3Digits(double v) { return to3Digits(v, false); }
std::string shown(double v) { return formatNumber(upTo3Digits(v)); }
std::string shownDown(double v) { return formatNumber(downTo3Digits(v)); }

// Plausible map_server maps for planning (docs/planner.md, "Bad input"): a pixel of at least 1 mm,
// at most 1e5 m a side (the planner's grids and OMPL's bounds), the origin within ±1e8 m (UTM
// northings reach 1e7 m; far beyond, the map's cells are lost to rounding).
constexpr double kMinResolutionM = 1e-3;
constexpr double kMaxMapSideM = 1e5;
constexpr double kMaxOriginM = 1e8;
// The guide path's grid search holds ~21 bytes a cell (cost, parent, closed, arc length).
constexpr double kMaxGuideCells = 1e7;
// CostGrid's own limit (its constructor refuses more).
constexpr double kMaxCostEntries = static_cast<double>(1 << 28);

// Refuses an occupancy map the planner cannot work on, naming its file and key.
const occupancy::OccupancyMap& checkedMap(const occupancy::OccupancyMap& occ) {
  const std::string src = occ.source().empty() ? "occupancy map" : occ.source();
  const double res = occ.resolution();
  const int side_px = std::max(occ.cols(), occ.rows());
  const std::string size =
      std::to_string(occ.cols()) + " × " + std::to_string(occ.rows()) + " px image";
  if (!(res >= kMinResolutionM))
    throw InvalidArgument(src + ": " +
                          validate::message("resolution", formatNumber(res),
                                            "must be >= 0.001 (m per pixel) for planning"));
  if (!(side_px * res <= kMaxMapSideM))
    throw InvalidArgument(
        src + ": " +
        validate::message("resolution", formatNumber(res),
                          "must be <= " + shownDown(kMaxMapSideM / side_px) + " for the " + size +
                              " (the planner takes maps of at most 1e5 m a side; this " +
                              "one would be " + shown(side_px * res) + " m)"));
  for (const double o : {occ.originX(), occ.originY()})
    if (!(std::abs(o) <= kMaxOriginM))
      throw InvalidArgument(src + ": origin = [" + formatNumber(occ.originX()) + ", " +
                            formatNumber(occ.originY()) +
                            "]; must be within ±1e8 m for planning (further out, rounding loses "
                            "the map's cells)");
  return occ;
}

}  // namespace

using detail::MotionCheck;
using detail::RefineOutcome;
using detail::refinePath;
using detail::setPose;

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
    : occupancy_(checkedMap(occupancy).inflated(options.robot_radius_m)),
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

  checkGrids();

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

void FlowPlanner::checkGrids() const {
  // The sizes of what a query builds over the free area, refused here, before any query.
  const double w = bx1_ - bx0_, h = by1_ - by0_, extent = std::hypot(w, h);
  const std::string src = occupancy_.source().empty() ? "the occupancy map" : occupancy_.source();
  const std::string area = "the free area of " + src + " (" + shown(w) + " × " + shown(h) + " m)";
  if (!(options_.collision_resolution_m < extent))
    throw InvalidArgument(
        validate::message("collision_resolution_m", formatNumber(options_.collision_resolution_m),
                          "must be < " + shownDown(extent) + ", the diagonal of " + area));
  const auto cells = [&](double cell_m) {
    return std::max(1.0, std::ceil(w / cell_m)) * std::max(1.0, std::ceil(h / cell_m));
  };
  // The smallest cell giving at most `cap` cells, rounded up to three digits.
  const auto smallest = [&](double per_cell, double cap) {
    double g = upTo3Digits(std::sqrt(w * h * per_cell / cap));
    while (cells(g) * per_cell > cap) g = upTo3Digits(g * 1.001);
    return formatNumber(g);
  };
  const double g = options_.guide_cell_m;
  if (cells(g) > kMaxGuideCells)
    throw InvalidArgument(
        validate::message("guide_cell_m", formatNumber(g),
                          "must be >= " + smallest(1.0, kMaxGuideCells) + " on " + area +
                              ": the guide path's grid is at most 1e7 cells (this one would have " +
                              shown(cells(g)) + ")"));
  const double c = options_.cost_cache_m, bins = options_.cost_cache_heading_bins;
  if (flow_ && c > 0.0 && cells(c) * bins > kMaxCostEntries)
    throw InvalidArgument(validate::message(
        "cost_cache_m", formatNumber(c),
        "must be >= " + smallest(bins, kMaxCostEntries) + " on " + area + " with " +
            std::to_string(options_.cost_cache_heading_bins) +
            " heading bins, or 0 (exact queries): the cost table is at most 2^28 entries (this "
            "one would have " +
            shown(cells(c) * bins) + ")"));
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
    setPose(s.get(), p, se2);
    return s;
  };
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  const ob::ScopedState<> start_state = makeState(req.start), goal_state = makeState(req.goal);
  constexpr double kGoalTolerance = 1e-3;  // state-space distance
  pdef->setStartAndGoalStates(start_state, goal_state, kGoalTolerance);
  // The goal within the goal tolerance of the start: solved as it stands, at once (the path is the
  // start, and the goal if it differs; docs/planner.md). The search would only look for a motion
  // away and back (RRT* fallback, an approximate solution after all its iterations).
  const double start_goal = si->distance(start_state.get(), goal_state.get());
  const bool trivial = start_goal <= kGoalTolerance;

  ObjectiveOptions oo;
  oo.w_d = options_.w_d;
  oo.w_q = options_.w_q;
  oo.w_c = w_c;
  oo.cost_resolution_m = options_.cost_resolution_m;
  oo.time_mode = options_.time_mode;
  oo.time_s = req.time_s;
  oo.start_x_m = req.start.x_m;
  oo.start_y_m = req.start.y_m;
  oo.people = req.people;
  oo.people_weight = req.people ? options_.people.weight : 0.0;
  oo.v_max_mps = options_.v_max_mps;
  auto objective = std::make_shared<FlowObjective>(si, flow_, oo);
  pdef->setOptimizationObjective(objective);

  PlanResult result;
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&t0] { return seconds(t0); };
  if (!trivial && flow_ && w_c > 0.0 && options_.cost_cache_m > 0.0)
    objective->setCostGrid(costTable(req.time_s, req.start.x_m, req.start.y_m, &result.cost_grid_s),
                           options_.planner == PlannerKind::kAstarRefine);

  std::shared_ptr<const std::vector<Pose2>> guide;
  const bool refine = !trivial && options_.planner == PlannerKind::kAstarRefine;
  const bool guided = refine || (!trivial && options_.sampler == SamplerKind::kGuidePath &&
                                 options_.planner == PlannerKind::kRrtStar);
  if (guided) {
    const auto tg = std::chrono::steady_clock::now();
    PlanRequest greq = req;
    greq.w_c = w_c;
    auto pts = refine ? guidePath(greq, options_.collision_resolution_m) : guidePath(greq);
    result.guide_s = seconds(tg);
    for (std::size_t i = 1; i < pts.size(); ++i)
      result.guide_length_m += std::hypot(pts[i].x_m - pts[i - 1].x_m, pts[i].y_m - pts[i - 1].y_m);
    guide = std::make_shared<const std::vector<Pose2>>(std::move(pts));
  }
  if (guided && !refine) {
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

  std::shared_ptr<og::PathGeometric> path;
  bool fallback = false;  // astar_refine found no motion chain: RRT* with the same options
  RefineOutcome ro;
  if (refine) {
    // A local optimiser pushes paths against the inflated obstacles, so its motions are checked
    // with one collision step of margin: every state every collision_resolution_m along the
    // motion and its four neighbours at that distance must be free (the returned path states lie
    // between such checks); within 0.3 m of the request's start and goal the states alone.
    const double m = options_.collision_resolution_m;
    const occupancy::OccupancyMap* occ = &occupancy_;
    const ob::StateSpace* sp = space.get();
    ob::ScopedState<> probe(si);
    const auto* rs = se2 ? dynamic_cast<const ob::ReedsSheppStateSpace*>(sp) : nullptr;
    const MotionCheck motionFree = [&, occ, sp, rs, m](const ob::State* a, const ob::State* b) {
      ob::ReedsSheppStateSpace::ReedsSheppPath rs_path;
      double d;
      if (rs) {
        rs_path = rs->reedsShepp(a, b);
        d = options_.turning_radius_m * rs_path.length();
      } else {
        d = sp->distance(a, b);
      }
      const int n = std::max(1, static_cast<int>(std::ceil(d / m)));
      bool first = false;
      for (int i = 0; i <= n; ++i) {
        if (rs)
          rs->interpolate(a, b, static_cast<double>(i) / n, first, rs_path, probe.get());
        else
          sp->interpolate(a, b, static_cast<double>(i) / n, probe.get());
        double x, y, yaw;
        objective->pose(probe.get(), x, y, yaw);
        if (!sp->satisfiesBounds(probe.get()) || !occ->isFree(x, y)) return false;
        if (std::hypot(x - req.start.x_m, y - req.start.y_m) < 0.3 ||
            std::hypot(x - req.goal.x_m, y - req.goal.y_m) < 0.3)
          continue;
        if (!occ->isFree(x + m, y) || !occ->isFree(x - m, y) || !occ->isFree(x, y + m) ||
            !occ->isFree(x, y - m))
          return false;
      }
      return true;
    };
    ro = refinePath(si, *objective, *guide, req.start, req.goal, options_, se2, motionFree);
    result.time_s = elapsed();
    result.search_s = result.time_s - search_t0;
    result.iterations = ro.evaluations;
    result.cost_curve = ro.curve;
    if (ro.states.empty() && guide->empty()) {
      result.status =
          "No solution (the guide path's grid search found none on its " +
          formatNumber(options_.guide_cell_m) +
          " m grid: a passage narrower than about one guide cell can be missed; a smaller "
          "guide_cell_m or planner: rrtstar may find one)";
      return result;
    }
    fallback = ro.states.empty();
    if (fallback) {
      // The grid's chain has no valid state-space motions (a tight corner for Reeds–Shepp
      // curves): the OMPL branch below with RRT* and the guide's samples, on the exact table.
      objective->setCostGrid(flow_ && w_c > 0.0 && options_.cost_cache_m > 0.0
                                 ? costTable(req.time_s, req.start.x_m, req.start.y_m)
                                 : nullptr,
                             false);
      const double bias = options_.sampler_bias, sigma = options_.guide_sigma_m;
      space->setStateSamplerAllocator([guide, bias, sigma, se2](const ob::StateSpace* sp) {
        return std::make_shared<GuidedSampler>(sp, guide, bias, sigma, se2);
      });
      result.cost_curve.clear();
    }
  }
  if (trivial) {
    path = std::make_shared<og::PathGeometric>(si, start_state.get());
    if (start_goal > 0.0) path->append(goal_state.get());
    result.solved = true;
    result.status = "Exact solution (the goal is the start)";
    result.time_s = result.first_solution_time_s = elapsed();
    result.search_s = result.time_s;
  } else if (refine && !fallback) {
    path = std::make_shared<og::PathGeometric>(si);
    for (const auto& st : ro.states) path->append(st.get());
    result.solved = true;
    result.status = "Exact solution";
    result.first_solution_time_s = result.time_s;
    result.first_solution_iteration = ro.evaluations;
    result.first_solution_cost = ro.curve.empty() ? -1.0 : ro.curve.back().second;
  } else {
    ob::PlannerPtr ompl_planner;
    std::function<unsigned()> iterations_of;
    const unsigned max_iter = fallback && options_.iterations == 0 ? 5000 : options_.iterations;
    if (options_.planner == PlannerKind::kBitStar || options_.planner == PlannerKind::kAbitStar) {
      std::shared_ptr<og::BITstar> bit;
      if (options_.planner == PlannerKind::kAbitStar)
        bit = std::make_shared<og::ABITstar>(si);
      else
        bit = std::make_shared<og::BITstar>(si);
      bit->setUseKNearest(options_.k_nearest);  // as RRT*: radius neighbours by default
      og::BITstar* raw = bit.get();
      iterations_of = [raw] { return raw->numIterations(); };
      ompl_planner = bit;
    } else {
      std::shared_ptr<og::RRTstar> rrt;
      if (options_.planner == PlannerKind::kInformedRrtStar)
        rrt = std::make_shared<og::InformedRRTstar>(si);
      else
        rrt = std::make_shared<og::RRTstar>(si);
      rrt->setRange(options_.range_m);
      rrt->setGoalBias(options_.goal_bias);
      rrt->setRewireFactor(options_.rewire_factor);
      rrt->setKNearest(options_.k_nearest);
      og::RRTstar* raw = rrt.get();
      iterations_of = [raw] { return raw->numIterations(); };
      ompl_planner = rrt;
    }
    ompl_planner->setProblemDefinition(pdef);
    ompl_planner->setup();

    pdef->setIntermediateSolutionCallback(
        [&result, &elapsed, &iterations_of](
            const ob::Planner*, const std::vector<const ob::State*>&, const ob::Cost cost) {
          if (result.first_solution_time_s < 0.0) {
            result.first_solution_time_s = elapsed();
            result.first_solution_iteration = iterations_of();
            result.first_solution_cost = cost.value();
          }
          if (result.cost_curve.empty() || cost.value() < result.cost_curve.back().second)
            result.cost_curve.emplace_back(iterations_of(), cost.value());
        });
    const double max_time = options_.time_limit_s;
    ob::PlannerTerminationCondition ptc([&] {
      return (max_iter > 0 && iterations_of() >= max_iter) ||
             (max_time > 0.0 && elapsed() >= max_time);
    });
    const ob::PlannerStatus status = ompl_planner->solve(ptc);
    result.time_s = elapsed();
    result.search_s = result.time_s - search_t0;
    result.iterations = iterations_of();
    result.status = status.asString();
    if (fallback) result.status += " (RRT* fallback: no valid motion chain along the guide)";
    result.solved = status == ob::PlannerStatus::EXACT_SOLUTION;
    if (!pdef->hasSolution()) return result;
    path = std::static_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  }

  CostBreakdown sum;
  for (std::size_t i = 0; i + 1 < path->getStateCount(); ++i)
    sum += objective->breakdown(path->getState(i), path->getState(i + 1), sum.length_m);
  result.people_cost = sum.people_cost;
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
