// Loads a map and scores one sample through the installed package.
#include <iostream>
#include <vector>

#include "lhmp/eval/Nll.hpp"
#include "lhmp/io/MapIO.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const auto map = lhmp::io::loadMap(argv[1]);
  const auto ll = map->logLikelihood(-41.094, -2.754, 0.0, {1.1546, 2.8724});
  if (!ll) return 1;
  // Mixtures cross the library boundary by value (built there, copied and destroyed here).
  const auto m = map->query(-41.094, -2.754, 0.0);
  if (!m) return 1;
  std::vector<lhmp::Mixture> copies(100, *m);
  lhmp::Rng rng(1);
  double sum = 0.0;
  for (const auto& c : copies) sum += c.sample(rng).speed_mps + c.logPdf(1.0, 2.0);
  std::cout << "consumer: log-likelihood " << *ll << ", " << *m << ", checksum " << sum << "\n";
  return 0;
}
