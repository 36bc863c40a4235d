// Prediction-aware planning (issue #36): the generic space-time field (TrackCost) against
// hand-computed values and a brute-force sum, its timing along a path (T + arc / v_max), the
// people present at T, zero people = the flow-only path exactly, avoidance, a person on the goal.

#include <gtest/gtest.h>
#include <ompl/util/Console.h>

#include <cmath>
#include <random>

#include "TestWorlds.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/people/People.hpp"
#include "lhmp/planner/Planner.hpp"
#include "lhmp/planner/SpaceTimeCost.hpp"

using namespace lhmp;
using namespace lhmp::planner;
using lhmp::planner::test::emptyWorld;
using lhmp::planner::test::flowMixture;
using lhmp::planner::test::FunctionFlow;

namespace {

const int kQuietOmpl = [] {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  return 0;
}();

std::shared_ptr<const MapOfDynamics> eastward() {
  return std::make_shared<FunctionFlow>([](double, double, double) {
    return std::optional<Mixture>(flowMixture(1.0, 0.0, 0.1, 0.1));
  });
}

TrackCost::Track track(std::vector<TrackCost::Point> pts, double w = 1.0) {
  TrackCost::Track t;
  t.points = std::move(pts);
  t.weight = w;
  return t;
}

// The field's definition, summed over every track without any bucketing.
double bruteForce(const std::vector<TrackCost::Track>& tracks, double r, double t_end, double x,
                  double y, double t) {
  if (t > t_end) return 0.0;
  double sum = 0.0;
  for (const auto& tr : tracks) {
    const auto& p = tr.points;
    if (t < p.front().t_s) continue;
    double px = p.back().x_m, py = p.back().y_m;
    for (std::size_t k = 1; k < p.size(); ++k)
      if (t <= p[k].t_s) {
        const double f = (t - p[k - 1].t_s) / (p[k].t_s - p[k - 1].t_s);
        px = p[k - 1].x_m + f * (p[k].x_m - p[k - 1].x_m);
        py = p[k - 1].y_m + f * (p[k].y_m - p[k - 1].y_m);
        break;
      }
    const double d2 = (x - px) * (x - px) + (y - py) * (y - py);
    if (d2 < r * r) sum += tr.weight * std::pow(1.0 - d2 / (r * r), 2);
  }
  return sum;
}

PlannerOptions refine(double people_weight) {
  PlannerOptions o;
  o.planner = PlannerKind::kAstarRefine;
  o.state_space = StateSpaceKind::kR2;
  o.robot_radius_m = 0.2;
  o.w_c = 0.0;  // shortest path plus people
  o.people.weight = people_weight;
  o.cost_resolution_m = 0.01;
  return o;
}

PlanRequest acrossTheRoom() {
  PlanRequest q;
  q.start = {1.0, 5.0, 0.0};
  q.goal = {19.0, 5.0, 0.0};
  return q;
}

double minDistance(const PlanResult& r, double x, double y) {
  double d = 1e9;
  for (const auto& p : r.path) d = std::min(d, std::hypot(p.x_m - x, p.y_m - y));
  return d;
}

}  // namespace

TEST(TrackCost, HandComputedValuesAndHolding) {
  // One track (0 s, (0, 0)) → (10 s, (10, 0)), weight 0.5, radius 1, field until 20 s.
  const TrackCost f({track({{0, 0, 0}, {10, 10, 0}}, 0.5)}, 1.0, 20.0);
  EXPECT_NEAR(f.cost(5.0, 0.5, 5.0), 0.5 * 0.75 * 0.75, 1e-12);  // at (5, 0) at 5 s; d = 0.5
  EXPECT_NEAR(f.cost(5.0, 0.0, 5.0), 0.5, 1e-12);
  EXPECT_EQ(f.cost(5.0, 1.0, 5.0), 0.0);             // d = r
  EXPECT_EQ(f.cost(2.0, 0.0, 5.0), 0.0);             // where it was at 2 s, not at 5 s
  EXPECT_NEAR(f.cost(10.0, 0.0, 15.0), 0.5, 1e-12);  // held at its last point
  EXPECT_EQ(f.cost(10.0, 0.0, 20.5), 0.0);           // after the field's end
  EXPECT_EQ(f.cost(0.0, 0.0, -0.5), 0.0);            // before its first point
}

