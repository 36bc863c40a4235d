// Example 1: load a published CLiFF-map and ask it how people move at one place.
//
//   build/examples/01_query_a_map data/atc/cliff_map_20121024_full_day.csv
//
// A map of dynamics answers query(x, y, t) with a semi-wrapped Gaussian mixture over velocity
// (speed [m/s], heading [rad]), or with "no information" (std::nullopt) where it has none.

#include <cmath>
#include <iostream>

#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/stef/StefMap.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: " << argv[0] << " MAP_FILE\n";
    return 2;
  }
  try {
    // 1. Load the map. The format (here the 11-column CLiFF-LHMP CSV) is detected from the file.
    //    NeMo models and STeF maps live in their own libraries: registering them lets loadMap
    //    read those files too (the CLI does the same).
    lhmp::nemo::registerMapFormats();
    lhmp::stef::registerMapFormats();
    const auto map = lhmp::io::loadMap(argv[1]);

    // 2. Query a point in the ATC east corridor. A discrete map answers with its nearest location
    //    within 1 m; the time is ignored by a static map.
    const double x = 20.0, y = -10.0, t = 1351065600.0;  // 2012-10-24 17:00 JST
    const auto mixture = map->query(x, y, t);
    if (!mixture) {
      std::cout << "no information at (" << x << ", " << y << ")\n";
      return 0;
    }
    std::cout << "at (" << x << ", " << y << "): " << *mixture << "\n";

    // 3. The heaviest component is the dominant flow direction.
    const auto& c = mixture->components()[mixture->heaviest()];
    std::cout << "dominant flow: " << c.mean(0) << " m/s towards " << c.mean(1) * 180.0 / M_PI
              << " deg (weight " << c.weight << ")\n";

    // 4. How likely is walking 1.2 m/s along +x there? (log-density in (m/s, rad) units)
    std::cout << "log p(1.2 m/s, 0 rad) = " << *map->logLikelihood(x, y, t, {1.2, 0.0}) << "\n";

    // 5. Draw a few velocities with a generator we own (always passed in, never global).
    lhmp::Rng rng(42);
    for (int i = 0; i < 3; ++i) {
      const auto v = map->sample(x, y, t, rng);
      std::cout << "sample " << i << ": " << v->speed_mps << " m/s, " << v->heading_rad << " rad\n";
    }
  } catch (const lhmp::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
