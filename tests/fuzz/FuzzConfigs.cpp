// Fuzz target: every YAML config reader (NeMo, CLiFF/online CLiFF, STeF, predictor, planner,
// planner pairs, map_server occupancy YAML). The first byte picks the reader.
#include <cstdint>

#include "FuzzCommon.hpp"
#include "lhmp/cliff/CliffConfig.hpp"
#include "lhmp/nemo/NemoYaml.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/planner/Planner.hpp"
#include "lhmp/predictor/PredictorConfig.hpp"
#include "lhmp/stef/StefConfig.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  lhmp::fuzz::TempInput in(data + 1, size - 1, ".yaml");
  const std::string& p = in.path();
  lhmp::fuzz::expectOnlyLhmpErrors([&] {
    switch (data[0] % 7) {
      case 0:
        lhmp::nemo::loadNemoConfig(p);
        break;
      case 1:
        lhmp::cliff::loadCliffBuildConfig(p);
        break;
      case 2:
        lhmp::stef::loadStefConfig(p);
        break;
      case 3:
        lhmp::predictor::loadPredictConfig(p);
        break;
      case 4:
        lhmp::planner::loadPlannerOptions(p);
        break;
      case 5:
        lhmp::planner::loadPlanPairs(p);
        break;
      default:
        lhmp::occupancy::loadMapServerYaml(p);
        break;
    }
  });
  return 0;
}
