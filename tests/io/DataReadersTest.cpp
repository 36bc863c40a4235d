// Readers of recordings on small shipped files, including every malformed case: each error names
// the file, the line and the field.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "lhmp/io/DataReaders.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::io {
namespace {

using ::testing::HasSubstr;

std::string data(const std::string& f) { return std::string(LHMP_TEST_DATA_DIR) + "/" + f; }

Dataset load(const std::string& f, DataFormat fmt = DataFormat::kAtc) {
  DataOptions o;
  o.format = fmt;
  return loadDataset({data(f)}, o);
}

std::string errorOf(const std::string& f, DataFormat fmt = DataFormat::kAtc) {
  try {
    load(f, fmt);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(AtcReader, ReadsPlainAndGzipIdentically) {
  const auto a = load("atc_small.csv");
  const auto b = load("atc_small.csv.gz");
  ASSERT_EQ(a.samples.size(), 40u);
  ASSERT_EQ(b.samples.size(), 40u);
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    EXPECT_EQ(a.samples[i].t_s, b.samples[i].t_s);
    EXPECT_EQ(a.samples[i].heading_rad, b.samples[i].heading_rad);
  }
  // Headings in [−π, π] in the file come out in [0, 2π).
  for (const auto& s : a.samples) {
    EXPECT_GE(s.heading_rad, 0.0);
    EXPECT_LT(s.heading_rad, kTwoPi);
  }
}

TEST(AtcReader, TrajectoriesAreGroupedPerPersonAndSortedByTime) {
  const auto d = load("atc_small.csv");
  std::size_t points = 0;
  for (const auto& t : d.trajectories) {
    points += t.points.size();
    for (std::size_t i = 1; i < t.points.size(); ++i)
      EXPECT_LT(t.points[i - 1].t_s, t.points[i].t_s);
  }
  EXPECT_EQ(points, 40u);
}

TEST(AtcReader, MalformedInputNamesFileLineAndField) {
  EXPECT_THAT(errorOf("atc_wrong_columns.csv"), HasSubstr("atc_wrong_columns.csv:2: expected 6"));
  EXPECT_THAT(errorOf("atc_non_numeric.csv"),
              HasSubstr("atc_non_numeric.csv:2: field 4 (y): 'abc' is not a number"));
  EXPECT_THAT(errorOf("atc_nan.csv"),
              HasSubstr("atc_nan.csv:1: field 5 (speed): 'nan' is not finite"));
  EXPECT_THAT(errorOf("atc_inf.csv"), HasSubstr("atc_inf.csv:1: field 5 (speed)"));
  EXPECT_THAT(errorOf("atc_negative_speed.csv"),
              HasSubstr("atc_negative_speed.csv:1: field 5 (speed): -0.5 is negative"));
  EXPECT_THAT(errorOf("empty.csv"), HasSubstr("empty.csv: no data rows"));
  EXPECT_THAT(errorOf("does_not_exist.csv"), HasSubstr("does_not_exist.csv: cannot open"));
}

TEST(Readers, PositionsBeyondABillionMetresAreRefusedInEveryFormat) {
  // 1e300 m passed before: squared distances overflowed and a horizon's mean ADE became NaN. The
  // limit itself (1e9) and recordings in millimetres (ATC's raw files) still read.
  const std::string dir = ::testing::TempDir();
  const auto errorIn = [&](const std::string& name, const std::string& text, DataFormat fmt) {
    std::ofstream(dir + name) << text;
    DataOptions o;
    o.format = fmt;
    try {
      loadDataset({dir + name}, o);
    } catch (const ParseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(errorIn("far.atc.csv", "1,1,0,0,1,0\n2,1,1e300,0,1,0\n", DataFormat::kAtc),
              HasSubstr("far.atc.csv:2: field 3 (x): 1e+300 is beyond ±1e9 m"));
  EXPECT_THAT(errorIn("far_y.atc.csv", "1,1,0,-2e9,1,0\n", DataFormat::kAtc),
              HasSubstr("far_y.atc.csv:1: field 4 (y): -2e+09 is beyond ±1e9 m"));
  EXPECT_THAT(errorIn("far.txt", "0\t1\t0\t0\n10\t1\t0\t1e10\n", DataFormat::kSgan),
              HasSubstr("far.txt:2: field 4 (y): 1e+10 is beyond ±1e9 m"));
  EXPECT_THAT(errorIn("far.csv", "t,person_id,x,y\n0,1,0,0\n1,1,-1e300,0\n", DataFormat::kCsv),
              HasSubstr("far.csv:3: field 3 (x): -1e+300 is beyond ±1e9 m"));
  EXPECT_THAT(
      errorIn("far_v.csv", "t,person_id,x,y,speed,heading\n0,1,0,5e9,1,0\n", DataFormat::kCsv),
      HasSubstr("far_v.csv:2: field 4 (y): 5e+09 is beyond ±1e9 m"));
  EXPECT_EQ(errorIn("edge.atc.csv", "1,1,1e9,-1e9,1,0\n2,1,-33661,-2918,1,0\n", DataFormat::kAtc),
            "no error");
  // Times beyond ±1e11 s (one row at 1e300 s made train-forecaster loop for ever; milliseconds
  // were read as walking a thousand times slower).
  EXPECT_THAT(errorIn("late.atc.csv", "1,1,0,0,1,0\n1e300,1,1,0,1,0\n", DataFormat::kAtc),
              HasSubstr("late.atc.csv:2: field 1 (t): 1e+300 is beyond ±1e11 s; times must be in "
                        "seconds"));
  EXPECT_THAT(errorIn("ms.csv", "t,person_id,x,y\n1351076400975,1,0,0\n", DataFormat::kCsv),
              HasSubstr("ms.csv:2: field 1 (t): 1351076400975 is beyond ±1e11 s"));
  EXPECT_THAT(
      errorIn("ms_v.csv", "t,person_id,x,y,speed,heading\n-2e11,1,0,0,1,0\n", DataFormat::kCsv),
      HasSubstr("ms_v.csv:2: field 1 (t): -2e+11 is beyond ±1e11 s"));
  EXPECT_THAT(errorIn("frames.txt", "1e13\t1\t0\t0\n", DataFormat::kSgan),
              HasSubstr("frames.txt:1: field 1 (frame × the step): 4e+11 is beyond"));
  EXPECT_EQ(errorIn("epoch.atc.csv", "1351076400.975,1,0,0,1,0\n", DataFormat::kAtc), "no error");
  // Speeds above 1000 m/s (mm/s were read as running) and headings beyond ±1e4 rad (1e300 rad
  // wrapped to noise), on the fast path and the slow one (a zero field takes the slow path).
  EXPECT_THAT(errorIn("fast.atc.csv", "1,1,0,0,1,0\n2,1,1,0,1400,0\n", DataFormat::kAtc),
              HasSubstr("fast.atc.csv:2: field 5 (speed): 1400 is above 1000 m/s; speeds must be "
                        "in m/s"));
  EXPECT_THAT(errorIn("fast0.atc.csv", "1,1,0,0,1e300,0\n", DataFormat::kAtc),
              HasSubstr("fast0.atc.csv:1: field 5 (speed): 1e+300 is above 1000 m/s"));
  EXPECT_THAT(errorIn("turn.atc.csv", "1,1,0,0,1,0\n2,1,1,0,1,1e300\n", DataFormat::kAtc),
              HasSubstr("turn.atc.csv:2: field 6 (heading): 1e+300 is beyond ±1e4 rad"));
  EXPECT_THAT(errorIn("turn0.atc.csv", "1,1,0,0,0,-2e4\n", DataFormat::kAtc),
              HasSubstr("turn0.atc.csv:1: field 6 (heading): -20000 is beyond ±1e4 rad"));
  EXPECT_THAT(
      errorIn("fast.csv", "t,person_id,x,y,speed,heading\n0,1,0,0,2000,1\n", DataFormat::kCsv),
      HasSubstr("fast.csv:2: field 5 (speed): 2000 is above 1000 m/s"));
  EXPECT_THAT(
      errorIn("turn.csv", "t,person_id,heading,x,y,speed\n0,1,1e5,0,0,1\n", DataFormat::kCsv),
      HasSubstr("turn.csv:2: field 3 (heading): 1e+05 is beyond ±1e4 rad"));
  EXPECT_EQ(errorIn("edge_v.atc.csv", "1,1,0,0,1000,-10000\n2,1,1,0,0,359.5\n", DataFormat::kAtc),
            "no error");
}

TEST(SganReader, FiniteDifferenceVelocities) {
  const auto d = load("sgan_small.txt", DataFormat::kSgan);
  // Ped 3 has a single point: dropped. Rows come in file order.
  ASSERT_EQ(d.samples.size(), 6u);
  // Ped 1: 1 m per 10 frames = 0.4 s → 2.5 m/s along +x, one-sided at the ends, central inside.
  for (std::size_t i : {0u, 2u, 4u}) {
    EXPECT_EQ(d.samples[i].person_id, 1);
    EXPECT_NEAR(d.samples[i].speed_mps, 2.5, 1e-12);
    EXPECT_NEAR(d.samples[i].heading_rad, 0.0, 1e-12);
  }
  EXPECT_NEAR(d.samples[0].t_s, 0.0, 1e-12);
  EXPECT_NEAR(d.samples[2].t_s, 0.4, 1e-12);
  // Ped 2: (5,5) → (5,6) → (4,6). Start: +y at 2.5 m/s; middle (central): (−1, 1)/0.8 s;
  // end: −x at 2.5 m/s.
  EXPECT_NEAR(d.samples[1].speed_mps, 2.5, 1e-12);
  EXPECT_NEAR(d.samples[1].heading_rad, kPi / 2, 1e-12);
  EXPECT_NEAR(d.samples[3].speed_mps, std::sqrt(2.0) / 0.8, 1e-12);
  EXPECT_NEAR(d.samples[3].heading_rad, 3 * kPi / 4, 1e-12);
  EXPECT_NEAR(d.samples[5].heading_rad, kPi, 1e-12);
  EXPECT_EQ(d.trajectories.size(), 2u);
}

TEST(SganReader, StepIsConfigurable) {
  DataOptions o;
  o.format = DataFormat::kSgan;
  o.sgan_step_s = 10.0 / 15.0;  // ETH's true step
  const auto d = loadDataset({data("sgan_small.txt")}, o);
  EXPECT_NEAR(d.samples[0].speed_mps, 1.5, 1e-12);
  EXPECT_THAT(errorOf("sgan_wrong_columns.txt", DataFormat::kSgan), HasSubstr(":1: expected 4"));
}

TEST(GenericCsv, PositionsOnlyAndVelocities) {
  const auto p = load("generic_positions.csv", DataFormat::kCsv);
  ASSERT_EQ(p.samples.size(), 3u);
  EXPECT_NEAR(p.samples[1].speed_mps, 2.0, 1e-12);
  EXPECT_NEAR(p.samples[1].heading_rad, 3 * kPi / 2, 1e-12);
  const auto v = load("generic_velocities.csv", DataFormat::kCsv);
  EXPECT_NEAR(v.samples[0].heading_rad, 3 * kPi / 2, 1e-12);
  EXPECT_THAT(errorOf("generic_missing_column.csv", DataFormat::kCsv),
              HasSubstr("lacks required column 'y'"));
}

TEST(Readers, MarkTrajectoriesWhoseVelocitiesComeFromPositions) {
  // Differentiated by the reader (a window's last velocity then uses the next position): sgan and
  // csv without speed columns. Read from the file: ATC's tracker columns and csv with velocities.
  auto flags = [](const Dataset& d) {
    std::vector<bool> f;
    for (const auto& t : d.trajectories) f.push_back(t.velocities_from_positions);
    return f;
  };
  using ::testing::Each;
  using ::testing::IsEmpty;
  using ::testing::Not;
  const auto sgan = load("sgan_small.txt", DataFormat::kSgan);
  EXPECT_THAT(flags(sgan), Not(IsEmpty()));
  EXPECT_THAT(flags(sgan), Each(true));
  EXPECT_THAT(flags(load("generic_positions.csv", DataFormat::kCsv)), Each(true));
  EXPECT_THAT(flags(load("generic_velocities.csv", DataFormat::kCsv)), Each(false));
  const auto atc = load("atc_small.csv");
  EXPECT_THAT(flags(atc), Not(IsEmpty()));
  EXPECT_THAT(flags(atc), Each(false));
}

TEST(Readers, SganTrajectoriesKnowTheirFile) {
  DataOptions o;
  o.format = DataFormat::kSgan;
  const auto two = loadDataset({data("sgan_small.txt"), data("sgan_small.txt")}, o);
  ASSERT_EQ(two.trajectories.size(), 4u);  // per file: the same ids twice
  EXPECT_EQ(two.trajectories[0].source, 0u);
  EXPECT_EQ(two.trajectories[1].source, 0u);
  EXPECT_EQ(two.trajectories[2].source, 1u);
  EXPECT_EQ(two.trajectories[3].source, 1u);
  for (const auto& t : load("atc_small.csv").trajectories) EXPECT_EQ(t.source, 0u);
}

TEST(Readers, APersonsPointsFarApartInTimeAreTwoTrajectories) {
  // Person 7 walks for 3 s, and again a day later (an id reused): two trajectories, velocities
  // one-sided at each part's ends, never differentiated or interpolated across the gap. A gap of
  // exactly kTrajectoryGapS is a dropout inside one trajectory (the recording's 10 median steps,
  // 10 s here, are less).
  const std::string f = ::testing::TempDir() + "lhmp_reader_gaps.csv";
  std::ofstream(f) << "t,person_id,x,y\n0,7,0,0\n1,7,1,0\n2,7,2,0\n"
                   << "86400,7,50,50\n86401,7,50,52\n"
                   << "0,8,0,0\n"
                   << kTrajectoryGapS << ",8,3,0\n";
  DataOptions o;
  o.format = DataFormat::kCsv;
  const Dataset d = loadDataset({f}, o);
  ASSERT_EQ(d.trajectories.size(), 3u);
  EXPECT_EQ(d.trajectory_gaps, 1u);
  EXPECT_EQ(d.trajectories[0].person_id, 7);
  EXPECT_EQ(d.trajectories[1].person_id, 7);  // the part after the gap, where the whole was
  EXPECT_EQ(d.trajectories[2].person_id, 8);
  ASSERT_EQ(d.trajectories[0].points.size(), 3u);
  ASSERT_EQ(d.trajectories[1].points.size(), 2u);
  EXPECT_EQ(d.trajectories[1].points[0].t_s, 86400.0);
  EXPECT_EQ(d.trajectories[2].points.size(), 2u);
  ASSERT_EQ(d.samples.size(), 7u);
  // The last point before the gap: (2 − 1) / 1 s along +x, not (50 − 2, 50) / 86398 s.
  EXPECT_NEAR(d.samples[2].speed_mps, 1.0, 1e-12);
  EXPECT_NEAR(d.samples[2].heading_rad, 0.0, 1e-12);
  // The first after it: (0, 2) / 1 s, along +y.
  EXPECT_NEAR(d.samples[3].speed_mps, 2.0, 1e-12);
  EXPECT_NEAR(d.samples[3].heading_rad, kPi / 2, 1e-12);
  // Person 8's points, exactly the gap apart: one trajectory, 3 m / 30 s.
  EXPECT_NEAR(d.samples[6].speed_mps, 3.0 / kTrajectoryGapS, 1e-12);
  EXPECT_EQ(d.trajectory_gap_s, kTrajectoryGapS);

  // A recording sampled once a minute: its steps are not gaps (the limit is 10 median steps),
  // but an id reused a day later still is.
  const std::string slow = ::testing::TempDir() + "lhmp_reader_slow.csv";
  std::ofstream(slow) << "t,person_id,x,y\n0,3,0,0\n60,3,60,0\n120,3,120,0\n180,3,180,0\n"
                      << "86400,3,0,0\n86460,3,0,60\n";
  const Dataset m = loadDataset({slow}, o);
  EXPECT_EQ(m.trajectory_gap_s, 10 * 60.0);
  ASSERT_EQ(m.trajectories.size(), 2u);
  EXPECT_EQ(m.trajectories[0].points.size(), 4u);
  EXPECT_EQ(m.trajectory_gaps, 1u);
  ASSERT_EQ(m.samples.size(), 6u);
  EXPECT_NEAR(m.samples[1].speed_mps, 1.0, 1e-12);  // central: 120 m / 120 s
  EXPECT_NEAR(m.samples[3].speed_mps, 1.0, 1e-12);  // one-sided before the day's gap
}

TEST(PersonSelection, TestKeepsIdsDivisibleByTheModulus) {
  DataOptions o;
  o.format = DataFormat::kSgan;
  o.persons = PersonSelection::kTest;
  o.person_modulus = 2;
  const auto test = loadDataset({data("sgan_small.txt")}, o);
  for (const auto& s : test.samples) EXPECT_EQ(s.person_id % 2, 0);
  EXPECT_EQ(test.samples.size(), 3u);
  EXPECT_EQ(test.excluded_by_persons, 3u);
  o.persons = PersonSelection::kTrain;
  const auto train = loadDataset({data("sgan_small.txt")}, o);
  for (const auto& s : train.samples) EXPECT_NE(s.person_id % 2, 0);
  EXPECT_THROW(parsePersonSelection("half"), InvalidArgument);
}

TEST(Bounds, EdgesIncludedAndExcludedCounted) {
  DataOptions o;
  o.format = DataFormat::kSgan;
  o.bounds = Bounds{0.0, 2.0, 0.0, 0.0};  // ped 1's points lie on this segment, edges included
  const auto d = loadDataset({data("sgan_small.txt")}, o);
  EXPECT_EQ(d.samples.size(), 3u);
  EXPECT_EQ(d.excluded_by_bounds, 3u);
  o.bounds = Bounds{1.0, 0.0, 0.0, 1.0};
  EXPECT_THROW(loadDataset({data("sgan_small.txt")}, o), InvalidArgument);
}

// --bounds used to filter the samples only: a trajectory was kept whole, so cvm-noise, predict
// and train-forecaster with bounds holding no sample gave the unbounded results. A trajectory now
// keeps only its points inside, and one that leaves and comes back is two, never interpolated
// across the stretch outside.
TEST(Bounds, TrajectoriesKeepTheirPointsInsideAndAreCutWhereTheyLeave) {
  const std::string f = ::testing::TempDir() + "lhmp_reader_bounds.csv";
  // x in [-1, 2]: person 1 leaves (t 2, 3) and comes back; 2 is never inside; 3 walks in; 4 walks
  // on the edge; 5 has a gap of 199 s (a gap cut) and its point after it lies outside.
  std::ofstream(f) << "1,1,0,0,1,0\n2,1,1,0,1,0\n3,1,5,0,1,0\n4,1,6,0,1,0\n5,1,1,0,1,0\n"
                   << "6,1,0,0,1,0\n"
                   << "1,2,10,0,1,0\n2,2,11,0,1,0\n"
                   << "1,3,5,0,1,3\n2,3,2,0,1,3\n3,3,1,0,1,3\n"
                   << "1,4,2,0,1,1.5\n2,4,2,1,1,1.5\n"
                   << "1,5,0,0,1,0\n2,5,1,0,1,0\n201,5,9,0,1,0\n202,5,1,0,1,0\n";
  DataOptions o;
  const Dataset whole = loadDataset({f}, o);
  ASSERT_EQ(whole.trajectories.size(), 6u);  // person 5 in two parts
  EXPECT_EQ(whole.trajectory_gaps, 1u);
  EXPECT_EQ(whole.trajectory_bounds_cuts, 0u);
  o.bounds = Bounds{-1.0, 2.0, -1.0, 1.0};
  const Dataset d = loadDataset({f}, o);
  EXPECT_EQ(d.samples.size(), 11u);
  EXPECT_EQ(d.excluded_by_bounds, 6u);
  EXPECT_EQ(d.trajectory_gaps, 1u);  // the gap rule sees the whole recording
  EXPECT_EQ(d.trajectory_bounds_cuts, 1u);
  std::vector<std::pair<std::int64_t, std::vector<double>>> got;
  std::size_t points = 0;
  for (const auto& tr : d.trajectories) {
    got.emplace_back(tr.person_id, std::vector<double>{});
    for (const auto& p : tr.points) {
      got.back().second.push_back(p.t_s);
      EXPECT_TRUE(o.bounds->contains(p.x_m, p.y_m)) << tr.person_id << " at " << p.t_s;
    }
    points += tr.points.size();
  }
  EXPECT_EQ(points, d.samples.size());
  const std::vector<std::pair<std::int64_t, std::vector<double>>> want = {
      {1, {1, 2}}, {1, {5, 6}}, {3, {2, 3}}, {4, {1, 2}}, {5, {1, 2}}, {5, {202}}};
  EXPECT_EQ(got, want);
  // Bounds that hold no sample leave no trajectory (before: every trajectory, whole).
  o.bounds = Bounds{1000.0, 1001.0, 1000.0, 1001.0};
  const Dataset none = loadDataset({data("atc_small.csv")}, o);
  EXPECT_TRUE(none.samples.empty());
  EXPECT_TRUE(none.trajectories.empty());
  EXPECT_EQ(none.excluded_by_bounds, 40u);
  // Bounds that hold everything change nothing.
  o.bounds = Bounds{-1e9, 1e9, -1e9, 1e9};
  const Dataset all = loadDataset({data("atc_small.csv")}, o);
  const Dataset unbounded = load("atc_small.csv");
  ASSERT_EQ(all.trajectories.size(), unbounded.trajectories.size());
  for (std::size_t i = 0; i < all.trajectories.size(); ++i)
    EXPECT_EQ(all.trajectories[i].points.size(), unbounded.trajectories[i].points.size());
  EXPECT_EQ(all.trajectory_bounds_cuts, 0u);
}

// A person twice at one time (a row duplicated in a file, or the same file given twice) was read
// as two points of one trajectory with the same time; predict and cvm-noise then failed in
// estimateStartState naming no file, line or person. Every reader refuses it, naming both rows.
TEST(Readers, APersonTwiceAtOneTimeIsRefusedNamingBothRowsAndThePerson) {
  const std::string dir = ::testing::TempDir();
  const auto messageOf = [](const std::function<void()>& f) -> std::string {
    try {
      f();
    } catch (const ParseError& e) {
      return e.what();
    }
    return "no error";
  };
  DataOptions o;
  // Within one file, the repeat away from the first row (another person in between).
  const std::string a = dir + "lhmp_repeat_a.csv";
  std::ofstream(a) << "0,1,0,0,1,0\n1,1,1,0,1,0\n2,1,2,0,1,0\n0,2,0,5,1,0\n1,2,1,5,1,0\n"
                   << "1,1,1,0,1,0\n";
  EXPECT_EQ(messageOf([&] { loadDataset({a}, o); }),
            a + ":6: person 1 appears twice at the same time, t = 1 s (also line 2)");
  // The same file twice, whichever way it is read.
  const std::string small = data("atc_small.csv");
  const std::string twice = small + ":1: person 19595501 appears twice at the same time, t = " +
                            "1351076400.975 s (also " + small + ":1; the file is given twice)";
  EXPECT_EQ(messageOf([&] { loadDataset({small, small}, o); }), twice);
  o.trajectories = false;
  EXPECT_EQ(messageOf([&] { loadDataset({small, small}, o); }), twice);
  EXPECT_EQ(messageOf([&] {
              forEachSample({small, small}, o, [](const VelocitySample*, std::size_t) {});
            }),
            twice);
  const std::string cache = dir + "lhmp_repeat.lhmpd";
  EXPECT_EQ(messageOf([&] { packRecordings({small, small}, o, cache); }), twice);
  // A cache and its recording; the person selection does not hide the repeat.
  packRecordings({small}, o, cache);
  o.persons = PersonSelection::kTest;
  o.person_modulus = 2;
  EXPECT_EQ(messageOf([&] {
              loadDataset({cache, small}, o);
            }),
            small + ":1: person 19595501 appears twice at the same time, t = 1351076400.975 s " +
                "(also " + cache + ": row 1)");
  // Generic csv, with velocities and without (those are differentiated per file: the repeat is
  // across the files).
  o = DataOptions{};
  o.format = DataFormat::kCsv;
  const std::string b = dir + "lhmp_repeat_b.csv", c = dir + "lhmp_repeat_c.csv";
  std::ofstream(b) << "t,person_id,x,y,speed,heading\n0,3,0,0,1,0\n# note\n1,3,1,0,1,0\n";
  std::ofstream(c) << "t,person_id,x,y,speed,heading\n5,3,5,0,1,0\n1,3,1,0,1,0\n";
  EXPECT_EQ(messageOf([&] {
              loadDataset({b, c}, o);
            }),
            c + ":3: person 3 appears twice at the same time, t = 1 s (also " + b + ":4)");
  std::ofstream(b) << "t,person_id,x,y\n0,3,0,0\n1,3,1,0\n";
  std::ofstream(c) << "t,person_id,x,y\n1,3,1,0\n2,3,2,0\n";
  EXPECT_EQ(messageOf([&] {
              loadDataset({b, c}, o);
            }),
            c + ":2: person 3 appears twice at the same time, t = 1 s (also " + b + ":3)");
  // sgan scenes have ids of their own: the same scene twice is two scenes, as before.
  o.format = DataFormat::kSgan;
  EXPECT_EQ(loadDataset({data("sgan_small.txt"), data("sgan_small.txt")}, o).trajectories.size(),
            4u);
}

// What recordings do and must still read: a person's rows split over two files given in reverse
// time order (ATC's hour files in name order: 10 before 9), rows of a person out of time order
// in one file and a person whose later rows fill a hole between earlier ones.
TEST(Readers, PersonsSplitOverFilesOrOutOfTimeOrderAreNotRepeats) {
  const std::string dir = ::testing::TempDir();
  const std::string early = dir + "lhmp_split_9.csv", late = dir + "lhmp_split_10.csv";
  std::ofstream(early) << "0,1,0,0,1,0\n1,1,1,0,1,0\n0,2,5,5,1,0\n";
  std::ofstream(late) << "2,1,2,0,1,0\n3,1,3,0,1,0\n";
  DataOptions o;
  const Dataset d = loadDataset({late, early}, o);
  ASSERT_EQ(d.trajectories.size(), 2u);
  ASSERT_EQ(d.trajectories[0].points.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(d.trajectories[0].points[i].t_s, double(i));
  const std::string mixed = dir + "lhmp_unsorted.csv";
  std::ofstream(mixed) << "3,1,3,0,1,0\n0,1,0,0,1,0\n0,2,5,5,1,0\n2,1,2,0,1,0\n1,1,1,0,1,0\n"
                       << "10,2,5,6,1,0\n5,2,5,5,1,0\n";
  const Dataset m = loadDataset({mixed}, o);
  ASSERT_EQ(m.trajectories.size(), 2u);
  ASSERT_EQ(m.trajectories[0].points.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(m.trajectories[0].points[i].t_s, double(i));
  EXPECT_EQ(m.samples.size(), 7u);
}

TEST(TimeBlocks, BlockIndexIsTheFloorOfTimeOverBlockLength) {
  EXPECT_EQ(timeBlockIndex(0.0, 60.0), 0);
  EXPECT_EQ(timeBlockIndex(59.999, 60.0), 0);
  EXPECT_EQ(timeBlockIndex(60.0, 60.0), 1);
  EXPECT_EQ(timeBlockIndex(-0.5, 60.0), -1);  // floor, not truncation
  EXPECT_EQ(timeBlockIndex(1351076400.975, 10.0), 135107640);
  // test = blocks divisible by the modulus (negative blocks too), train the others.
  EXPECT_TRUE(selectTimeBlock(0.0, 60.0, 5, BlockSide::kTest));
  EXPECT_TRUE(selectTimeBlock(301.0, 60.0, 5, BlockSide::kTest));   // block 5
  EXPECT_TRUE(selectTimeBlock(61.0, 60.0, 5, BlockSide::kTrain));   // block 1
  EXPECT_TRUE(selectTimeBlock(-241.0, 60.0, 5, BlockSide::kTest));  // block -5
  EXPECT_FALSE(selectTimeBlock(-241.0, 60.0, 5, BlockSide::kTrain));
  EXPECT_TRUE(selectTimeBlock(-61.0, 60.0, 5, BlockSide::kTrain));  // block -2
  EXPECT_EQ(parseBlockSide("test"), BlockSide::kTest);
  EXPECT_THROW(parseBlockSide("both"), InvalidArgument);
}

TEST(TimeBlocks, SidesPartitionTheDataAndIntersectWithPersons) {
  DataOptions o;
  o.time_block_s = 10.0;
  o.block_modulus = 2;
  o.block_side = BlockSide::kTest;
  const auto all = load("atc_small.csv");
  const auto test = loadDataset({data("atc_small.csv")}, o);
  o.block_side = BlockSide::kTrain;
  const auto train = loadDataset({data("atc_small.csv")}, o);
  // Hand count from the file: 10 s blocks; an even block index is test.
  std::size_t expect_test = 0;
  for (const auto& s : all.samples)
    if (static_cast<long long>(std::floor(s.t_s / 10.0)) % 2 == 0) ++expect_test;
  ASSERT_GT(expect_test, 0u);
  ASSERT_LT(expect_test, all.samples.size());
  EXPECT_EQ(test.samples.size(), expect_test);
  EXPECT_EQ(test.samples.size() + train.samples.size(), all.samples.size());
  EXPECT_EQ(test.excluded_by_time_blocks, train.samples.size());
  for (const auto& s : test.samples)
    EXPECT_EQ(static_cast<long long>(std::floor(s.t_s / 10.0)) % 2, 0) << s.t_s;
  // A trajectory that crosses a left-out block is cut there: with every other 10 s block left
  // out, no trajectory of either side spans two blocks. Hand count from the file: one person of
  // the test side is seen in two test blocks, none of the train side in two train blocks.
  for (const auto* side : {&test, &train}) {
    for (const auto& tr : side->trajectories)
      EXPECT_EQ(std::floor(tr.points.front().t_s / 10.0), std::floor(tr.points.back().t_s / 10.0))
          << tr.person_id;
    EXPECT_EQ(side->trajectory_gaps, 0u);
  }
  EXPECT_EQ(test.trajectory_block_cuts, 1u);
  EXPECT_EQ(train.trajectory_block_cuts, 0u);
  // Intersection with the person selection.
  o.persons = PersonSelection::kTest;
  o.person_modulus = 2;
  const auto both = loadDataset({data("atc_small.csv")}, o);
  std::size_t expect_both = 0;
  for (const auto& s : all.samples)
    if (s.person_id % 2 == 0 && static_cast<long long>(std::floor(s.t_s / 10.0)) % 2 != 0)
      ++expect_both;
  EXPECT_EQ(both.samples.size(), expect_both);
  for (const auto& s : both.samples) EXPECT_EQ(s.person_id % 2, 0);
  // Bad values are named.
  o.time_block_s = 0.0;
  EXPECT_THAT(
      [&] {
        try {
          loadDataset({data("atc_small.csv")}, o);
        } catch (const InvalidArgument& e) {
          return std::string(e.what());
        }
        return std::string("no error");
      }(),
      HasSubstr("time_block_s = 0; must be finite and >= 0.001 s"));
  // Blocks of 1e-12 s: floor(t / S) of an epoch time overflowed int64 (undefined; every sample
  // went to the train side).
  o.time_block_s = 1e-12;
  EXPECT_THROW(loadDataset({data("atc_small.csv")}, o), InvalidArgument);
  EXPECT_EQ(timeBlockIndex(1351076400.0, 1e-12), static_cast<std::int64_t>(9.0e18));
  o.time_block_s = 10.0;
  o.block_modulus = 1;
  EXPECT_THROW(loadDataset({data("atc_small.csv")}, o), InvalidArgument);
}

}  // namespace
}  // namespace lhmp::io
