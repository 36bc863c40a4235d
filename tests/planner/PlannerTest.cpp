// FlowPlanner on analytic worlds (seeded, iteration-terminated: no wall-clock pass/fail), errors,
// and the shipped configs.

#include <gtest/gtest.h>
#include <ompl/util/Console.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "TestWorlds.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/planner/Planner.hpp"

using namespace lhmp;
using namespace lhmp::planner;
using lhmp::planner::test::emptyWorld;
using lhmp::planner::test::flowMixture;
using lhmp::planner::test::FunctionFlow;
namespace fs = std::filesystem;

namespace {

// OMPL's INFO lines would drown the test log.
const int kQuietOmpl = [] {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  return 0;
}();

constexpr double kLaneY = 5.0;

// A 20 × 10 m corridor: y > 5 flows +x, y < 5 flows −x.
std::shared_ptr<const MapOfDynamics> twoLanes() {
  return std::make_shared<FunctionFlow>([](double, double y, double) {
    return std::optional<Mixture>(flowMixture(0.5, y >= kLaneY ? 0.0 : kPi, 0.2, 0.3));
  });
}

double shareAbove(const std::vector<Pose2>& path, double y0) {
  double above = 0.0, total = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double len = std::hypot(path[i].x_m - path[i - 1].x_m, path[i].y_m - path[i - 1].y_m);
    total += len;
    if (0.5 * (path[i].y_m + path[i - 1].y_m) > y0) above += len;
  }
  return total > 0 ? above / total : 0.0;
}

PlannerOptions laneOptions(StateSpaceKind space, double w_c) {
  PlannerOptions o;
  o.cost = FlowCostKind::kDtc;  // the lane tests' weights are DTC's
  o.state_space = space;
  o.iterations = space == StateSpaceKind::kR2 ? 2000 : 1000;
  o.range_m = 2.0;
  o.robot_radius_m = 0.2;
  o.w_c = w_c;
  o.seed = 11;
  return o;
}

PlanRequest lowerLaneEastward() {
  PlanRequest r;
  r.start = {1.0, 4.0, 0.0};
  r.goal = {19.0, 4.0, 0.0};
  return r;
}

}  // namespace

TEST(FlowPlanner, TwoLaneWorldPathKeepsToTheLaneGoingItsWay) {
  const auto occ = emptyWorld(20, 10);
  for (auto space : {StateSpaceKind::kR2, StateSpaceKind::kReedsShepp}) {
    SCOPED_TRACE(space == StateSpaceKind::kR2 ? "r2" : "reeds_shepp");
    const FlowPlanner aware(occ, twoLanes(), laneOptions(space, 0.1));
    const FlowPlanner plain(occ, twoLanes(), laneOptions(space, 0.0));
    const PlanResult a = aware.plan(lowerLaneEastward());
    const PlanResult p = plain.plan(lowerLaneEastward());
    std::printf("planning time [s]: aware %.2f (grid %.2f), plain %.2f\n", a.time_s, a.cost_grid_s,
                p.time_s);
    ASSERT_TRUE(a.solved) << a.status;
    ASSERT_TRUE(p.solved) << p.status;
    EXPECT_TRUE(a.all_states_free);
    // Going +x, the flow-aware path crosses into the upper (+x) lane; the plain one stays low.
    EXPECT_GT(shareAbove(a.path, kLaneY), 0.7) << "seed 11";
    // Reeds–Shepp paths after 1000 iterations still wander a little, hence the margin.
    EXPECT_LT(shareAbove(p.path, kLaneY), 0.25) << "seed 11";
    EXPECT_LT(a.against_flow_fraction, 0.3);
    EXPECT_GT(p.against_flow_fraction, 0.8);
    EXPECT_LT(a.mod_cost, 0.5 * p.mod_cost);
    EXPECT_GT(a.length_m, p.length_m);  // the detour is longer
    EXPECT_GE(p.length_m, 18.0 - 1e-6);
    // total_cost is the objective on the same pieces: w_d·L + w_q·yaw + w_c·mod_cost.
    EXPECT_GE(a.total_cost, a.length_m + 0.1 * a.mod_cost - 1e-9);
    EXPECT_EQ(a.iterations, laneOptions(space, 0.1).iterations);
    EXPECT_GE(a.first_solution_time_s, 0.0);
  }
}

TEST(FlowPlanner, SameSeedGivesTheSamePath) {
  const auto occ = emptyWorld(20, 10);
  PlannerOptions o = laneOptions(StateSpaceKind::kR2, 0.1);
  o.iterations = 800;
  const FlowPlanner planner(occ, twoLanes(), o);
  const PlanResult a = planner.plan(lowerLaneEastward());
  const PlanResult b = planner.plan(lowerLaneEastward());
  ASSERT_EQ(a.waypoints.size(), b.waypoints.size());
  for (std::size_t i = 0; i < a.waypoints.size(); ++i) {
    EXPECT_DOUBLE_EQ(a.waypoints[i].x_m, b.waypoints[i].x_m);
    EXPECT_DOUBLE_EQ(a.waypoints[i].y_m, b.waypoints[i].y_m);
  }
  EXPECT_DOUBLE_EQ(a.total_cost, b.total_cost);
}

