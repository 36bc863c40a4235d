// Loads a map and scores one sample through the installed package.
#include <iostream>

#include "lhmp/eval/Nll.hpp"
#include "lhmp/io/MapIO.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const auto map = lhmp::io::loadMap(argv[1]);
  const auto ll = map->logLikelihood(-41.094, -2.754, 0.0, {1.1546, 2.8724});
  if (!ll) return 1;
  std::cout << "consumer: log-likelihood " << *ll << "\n";
  return 0;
}
