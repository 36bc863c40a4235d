// MoD costs (DTC, upstream, intensity) against hand-computed values, and the objective's
// analytic-world behaviour: uniform flow, resolution independence, time along the path.

#include <gtest/gtest.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>

#include "TestWorlds.hpp"
#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/planner/CostGrid.hpp"
#include "lhmp/planner/FlowCost.hpp"
#include "lhmp/planner/FlowObjective.hpp"

namespace ob = ompl::base;
using namespace lhmp;
using namespace lhmp::planner;
using lhmp::planner::test::flowMixture;
using lhmp::planner::test::FunctionFlow;

namespace {
constexpr double kTol = 1e-9;  // pure arithmetic
constexpr double kSigmaHeading = 0.3;
constexpr double kSigmaSpeed = 0.2;

std::shared_ptr<const MapOfDynamics> uniformFlow(double heading) {
  return std::make_shared<FunctionFlow>([heading](double, double, double) {
    return std::optional<Mixture>(flowMixture(0.5, heading, kSigmaSpeed, kSigmaHeading));
  });
}

ob::SpaceInformationPtr r2Space() {
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  space->setBounds(-100, 100);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([](const ob::State*) { return true; });
  si->setup();
  return si;
}

ob::SpaceInformationPtr rsSpace() {
  auto space = std::make_shared<ob::ReedsSheppStateSpace>(0.5);
  ob::RealVectorBounds b(2);
  b.setLow(-100);
  b.setHigh(100);
  space->setBounds(b);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([](const ob::State*) { return true; });
  si->setup();
  return si;
}

ob::ScopedState<> r2(const ob::SpaceInformationPtr& si, double x, double y) {
  ob::ScopedState<> s(si->getStateSpace());
  s[0] = x;
  s[1] = y;
  return s;
}

ob::ScopedState<> se2(const ob::SpaceInformationPtr& si, double x, double y, double yaw) {
  ob::ScopedState<> s(si->getStateSpace());
  s->as<ob::SE2StateSpace::StateType>()->setXY(x, y);
  s->as<ob::SE2StateSpace::StateType>()->setYaw(yaw);
  return s;
}
}  // namespace

TEST(FlowCost, DtcMatchesHandComputedMahalanobis) {
  const Mixture m = flowMixture(0.5, 0.0, kSigmaSpeed, kSigmaHeading);
  EXPECT_NEAR(dtcCost(m, 0.5, 0.0), 0.0, kTol);
  EXPECT_NEAR(dtcCost(m, 0.5, kPi / 2), (kPi / 2) / kSigmaHeading, kTol);
  EXPECT_NEAR(dtcCost(m, 0.5, -kPi / 2), (kPi / 2) / kSigmaHeading, kTol);
  EXPECT_NEAR(dtcCost(m, 0.5, kPi), 10.0, kTol);  // π/0.3 = 10.47, capped
  EXPECT_NEAR(dtcCost(m, 0.5, kPi, 20.0), kPi / kSigmaHeading, kTol);
  EXPECT_NEAR(dtcCost(m, 0.9, 0.0), 0.4 / kSigmaSpeed, kTol);  // speed residual only
  // Wrapped angle: μ_θ = 6.2, α = 0.1 differ by 0.1 − 6.2 + 2π.
  const Mixture w = flowMixture(0.5, 6.2, kSigmaSpeed, kSigmaHeading);
  EXPECT_NEAR(dtcCost(w, 0.5, 0.1), (0.1 - 6.2 + kTwoPi) / kSigmaHeading, kTol);
  // Correlated two-component mixture: Σ = [[a, c], [c, b]], d = (dρ, dθ):
  // d'Σ⁻¹d = (b dρ² − 2 c dρ dθ + a dθ²) / (ab − c²).
  MixtureComponent c1;
  c1.weight = 0.25;
  c1.mean = {0.3, 1.0};
  c1.covariance << 0.04, 0.01, 0.01, 0.25;
  MixtureComponent c2;
  c2.weight = 0.75;
  c2.mean = {1.0, 4.0};
  c2.covariance << 0.09, 0.0, 0.0, 0.16;
  const Mixture two({c1, c2});
  const double alpha = 1.5, v = 0.5;
  const double dr = v - 0.3, dt = alpha - 1.0;
  const double m1 = std::sqrt((0.25 * dr * dr - 2 * 0.01 * dr * dt + 0.04 * dt * dt) /
                              (0.04 * 0.25 - 0.01 * 0.01));
  const double m2 = std::sqrt((v - 1.0) * (v - 1.0) / 0.09 + (alpha - 4.0) * (alpha - 4.0) / 0.16);
  EXPECT_NEAR(dtcCost(two, v, alpha), 0.25 * std::min(m1, 10.0) + 0.75 * std::min(m2, 10.0), kTol);
}