TEST(FlowPlanner, OnePlannerAnswersManyQueriesWithOneTablePerTime) {
  const auto occ = emptyWorld(20, 10);
  PlannerOptions o = laneOptions(StateSpaceKind::kR2, 0.1);
  o.iterations = 500;
  const FlowPlanner planner(occ, twoLanes(), o);
  PlanRequest q1 = lowerLaneEastward(), q2 = lowerLaneEastward();
  q2.start = {2.0, 8.0, 0.0};
  q2.goal = {18.0, 2.0, 0.0};
  const PlanResult a = planner.plan(q1);
  const PlanResult b = planner.plan(q2);  // same time: the kept table
  EXPECT_GT(a.cost_grid_s, 0.0);
  EXPECT_EQ(b.cost_grid_s, 0.0);
  EXPECT_EQ(planner.costTable(0.0, 0, 0).get(), planner.costTable(0.0, 5, 5).get());  // fixed mode
  double built = -1.0;
  const auto other = planner.costTable(100.0, 0, 0, &built);
  EXPECT_GT(built, 0.0);
  EXPECT_NE(other.get(), planner.costTable(0.0, 0, 0).get());
  // Answers equal a fresh planner's (same seed): nothing of one query leaks into the next.
  const PlanResult fresh = FlowPlanner(occ, twoLanes(), o).plan(q2);
  ASSERT_EQ(b.waypoints.size(), fresh.waypoints.size());
  for (std::size_t i = 0; i < b.waypoints.size(); ++i) {
    EXPECT_DOUBLE_EQ(b.waypoints[i].x_m, fresh.waypoints[i].x_m);
    EXPECT_DOUBLE_EQ(b.waypoints[i].y_m, fresh.waypoints[i].y_m);
  }
  // A per-query w_c = 0 is the plain planner's answer.
  PlanRequest q0 = q1;
  q0.w_c = 0.0;
  const PlanResult p0 = planner.plan(q0);
  const PlanResult plain =
      FlowPlanner(occ, twoLanes(), laneOptions(StateSpaceKind::kR2, 0.0)).plan(lowerLaneEastward());
  PlannerOptions po = laneOptions(StateSpaceKind::kR2, 0.0);
  po.iterations = 500;
  const PlanResult plain500 = FlowPlanner(occ, twoLanes(), po).plan(lowerLaneEastward());
  EXPECT_DOUBLE_EQ(p0.total_cost, plain500.total_cost);
  EXPECT_LE(plain.total_cost, plain500.total_cost + 1e-9);
}

TEST(FlowPlanner, GuidePathFollowsTheObjectiveOnTheGrid) {
  const auto occ = emptyWorld(20, 10);
  const FlowPlanner aware(occ, twoLanes(), laneOptions(StateSpaceKind::kR2, 0.1));
  const FlowPlanner plain(occ, twoLanes(), laneOptions(StateSpaceKind::kR2, 0.0));
  const auto ga = aware.guidePath(lowerLaneEastward());
  const auto gp = plain.guidePath(lowerLaneEastward());
  ASSERT_GE(ga.size(), 2u);
  ASSERT_GE(gp.size(), 2u);
  // Ends at the request's points exactly.
  EXPECT_DOUBLE_EQ(ga.front().x_m, 1.0);
  EXPECT_DOUBLE_EQ(ga.back().x_m, 19.0);
  EXPECT_DOUBLE_EQ(ga.back().y_m, 4.0);
  // The plain guide is the straight line at y = 4 (the grid row through it): 18 m.
  double len = 0.0;
  for (std::size_t i = 1; i < gp.size(); ++i)
    len += std::hypot(gp[i].x_m - gp[i - 1].x_m, gp[i].y_m - gp[i - 1].y_m);
  EXPECT_NEAR(len, 18.0, 0.5);
  EXPECT_LT(shareAbove(gp, kLaneY), 0.05);
  // The aware one crosses into the +x lane (y > 5) for most of the way.
  // The aware one moves into the +x lane (y > 5) for most of the way; up to the cost table's cell
  // (0.25 m) from the boundary, where the table already reads the +x lane.
  EXPECT_GT(shareAbove(ga, kLaneY - 0.25), 0.7);
  // Headings point to the next guide point.
  EXPECT_NEAR(gp[1].yaw_rad, 0.0, 1e-9);
}

