// Concurrency stress (issue #8): one loaded map of each backend — a published CLiFF-map, a
// time-indexed sequence, a STeF-map and a NeMo model — queried from many threads at once while a
// predictor and a planner run on the same maps. Every concurrent answer must equal the answer of a
// single-threaded pass. Meant to run under ThreadSanitizer (-DLHMP_TSAN=ON) as well.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>
#include <thread>

#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/MapSequence.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/nemo/Network.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/planner/Planner.hpp"
#include "lhmp/predictor/Predictor.hpp"
#include "lhmp/stef/StefMap.hpp"

namespace lhmp {
namespace {

const std::string kSrc = LHMP_SOURCE_DIR;
constexpr double kT20 = 1351076400.0;  // 2012-10-24 20:00 JST

struct Query {
  double x, y, t;
  Velocity v;
};

std::vector<Query> randomQueries(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(-42, 50), uy(-28, 24), ut(0, 1800), us(0, 2),
      uh(0, 2 * M_PI);
  std::vector<Query> q(n);
  for (auto& e : q) e = {ux(rng), uy(rng), kT20 + ut(rng), {us(rng), uh(rng)}};
  return q;
}

std::vector<std::shared_ptr<const MapOfDynamics>> loadAllBackends() {
  std::vector<std::shared_ptr<const MapOfDynamics>> maps;
  const auto cliff = io::loadMap(kSrc + "/data/atc/cliff_map_20121024_full_day.csv");
  maps.push_back(cliff);
  maps.push_back(std::make_shared<MapSequence>(
      TimeBase::kHourOfDay, 9.0, std::vector<SequenceEntry>{{19, 20, cliff}, {20, 21, cliff}}));
  const auto data = io::loadDataset({kSrc + "/data/atc/atc-1024-20_train.csv.gz"}, {});
  stef::StefOptions so;
  maps.push_back(std::make_shared<stef::StefMap>(stef::buildStefMap(data.samples, so, 2)));
  nemo::NemoModel model;
  const nemo::Network<float> net(model.network);
  model.params.resize(net.numParams());
  std::mt19937_64 rng(3);
  net.initialise(model.params.data(), rng);
  maps.push_back(std::make_shared<nemo::NemoMap>(model, 2));
  return maps;
}

TEST(ConcurrencyStress, ConcurrentQueriesPredictionAndPlanningAgreeWithSerialAnswers) {
  const auto maps = loadAllBackends();
  const auto queries = randomQueries(3000, 11);
  // Serial reference answers.
  std::vector<std::vector<double>> ref(maps.size(), std::vector<double>(queries.size()));
  for (std::size_t m = 0; m < maps.size(); ++m)
    for (std::size_t i = 0; i < queries.size(); ++i) {
      const auto& q = queries[i];
      const auto ll = maps[m]->logLikelihood(q.x, q.y, q.t, q.v);
      ref[m][i] = ll ? *ll : NAN;
    }
  std::vector<std::vector<QueryPoint>> batches(1, std::vector<QueryPoint>{});
  for (const auto& q : queries) batches[0].push_back({q.x, q.y, q.t});
  const auto ref_batch = maps[3]->queryBatch(batches[0]);

  std::atomic<int> mismatches{0};
  std::atomic<bool> stop{false};
  std::vector<std::thread> workers;
  for (int w = 0; w < 6; ++w) {
    workers.emplace_back([&, w] {
      for (int round = 0; round < 3; ++round)
        for (std::size_t m = 0; m < maps.size(); ++m)
          for (std::size_t i = w; i < queries.size(); i += 3) {
            const auto& q = queries[i];
            const auto ll = maps[m]->logLikelihood(q.x, q.y, q.t, q.v);
            const double got = ll ? *ll : NAN;
            if (!(got == ref[m][i] || (std::isnan(got) && std::isnan(ref[m][i])))) ++mismatches;
          }
    });
  }
  // NeMo batch queries (its own worker pool) from another thread at the same time.
  workers.emplace_back([&] {
    for (int round = 0; round < 3; ++round) {
      const auto b = maps[3]->queryBatch(batches[0]);
      for (std::size_t i = 0; i < b.size(); ++i)
        if (b[i].has_value() != ref_batch[i].has_value() ||
            (b[i] && !b[i]->isApprox(*ref_batch[i], 0.0)))
          ++mismatches;
    }
  });
  // Prediction with every backend, reproducible per seed even while the others run.
  std::vector<std::vector<double>> final_x(maps.size());
  workers.emplace_back([&] {
    predictor::PredictorOptions po;
    po.horizon_s = 20;
    po.no_information = predictor::NoInformation::kConstantVelocity;
    for (std::size_t m = 0; m < maps.size(); ++m) {
      const predictor::MoDPredictor p(maps[m], po);
      for (int s = 0; s < 20; ++s) {
        Rng rng(s);
        const auto pred = p.predict({kT20, -20.0 + s, 2.0, 1.2, 0.1 * s}, rng);
        final_x[m].push_back(pred.rollouts.front().points.back().x_m);
      }
    }
  });
  // One planner (OMPL's seed is process-global, so planning itself is not run concurrently).
  planner::PlanResult plan;
  // Loaded before the threads start: image decoding is not what is stressed here.
  const auto occ = occupancy::OccupancyMap::load(kSrc + "/data/atc/map.yaml");
  workers.emplace_back([&] {
    planner::PlannerOptions o;
    o.iterations = 400;
    const planner::FlowPlanner fp(occ, maps[0], o);
    plan = fp.plan({{-23, 1, 0}, {0, 0, 0}, kT20, std::nullopt, nullptr});
  });
  for (auto& t : workers) t.join();
  EXPECT_EQ(mismatches.load(), 0);
  EXPECT_TRUE(plan.solved) << plan.status;
  // The same predictions serially.
  predictor::PredictorOptions po;
  po.horizon_s = 20;
  po.no_information = predictor::NoInformation::kConstantVelocity;
  for (std::size_t m = 0; m < maps.size(); ++m) {
    const predictor::MoDPredictor p(maps[m], po);
    for (int s = 0; s < 20; ++s) {
      Rng rng(s);
      const auto pred = p.predict({kT20, -20.0 + s, 2.0, 1.2, 0.1 * s}, rng);
      EXPECT_EQ(pred.rollouts.front().points.back().x_m, final_x[m][s]) << "map " << m;
    }
  }
}

}  // namespace
}  // namespace lhmp
