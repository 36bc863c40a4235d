// Real-data conformance of the authors_python preset (docs/classical.md): the Online CLiFF
// sequence built from the ATC train files of 09:00–11:00 is compared with the authors' shipped
// hourly online maps (online_cliff_20121024_hourly, built by their online-mod code from the same
// files): mean NLL on each hour's test samples within 0.005, and the number of components per
// location (matched by coordinates) within 5 %. Skips when the data location lacks the files.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "lhmp/cliff/CliffConfig.hpp"
#include "lhmp/eval/Nll.hpp"
#include "lhmp/io/DataDir.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/DiscreteMap.hpp"

namespace lhmp::cliff {
namespace {

namespace fs = std::filesystem;

// Components per location with a usable mixture, keyed by the location's coordinates (the grid is
// integral, so rounding to millimetres matches both maps' keys).
std::map<std::pair<long long, long long>, std::size_t> componentsByLocation(
    const std::vector<MapLocation>& locs) {
  std::map<std::pair<long long, long long>, std::size_t> out;
  for (const auto& l : locs) {
    const auto m = usableMixture(l.components);
    if (!m) continue;
    out[{std::llround(l.x_m * 1000.0), std::llround(l.y_m * 1000.0)}] = m->size();
  }
  return out;
}

TEST(AuthorsConformance, OnlineSequenceOfHours9To11MatchesTheShippedMaps) {
  const std::string atc = io::dataDir() + "/atc";
  const std::string traj = atc + "/trajectories_20121024_1hz";
  const std::string mods = atc + "/mods/online_cliff_20121024_hourly";
  std::vector<std::string> train, test, theirs;
  for (int h = 9; h <= 11; ++h) {
    train.push_back(traj + "/atc-1024-" + std::to_string(h) + "_train.csv.gz");
    test.push_back(traj + "/atc-1024-" + std::to_string(h) + "_test.csv.gz");
    theirs.push_back(mods + "/atc_1024_" + std::to_string(h) + "_" + std::to_string(h + 1) +
                     ".csv");
  }
  for (const auto* list : {&train, &test, &theirs})
    for (const auto& f : *list)
      if (!fs::exists(f)) GTEST_SKIP() << f << " is not at the data location";

  const auto config =
      loadCliffBuildConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/online_cliff_authors.yaml");
  ASSERT_EQ(config.preset, "authors_python");
  const Dataset data = io::loadDataset(train, {});
  const auto seq = buildOnlineCliffSequence(data.samples, config.online, *config.sequence, 0);
  ASSERT_EQ(seq.size(), 3u);
  io::DataOptions scored;
  scored.bounds = Bounds{-60.0, 80.0, -40.0, 20.0};  // as experiments/classical_atc.py
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE("hour " + std::to_string(9 + k));
    EXPECT_EQ(seq[k].start, 9.0 + k);
    const auto their_locs = io::readCliffPythonCsv(theirs[k]);
    const Dataset samples = io::loadDataset({test[k]}, scored);
    const double nll_ours =
        eval::summarise(eval::scoreSamples(DiscreteMap(seq[k].locations), samples.samples))
            .nll_mean;
    const double nll_theirs =
        eval::summarise(eval::scoreSamples(DiscreteMap(their_locs), samples.samples)).nll_mean;
    EXPECT_NEAR(nll_ours, nll_theirs, 0.005);

    const auto ours = componentsByLocation(seq[k].locations);
    const auto them = componentsByLocation(their_locs);
    std::size_t matched = 0, same = 0, comp_ours = 0, comp_them = 0, abs_diff = 0;
    for (const auto& [key, n] : them) {
      const auto it = ours.find(key);
      if (it == ours.end()) continue;
      ++matched;
      comp_them += n;
      comp_ours += it->second;
      abs_diff += it->second > n ? it->second - n : n - it->second;
      if (it->second == n) ++same;
    }
    std::cout << "hour " << 9 + k << ": NLL ours " << nll_ours << " theirs " << nll_theirs << " (n "
              << samples.samples.size() << "); locations ours " << ours.size() << " theirs "
              << them.size() << " matched " << matched << " same count " << same
              << "; components on matched ours " << comp_ours << " theirs " << comp_them
              << " sum |diff| " << abs_diff << "\n";
    // Most of their locations are ours too, and the component counts agree within 5 %.
    EXPECT_GE(static_cast<double>(matched), 0.95 * static_cast<double>(them.size()));
    EXPECT_LE(std::abs(static_cast<double>(comp_ours) - static_cast<double>(comp_them)),
              0.05 * static_cast<double>(comp_them));
  }
}

}  // namespace
}  // namespace lhmp::cliff