TEST(FlowCost, UpstreamMatchesFormula) {
  MixtureComponent a, b;
  a.weight = 0.7;
  a.mean = {0.5, 0.0};
  b.weight = 0.3;
  b.mean = {0.5, kPi};
  const Mixture m({a, b});
  EXPECT_NEAR(upstreamCost(m, 0.0), 0.3 * 2.0, kTol);
  EXPECT_NEAR(upstreamCost(m, kPi), 0.7 * 2.0, kTol);
  EXPECT_NEAR(upstreamCost(m, kPi / 2), 1.0, kTol);
  double bins[8] = {0, 0, 4, 0, 0, 0, 0, 0};  // unnormalised: all mass at π/2
  EXPECT_NEAR(upstreamCostBins(bins, 8, 0.0), 1.0, kTol);
  EXPECT_NEAR(upstreamCostBins(bins, 8, -kPi / 2), 2.0, kTol);
  double none[8] = {};
  EXPECT_EQ(upstreamCostBins(none, 8, 0.0), 0.0);
}

TEST(FlowCost, PairingsAreCheckedAndNoInformationCostsNothing) {
  const auto headingOnly = std::make_shared<FunctionFlow>(
      [](double, double, double) {
        return std::optional<Mixture>(flowMixture(0.5, 0.0, kSigmaSpeed, kSigmaHeading));
      },
      /*mixtures=*/false);
  EXPECT_THROW(FlowCost(headingOnly, FlowCostKind::kDtc), InvalidArgument);
  EXPECT_THROW(FlowCost(uniformFlow(0.0), FlowCostKind::kIntensity), InvalidArgument);
  EXPECT_THROW(FlowCost(nullptr, FlowCostKind::kDtc), InvalidArgument);
  EXPECT_THROW(parseFlowCostKind("fast"), InvalidArgument);
  // Heading-only upstream uses 8 bins of the density: flow at 0 rad, moving at π costs ≈ 2.
  const FlowCost up(headingOnly, FlowCostKind::kUpstream);
  EXPECT_GT(up.cost(0, 0, 0, kPi), 1.9);
  EXPECT_LT(up.cost(0, 0, 0, 0.0), 0.1);
  EXPECT_NEAR(*up.dominantHeading(0, 0, 0), 0.0, kTol);
  // No information (x < 0): 0.
  const auto half = std::make_shared<FunctionFlow>([](double x, double, double) {
    return x < 0 ? std::nullopt
                 : std::optional<Mixture>(flowMixture(0.5, 0.0, kSigmaSpeed, kSigmaHeading));
  });
  const FlowCost dtc(half, FlowCostKind::kDtc);
  EXPECT_EQ(dtc.cost(-1.0, 0.0, 0.0, kPi), 0.0);
  EXPECT_NEAR(dtc.cost(1.0, 0.0, 0.0, kPi), 10.0, kTol);
  EXPECT_FALSE(dtc.dominantHeading(-1.0, 0.0, 0.0));
}

TEST(FlowCost, IntensityReadsTheMotionRatioOfADiscreteMap) {
  std::vector<MapLocation> locs(2);
  locs[0].x_m = 0.0;
  locs[0].motion_ratio = 0.25;
  locs[1].x_m = 2.0;
  locs[1].motion_ratio = 1.0;
  for (auto& l : locs) {
    RawComponent r;
    r.weight = 1.0;
    r.mean_speed_mps = 0.5;
    r.covariance = Eigen::Vector2d(0.04, 0.09).asDiagonal();
    l.components.push_back(r);
  }
  const auto map = std::make_shared<DiscreteMap>(locs);
  ASSERT_TRUE(mapHasIntensity(*map));
  const FlowCost c(map, FlowCostKind::kIntensity);
  EXPECT_DOUBLE_EQ(c.cost(0.1, 0.0, 0.0, 1.0), 0.25);
  EXPECT_DOUBLE_EQ(c.cost(1.9, 0.0, 0.0, 1.0), 1.0);
  EXPECT_EQ(c.cost(10.0, 0.0, 0.0, 1.0), 0.0);  // no location within 1 m
}

