// The C++ side of bench/python_bench.py: the batch NLL call behind `lhmp eval-nll`
// (eval::scoreSamples) timed on a map and recordings, for comparison with Python's
// Map.log_likelihood on the same data. Prints one JSON object.
//   python_bench_cpp --map FILE --data FILE... [--reps N] [--warmup N] [--threads N]
// Only the scoring call is timed (map and data are loaded first); medians after a warm-up.

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lhmp/eval/Nll.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/stef/StefMap.hpp"

using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  std::string map_path;
  std::vector<std::string> files;
  int reps = 10, warmup = 2, threads = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "python_bench_cpp: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--map") {
      map_path = next();
    } else if (a == "--data") {
      while (i + 1 < argc && std::strncmp(argv[i + 1], "--", 2) != 0) files.push_back(argv[++i]);
    } else if (a == "--reps") {
      reps = std::max(1, std::atoi(next().c_str()));
    } else if (a == "--warmup") {
      warmup = std::max(0, std::atoi(next().c_str()));
    } else if (a == "--threads") {
      threads = std::atoi(next().c_str());
    } else {
      std::cerr << "usage: python_bench_cpp --map FILE --data FILE... [--reps N] [--warmup N] "
                   "[--threads N]\n";
      return 2;
    }
  }
  try {
    lhmp::nemo::registerMapFormats();
    lhmp::stef::registerMapFormats();
    const auto map = lhmp::io::loadMap(map_path);
    const auto samples = lhmp::io::loadDataset(files, {}).samples;
    double checksum = 0.0;
    for (int w = 0; w < warmup; ++w) lhmp::eval::scoreSamples(*map, samples, threads);
    std::vector<double> times;
    for (int r = 0; r < reps; ++r) {
      const auto t0 = Clock::now();
      const auto scores = lhmp::eval::scoreSamples(*map, samples, threads);
      times.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      checksum = 0.0;
      for (const auto& s : scores) checksum += s.nll;
    }
    std::sort(times.begin(), times.end());
    const double med = times[times.size() / 2];
    nlohmann::json j{{"side", "c++ eval::scoreSamples"},
                     {"map", map_path},
                     {"map_type", map->typeName()},
                     {"samples", samples.size()},
                     {"threads", lhmp::resolveThreads(threads)},
                     {"reps", reps},
                     {"warmup", warmup},
                     {"median_s", med},
                     {"min_s", times.front()},
                     {"samples_per_s", samples.size() / med},
                     {"nll_sum", checksum}};
    std::cout << j.dump(2) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "python_bench_cpp: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