TEST(FlowPlanner, GuidedSamplingConvergesFasterThanUniformOnTheLaneWorld) {
  const auto occ = emptyWorld(20, 10);
  PlannerOptions o = laneOptions(StateSpaceKind::kReedsShepp, 0.1);
  o.iterations = 600;
  PlannerOptions u = o;
  u.sampler = SamplerKind::kUniform;
  const PlanResult g = FlowPlanner(occ, twoLanes(), o).plan(lowerLaneEastward());
  const PlanResult r = FlowPlanner(occ, twoLanes(), u).plan(lowerLaneEastward());
  ASSERT_TRUE(g.solved);
  ASSERT_TRUE(r.solved);
  EXPECT_LT(g.total_cost, r.total_cost) << "seed 11";
  EXPECT_GT(g.guide_length_m, 18.0);
  EXPECT_EQ(r.guide_length_m, 0.0);
  // The cost curve decreases and ends at the planner's final cost.
  ASSERT_FALSE(g.cost_curve.empty());
  for (std::size_t i = 1; i < g.cost_curve.size(); ++i) {
    EXPECT_LT(g.cost_curve[i].second, g.cost_curve[i - 1].second);
    EXPECT_GT(g.cost_curve[i].first, g.cost_curve[i - 1].first);
  }
  EXPECT_LE(g.cost_curve.back().first, o.iterations);
}

TEST(FlowPlanner, TimedModCostAndWeightedShareOnAnalyticFlows) {
  // Uniform +x flow until t = 10 s, then −x. Straight R² path x = 1 → 19 at y = 4 from T = 0 at
  // v_max = 0.5 m/s: the robot reaches x = 1 + 5 = 6 at t = 10 s. Upstream: 0 with, 2 against.
  const auto occ = emptyWorld(20, 1);  // a 1 m corridor: the path is nearly straight
  const auto switching = std::make_shared<FunctionFlow>([](double, double, double t) {
    return std::optional<Mixture>(flowMixture(0.5, t < 10.0 ? 0.0 : kPi, 0.2, 0.3));
  });
  PlannerOptions o = laneOptions(StateSpaceKind::kR2, 0.0);  // shortest: the straight line
  o.cost = FlowCostKind::kUpstream;
  o.iterations = 300;
  o.sampler = SamplerKind::kGuidePath;
  o.cost_resolution_m = 0.05;
  PlanRequest q;
  q.start = {1.0, 0.5, 0.0};
  q.goal = {19.0, 0.5, 0.0};
  const PlanResult r = FlowPlanner(occ, switching, o).plan(q);
  ASSERT_TRUE(r.solved);
  ASSERT_GE(r.length_m, 18.0 - 1e-9);
  ASSERT_LT(r.length_m, 18.3);
  EXPECT_LT(r.mod_cost, 0.2);  // queried at T = 0: with the flow, but for the small wiggles
  // Timed: after 5 m of arc (10 s at 0.5 m/s) the flow turns: the remaining L − 5 m cost ≈ 2/m.
  EXPECT_NEAR(r.mod_cost_timed, 2.0 * (r.length_m - 5.0), 0.3);
  EXPECT_NEAR(r.against_flow_fraction, 0.0, 1e-12);
  // A function map has no intensity: weight 1 where it answers, so the weighted share equals
  // the plain one.
  EXPECT_DOUBLE_EQ(r.against_flow_fraction_weighted, r.against_flow_fraction);
  // The pieces are the ones the share counts.
  double len = 0.0;
  for (const auto& p : r.pieces) {
    len += std::hypot(p.x1 - p.x0, p.y1 - p.y0);
    EXPECT_EQ(p.against, 0);
  }
  EXPECT_NEAR(len, r.length_m, 1e-9);
}

TEST(FlowPlanner, InformedRrtStarSolvesWithTheLengthHeuristic) {
  const auto occ = emptyWorld(20, 10);
  PlannerOptions o = laneOptions(StateSpaceKind::kR2, 0.1);
  o.planner = PlannerKind::kInformedRrtStar;
  const PlanResult r = FlowPlanner(occ, twoLanes(), o).plan(lowerLaneEastward());
  ASSERT_TRUE(r.solved) << r.status;
  EXPECT_GT(shareAbove(r.path, kLaneY), 0.6);
  EXPECT_GE(r.total_cost, std::hypot(18.0, 0.0));  // never below the admissible heuristic
}

// astar_refine (issue #36): the guide's A*, a DP shortcut over its nodes and coordinate descent.
PlannerOptions refineOptions(StateSpaceKind space, double w_c) {
  PlannerOptions o = laneOptions(space, w_c);
  o.planner = PlannerKind::kAstarRefine;
  return o;
}

TEST(AstarRefine, EmptyWorldShortestPathIsTheStraightLine) {
  const auto occ = emptyWorld(20, 10);
  for (auto space : {StateSpaceKind::kR2, StateSpaceKind::kReedsShepp}) {
    SCOPED_TRACE(space == StateSpaceKind::kR2 ? "r2" : "reeds_shepp");
    PlanRequest q;
    q.start = {1.3, 2.2, 0.4};
    q.goal = {18.1, 7.9, 0.4};  // the yaws of the line's direction (atan2(5.7, 16.8) = 0.327)
    q.start.yaw_rad = q.goal.yaw_rad = std::atan2(5.7, 16.8);
    const PlanResult r = FlowPlanner(occ, twoLanes(), refineOptions(space, 0.0)).plan(q);
    ASSERT_TRUE(r.solved) << r.status;
    EXPECT_TRUE(r.all_states_free);
    const double straight = std::hypot(16.8, 5.7);
    EXPECT_GE(r.length_m, straight - 1e-9);
    EXPECT_NEAR(r.length_m, straight, 1e-6);  // the grid's zig-zag is gone
    EXPECT_NEAR(r.total_cost, straight, 1e-6);
  }
}

