// MapOfDynamics::candidateLocations: the locations a discrete lookup chooses from, through the
// interface (no downcast): a discrete map's valid locations within r in location order, a
// sequence's map of the query's time, nothing for continuous maps.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/MapSequence.hpp"

namespace lhmp {
namespace {

MapLocation location(double x, double y, double speed, double p) {
  MapLocation l;
  l.x_m = x;
  l.y_m = y;
  l.motion_ratio = p;
  RawComponent c;
  c.weight = 1;
  c.mean_speed_mps = speed;
  c.covariance << 0.1, 0, 0, 0.1;
  l.components = {c};
  return l;
}

// A location whose only row has weight 0: kept in the file, never a candidate.
MapLocation unusable(double x, double y) {
  MapLocation l = location(x, y, 1.0, 0.9);
  l.components[0].weight = 0;
  return l;
}

/// A continuous test map: the same mixture everywhere.
class Uniform final : public MapOfDynamics {
 public:
  std::string typeName() const override { return "uniform"; }

 private:
  std::optional<Mixture> doQuery(double, double, double) const override {
    return Mixture({MixtureComponent{1.0, Eigen::Vector2d(1.0, 0.0), Eigen::Matrix2d::Identity()}});
  }
};

TEST(CandidateLocations, DiscreteMapGivesItsValidLocationsWithinRInOrder) {
  const DiscreteMap map({location(0, 0, 1.0, 0.2), unusable(0.5, 0), location(1.0, 0, 2.0, 0.7),
                         location(3.0, 0, 3.0, 1.0)});
  EXPECT_TRUE(map.hasDiscreteLocations());
  const auto c = map.candidateLocations(0.4, 0.0, 0.0, 1.0);
  ASSERT_EQ(c.size(), 2u);  // (0, 0) at 0.4 m and (1, 0) at 0.6 m; the unusable one is skipped
  EXPECT_EQ(c[0].x_m, 0.0);
  EXPECT_EQ(c[1].x_m, 1.0);
  EXPECT_EQ(c[0].motion_ratio, 0.2);
  EXPECT_EQ(c[1].motion_ratio, 0.7);
  ASSERT_NE(c[1].mixture, nullptr);
  EXPECT_EQ(c[1].mixture, &*map.mixtureAt(2));  // the map's own mixture, not a copy
  EXPECT_TRUE(map.candidateLocations(10.0, 10.0, 0.0, 1.0).empty());
  // The radius is inclusive: (3, 0) is exactly 2 m from (1, 0).
  EXPECT_EQ(map.candidateLocations(1.0, 0.0, 0.0, 2.0).size(), 3u);
}

TEST(CandidateLocations, SequenceAnswersWithTheMapOfTheQueryTime) {
  auto early = std::make_shared<DiscreteMap>(std::vector<MapLocation>{location(0, 0, 1.0, 0.1)});
  auto late = std::make_shared<DiscreteMap>(
      std::vector<MapLocation>{location(0, 0, 5.0, 0.5), location(0.5, 0, 6.0, 0.6)});
  const MapSequence seq(TimeBase::kAbsolute, 0.0, {{0, 100, early}, {100, 200, late}});
  EXPECT_TRUE(seq.hasDiscreteLocations());
  EXPECT_EQ(seq.candidateLocations(0, 0, 50, 1.0).size(), 1u);
  const auto c = seq.candidateLocations(0, 0, 150, 1.0);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[1].motion_ratio, 0.6);
  EXPECT_EQ(c[0].mixture, &*late->mixtureAt(0));

  const MapSequence mixed(TimeBase::kAbsolute, 0.0,
                          {{0, 100, early}, {100, 200, std::make_shared<Uniform>()}});
  EXPECT_FALSE(mixed.hasDiscreteLocations());
}

TEST(CandidateLocations, ContinuousMapsHaveNoneAndBadInputThrows) {
  const Uniform u;
  EXPECT_FALSE(u.hasDiscreteLocations());
  EXPECT_TRUE(u.candidateLocations(0, 0, 0, 1.0).empty());
  const DiscreteMap map({location(0, 0, 1.0, 0.2)});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(map.candidateLocations(nan, 0, 0, 1.0), InvalidArgument);
  EXPECT_THROW(map.candidateLocations(0, 0, INFINITY, 1.0), InvalidArgument);
  EXPECT_THROW(map.candidateLocations(0, 0, 0, 0.0), InvalidArgument);
  EXPECT_THROW(map.candidateLocations(0, 0, 0, nan), InvalidArgument);
}

}  // namespace
}  // namespace lhmp
