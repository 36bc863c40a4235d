// Example 2: score a map on held-out recordings by negative log-likelihood (docs/math.md), the way
// `lhmp eval-nll` does, in a few lines of library code.
//
//   build/examples/02_score_a_map MAP TEST_FILE
//   with MAP = data/atc/cliff_map_20121024_full_day.csv
//   and TEST_FILE = data/atc/atc-1024-20_test.csv.gz

#include <iostream>

#include "lhmp/eval/Nll.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/stef/StefMap.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: " << argv[0] << " MAP_FILE ATC_CSV\n";
    return 2;
  }
  try {
    lhmp::nemo::registerMapFormats();  // NeMo models and STeF maps too (as example 01)
    lhmp::stef::registerMapFormats();
    const auto map = lhmp::io::loadMap(argv[1]);

    // 1. Read the recording (6-column ATC CSV, gzip or plain) inside the published ATC bounds.
    lhmp::io::DataOptions options;
    options.bounds = lhmp::Bounds{-60, 80, -40, 20};
    const lhmp::Dataset data = lhmp::io::loadDataset({argv[2]}, options);

    // 2. Score every sample on all cores: −log p(v), 27.631 where the map has no answer.
    const auto scores = lhmp::eval::scoreSamples(*map, data.samples, /*threads=*/0);
    const auto summary = lhmp::eval::summarise(scores);

    std::cout << "n = " << summary.n << ", NLL = " << summary.nll_mean << " ± " << summary.nll_std
              << ", not found = " << summary.not_found
              << ", outside the bounds = " << data.excluded_by_bounds << "\n";
  } catch (const lhmp::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