TEST(AstarRefine, AroundAWallItIsNearTheHandComputedShortestPath) {
  // A wall x = 9.5..10.5 m from y = 0 to 7 m; start (2, 2), goal (18, 2). Inflated by 0.2 m, the
  // shortest R² path bends over the corner (10.5 ± 0.5 ± 0.2, 7.2): it is at least the two
  // straight legs to the inflated corners and the top edge between them.
  cv::Mat states(100, 200, CV_8UC1, cv::Scalar(0));
  states(cv::Rect(95, 30, 10, 70)).setTo(1);  // rows from the top: y = 0..7 m
  const occupancy::OccupancyMap occ(states, 0.1, 0.0, 0.0);
  PlanRequest q;
  q.start = {2.0, 2.0, 0.0};
  q.goal = {18.0, 2.0, 0.0};
  const PlanResult r =
      FlowPlanner(occ, twoLanes(), refineOptions(StateSpaceKind::kR2, 0.0)).plan(q);
  ASSERT_TRUE(r.solved) << r.status;
  EXPECT_TRUE(r.all_states_free);
  const double bound = 2.0 * std::hypot(9.3 - 2.0, 7.2 - 2.0) + 1.4;
  EXPECT_GE(r.length_m, bound - 0.05);  // the inflation is rasterised at 0.1 m
  EXPECT_LT(r.length_m, bound * 1.02);
  // RRT* with many iterations on the same objective is no better.
  PlannerOptions rrt = laneOptions(StateSpaceKind::kR2, 0.0);
  rrt.iterations = 4000;
  const PlanResult b = FlowPlanner(occ, twoLanes(), rrt).plan(q);
  ASSERT_TRUE(b.solved);
  EXPECT_LE(r.total_cost, b.total_cost * 1.005);
}

TEST(AstarRefine, TwoLaneWorldMatchesRrtStarAndIsDeterministic) {
  const auto occ = emptyWorld(20, 10);
  for (auto space : {StateSpaceKind::kR2, StateSpaceKind::kReedsShepp}) {
    SCOPED_TRACE(space == StateSpaceKind::kR2 ? "r2" : "reeds_shepp");
    const FlowPlanner refine(occ, twoLanes(), refineOptions(space, 0.1));
    const PlanResult a = refine.plan(lowerLaneEastward());
    ASSERT_TRUE(a.solved) << a.status;
    EXPECT_TRUE(a.all_states_free);
    EXPECT_GT(shareAbove(a.path, kLaneY), 0.6);  // in the lane that goes its way
    // The descent only ever lowers the cost: the curve is non-increasing, and the planner's own
    // (table) cost of the final path is its last entry.
    ASSERT_GE(a.cost_curve.size(), 2u);
    for (std::size_t i = 1; i < a.cost_curve.size(); ++i)
      EXPECT_LE(a.cost_curve[i].second, a.cost_curve[i - 1].second + 1e-12);
    PlannerOptions ro = laneOptions(space, 0.1);
    ro.iterations = 3000;
    const PlanResult rrt = FlowPlanner(occ, twoLanes(), ro).plan(lowerLaneEastward());
    ASSERT_TRUE(rrt.solved);
    EXPECT_LT(a.total_cost, rrt.total_cost * 1.03);
    // Same answer on a second query of the same planner (no seed involved).
    const PlanResult b = refine.plan(lowerLaneEastward());
    ASSERT_EQ(a.waypoints.size(), b.waypoints.size());
    for (std::size_t i = 0; i < a.waypoints.size(); ++i) {
      EXPECT_EQ(a.waypoints[i].x_m, b.waypoints[i].x_m);
      EXPECT_EQ(a.waypoints[i].y_m, b.waypoints[i].y_m);
    }
    EXPECT_EQ(a.total_cost, b.total_cost);
  }
}

TEST(AstarRefine, SplitWorldIsNoSolutionNotAnException) {
  cv::Mat states(100, 200, CV_8UC1, cv::Scalar(0));
  states(cv::Rect(90, 0, 20, 100)).setTo(1);
  const occupancy::OccupancyMap occ(states, 0.1, 0.0, 0.0);
  const PlanResult r = FlowPlanner(occ, twoLanes(), refineOptions(StateSpaceKind::kReedsShepp, 0.1))
                           .plan(lowerLaneEastward());
  EXPECT_FALSE(r.solved);
  EXPECT_NE(r.status.find("No solution"), std::string::npos) << r.status;
}