TEST(FlowCost, DtcTrustMultipliesBySourcesFactor) {
  // One location with p = 0.5, q = 0.4 and one narrow-ish component heading 0 at 0.5 m/s.
  std::vector<MapLocation> locs(1);
  locs[0].motion_ratio = 0.5;
  locs[0].observation_ratio = 0.4;
  RawComponent r;
  r.weight = 1.0;
  r.mean_speed_mps = 0.5;
  r.covariance = Eigen::Vector2d(0.04, 0.09).asDiagonal();
  locs[0].components.push_back(r);
  const auto map = std::make_shared<DiscreteMap>(locs);
  ASSERT_TRUE(mapHasTrustPq(*map));
  EXPECT_DOUBLE_EQ(*trustPq(*map, 0.1, 0.0, 0.0), 0.2);
  EXPECT_FALSE(trustPq(*map, 5.0, 0.0, 0.0));  // no location within 1 m
  // Heading π/2 at v = 0.5: Mahalanobis (π/2)/0.3 = 5.236 (speed residual 0); hand-computed.
  const double plain = (kPi / 2) / 0.3;
  const FlowCost none(map, FlowCostKind::kDtc, 0.5, 10.0, DtcTrust::kNone);
  const FlowCost pq(map, FlowCostKind::kDtc, 0.5, 10.0, DtcTrust::kPq);
  const FlowCost in(map, FlowCostKind::kDtc, 0.5, 10.0, DtcTrust::kIntensity);
  EXPECT_NEAR(none.cost(0.0, 0.0, 0.0, kPi / 2), plain, 1e-9);
  EXPECT_NEAR(pq.cost(0.0, 0.0, 0.0, kPi / 2), 0.2 * plain, 1e-9);  // × p·q
  EXPECT_NEAR(in.cost(0.0, 0.0, 0.0, kPi / 2), 0.5 * plain, 1e-9);  // × p
  // The batch form used by the cost table applies the same factor.
  const double h[2] = {kPi / 2, 0.0};
  double out[2];
  pq.costs(0.0, 0.0, 0.0, h, 2, out);
  EXPECT_NEAR(out[0], 0.2 * plain, 1e-9);
  EXPECT_NEAR(out[1], 0.0, 1e-9);
  // Maps without p and q refuse the factor, naming it.
  try {
    FlowCost(uniformFlow(0.0), FlowCostKind::kDtc, 0.5, 10.0, DtcTrust::kPq);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("dtc_trust = pq"), std::string::npos) << e.what();
  }
  EXPECT_THROW(FlowCost(uniformFlow(0.0), FlowCostKind::kDtc, 0.5, 10.0, DtcTrust::kIntensity),
               InvalidArgument);
  // Other costs ignore the trust.
  EXPECT_EQ(FlowCost(uniformFlow(0.0), FlowCostKind::kUpstream, 0.5, 10.0, DtcTrust::kPq).trust(),
            DtcTrust::kNone);
}

