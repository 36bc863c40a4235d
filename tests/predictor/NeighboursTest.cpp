// The group start velocity with hand-computed answers: who counts as walking with the person, the
// weighted average, sources and causal neighbour velocities; and evaluatePredictor's use of it.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/Neighbours.hpp"

namespace lhmp::predictor {
namespace {

// A walker at 1 Hz with constant velocity (vx, vy), at (x3, y3) at t = 103, n points from t = 100;
// recorded velocity columns unless `derived` (then the columns hold nonsense the index must not
// use).
Trajectory walker(std::int64_t id, double x3, double y3, double vx, double vy, int n = 6,
                  bool derived = false, std::uint32_t source = 0) {
  Trajectory tr;
  tr.person_id = id;
  tr.velocities_from_positions = derived;
  tr.source = source;
  for (int i = 0; i < n; ++i) {
    const double sp = derived ? 99.0 : std::hypot(vx, vy);
    const double hd = derived ? 1.0 : std::fmod(std::atan2(vy, vx) + 2 * M_PI, 2 * M_PI);
    tr.points.push_back({100.0 + i, x3 + vx * (i - 3), y3 + vy * (i - 3), sp, hd});
  }
  return tr;
}

PredictorOptions groupOptions() {
  PredictorOptions o;
  o.group_radius_m = 1.5;
  o.group_speed_difference_mps = 0.6;
  o.group_weight = 0.3;
  return o;
}

StartState startOf(const Trajectory& tr, int k) {
  StartState s;
  s.t_s = tr.points[k].t_s;
  s.x_m = tr.points[k].x_m;
  s.y_m = tr.points[k].y_m;
  s.speed_mps = tr.points[k].speed_mps;
  s.heading_rad = tr.points[k].heading_rad;
  return s;
}

TEST(GroupStart, AveragesWithCoMovingNeighboursOnly) {
  const Trajectory me = walker(1, 0, 0, 1.0, 0.0);
  const std::vector<Trajectory> all = {
      me,
      walker(2, 0, 1.0, 1.2, 0.2),    // beside me, similar velocity: counts
      walker(3, 0, -1.2, 0.8, -0.2),  // beside me, similar: counts
      walker(4, 0, 1.4, -1.0, 0.0),   // close but walking the other way: |dv| = 2
      walker(5, 0, 3.0, 1.0, 0.0),    // same velocity, 3 m away
      walker(6, 0, 0.5, 1.0, 0.0, 6, false, /*source=*/1),  // another scene's person
  };
  const NeighbourIndex index(all);
  const StartState s = startOf(me, 3);
  std::size_t used = 0;
  const StartState g = groupStart(s, me, index, groupOptions(), 0.01, &used);
  EXPECT_EQ(used, 2u);
  // The two count (used); their mean (1, 0) equals mine, so the start stays (1, 0).
  EXPECT_NEAR(g.speed_mps * std::cos(g.heading_rad), 0.7 * 1.0 + 0.3 * 1.0, 1e-12);
  EXPECT_NEAR(g.speed_mps * std::sin(g.heading_rad), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(g.x_m, s.x_m);
  EXPECT_DOUBLE_EQ(g.t_s, s.t_s);

  // One neighbour at (1.2, 0.3): 0.7 (1, 0) + 0.3 (1.2, 0.3) = (1.06, 0.09).
  const NeighbourIndex two({me, walker(2, 0, 1.0, 1.2, 0.3)});
  const StartState g2 = groupStart(s, me, two, groupOptions(), 0.01, &used);
  EXPECT_EQ(used, 1u);
  EXPECT_NEAR(g2.speed_mps * std::cos(g2.heading_rad), 1.06, 1e-12);
  EXPECT_NEAR(g2.speed_mps * std::sin(g2.heading_rad), 0.09, 1e-12);

  // Off, or nobody near: the start as it was.
  PredictorOptions off = groupOptions();
  off.group_radius_m = 0.0;
  EXPECT_DOUBLE_EQ(groupStart(s, me, two, off, 0.01).speed_mps, s.speed_mps);
  const NeighbourIndex alone({me, walker(5, 0, 3.0, 1.0, 0.0)});
  EXPECT_DOUBLE_EQ(groupStart(s, me, alone, groupOptions(), 0.01, &used).heading_rad,
                   s.heading_rad);
  EXPECT_EQ(used, 0u);
}

TEST(GroupStart, SlowPeopleNeitherTakeNorGiveAGroupVelocity) {
  // A standing person beside a slow walker (|dv| = 0.5 < 0.6): without a minimum it starts to
  // move; with a minimum of 0.4 m/s it keeps standing, and the walker ignores the stander.
  const Trajectory stander = walker(1, 0, 0, 0.0, 0.0);
  const Trajectory slow = walker(2, 0, 0.8, 0.5, 0.0);
  const NeighbourIndex index({stander, slow});
  PredictorOptions o = groupOptions();
  std::size_t used = 0;
  const StartState moved = groupStart(startOf(stander, 3), stander, index, o, 0.01, &used);
  EXPECT_EQ(used, 1u);
  EXPECT_NEAR(moved.speed_mps, 0.15, 1e-12);  // 0.3 × 0.5
  o.group_min_speed_mps = 0.4;
  EXPECT_DOUBLE_EQ(groupStart(startOf(stander, 3), stander, index, o, 0.01, &used).speed_mps, 0.0);
  EXPECT_EQ(used, 0u);
  EXPECT_DOUBLE_EQ(groupStart(startOf(slow, 3), slow, index, o, 0.01, &used).speed_mps, 0.5);
  EXPECT_EQ(used, 0u);
  o.group_min_speed_mps = -1.0;
  EXPECT_THROW(o.validate(), InvalidArgument);
}

TEST(NeighbourIndex, DifferentiatedVelocitiesLookBackOnly) {
  // The neighbour's columns say 99 m/s; from positions its velocity at t is (p(t) - p(t-1)) / 1 s.
  Trajectory n = walker(2, 0, 1.0, 1.0, 0.0, 6, /*derived=*/true);
  n.points[4].x_m += 0.5;  // a step forward at t = 104: the velocity there is 1.5, at 103 still 1
  const NeighbourIndex index({n});
  const auto at103 = index.near(0, 1, 103.0, 0.0, 0.0, 2.0, 0.01);
  ASSERT_EQ(at103.size(), 1u);
  EXPECT_NEAR(at103[0].vx_mps, 1.0, 1e-12);  // not the central difference, which sees t = 104
  const auto at104 = index.near(0, 1, 104.0, 1.0, 0.0, 2.0, 0.01);
  ASSERT_EQ(at104.size(), 1u);
  EXPECT_NEAR(at104[0].vx_mps, 1.5, 1e-12);
  EXPECT_TRUE(index.near(0, 1, 100.0, -3.0, 1.0, 2.0, 0.01).empty());  // first point: no velocity
  EXPECT_EQ(index.size(), 5u);
  EXPECT_TRUE(index.near(0, 2, 103.0, 0.0, 1.0, 2.0, 0.01).empty());  // the person itself
}

TEST(NeighbourIndex, UnsynchronisedPointsAreMovedToTheStartTime) {
  // ATC-like: the neighbour's points are at t = 100.6, 101.6, ... with recorded velocity (2, 0).
  Trajectory n;
  n.person_id = 9;
  for (int i = 0; i < 5; ++i) n.points.push_back({100.6 + i, -5.0 + 2.0 * i, 0.0, 2.0, 0.0});
  const NeighbourIndex index({n});
  // Points at 102.6 (x = -1) and 103.6 (x = 1); 102.6 is closer to 103: moved to x = -1 + 0.8.
  const auto e = index.near(0, 1, 103.0, 0.0, 0.0, 0.5, 0.5);
  ASSERT_EQ(e.size(), 1u);  // one entry per person, though two points lie within 0.5 s
  EXPECT_NEAR(e[0].x_m, -0.2, 1e-12);
  EXPECT_DOUBLE_EQ(e[0].t_s, 103.0);
  EXPECT_TRUE(index.near(0, 1, 103.0, 0.0, 0.0, 0.5, 0.3).empty());  // no point within 0.3 s
  EXPECT_TRUE(index.near(0, 1, 103.0, 1.0, 0.0, 0.5, 0.5).empty());  // 1.2 m from the moved point
}

TEST(NeighbourIndex, OnlyPointsAtOrBeforeTheStartCount) {
  // Issue #35: a neighbour's point after the prediction start is its future. The neighbour walks
  // east at 1 m/s and turns north at t = 103.2 (its points at 102.7 and 103.2 record (1, 0) and
  // (0, 1)); the nearest point in time to t = 103 is the later one, but only 102.7 may be used.
  Trajectory n;
  n.person_id = 9;
  n.points.push_back({101.7, -1.3, 0.0, 1.0, 0.0});
  n.points.push_back({102.7, -0.3, 0.0, 1.0, 0.0});
  n.points.push_back({103.2, 0.2, 0.0, 1.0, M_PI / 2});
  n.points.push_back({104.2, 0.2, 1.0, 1.0, M_PI / 2});
  const NeighbourIndex index({n});
  const auto e = index.near(0, 1, 103.0, 0.0, 0.0, 1.0, 0.5);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_NEAR(e[0].t_s, 103.0, 1e-12);
  EXPECT_NEAR(e[0].x_m, 0.0, 1e-12);  // −0.3 + 0.3 s · 1 m/s, from the point at 102.7
  EXPECT_NEAR(e[0].vx_mps, 1.0, 1e-12);
  EXPECT_NEAR(e[0].vy_mps, 0.0, 1e-12);
  // A neighbour whose only point near the start lies after it is not seen at all.
  Trajectory late;
  late.person_id = 10;
  late.points.push_back({103.3, 0.0, 0.5, 1.0, 0.0});
  late.points.push_back({104.3, 1.0, 0.5, 1.0, 0.0});
  EXPECT_TRUE(NeighbourIndex({late}).near(0, 1, 103.0, 0.0, 0.0, 1.0, 0.5).empty());
  // Through the group start of evaluatePredictor (look-back one step): walker 1 starts at t = 103
  // going east at 1 m/s; with only the late neighbour (its future at 103.3) nothing changes.
  PredictorOptions po = groupOptions();
  const Trajectory me = walker(1, 0, 0, 1.0, 0.0);
  std::size_t used = 99;
  const StartState st = estimateStartState(observedWindow(me, 4), po.velocity_sigma_steps);
  groupStart(st, me, NeighbourIndex({late}), po, po.dt_s, &used);
  EXPECT_EQ(used, 0u);
  groupStart(st, me, NeighbourIndex({late, n}), po, po.dt_s, &used);
  EXPECT_EQ(used, 1u);
}

TEST(EvaluatePredictor, GroupStartNeedsNeighboursAndMovesTheStart) {
  PredictorOptions po = groupOptions();
  po.horizon_s = 2.0;
  po.dt_s = 1.0;
  po.velocity_sigma_steps = 0.5;
  // A MoD-less check through the constant-velocity predictor's options would drop the group
  // (CvmOptions::apply); a ConstantVelocityPredictor built with these options directly uses them.
  ConstantVelocityPredictor p(po);
  EvaluationOptions eo;
  eo.observe_points = 4;
  eo.horizons_s = {2.0};
  const std::vector<Trajectory> me = {walker(1, 0, 0, 1.0, 0.0, 7)};
  const std::vector<Trajectory> all = {me[0], walker(2, 0, 1.0, 1.2, 0.3, 7)};
  try {
    evaluatePredictor(p, me, eo, 42, 1);
    FAIL() << "group start without neighbours was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("predictor.group_radius_m"));
  }
  const NeighbourIndex index(all);
  const auto run = evaluatePredictor(p, me, eo, 42, 1, false, {}, &index);
  ASSERT_EQ(run.trajectories.size(), 1u);
  EXPECT_EQ(run.group_starts, 1u);
  const auto& st = run.trajectories[0].start;
  EXPECT_NEAR(st.speed_mps * std::cos(st.heading_rad), 1.06, 1e-12);
  EXPECT_NEAR(st.speed_mps * std::sin(st.heading_rad), 0.09, 1e-12);
  // The baseline's options never carry the group start.
  EXPECT_EQ(CvmOptions{}.apply(po).group_radius_m, 0.0);
}

}  // namespace
}  // namespace lhmp::predictor
