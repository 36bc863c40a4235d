// The discrete-map lookup (nearest valid location within r, ties to the earlier location) and the
// component filtering of the NLL protocol (docs/math.md), checked against a brute-force oracle.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp {
namespace {

RawComponent row(double w, double speed, double heading, double srr = 0.1, double stt = 0.1,
                 double off = 0.0) {
  RawComponent c;
  c.weight = w;
  c.mean_speed_mps = speed;
  c.mean_heading_rad = heading;
  c.covariance << srr, off, off, stt;
  return c;
}

MapLocation loc(double x, double y, std::vector<RawComponent> rows, double p = 1.0) {
  MapLocation l;
  l.x_m = x;
  l.y_m = y;
  l.motion_ratio = p;
  l.components = std::move(rows);
  return l;
}

TEST(UsableMixture, DropsInvalidRowsAndRenormalises) {
  const auto m = usableMixture({row(0.3, 1, 0), row(0.0, 1, 1), row(-0.2, 1, 2),
                                row(0.1, 1, 3, 1e-4, 1e-4),     // det 1e−8 < 1e−6
                                row(0.2, 1, 4, 0.1, 0.1, 0.2),  // not positive definite
                                row(0.1, 1, 7.0)});             // heading beyond 2π: kept, wrapped
  ASSERT_TRUE(m);
  ASSERT_EQ(m->size(), 2u);
  EXPECT_NEAR(m->components()[0].weight, 0.75, 1e-12);
  EXPECT_NEAR(m->components()[1].weight, 0.25, 1e-12);
  EXPECT_NEAR(m->components()[1].mean(1), 7.0 - 2 * M_PI, 1e-12);
  EXPECT_FALSE(usableMixture({row(0.0, 1, 0), row(-1, 1, 0)}));
}

TEST(DiscreteMap, NearestWithinRadiusInclusive) {
  const DiscreteMap map({loc(0, 0, {row(1, 1, 0)}), loc(2, 0, {row(1, 2, 1)})});
  EXPECT_EQ(map.nearestLocation(0.2, 0.1).value(), 0u);
  EXPECT_EQ(map.nearestLocation(1.9, 0.0).value(), 1u);
  EXPECT_EQ(map.nearestLocation(0.0, 1.0).value(), 0u);  // exactly at r = 1: inclusive
  EXPECT_FALSE(map.nearestLocation(0.0, 1.0 + 1e-9));
  EXPECT_FALSE(map.query(10, 10, 0));
  EXPECT_FALSE(map.logLikelihood(10, 10, 0, {1, 0}));
}

TEST(DiscreteMap, ExactTiesGoToTheEarlierLocation) {
  const DiscreteMap map({loc(1, 0, {row(1, 1, 0)}), loc(0, 0, {row(1, 2, 1)})});
  EXPECT_EQ(map.nearestLocation(0.5, 0.0).value(), 0u);
  const DiscreteMap swapped({loc(0, 0, {row(1, 2, 1)}), loc(1, 0, {row(1, 1, 0)})});
  EXPECT_EQ(swapped.nearestLocation(0.5, 0.0).value(), 0u);
}

TEST(DiscreteMap, InvalidLocationDropsOutAndTheNextNearestAnswers) {
  const DiscreteMap map({loc(0, 0, {row(0.0, 1, 0)}), loc(0.8, 0, {row(1, 2, 1)})});
  EXPECT_EQ(map.validLocationCount(), 1u);
  EXPECT_EQ(map.nearestLocation(0.0, 0.0).value(), 1u);
  EXPECT_EQ(map.locations().size(), 2u);  // kept as read
}

TEST(DiscreteMap, GridIndexAgreesWithBruteForce) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-20, 20);
  std::vector<MapLocation> locs;
  for (int i = 0; i < 400; ++i)
    locs.push_back(loc(std::round(u(rng)), std::round(u(rng)), {row(1, 1, 0)}));
  for (double radius : {0.5, 1.0, 2.5}) {
    const DiscreteMap map(locs, DiscreteMapOptions{radius});
    for (int q = 0; q < 2000; ++q) {
      const double x = u(rng), y = u(rng);
      std::optional<std::size_t> best;
      double bd = 0;
      for (std::size_t i = 0; i < locs.size(); ++i) {
        const double dx = locs[i].x_m - x, dy = locs[i].y_m - y;
        const double d2 = dx * dx + dy * dy;
        if (d2 <= radius * radius && (!best || d2 < bd)) {
          best = i;
          bd = d2;
        }
      }
      const auto got = map.nearestLocation(x, y);
      ASSERT_EQ(got.has_value(), best.has_value()) << x << "," << y;
      if (best) {
        const double dx = locs[*got].x_m - x, dy = locs[*got].y_m - y;
        EXPECT_EQ(dx * dx + dy * dy, bd);
      }
    }
  }
}

TEST(DiscreteMap, LocationsWithinAndIntensity) {
  const DiscreteMap map({loc(0, 0, {row(1, 1, 0)}, 0.2), loc(0.5, 0, {row(1, 1, 0)}, 0.9),
                         loc(3, 0, {row(1, 1, 0)}, 0.5)});
  EXPECT_EQ(map.locationsWithin(0.1, 0, 1.0), (std::vector<std::size_t>{0, 1}));
  EXPECT_DOUBLE_EQ(map.intensity(0.0, 0.0, 0.0).value(), 0.2);
  EXPECT_FALSE(map.intensity(10, 0, 0));
}

TEST(DiscreteMap, FarAwayCoordinatesAreLookedUpExactly) {
  // Regression (fuzzing): cell indices of huge coordinates overflowed a signed shift.
  const DiscreteMap map({loc(1e300, -1e300, {row(1, 1, 0)}), loc(-4e9, 3e9, {row(1, 2, 0)}),
                         loc(0, 0, {row(1, 3, 0)})});
  EXPECT_EQ(map.nearestLocation(1e300, -1e300).value(), 0u);
  EXPECT_EQ(map.nearestLocation(-4e9 + 0.5, 3e9).value(), 1u);
  EXPECT_FALSE(map.nearestLocation(-4e9 + 2.0, 3e9));
  EXPECT_EQ(map.nearestLocation(0.1, 0.0).value(), 2u);
  EXPECT_FALSE(map.nearestLocation(1e12, 0.0));
}

TEST(DiscreteMap, QueriesRejectNonFiniteInput) {
  const DiscreteMap map({loc(0, 0, {row(1, 1, 0)})});
  EXPECT_THROW(map.query(NAN, 0, 0), InvalidArgument);
  EXPECT_THROW(map.query(0, INFINITY, 0), InvalidArgument);
  EXPECT_THROW(map.logLikelihood(0, 0, 0, {NAN, 0}), InvalidArgument);
  EXPECT_THROW(DiscreteMap({}, DiscreteMapOptions{0.0}), InvalidArgument);
}

}  // namespace
}  // namespace lhmp
