// The map-of-dynamics conformance suite (tests/support/ModConformance.hpp) on every backend: a
// batch CLiFF-map, a published CLiFF-map file, the online CLiFF-map sequence, a manifest of maps in
// three formats, STeF and a small trained NeMo model. All maps are built here from one small
// synthetic world (fixed seed), in well under a second each.

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "lhmp/cliff/CliffMap.hpp"
#include "lhmp/io/Manifest.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/DiscreteMap.hpp"
#include "lhmp/mod/MapSequence.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/nemo/Trainer.hpp"
#include "lhmp/stef/StefMap.hpp"
#include "support/ModConformance.hpp"

namespace lhmp::test {
namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kWorldSeed = 1907;  // the synthetic world's samples
constexpr int kHours = 3;                   // samples at t ∈ [0, 3 h)
constexpr int kSamplesPerHour = 1200;
constexpr double kWorldW_m = 8.0, kWorldH_m = 4.0;
constexpr double kRadius_m = 1.0;  // lookup radius of every discrete map and of STeF

// A two-way corridor over [0, 8] × [0, 4] m for kHours hours: below y = 2 people walk at
// N(1.2, 0.15²) m/s with heading N(0.3 + 0.4·hour, 0.2²), above it at N(0.8, 0.1²) m/s with heading
// N(π + 0.3, 0.2²); five samples per person.
std::vector<VelocitySample> corridor() {
  std::mt19937_64 rng(kWorldSeed);
  std::uniform_real_distribution<double> ux(0.0, kWorldW_m), uy(0.0, kWorldH_m), ut(0.0, 3600.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<VelocitySample> s;
  for (int hour = 0; hour < kHours; ++hour) {
    for (int i = 0; i < kSamplesPerHour; ++i) {
      VelocitySample v;
      v.t_s = 3600.0 * hour + ut(rng);
      v.person_id = (hour * kSamplesPerHour + i) / 5;
      v.x_m = ux(rng);
      v.y_m = uy(rng);
      const bool low = v.y_m < 0.5 * kWorldH_m;
      v.speed_mps = std::max(0.0, low ? 1.2 + 0.15 * noise(rng) : 0.8 + 0.1 * noise(rng));
      v.heading_rad = wrapTo2Pi((low ? 0.3 + 0.4 * hour : kPi + 0.3) + 0.2 * noise(rng));
      s.push_back(v);
    }
  }
  return s;
}

// Points no map of the world answers: beyond every location's radius and NeMo's bounds.
std::vector<QueryPoint> offWorld() {
  return {{14.0, 2.0, 1800.0}, {4.0, -6.0, 0.0}, {-1e4, 1e4, 5000.0}, {1e9, -3.0, 1e9}};
}

// A point beside every valid location of a discrete map (0.3 m off, inside the radius) at time t.
void besideLocations(const DiscreteMap& map, double t_s, std::vector<QueryPoint>& out) {
  for (std::size_t i = 0; i < map.locations().size(); i += 3)
    if (map.mixtureAt(i))
      out.push_back({map.locations()[i].x_m + 0.3, map.locations()[i].y_m, t_s});
}

std::vector<MapLocation> hourOf(const std::vector<VelocitySample>& samples, int hour) {
  std::vector<std::size_t> subset;
  for (std::size_t i = 0; i < samples.size(); ++i)
    if (samples[i].t_s >= 3600.0 * hour && samples[i].t_s < 3600.0 * (hour + 1))
      subset.push_back(i);
  return cliff::buildCliffMap(samples, {}, 1, &subset);
}

ModInstance sequenceInstance(std::shared_ptr<const MapSequence> seq,
                             const std::vector<double>& entry_times_s) {
  ModInstance m;
  for (std::size_t k = 0; k < seq->entries().size(); ++k) {
    const auto& d = dynamic_cast<const DiscreteMap&>(*seq->entries()[k].map);
    besideLocations(d, entry_times_s[k], m.on_map);
  }
  m.off_map = offWorld();
  m.map = std::move(seq);
  return m;
}

// --- the backends -----------------------------------------------------------------------------

ModFactory discreteCliff() {
  return {"DiscreteCliff", {true, true, true}, [] {
            auto locs = cliff::buildCliffMap(corridor(), {}, 1);
            auto map = std::make_shared<DiscreteMap>(locs, DiscreteMapOptions{kRadius_m});
            ModInstance m;
            for (const double t : {0.0, 5000.0, 1e9}) besideLocations(*map, t, m.on_map);
            m.off_map = offWorld();
            m.save = [locs](const fs::path& dir) {
              const auto p = (dir / "map.lhmp").string();
              io::writeLhmpDiscrete(p, locs);
              return p;
            };
            m.load_options.radius_m = kRadius_m;
            m.map = std::move(map);
            return m;
          }};
}

// A published CLiFF-map file as it is read (rows with weight ≤ 0 and locations without a usable
// mixture included), written back with the published Python CSV writer.
ModFactory publishedCliffCsv() {
  return {"PublishedCliffCsv", {true, true, true}, [] {
            auto locs =
                io::readCliffPythonCsv(std::string(LHMP_TEST_DATA_DIR) + "/cliff_python_small.csv");
            auto map = std::make_shared<DiscreteMap>(locs, DiscreteMapOptions{kRadius_m});
            ModInstance m;
            for (std::size_t i = 0; i < map->locations().size(); ++i)
              if (map->mixtureAt(i))
                m.on_map.push_back(
                    {map->locations()[i].x_m - 0.2, map->locations()[i].y_m + 0.1, 100.0 * i});
            m.off_map = {{1e4, 0.0, 0.0}, {0.0, -1e4, 0.0}, {200.0, 200.0, 7.0}, {-1e9, 1e9, 0.0}};
            m.save = [locs](const fs::path& dir) {
              const auto p = (dir / "published.csv").string();
              io::writeCliffPythonCsv(p, locs);
              return p;
            };
            m.load_options.radius_m = kRadius_m;
            m.map = std::move(map);
            return m;
          }};
}

// The online CLiFF-map after each hour (local = UTC + 9: hours 9, 10, 11), as lhmp build writes it.
ModFactory onlineCliffSequence() {
  return {"OnlineCliffSequence", {true, true, true}, [] {
            cliff::SequenceOptions seq;
            seq.time_base = TimeBase::kHourOfDay;
            seq.utc_offset_h = 9.0;
            const auto maps = cliff::buildOnlineCliffSequence(corridor(), {}, seq, 1);
            std::vector<SequenceEntry> entries;
            for (const auto& sm : maps)
              entries.push_back(
                  {sm.start, sm.end,
                   std::make_shared<DiscreteMap>(sm.locations, DiscreteMapOptions{kRadius_m})});
            auto s = std::make_shared<MapSequence>(seq.time_base, seq.utc_offset_h, entries);
            // Half past each hour, and local 15:30 (no interval: the nearest map, 11:00, answers).
            ModInstance m = sequenceInstance(s, {1800.0, 5400.0, 9000.0});
            besideLocations(dynamic_cast<const DiscreteMap&>(*s->entries().back().map), 23400.0,
                            m.on_map);
            m.save = [seq, maps](const fs::path& dir) {
              const auto p = (dir / "online.yaml").string();
              cliff::writeDiscreteSequence(p, seq, maps);
              return p;
            };
            m.load_options.radius_m = kRadius_m;
            return m;
          }};
}

// A manifest of hourly batch CLiFF-maps in three file formats (cliff-xml, cliff-matlab-csv,
// lhmp-discrete), absolute time base, with a gap of one hour between the first two.
ModFactory cliffManifest() {
  return {
      "CliffManifest", {true, true, true}, [] {
        const auto samples = corridor();
        struct Part {
          double start, end;
          std::string file, format;
          std::vector<MapLocation> locs;
        };
        const std::vector<Part> parts = {
            {0.0, 3600.0, "first.xml", "cliff-xml", hourOf(samples, 0)},
            {7200.0, 10800.0, "second.csv", "cliff-matlab-csv", hourOf(samples, 1)},
            {10800.0, 14400.0, "third.lhmp", "lhmp-discrete", hourOf(samples, 2)}};
        std::vector<SequenceEntry> entries;
        for (const auto& p : parts)
          entries.push_back({p.start, p.end,
                             std::make_shared<DiscreteMap>(p.locs, DiscreteMapOptions{kRadius_m})});
        auto s = std::make_shared<MapSequence>(TimeBase::kAbsolute, 0.0, entries);
        // Inside each interval; t = 5000 s lies in the gap (the first map is nearer) and
        // t = 1e6 s after the last interval.
        ModInstance m = sequenceInstance(s, {1000.0, 8000.0, 14000.0});
        besideLocations(dynamic_cast<const DiscreteMap&>(*s->entries().front().map), 5000.0,
                        m.on_map);
        besideLocations(dynamic_cast<const DiscreteMap&>(*s->entries().back().map), 1e6, m.on_map);
        m.save = [parts](const fs::path& dir) {
          io::Manifest manifest;
          manifest.time_base = TimeBase::kAbsolute;
          for (const auto& p : parts) {
            io::writeDiscreteLocations((dir / p.file).string(), p.format, p.locs);
            manifest.maps.push_back({p.start, p.end, p.file, p.format});
          }
          const auto path = (dir / "maps.yaml").string();
          io::writeManifest(path, manifest);
          return path;
        };
        m.load_options.radius_m = kRadius_m;
        return m;
      }};
}

// STeF with 10-minute intervals and periods up to a day, so the three hours give a time-varying
// map. Heading only: no mixtures, no speed density, no intensity.
ModFactory stefMap() {
  return {"Stef", {false, false, false}, [] {
            stef::registerMapFormats();
            stef::StefOptions o;
            o.interval_s = 600.0;
            o.longest_period_s = 86400.0;
            o.radius_m = kRadius_m;
            auto map = std::make_shared<stef::StefMap>(stef::buildStefMap(corridor(), o, 1));
            ModInstance m;
            for (std::size_t i = 0; i < map->cells().size(); i += 2) {
              const auto& c = map->cells()[i];
              m.on_map.push_back({c.x_m + 0.2, c.y_m - 0.1, 450.0 * i});
            }
            m.off_map = offWorld();
            m.save = [map](const fs::path& dir) {
              const auto p = (dir / "map.stef").string();
              stef::writeStef(p, *map);
              return p;
            };
            m.load_options.radius_m = kRadius_m;
            m.map = std::move(map);
            return m;
          }};
}

// A small NeMo model trained for three epochs on the corridor (bounds [−1, 9] × [−1, 5] m); it
// answers inside its bounds only.
ModFactory nemoMap() {
  return {"Nemo", {true, true, false}, [] {
            nemo::registerMapFormats();
            nemo::NemoConfig c;
            c.network.grid_height = 4;
            c.network.grid_width = 6;
            c.network.grid_features = 4;
            c.network.spatial_hidden = 16;
            c.network.spatial_out = 8;
            c.network.siren_hidden = 16;
            c.network.components = 2;
            c.normalization.x_min = -1;
            c.normalization.x_max = 9;
            c.normalization.y_min = -1;
            c.normalization.y_max = 5;
            c.training.epochs = 3;
            c.training.batch_size = 128;
            c.training.learning_rate = 3e-3;
            c.training.threads = 1;
            c.training.seed = 5;
            const nemo::NemoModel model = nemo::train(c, corridor()).model;
            auto map = std::make_shared<nemo::NemoMap>(model, 2);
            ModInstance m;
            std::mt19937_64 rng(kWorldSeed);
            std::uniform_real_distribution<double> ux(-1, 9), uy(-1, 5), ut(0, 86400);
            for (int i = 0; i < 24; ++i) m.on_map.push_back({ux(rng), uy(rng), ut(rng)});
            m.on_map.push_back({-1.0, -1.0, 0.0});  // the bounds' edges answer (NemoMap.hpp)
            m.on_map.push_back({9.0, 5.0, 1e9});
            m.off_map = offWorld();
            m.off_map.push_back({9.01, 2.0, 0.0});  // 1 cm outside the bounds
            m.off_map.push_back({4.0, -1.01, 0.0});
            // float32 network (ε = 1.2e−7): the batched forward pass sums in another order than
            // the single one; ≤ 1e−6 observed here, 1e−5 as in NemoModelTest and BadNumbersTest.
            m.batch_tolerance = 1e-5;
            m.log_likelihood_batch = [map](const std::vector<QueryPoint>& p,
                                           const std::vector<Velocity>& v) {
              return map->logLikelihoodBatch(p, v);
            };
            m.save = [model](const fs::path& dir) {
              const auto p = (dir / "model.nemo").string();
              nemo::saveModel(p, model);
              return p;
            };
            m.map = std::move(map);
            return m;
          }};
}

INSTANTIATE_TEST_SUITE_P(DiscreteCliff, ModConformance, ::testing::Values(discreteCliff()));
INSTANTIATE_TEST_SUITE_P(PublishedCliffCsv, ModConformance, ::testing::Values(publishedCliffCsv()));
INSTANTIATE_TEST_SUITE_P(OnlineCliffSequence, ModConformance,
                         ::testing::Values(onlineCliffSequence()));
INSTANTIATE_TEST_SUITE_P(CliffManifest, ModConformance, ::testing::Values(cliffManifest()));
INSTANTIATE_TEST_SUITE_P(Stef, ModConformance, ::testing::Values(stefMap()));
INSTANTIATE_TEST_SUITE_P(Nemo, ModConformance, ::testing::Values(nemoMap()));

}  // namespace
}  // namespace lhmp::test
