// Fuzz target: model and map files of the other backends — NeMo model files (versioned, with a
// checksum) and lhmp-stef files — then a few queries. The first byte picks the reader.
#include <cmath>
#include <cstdint>

#include "FuzzCommon.hpp"
#include "lhmp/nemo/ModelFile.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/stef/StefMap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  lhmp::fuzz::TempInput in(data + 1, size - 1, ".model");
  lhmp::fuzz::expectOnlyLhmpErrors([&] {
    if (data[0] % 2 == 0) {
      const auto map = lhmp::nemo::loadNemoMap(in.path(), 1);
      const auto ll = map->logLikelihood(0.0, 0.0, 1351065600.0, {1.0, 0.5});
      if (ll && !std::isfinite(*ll)) std::abort();
    } else {
      const auto map = lhmp::stef::readStef(in.path());
      map.logLikelihood(0.0, 0.0, 1351065600.0, {1.0, 0.5});
    }
  });
  return 0;
}
