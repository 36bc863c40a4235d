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
#include "lhmp/predictor/Predictor.hpp"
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
  for (std::size_t i = 0; i < locs.size(); ++i) {
    if (!map.mixtureAt(i)) continue;
    for (const auto& c : map.mixtureAt(i)->components()) {
      EXPECT_TRUE(c.covariance.allFinite());
    }
  }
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

// The default (published) architecture with randomly initialised parameters.
nemo::NemoModel randomNemoModel(std::uint64_t seed) {
  nemo::NemoModel model;
  const nemo::Network<float> net(model.network);
  model.params.resize(net.numParams());
  std::mt19937_64 rng(seed);
  net.initialise(model.params.data(), rng);
  return model;
}

TEST(BadNumbers, NemoAnswersInsideItsBoundsAtAnyTimeAndNotOutside) {
  const nemo::NemoModel model = randomNemoModel(5);
  const nemo::NemoMap map(model, 1);
  std::mt19937_64 rng(5);
  const auto& nz = model.normalization;
  for (double t : {-1e9, 0.0, 1351065600.0, 1e12}) {
    // Inside and on the edges: finite mixtures at any time (time of day wraps).
    for (const auto& [x, y] : std::vector<std::pair<double, double>>{
             {0.5 * (nz.x_min + nz.x_max), 0.5 * (nz.y_min + nz.y_max)},
             {nz.x_min, nz.y_min},
             {nz.x_max, nz.y_max}}) {
      const auto m = map.query(x, y, t);
      ASSERT_TRUE(m) << x << ", " << y << ", " << t;
      for (const auto& c : m->components()) {
        EXPECT_TRUE(c.mean.allFinite());
        EXPECT_TRUE(c.covariance.allFinite());
      }
      expectFiniteOrNoAnswer(map, x, y, t);
    }
    // Outside (1 cm or 10 km): no information, never a made-up or non-finite answer. The grid's
    // linear extrapolation grew without limit there (a rollout once reached 1e23 m and NaN).
    for (const auto& [x, y] : std::vector<std::pair<double, double>>{
             {nz.x_max + 0.01, 0.0}, {0.0, nz.y_min - 0.01}, {-1e4, 1e4}, {1e23, 2e23}}) {
      EXPECT_FALSE(map.query(x, y, t)) << x << ", " << y;
      EXPECT_FALSE(map.logLikelihood(x, y, t, Velocity{1.0, 0.0}));
      EXPECT_FALSE(map.sample(x, y, t, rng));
    }
  }
  // Batches keep their order with points inside and outside mixed; outside scores the floor.
  const std::vector<QueryPoint> pts = {{0, 0, 0}, {1e4, 0, 0}, {1, 1, 0}, {0, -1e4, 0}};
  const auto batch = map.queryBatch(pts);
  ASSERT_EQ(batch.size(), 4u);
  EXPECT_TRUE(batch[0] && batch[2]);
  EXPECT_FALSE(batch[1] || batch[3]);
  EXPECT_TRUE(batch[2]->isApprox(*map.query(1, 1, 0), 1e-5));  // float32 network: batch vs single
  const auto ll = map.logLikelihoodBatch(pts, std::vector<Velocity>(4, Velocity{1.0, 0.5}));
  EXPECT_DOUBLE_EQ(ll[1], -DensityFloors::kMaxNll);
  EXPECT_NEAR(ll[2], *map.logLikelihood(1, 1, 0, Velocity{1.0, 0.5}), 1e-5);
}

TEST(BadNumbers, SpeedBlendingRolloutsLeavingNemoBoundsStayFinite) {
  // Regression: with speed blending, rollouts that left the bounds sampled the extrapolated grid's
  // ever larger speeds, flew off to 1e23 m and the network returned NaN ("Mixture: needs at least
  // one component"). Now they continue at constant velocity (or stop) outside the bounds.
  const nemo::NemoModel model = randomNemoModel(11);
  const auto map = std::make_shared<nemo::NemoMap>(model, 1);
  const auto& nz = model.normalization;
  for (const auto noinfo :
       {predictor::NoInformation::kConstantVelocity, predictor::NoInformation::kStop}) {
    predictor::PredictorOptions o;
    o.speed_blending = true;
    o.horizon_s = 300.0;
    o.num_rollouts = 8;
    o.no_information = noinfo;
    const predictor::MoDPredictor pred(map, o);
    predictor::StartState st;
    st.x_m = nz.x_max - 1.0;
    st.y_m = 0.5 * (nz.y_min + nz.y_max);
    st.speed_mps = 1.5;
    st.heading_rad = 0.0;  // towards the +x edge
    Rng rng(3);
    const auto p = pred.predict(st, rng);
    for (const auto& r : p.rollouts)
      for (const auto& q : r.points) {
        ASSERT_TRUE(std::isfinite(q.x_m) && std::isfinite(q.y_m));
        ASSERT_LT(std::abs(q.x_m), 1e4);
      }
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