TEST(FlowPlanner, BitStarSolvesOnTheLaneWorld) {
  const auto occ = emptyWorld(20, 10);
  for (auto kind : {PlannerKind::kBitStar, PlannerKind::kAbitStar}) {
    PlannerOptions o = laneOptions(StateSpaceKind::kR2, 0.1);
    o.planner = kind;
    o.iterations = 3000;
    const PlanResult r = FlowPlanner(occ, twoLanes(), o).plan(lowerLaneEastward());
    ASSERT_TRUE(r.solved) << toString(kind) << ": " << r.status;
    EXPECT_GE(r.total_cost, 18.0);
    EXPECT_TRUE(r.all_states_free);
  }
}

TEST(FlowPlanner, StartOrGoalInAnObstacleOrOffTheMapIsAClearError) {
  cv::Mat states(100, 200, CV_8UC1, cv::Scalar(0));
  states(cv::Rect(90, 0, 20, 100)).setTo(1);  // a wall at x = 9..11 m
  const occupancy::OccupancyMap occ(states, 0.1, 0.0, 0.0);
  const FlowPlanner planner(occ, twoLanes(), laneOptions(StateSpaceKind::kR2, 0.1));
  PlanRequest r = lowerLaneEastward();
  r.start = {10.0, 5.0, 0.0};
  try {
    planner.plan(r);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("start (10, 5) is in an obstacle"), std::string::npos)
        << e.what();
  }
  r = lowerLaneEastward();
  r.goal = {25.0, 5.0, 0.0};
  try {
    planner.plan(r);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("goal (25, 5) is off the occupancy map"),
              std::string::npos)
        << e.what();
  }
  // Inside but within the robot radius of the wall.
  r = lowerLaneEastward();
  r.goal = {8.85, 5.0, 0.0};
  EXPECT_THROW(planner.plan(r), InvalidArgument);
  // The wall splits the world: no exact solution, reported as a status, not an exception.
  r = lowerLaneEastward();
  PlannerOptions o = laneOptions(StateSpaceKind::kR2, 0.1);
  o.iterations = 300;
  const PlanResult res = FlowPlanner(occ, twoLanes(), o).plan(r);
  EXPECT_FALSE(res.solved);
}

TEST(FlowPlanner, OptionsAreValidated) {
  const auto occ = emptyWorld(20, 10);
  PlannerOptions o;
  o.range_m = 0.0;
  EXPECT_THROW(FlowPlanner(occ, twoLanes(), o), InvalidArgument);
  o = PlannerOptions();
  o.iterations = 0;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = PlannerOptions();
  o.w_c = 0.1;
  EXPECT_THROW(FlowPlanner(occ, nullptr, o), InvalidArgument);
  o.w_c = 0.0;
  EXPECT_NO_THROW(FlowPlanner(occ, nullptr, o));
  o.cost = FlowCostKind::kIntensity;  // a function map has no intensity
  EXPECT_THROW(FlowPlanner(occ, twoLanes(), o), InvalidArgument);
}

