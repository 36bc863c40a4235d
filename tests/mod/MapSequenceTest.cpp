// Time-indexed sequences: hour-of-day with a UTC offset and absolute intervals, nearest-interval
// fallback.

#include <gtest/gtest.h>

#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/MapSequence.hpp"

namespace lhmp {
namespace {

std::shared_ptr<const MapOfDynamics> mapWithSpeed(double speed) {
  MapLocation l;
  RawComponent c;
  c.weight = 1;
  c.mean_speed_mps = speed;
  c.covariance << 0.1, 0, 0, 0.1;
  l.components = {c};
  return std::make_shared<DiscreteMap>(std::vector<MapLocation>{l});
}

double speedAt(const MapOfDynamics& m, double t) {
  return m.query(0, 0, t)->components()[0].mean(0);
}

// 2012-10-24 00:00 UTC = 09:00 JST.
constexpr double kMidnightUtc = 1351036800.0;

TEST(MapSequence, HourOfDayUsesTheLocalHour) {
  const MapSequence seq(TimeBase::kHourOfDay, 9.0,
                        {{9, 10, mapWithSpeed(9)},
                         {10, 11, mapWithSpeed(10)},
                         {11, 12, mapWithSpeed(11)},
                         {13, 14, mapWithSpeed(13)}});
  EXPECT_EQ(speedAt(seq, kMidnightUtc + 0.5 * 3600), 9);  // 09:30 JST
  EXPECT_EQ(speedAt(seq, kMidnightUtc + 1 * 3600), 10);   // 10:00 JST, start inclusive
  EXPECT_TRUE(seq.coversTime(kMidnightUtc + 1.5 * 3600));
  // 12:10 JST (the ATC hour without a map): 12:00, the end of [11, 12), is nearer than 13:00.
  EXPECT_FALSE(seq.coversTime(kMidnightUtc + 3 * 3600 + 600));
  EXPECT_EQ(speedAt(seq, kMidnightUtc + 3 * 3600 + 600), 11);
  // 12:50 JST: 13:00 is nearer.
  EXPECT_EQ(speedAt(seq, kMidnightUtc + 3 * 3600 + 3000), 13);
  // 03:00 JST: around midnight, [9, 10) is 6 h away but [13, 14) is 13 h away.
  EXPECT_EQ(speedAt(seq, kMidnightUtc - 6 * 3600), 9);
  // 23:30 JST: 9.5 h to 09:00 forwards, 9.5 h back to 14:00 — tie goes to the earlier entry.
  EXPECT_EQ(speedAt(seq, kMidnightUtc + 14.5 * 3600), 9);
}

TEST(MapSequence, AbsoluteIntervals) {
  const MapSequence seq(TimeBase::kAbsolute, 0.0,
                        {{0, 200, mapWithSpeed(1)}, {200, 400, mapWithSpeed(2)}});
  EXPECT_EQ(speedAt(seq, 0), 1);
  EXPECT_EQ(speedAt(seq, 199.9), 1);
  EXPECT_EQ(speedAt(seq, 200), 2);
  EXPECT_EQ(speedAt(seq, 1e6), 2);
  EXPECT_FALSE(seq.coversTime(1e6));
  EXPECT_EQ(speedAt(seq, -50), 1);
}

TEST(MapSequence, RejectsBadIntervals) {
  EXPECT_THROW(MapSequence(TimeBase::kAbsolute, 0, {}), InvalidArgument);
  EXPECT_THROW(MapSequence(TimeBase::kAbsolute, 0, {{1, 1, mapWithSpeed(1)}}), InvalidArgument);
  EXPECT_THROW(
      MapSequence(TimeBase::kAbsolute, 0, {{0, 2, mapWithSpeed(1)}, {1, 3, mapWithSpeed(1)}}),
      InvalidArgument);
  EXPECT_THROW(MapSequence(TimeBase::kHourOfDay, 0, {{20, 25, mapWithSpeed(1)}}), InvalidArgument);
  EXPECT_THROW(MapSequence(TimeBase::kAbsolute, 0, {{0, 1, nullptr}}), InvalidArgument);
}

}  // namespace
}  // namespace lhmp