TEST(FlowObjective, UniformFlowWithIsCheaperThanAgainstByTheFormulasAmount) {
  const auto si = r2Space();
  const auto flow = std::make_shared<FlowCost>(uniformFlow(0.0), FlowCostKind::kDtc);
  ObjectiveOptions o;
  o.w_c = 0.1;
  const FlowObjective obj(si, flow, o);
  EXPECT_FALSE(obj.isSymmetric());
  const auto a = r2(si, 0, 0), b = r2(si, 4, 0), c = r2(si, 0, 4);
  const double with = obj.motionCost(a.get(), b.get()).value();
  const double against = obj.motionCost(b.get(), a.get()).value();
  const double across = obj.motionCost(a.get(), c.get()).value();
  EXPECT_NEAR(with, 4.0, kTol);                         // w_d·L + w_c·0·L
  EXPECT_NEAR(against - with, 0.1 * 10.0 * 4.0, kTol);  // w_c·min(π/σθ, 10)·L
  EXPECT_NEAR(across, 4.0 + 0.1 * (kPi / 2 / kSigmaHeading) * 4.0, kTol);
  EXPECT_NEAR(obj.breakdown(b.get(), a.get()).total, against, kTol);
  EXPECT_NEAR(obj.breakdown(b.get(), a.get()).mod_cost, 40.0, kTol);
  EXPECT_NEAR(obj.breakdown(b.get(), a.get()).against_length_m, 4.0, kTol);
  EXPECT_NEAR(obj.breakdown(a.get(), b.get()).against_length_m, 0.0, kTol);
  EXPECT_NEAR(obj.motionCostHeuristic(b.get(), a.get()).value(), 4.0, kTol);

  // Upstream: against costs w_c·2·L more.
  const auto up = std::make_shared<FlowCost>(uniformFlow(0.0), FlowCostKind::kUpstream);
  o.w_c = 0.5;
  const FlowObjective objUp(si, up, o);
  EXPECT_NEAR(
      objUp.motionCost(b.get(), a.get()).value() - objUp.motionCost(a.get(), b.get()).value(),
      0.5 * 2.0 * 4.0, kTol);
}

TEST(FlowObjective, MoDTermDoesNotDependOnTheCostResolution) {
  const auto si = r2Space();
  // Heading varies with position so the pieces matter.
  const auto map = std::make_shared<FunctionFlow>([](double x, double y, double) {
    return std::optional<Mixture>(flowMixture(0.5, 0.3 * x + 0.1 * y, kSigmaSpeed, 1.0));
  });
  const auto flow = std::make_shared<FlowCost>(map, FlowCostKind::kUpstream);
  ObjectiveOptions fine, coarse;
  fine.w_c = coarse.w_c = 1.0;
  fine.w_q = coarse.w_q = 0.0;
  fine.cost_resolution_m = 0.01;
  coarse.cost_resolution_m = 0.05;
  const FlowObjective a(si, flow, fine), b(si, flow, coarse);
  const auto s = r2(si, 0, 0), g = r2(si, 5, 3);
  const double ca = a.motionCost(s.get(), g.get()).value();
  const double cb = b.motionCost(s.get(), g.get()).value();
  // A Riemann sum of a smooth integrand: the two agree to O(resolution).
  EXPECT_NEAR(ca, cb, 0.01 * ca);
  EXPECT_GT(ca, std::hypot(5, 3) + 0.1);  // the MoD term is present
}

TEST(FlowObjective, ReedsSheppStraightMotionsMatchTheR2Formula) {
  const auto si = rsSpace();
  const auto flow = std::make_shared<FlowCost>(uniformFlow(0.0), FlowCostKind::kDtc);
  ObjectiveOptions o;
  o.w_c = 0.1;
  const FlowObjective obj(si, flow, o);
  const auto a = se2(si, 0, 0, 0), b = se2(si, 4, 0, 0);
  const auto ap = se2(si, 0, 0, kPi), bp = se2(si, 4, 0, kPi);
  EXPECT_NEAR(obj.motionCost(a.get(), b.get()).value(), 4.0, 1e-6);
  // Facing −x and driving forward from x = 4 to x = 0: against the flow.
  EXPECT_NEAR(obj.motionCost(bp.get(), ap.get()).value(), 4.0 + 0.1 * 10.0 * 4.0, 1e-6);
  // A turn adds yaw cost: w_q·Σ sin²(Δyaw/2) > 0.
  const auto c = se2(si, 2, 2, kPi / 2);
  const CostBreakdown turn = obj.breakdown(a.get(), c.get());
  EXPECT_GT(turn.yaw_term, 0.0);
  EXPECT_NEAR(turn.total, obj.motionCost(a.get(), c.get()).value(), 1e-9);
}

