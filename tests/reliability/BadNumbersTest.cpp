// Bad numbers (issue #8): degenerate inputs get a defined, documented answer — never NaN, a crash
// or a hang.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "lhmp/cliff/CliffMap.hpp"
#include "lhmp/eval/Nll.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/nemo/Network.hpp"
#include "lhmp/stef/StefMap.hpp"

namespace lhmp {
namespace {

// n samples at exactly (3, 4): identical velocities, or speeds N(1.2, 0.1²) and headings
// N(0.5, 0.2²) (seed 9).
std::vector<VelocitySample> samplesAtOnePoint(std::size_t n, bool same_velocity) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> sp(1.2, 0.1), hd(0.5, 0.2);
  std::vector<VelocitySample> s;
  for (std::size_t i = 0; i < n; ++i) {
    const double speed = same_velocity ? 1.2 : sp(rng);
    const double heading = same_velocity ? 0.5 : wrapTo2Pi(hd(rng));
    s.push_back({1000.0 + i, static_cast<std::int64_t>(i), 3.0, 4.0, speed, heading});
  }
  return s;
}

void expectFiniteOrNoAnswer(const MapOfDynamics& map, double x, double y, double t) {
  const auto ll = map.logLikelihood(x, y, t, {1.2, 0.5});
  if (ll) {
    EXPECT_TRUE(std::isfinite(*ll));
    EXPECT_GE(*ll, -DensityFloors::kMaxNll);
  }
}

TEST(BadNumbers, ZeroVarianceCellGivesNoComponentOrAValidOne) {
  // 50 identical velocities at one point: zero variance. The fit must not produce NaN or a
  // non-positive-definite component; dropping the location is the documented answer.
  const auto locs = cliff::buildCliffMap(samplesAtOnePoint(50, true), {}, 1);
  const DiscreteMap map(locs);
  for (std::size_t i = 0; i < locs.size(); ++i)
    if (map.mixtureAt(i))
      for (const auto& c : map.mixtureAt(i)->components()) EXPECT_TRUE(c.covariance.allFinite());
  expectFiniteOrNoAnswer(map, 3.0, 4.0, 0.0);
}

TEST(BadNumbers, AllSamplesAtOnePointWithSpreadVelocities) {
  const auto locs = cliff::buildCliffMap(samplesAtOnePoint(200, false), {}, 1);
  const DiscreteMap map(locs);
  EXPECT_GT(map.validLocationCount(), 0u);
  expectFiniteOrNoAnswer(map, 3.0, 4.0, 0.0);
  stef::StefOptions so;
  const auto stef = stef::buildStefMap(samplesAtOnePoint(200, false), so, 1);
  expectFiniteOrNoAnswer(stef, 3.0, 4.0, 1500.0);
  expectFiniteOrNoAnswer(stef, 3.0, 4.0, 1e9);  // far outside the recorded time
}

TEST(BadNumbers, MapWithNoLocationsAnswersNothingAndScoresTheCap) {
  const DiscreteMap empty({});
  EXPECT_FALSE(empty.query(0, 0, 0));
  const auto scores = eval::scoreSamples(empty, samplesAtOnePoint(3, true), 1);
  for (const auto& s : scores) {
    EXPECT_FALSE(s.found);
    EXPECT_EQ(s.nll, DensityFloors::kMaxNll);
  }
}

TEST(BadNumbers, NemoFarOutsideTheBoundsAndTheTrainingTimesStaysFinite) {
  nemo::NemoModel model;
  const nemo::Network<float> net(model.network);
  model.params.resize(net.numParams());
  std::mt19937_64 rng(5);
  net.initialise(model.params.data(), rng);
  const nemo::NemoMap map(model, 1);
  for (double x : {-1e4, 0.0, 1e4})
    for (double t : {-1e9, 0.0, 1351065600.0, 1e12}) {
      const auto m = map.query(x, -x, t);
      ASSERT_TRUE(m);
      for (const auto& c : m->components()) {
        EXPECT_TRUE(c.mean.allFinite());
        EXPECT_TRUE(c.covariance.allFinite());
      }
      expectFiniteOrNoAnswer(map, x, -x, t);
    }
}

TEST(BadNumbers, HeadingOfExactlyTwoPiIsReadAsZero) {
  const std::string f = ::testing::TempDir() + "/two_pi.csv";
  std::ofstream(f) << "0,1,0,0,1.0,6.283185307179586\n";
  const auto d = io::loadDataset({f}, {});
  ASSERT_EQ(d.samples.size(), 1u);
  EXPECT_EQ(d.samples[0].heading_rad, 0.0);
}

}  // namespace
}  // namespace lhmp