TEST(PlannerConfig, ShippedConfigsLoadAndUnknownKeysAreErrors) {
  const fs::path root(LHMP_SOURCE_DIR);
  const PlannerOptions o = loadPlannerOptions((root / "configs/atc/plan.yaml").string());
  EXPECT_NO_THROW(o.validate());
  EXPECT_EQ(o.state_space, StateSpaceKind::kReedsShepp);
  EXPECT_DOUBLE_EQ(o.turning_radius_m, 0.5);
  const auto pairs = loadPlanPairs((root / "configs/atc/plan_pairs.yaml").string());
  EXPECT_GE(pairs.size(), 4u);
  for (const auto& p : pairs) EXPECT_GT(p.request.time_s, 1.35e9) << p.name;
  // Round trip of the effective config.
  const fs::path d = fs::temp_directory_path() / "lhmp_planner_cfg";
  fs::create_directories(d);
  { std::ofstream(d / "eff.yaml") << toYaml(o); }
  const PlannerOptions back = loadPlannerOptions((d / "eff.yaml").string());
  EXPECT_EQ(toYaml(back), toYaml(o));
  { std::ofstream(d / "bad.yaml") << "iterations: 10\nspeed_limit: 3\n"; }
  try {
    loadPlannerOptions((d / "bad.yaml").string());
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:2: unknown key 'speed_limit'"),
              std::string::npos)
        << e.what();
  }
  { std::ofstream(d / "bad2.yaml") << "cost: fastest\n"; }
  EXPECT_THROW(loadPlannerOptions((d / "bad2.yaml").string()), InvalidArgument);
  { std::ofstream(d / "bad3.yaml") << "turning_radius_m: -1\n"; }
  EXPECT_THROW(loadPlannerOptions((d / "bad3.yaml").string()), InvalidArgument);
  const auto message = [&](const std::string& text) {
    std::ofstream(d / "m.yaml") << text;
    try {
      loadPlannerOptions((d / "m.yaml").string());
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const std::string m = (d / "m.yaml").string();
  EXPECT_EQ(message("iterations: 10\ngoal_bias: 1.5\n"),
            m + ":2: goal_bias = 1.5; must be in [0, 1]");
  EXPECT_EQ(message("seed: 0\n"), m + ":1: seed = 0; must be >= 1 (OMPL ignores 0)");
  EXPECT_EQ(message("cost: fastest\n"),
            m + ":1: cost = 'fastest'; must be one of dtc, upstream, intensity");
  EXPECT_EQ(message("iterations: 2.5\n"),
            m + ":1: iterations = '2.5'; must be a non-negative integer");
  EXPECT_EQ(message("w_c: -1\n"), m + ":1: w_c = -1; must be finite and >= 0");
  EXPECT_EQ(message("threads: -2\n"), m + ":1: threads = -2; must be in [0, 1024]");
  EXPECT_EQ(message("sampler_bias: 1.5\n"), m + ":1: sampler_bias = 1.5; must be in [0, 1]");
  EXPECT_EQ(message("sampler: smart\n"),
            m + ":1: sampler = 'smart'; must be one of uniform, guide_path");
  EXPECT_EQ(message("dtc_trust: full\n"),
            m + ":1: dtc_trust = 'full'; must be one of none, pq, intensity");
  EXPECT_EQ(message("guide_cell_m: 0\n"), m + ":1: guide_cell_m = 0; must be finite and > 0");
  EXPECT_EQ(message("planner: prmstar\n"),
            m + ":1: planner = 'prmstar'; must be one of rrtstar, informed_rrtstar, bitstar, "
                "abitstar, astar_refine");
  EXPECT_EQ(message("refine_rounds: 30\n"), m + ":1: refine_rounds = 30; must be in [0, 20]");
  EXPECT_EQ(message("k_nearest: perhaps\n"),
            m + ":1: k_nearest = 'perhaps'; must be true or false");
  EXPECT_EQ(message("iterations: 0\n"),
            m + ":1: iterations = 0 and time_limit_s = 0; at least one must be > 0");
  // Every key, with w_c unset (written as the cost's default), reads back the same.
  PlannerOptions q;
  q.state_space = StateSpaceKind::kR2;
  q.planner = PlannerKind::kInformedRrtStar;
  q.cost = FlowCostKind::kUpstream;
  q.time_mode = TimeMode::kStraightLine;
  q.goal_bias = 0.1;
  q.seed = 4000000000u;
  q.k_nearest = true;
  q.dtc_trust = DtcTrust::kIntensity;
  q.sampler = SamplerKind::kUniform;
  q.sampler_bias = 0.25;
  { std::ofstream(d / "q.yaml") << toYaml(q); }
  const PlannerOptions qb = loadPlannerOptions((d / "q.yaml").string());
  EXPECT_EQ(toYaml(qb), toYaml(q));
  EXPECT_EQ(qb.seed, q.seed);
  EXPECT_EQ(qb.effectiveWc(), q.effectiveWc());
  EXPECT_EQ(qb.time_mode, TimeMode::kStraightLine);
  EXPECT_EQ(qb.dtc_trust, DtcTrust::kIntensity);
  EXPECT_EQ(qb.sampler, SamplerKind::kUniform);
  EXPECT_DOUBLE_EQ(qb.sampler_bias, 0.25);
  const auto holdout = loadPlanPairs((root / "configs/atc/plan_pairs_holdout.yaml").string());
  EXPECT_GE(holdout.size(), 4u);
  fs::remove_all(d);
}

// Bad input (docs/planner.md, "Bad input"): each refused with the key, the value and the rule
// before any query runs; the goal at the start is answered at once.
namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(PlannerConfig, StepsFinerThanAMillimetreAndHorizonsBeyondAnHourAreRefused) {
  const fs::path d = fs::temp_directory_path() / "lhmp_planner_steps";
  fs::create_directories(d);
  const std::string m = (d / "m.yaml").string();
  const auto message = [&](const std::string& text) {
    std::ofstream(m) << text;
    return errorOf([&] { loadPlannerOptions(m); });
  };
  // 1e-9 m hung (1e10 checks per motion); 1e-6 m returned 11.8 million states (43 s, 2.9 GB).
  EXPECT_EQ(message("collision_resolution_m: 1e-9\n"),
            m + ":1: collision_resolution_m = 1e-09; must be finite and >= 0.001 (1 mm; a finer "
                "step only multiplies the checks)");
  EXPECT_EQ(message("output_step_m: 1e-6\n"),
            m + ":1: output_step_m = 1e-06; must be finite and >= 0.001 (1 mm; a finer spacing "
                "only multiplies the states)");
  EXPECT_EQ(message("people:\n  horizon_s: 1e9\n"),
            m + ":2: people.horizon_s = 1e+09; must be in (0, 3600] (an hour: 1.8 km of path at "
                "0.5 m/s; every step of every rollout is kept)");
  EXPECT_EQ(message("collision_resolution_m: 0.001\noutput_step_m: 0.001\npeople:\n  horizon_s: "
                    "3600\n"),
            "(no error)");
  fs::remove_all(d);
}

TEST(PlanPairs, NamesMustBePlainUniqueFileStemsAndTimesFinite) {
  const fs::path d = fs::temp_directory_path() / "lhmp_planner_pairs";
  fs::create_directories(d);
  const std::string p = (d / "p.yaml").string();
  const auto message = [&](const std::string& entries) {
    std::ofstream(p) << "pairs:\n" << entries;
    return errorOf([&] { loadPlanPairs(p); });
  };
  const std::string pose = "start: [1, 1], goal: [2, 2], time: 0";
  const std::string rule =
      "; must be a plain file name stem: letters, digits, '.', '_' and '-', not starting with "
      "'.', at most 200 characters (it names the pair's output files in --out-dir)";
  // A name is the stem of DIR/<name>_aware.csv: "../../escape" wrote outside DIR (exit 0).
  for (const std::string bad : {"../../escape", "a/b", ".hidden", "a b", "/abs"})
    EXPECT_EQ(message("  - {name: '" + bad + "', " + pose + "}\n"),
              p + ":2: pairs[0].name = '" + bad + "'" + rule)
        << bad;
  EXPECT_EQ(message("  - {name: '', " + pose + "}\n"), p + ":2: pairs[0].name = ''" + rule);
  EXPECT_EQ(message("  - {name: " + std::string(201, 'a') + ", " + pose + "}\n"),
            p + ":2: pairs[0].name = '" + std::string(201, 'a') + "'" + rule);
  // Two pairs of one name overwrote each other's files (exit 0); so may an unnamed pair ("pair1")
  // and a pair named like it.
  EXPECT_EQ(message("  - {name: a, " + pose + "}\n  - {name: a, " + pose + "}\n"),
            p + ":3: pairs[1].name = 'a'; must be unique: line 2 has it (it names the pair's "
                "output files)");
  EXPECT_EQ(message("  - name: pair1\n    " + pose.substr(0, 13) +
                    "\n    goal: [2, 2]\n    "
                    "time: 0\n  - {" +
                    pose + "}\n"),
            p + ":6: pairs[1].name = 'pair1' (unnamed); must be unique: line 2 has it (it names "
                "the pair's output files)");
  // A time of .nan said only "time is not finite".
  EXPECT_EQ(message("  - {name: a, start: [1, 1], goal: [2, 2],\n     time: .nan}\n"),
            p + ":3: pairs[0].time = nan; must be finite");
  EXPECT_EQ(message("  - {name: A.b_c-9, " + pose + "}\n  - {" + pose + "}\n"), "(no error)");
  fs::remove_all(d);
}

TEST(FlowPlanner, GridsTooFineForTheMapAreRefusedBeforeAnyQuery) {
  // emptyWorld(20, 10) inflated by 0.2 m: the free area is 19.6 × 9.6 m (diagonal 21.82 m).
  const auto occ = emptyWorld(20, 10);
  const auto message = [&](const PlannerOptions& o) {
    return errorOf([&] { FlowPlanner(occ, twoLanes(), o); });
  };
  const std::string area = "the free area of the occupancy map (19.6 × 9.6 m)";
  PlannerOptions o = laneOptions(StateSpaceKind::kR2, 0.1);
  // std::bad_alloc before: 1.9e14 guide cells. The least cell: √(19.6 · 9.6 / 1e7) = 0.004338.
  o.guide_cell_m = 1e-6;
  EXPECT_EQ(message(o), "guide_cell_m = 1e-06; must be >= 0.00434 on " + area +
                            ": the guide path's grid is at most 1e7 cells (this one would have "
                            "1.89e+14)");
  o.guide_cell_m = 0.00434;
  EXPECT_EQ(message(o), "(no error)");
  o = laneOptions(StateSpaceKind::kR2, 0.1);
  // The table's own limit said "raise cost_cache_m" only at the first query.
  o.cost_cache_m = 1e-4;
  // √(19.6 · 9.6 · 64 / 2^28) = 0.006698.
  EXPECT_EQ(message(o), "cost_cache_m = 1e-04; must be >= 0.0067 on " + area +
                            " with 64 heading bins, or 0 (exact queries): the cost table is at "
                            "most 2^28 entries (this one would have 1.21e+12)");
  o.cost_cache_m = 0.0067;
  EXPECT_EQ(message(o), "(no error)");
  o = laneOptions(StateSpaceKind::kR2, 0.1);
  // OMPL's "The fraction of the extent must be larger than 0 and less than 1" before.
  o.collision_resolution_m = 100.0;
  for (auto space : {StateSpaceKind::kR2, StateSpaceKind::kReedsShepp}) {
    o.state_space = space;
    EXPECT_EQ(message(o), "collision_resolution_m = 100; must be < 21.8, the diagonal of " + area);
  }
}

TEST(FlowPlanner, ImplausibleOccupancyMapsAreRefusedNamingTheKey) {
  const cv::Mat states(100, 200, CV_8UC1, cv::Scalar(0));
  const PlannerOptions o = laneOptions(StateSpaceKind::kR2, 0.1);
  const auto message = [&](double res, double ox, double oy) {
    const occupancy::OccupancyMap occ(states, res, ox, oy);
    return errorOf([&] { FlowPlanner(occ, twoLanes(), o); });
  };
  // Before: OMPL's "The fraction of the extent must be larger than 0 and less than 1" (1e30),
  // "cost grid ... too large; raise cost_cache_m" (1e6), "The longest valid segment ... must be
  // positive" with OMPL's settings dump (origin 1e300).
  EXPECT_EQ(message(1e30, 0, 0),
            "occupancy map: resolution = 1e+30; must be <= 500 for the 200 × 100 px image (the "
            "planner takes maps of at most 1e5 m a side; this one would be 2e+32 m)");
  EXPECT_EQ(message(1e6, 0, 0),
            "occupancy map: resolution = 1e+06; must be <= 500 for the 200 × 100 px image (the "
            "planner takes maps of at most 1e5 m a side; this one would be 2e+08 m)");
  EXPECT_EQ(message(1e-5, 0, 0),
            "occupancy map: resolution = 1e-05; must be >= 0.001 (m per pixel) for planning");
  EXPECT_EQ(message(0.1, 1e300, 1e300),
            "occupancy map: origin = [1e+300, 1e+300]; must be within ±1e8 m for planning "
            "(further out, rounding loses the map's cells)");
  EXPECT_EQ(message(0.1, -1e8, 9.9e7), "(no error)");  // UTM-sized coordinates plan
}

TEST(FlowPlanner, GoalAtTheStartIsSolvedAtOnce) {
  // Before: astar_refine fell back to RRT* and, after all its iterations, answered "not solved
  // (Approximate solution ...)" (17 s on a 20 × 16 m map). Now a zero-length plan of one state.
  const auto occ = emptyWorld(20, 10);
  for (auto space : {StateSpaceKind::kR2, StateSpaceKind::kReedsShepp})
    for (auto planner : {PlannerKind::kAstarRefine, PlannerKind::kRrtStar, PlannerKind::kBitStar}) {
      SCOPED_TRACE(toString(planner) + (space == StateSpaceKind::kR2 ? " r2" : " reeds_shepp"));
      PlannerOptions o = laneOptions(space, 0.1);
      o.planner = planner;
      const FlowPlanner fp(occ, twoLanes(), o);
      PlanRequest q;
      q.start = q.goal = {5.0, 5.0, 0.5};
      const PlanResult r = fp.plan(q);
      EXPECT_TRUE(r.solved) << r.status;
      EXPECT_EQ(r.status, "Exact solution (the goal is the start)");
      EXPECT_EQ(r.iterations, 0u);
      EXPECT_EQ(r.length_m, 0.0);
      EXPECT_EQ(r.total_cost, 0.0);
      EXPECT_TRUE(r.all_states_free);
      ASSERT_EQ(r.path.size(), 1u);
      EXPECT_EQ(r.path[0].x_m, 5.0);
      EXPECT_EQ(r.path[0].y_m, 5.0);
      EXPECT_EQ(r.waypoints.size(), 1u);
      // The same yaw written as another angle (0.5 + 2π) is the same state.
      q.goal.yaw_rad = 0.5 + 2.0 * kPi;
      EXPECT_EQ(fp.plan(q).status, "Exact solution (the goal is the start)");
    }
}

TEST(AstarRefine, GoalInTheStartsGuideCellIsTheDirectMotion) {
  // Start and goal in one guide cell (0.5 m): the guide was one node, and astar_refine fell back
  // to RRT* (5000 iterations, 27 s) instead of the motion between them.
  const auto occ = emptyWorld(20, 10);
  for (auto space : {StateSpaceKind::kR2, StateSpaceKind::kReedsShepp}) {
    SCOPED_TRACE(space == StateSpaceKind::kR2 ? "r2" : "reeds_shepp");
    PlannerOptions o = refineOptions(space, 0.1);
    o.iterations = 5000;
    const FlowPlanner fp(occ, twoLanes(), o);
    PlanRequest q;
    q.start = {5.1, 5.1, 0.0};
    q.goal = {5.3, 5.1, 0.0};
    PlanResult r = fp.plan(q);
    ASSERT_TRUE(r.solved) << r.status;
    EXPECT_EQ(r.status, "Exact solution");
    EXPECT_NEAR(r.length_m, 0.2, 1e-9);
    EXPECT_NEAR(r.path.back().x_m, 5.3, 1e-9);
    EXPECT_LT(r.iterations, 1000u);              // objective evaluations, not RRT* iterations
    if (space == StateSpaceKind::kReedsShepp) {  // a turn on the spot: a Reeds–Shepp manoeuvre
      q.goal = {5.1, 5.1, 3.0};
      r = fp.plan(q);
      ASSERT_TRUE(r.solved) << r.status;
      EXPECT_EQ(r.status, "Exact solution");
      EXPECT_GT(r.length_m, 0.0);
      EXPECT_LT(r.iterations, 1000u);
    }
  }
}
