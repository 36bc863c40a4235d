// Core MoD throughput: mixture log-density, discrete-map lookup and NLL scoring of the ATC test
// split with the authors' full-day CLiFF-map (shipped in data/). Google Benchmark; run with
//   build/bench/mod_bench --benchmark_format=json --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
// (medians in the JSON; Google Benchmark warms up by running each case until its timing settles).

#include <benchmark/benchmark.h>

#include <random>

#include "lhmp/eval/Nll.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/MapIO.hpp"

namespace {

const std::string kMap = std::string(LHMP_SOURCE_DIR) + "/data/atc/cliff_map_20121024_full_day.csv";
const std::string kTest = std::string(LHMP_SOURCE_DIR) + "/data/atc/atc-1024-20_test.csv.gz";

void BM_MixtureLogPdf3(benchmark::State& state) {
  std::vector<lhmp::MixtureComponent> cs(3);
  for (int j = 0; j < 3; ++j) {
    cs[j].weight = 1.0 + j;
    cs[j].mean << 1.0 + 0.1 * j, 2.0 * j;
    cs[j].covariance << 0.1, 0.01, 0.01, 0.2;
  }
  const lhmp::Mixture m(cs);
  double th = 0.0, acc = 0.0;
  for (auto _ : state) {
    acc += m.logPdf(1.1, th);
    th += 0.01;
    if (th > 6.28) th = 0.0;
  }
  benchmark::DoNotOptimize(acc);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MixtureLogPdf3);

void BM_DiscreteLookup(benchmark::State& state) {
  const auto map = lhmp::io::loadMap(kMap);
  const auto* d = dynamic_cast<const lhmp::DiscreteMap*>(map.get());
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> ux(-45, 50), uy(-30, 25);
  std::vector<std::pair<double, double>> pts(4096);
  for (auto& p : pts) p = {ux(rng), uy(rng)};
  std::size_t i = 0, found = 0;
  for (auto _ : state) {
    const auto& p = pts[i++ & 4095];
    found += d->nearestLocation(p.first, p.second).has_value();
  }
  benchmark::DoNotOptimize(found);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DiscreteLookup);

void BM_ScoreAtcTestHour(benchmark::State& state) {
  const auto map = lhmp::io::loadMap(kMap);
  const auto data = lhmp::io::loadDataset({kTest}, {});
  for (auto _ : state) {
    const auto s = lhmp::eval::scoreSamples(*map, data.samples, static_cast<int>(state.range(0)));
    benchmark::DoNotOptimize(s.data());
  }
  state.SetItemsProcessed(state.iterations() * data.samples.size());
}
BENCHMARK(BM_ScoreAtcTestHour)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