TEST(TrackCost, EqualsTheBruteForceSumOnRandomTracks) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-10.0, 10.0), dt(0.2, 2.0), w(0.0, 1.0);
  std::vector<TrackCost::Track> tracks;
  for (int i = 0; i < 40; ++i) {
    std::vector<TrackCost::Point> pts;
    double t = 100.0 + std::abs(u(rng)), x = u(rng), y = u(rng);
    for (int k = 0; k < 8; ++k) {
      pts.push_back({t, x, y});
      t += dt(rng), x += 0.3 * u(rng), y += 0.3 * u(rng);
    }
    tracks.push_back(track(pts, w(rng)));
  }
  const double r = 1.5, t_end = 115.0;
  const TrackCost f(tracks, r, t_end);
  std::uniform_real_distribution<double> tt(98.0, 117.0);
  int nonzero = 0;
  for (int k = 0; k < 20000; ++k) {
    const double x = 1.5 * u(rng), y = 1.5 * u(rng), t = tt(rng);
    const double want = bruteForce(tracks, r, t_end, x, y, t);
    EXPECT_NEAR(f.cost(x, y, t), want, 1e-12) << x << " " << y << " " << t;
    nonzero += want > 0.0;
  }
  EXPECT_GT(nonzero, 500);  // the comparison saw the kernel, not only zeros
}