TEST(FlowObjective, StraightLineTimeModeQueriesTheMapAtArrivalTime) {
  const auto si = r2Space();
  // Flow +x before t = 100 s, −x from then on.
  const auto map = std::make_shared<FunctionFlow>([](double, double, double t) {
    return std::optional<Mixture>(
        flowMixture(0.5, t < 100 ? 0.0 : kPi, kSigmaSpeed, kSigmaHeading));
  });
  const auto flow = std::make_shared<FlowCost>(map, FlowCostKind::kDtc, 0.5);
  ObjectiveOptions o;
  o.w_c = 1.0;
  o.time_s = 90.0;
  o.cost_resolution_m = 0.1;
  const auto a = r2(si, 0, 0), b = r2(si, 10, 0);
  const FlowObjective fixed(si, flow, o);
  EXPECT_NEAR(fixed.breakdown(a.get(), b.get()).mod_cost, 0.0, kTol);
  o.time_mode = TimeMode::kStraightLine;  // t = 90 + d/0.5: the flow turns at d = 5 m
  const FlowObjective arrival(si, flow, o);
  EXPECT_NEAR(arrival.breakdown(a.get(), b.get()).mod_cost, 10.0 * 5.0, 10.0 * 0.1 + kTol);
}

TEST(CostGrid, AgreesWithExactQueriesAtCellCentresAndTabulatedHeadings) {
  const auto map = std::make_shared<FunctionFlow>([](double x, double y, double t) {
    if (x > 8.0) return std::optional<Mixture>();
    return std::optional<Mixture>(flowMixture(0.5, 0.2 * x - 0.1 * y + 0.01 * t, 0.2, 0.4));
  });
  const FlowCost flow(map, FlowCostKind::kDtc);
  const auto timeOf = [](double x, double) { return 3.0 + x; };
  const CostGrid grid(flow, 0.0, 10.0, -2.0, 3.0, 0.5, 32, timeOf, 2);
  EXPECT_EQ(grid.cols(), 20);
  EXPECT_EQ(grid.rows(), 10);
  for (double x = 0.25; x < 10.0; x += 0.5)
    for (double y = -1.75; y < 3.0; y += 0.5)
      for (int k = 0; k < 32; k += 5) {
        const double a = kTwoPi * k / 32;
        EXPECT_NEAR(grid.cost(x, y, a), flow.cost(x, y, timeOf(x, y), a), 1e-5)
            << x << ", " << y << ", " << a;  // float storage
      }
  // Between tabulated headings: linear interpolation of the two neighbours.
  const double a0 = kTwoPi * 3 / 32, a1 = kTwoPi * 4 / 32;
  EXPECT_NEAR(grid.cost(1.25, 0.25, 0.5 * (a0 + a1)),
              0.5 * (flow.cost(1.25, 0.25, 4.25, a0) + flow.cost(1.25, 0.25, 4.25, a1)), 1e-5);
  EXPECT_EQ(grid.cost(-1.0, 0.0, 0.0), 0.0);  // outside
  EXPECT_EQ(grid.cost(9.0, 0.0, 0.0), 0.0);   // no information
  EXPECT_THROW(CostGrid(flow, 0, 1, 0, 1, 0.0, 32, timeOf), InvalidArgument);
}

TEST(FlowCost, BatchCostsEqualSingleCosts) {
  MixtureComponent c1, c2;
  c1.weight = 0.4;
  c1.mean = {0.3, 1.0};
  c1.covariance << 0.04, 0.01, 0.01, 0.25;
  c2.weight = 0.6;
  c2.mean = {1.0, 4.0};
  c2.covariance << 0.09, 0.0, 0.0, 0.16;
  const Mixture two({c1, c2});
  const auto map = std::make_shared<FunctionFlow>([two](double x, double, double) {
    return x < 0 ? std::nullopt : std::optional<Mixture>(two);
  });
  const double headings[5] = {0.0, 1.0, 3.0, 5.5, 6.28};
  for (auto kind : {FlowCostKind::kDtc, FlowCostKind::kUpstream}) {
    const FlowCost f(map, kind);
    for (double x : {-1.0, 1.0}) {
      double out[5];
      f.costs(x, 0.0, 0.0, headings, 5, out);
      for (int k = 0; k < 5; ++k) EXPECT_NEAR(out[k], f.cost(x, 0.0, 0.0, headings[k]), kTol);
    }
  }
}
