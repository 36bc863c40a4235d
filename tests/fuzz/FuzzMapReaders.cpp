// Fuzz target: the map readers (lhmp-discrete, cliff-matlab-csv, cliff-python-csv, cliff-xml),
// then building the lookup and querying it. The first byte picks the format.
#include <cmath>
#include <cstdint>

#include "FuzzCommon.hpp"
#include "lhmp/io/MapIO.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* kFormats[] = {"lhmp-discrete", "cliff-matlab-csv", "cliff-python-csv",
                                   "cliff-xml"};
  const std::string format = kFormats[data[0] % 4];
  lhmp::fuzz::TempInput in(data + 1, size - 1, ".map");
  lhmp::fuzz::expectOnlyLhmpErrors([&] {
    const auto locs = lhmp::io::readDiscreteLocations(in.path(), format);
    const lhmp::DiscreteMap map(locs);
    for (std::size_t i = 0; i < std::min<std::size_t>(locs.size(), 8); ++i) {
      const auto ll = map.logLikelihood(locs[i].x_m, locs[i].y_m, 0.0, {1.0, 0.5});
      if (ll && !(std::isfinite(*ll) && *ll >= -27.64)) std::abort();  // floored, finite
    }
  });
  return 0;
}