TEST(TrackCost, BadInputIsAClearError) {
  EXPECT_THROW(TrackCost({track({{0, 0, 0}})}, 0.0, 1.0), InvalidArgument);
  try {
    TrackCost({track({{1, 0, 0}, {0, 1, 0}})}, 1.0, 5.0);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("track 0: times must not decrease"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(TrackCost({track({{0, 0, 0}}, -1.0)}, 1.0, 5.0), InvalidArgument);
  EXPECT_THROW(TrackCost({track({})}, 1.0, 5.0), InvalidArgument);
  EXPECT_THROW(TrackCost({track({{0, NAN, 0}})}, 1.0, 5.0), InvalidArgument);
}

TEST(PeopleCost, IsTimedByArcLengthOverVmax) {
  // A straight shortest path y = 5 from x = 1 at T = 0, 0.5 m/s: at x it is at t = 2 (x − 1).
  // A person standing at (10, 5): ∫ (1 − x²)² dx over [−1, 1] = 16/15. Present only from t = 18
  // (when the robot is at x = 10): half of it, 8/15. Gone (moved 30 m away by then): 0.
  const auto occ = emptyWorld(20, 10);
  const FlowPlanner fp(occ, eastward(), refine(1e-9));  // a weight too small to bend the path
  const auto cost = [&](std::vector<TrackCost::Point> pts) {
    PlanRequest q = acrossTheRoom();
    q.people = std::make_shared<const TrackCost>(std::vector{track(pts)}, 1.0, 100.0);
    const PlanResult r = fp.plan(q);
    EXPECT_TRUE(r.solved);
    EXPECT_NEAR(r.length_m, 18.0, 1e-6);
    return r.people_cost;
  };
  EXPECT_NEAR(cost({{0, 10, 5}}), 16.0 / 15.0, 2e-3);
  // (the right-end rule of 0.01 m pieces: within h/2 · P(10) = 0.005 of the integral)
  EXPECT_NEAR(cost({{18.001, 10, 5}}), 8.0 / 15.0, 6e-3);
  EXPECT_NEAR(cost({{0, 10, 5}, {1, 10, 35}}), 0.0, 1e-12);
}

TEST(PeopleCost, ZeroOrFarPeopleGiveExactlyTheFlowOnlyPath) {
  const auto occ = emptyWorld(20, 10);
  for (auto kind : {PlannerKind::kAstarRefine, PlannerKind::kRrtStar}) {
    PlannerOptions o = refine(5.0);
    o.planner = kind;
    o.state_space = StateSpaceKind::kReedsShepp;
    o.w_c = 0.5;
    o.cost = FlowCostKind::kUpstream;
    o.cost_resolution_m = 0.2;
    o.iterations = 400;
    const FlowPlanner fp(occ, eastward(), o);
    PlanRequest q = acrossTheRoom();
    q.goal = {2.0, 8.0, 3.0};  // against the flow: a non-trivial path
    const PlanResult flow_only = fp.plan(q);
    ASSERT_TRUE(flow_only.solved);
    for (int variant = 0; variant < 2; ++variant) {
      PlanRequest p = q;
      p.people =
          variant == 0
              ? std::make_shared<const TrackCost>(std::vector<TrackCost::Track>{}, 1.0, 100.0)
              : std::make_shared<const TrackCost>(std::vector{track({{0, 60, 60}})}, 1.0, 100.0);
      const PlanResult r = fp.plan(p);
      ASSERT_EQ(r.waypoints.size(), flow_only.waypoints.size()) << toString(kind);
      for (std::size_t i = 0; i < r.waypoints.size(); ++i) {
        EXPECT_EQ(r.waypoints[i].x_m, flow_only.waypoints[i].x_m);
        EXPECT_EQ(r.waypoints[i].y_m, flow_only.waypoints[i].y_m);
      }
      EXPECT_EQ(r.total_cost, flow_only.total_cost);
      EXPECT_EQ(r.people_cost, 0.0);
    }
  }
}

TEST(PeopleCost, PlannerWalksAroundAStandingPersonAndStillReachesAGoalSomeoneStandsOn) {
  const auto occ = emptyWorld(20, 10);
  const auto standing = [](double x, double y) {
    return std::make_shared<const TrackCost>(std::vector{track({{0, x, y}})}, 1.0, 100.0);
  };
  PlanRequest q = acrossTheRoom();
  const PlanResult plain = FlowPlanner(occ, eastward(), refine(0.0)).plan(q);
  EXPECT_LT(minDistance(plain, 10.0, 5.0), 0.05);
  q.people = standing(10.0, 5.0);
  const PlanResult aware = FlowPlanner(occ, eastward(), refine(5.0)).plan(q);
  ASSERT_TRUE(aware.solved);
  EXPECT_TRUE(aware.all_states_free);
  EXPECT_GT(minDistance(aware, 10.0, 5.0), 0.9);  // around the kernel (radius 1)
  EXPECT_LT(aware.people_cost, 0.05);
  EXPECT_LT(aware.length_m, 18.0 * 1.1);
  // Someone on the goal: the query still succeeds and ends on the goal; the cost says so.
  PlanRequest g = acrossTheRoom();
  g.people = standing(19.0, 5.0);
  for (auto kind : {PlannerKind::kAstarRefine, PlannerKind::kRrtStar}) {
    PlannerOptions o = refine(5.0);
    o.planner = kind;
    o.iterations = 500;
    const PlanResult r = FlowPlanner(occ, eastward(), o).plan(g);
    ASSERT_TRUE(r.solved) << toString(kind) << " " << r.status;
    EXPECT_NEAR(r.path.back().x_m, 19.0, 1e-6);
    EXPECT_GT(r.people_cost, 0.0);
  }
}

TEST(PeopleCost, AtTheShippedDefaultsAStandingPersonIsPassedWideAndOneOnTheGoalFailsNothing) {
  // The people section of the shipped configs/atc/plan.yaml: the path keeps more than the kernel
  // radius from a person standing on the straight line, and a person on the goal leaves the query
  // solved, ending on the goal, with the cost that was left reported.
  const auto occ = emptyWorld(20, 10);
  const PeopleOptions shipped =
      loadPlannerOptions(std::string(LHMP_SOURCE_DIR) + "/configs/atc/plan.yaml").people;
  const auto standing = [&](double x, double y) {
    return std::make_shared<const TrackCost>(std::vector{track({{0, x, y}})}, shipped.radius_m,
                                             100.0);
  };
  for (auto space : {StateSpaceKind::kR2, StateSpaceKind::kReedsShepp}) {
    PlannerOptions o = refine(shipped.weight);
    o.state_space = space;
    o.cost_resolution_m = 0.1;
    PlanRequest q = acrossTheRoom();
    q.people = standing(10.0, 5.0);
    const PlanResult aware = FlowPlanner(occ, eastward(), o).plan(q);
    ASSERT_TRUE(aware.solved) << static_cast<int>(space);
    EXPECT_TRUE(aware.all_states_free);
    EXPECT_GT(minDistance(aware, 10.0, 5.0), 0.9 * shipped.radius_m) << static_cast<int>(space);
    PlanRequest g = acrossTheRoom();
    g.people = standing(19.0, 5.0);
    for (auto kind : {PlannerKind::kAstarRefine, PlannerKind::kRrtStar}) {
      o.planner = kind;
      o.iterations = 500;
      const PlanResult r = FlowPlanner(occ, eastward(), o).plan(g);
      ASSERT_TRUE(r.solved) << toString(kind) << " " << static_cast<int>(space) << " " << r.status;
      EXPECT_NEAR(r.path.back().x_m, 19.0, 1e-6);
      EXPECT_NEAR(r.path.back().y_m, 5.0, 1e-6);
      EXPECT_GT(r.people_cost, 0.0);
      EXPECT_TRUE(std::isfinite(r.total_cost));
    }
  }
}

TEST(People, PresentAtTAndNothingAfterIt) {
  const auto walker = [](std::int64_t id, double t0, int n) {
    Trajectory t;
    t.person_id = id;
    for (int i = 0; i < n; ++i) t.points.push_back({t0 + i, 1.0 + i, 2.0, 1.0, 0.0});
    return t;
  };
  // T = 10: id 1 has points 5..14 (6 at or before T, last at 10); id 2 ends at 8.5 (> 1 s ago);
  // id 3 starts at 8 (3 points at or before T: fewer than 4); id 4 ends at 9.5 (within 1 s).
  const std::vector<Trajectory> all{walker(1, 5, 10), walker(2, 0.5, 9), walker(3, 8, 10),
                                    walker(4, 4.5, 6)};
  const auto p = people::peopleAt(all, 10.0, 4);
  ASSERT_EQ(p.observed.size(), 2u);
  EXPECT_EQ(p.observed[0].person_id, 1);
  EXPECT_EQ(p.observed[1].person_id, 4);
  EXPECT_EQ(p.observed[0].points.size(), 6u);
  for (const auto& tr : p.observed)
    for (const auto& q : tr.points) EXPECT_LE(q.t_s, 10.0);
  EXPECT_EQ(p.future[0].points.size(), 4u);
  EXPECT_GT(p.future[0].points.front().t_s, 10.0);
  EXPECT_THROW(people::peopleAt(all, 10.0, 0), InvalidArgument);
}

TEST(People, PredictedRolloutsBecomeTheFieldAhead) {
  // A person walking +x at 1 m/s in a +x flow: their density 5 s after T is ahead of them.
  Trajectory t;
  t.person_id = 7;
  for (int i = 0; i <= 5; ++i) t.points.push_back({100.0 + i, 2.0 + i, 5.0, 1.0, 0.0});
  const auto present = people::peopleAt({t}, 105.2, 4);
  ASSERT_EQ(present.observed.size(), 1u);
  PeopleOptions po;
  po.horizon_s = 10.0;
  predictor::PredictorOptions base;
  base.dt_s = 1.0;
  const predictor::MoDPredictor pred(eastward(), people::makePredictorOptions(base, po));
  EXPECT_EQ(pred.options().num_rollouts, 20);
  const auto pp = people::predictPeople(pred, present.observed, 105.2, po, 4);
  ASSERT_TRUE(pp.field);
  EXPECT_EQ(pp.field->size(), 20u);
  EXPECT_EQ(pp.predictions.size(), 1u);
  // At 110 s (5 s after the last point at (7, 5)) the person is near (12, 5).
  EXPECT_GT(pp.field->cost(12.0, 5.0, 110.0), 0.3);
  EXPECT_EQ(pp.field->cost(7.0, 5.0, 110.0), 0.0);
  EXPECT_EQ(pp.field->cost(12.0, 5.0, 115.3), 0.0);  // after T + horizon
  // Nobody present: no field (the flow-only plan).
  EXPECT_FALSE(people::predictPeople(pred, {}, 105.2, po, 4).field);
}
