// NeMo model files, the MapOfDynamics backend and configs.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <thread>

#include "NemoFileEdit.hpp"
#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/Coverage.hpp"
#include "lhmp/nemo/Loss.hpp"
#include "lhmp/nemo/NemoMap.hpp"
#include "lhmp/nemo/NemoYaml.hpp"
#include "lhmp/nemo/NetworkParts.hpp"

namespace lhmp::nemo {
namespace {

namespace fs = std::filesystem;

NemoModel smallModel(std::uint64_t seed) {
  NemoModel m;
  m.network.grid_height = 5;
  m.network.grid_width = 6;
  m.network.grid_features = 4;
  m.network.spatial_hidden = 16;
  m.network.spatial_out = 8;
  m.network.siren_hidden = 16;
  m.normalization.x_min = -10;
  m.normalization.x_max = 10;
  m.normalization.y_min = -5;
  m.normalization.y_max = 5;
  const Network<float> net(m.network);
  m.params.resize(net.numParams());
  std::mt19937_64 rng(seed);
  net.initialise(m.params.data(), rng);
  return m;
}

std::string tempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("lhmp_nemo_test_" + name)).string();
}

std::string readBytes(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void writeBytes(const std::string& p, const std::string& s) {
  std::ofstream(p, std::ios::binary) << s;
}

void expectParseError(const std::string& path, const std::string& needle) {
  try {
    loadModel(path);
    FAIL() << "expected a ParseError containing '" << needle << "'";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(NemoModelFile, RoundTripKeepsEveryNumber) {
  NemoModel m = smallModel(1);
  m.normalization.time_mode = TimeMode::kLinear;
  m.normalization.t_min = 10;
  m.normalization.t_max = 500;
  m.info_json = R"({"note":"test"})";
  const std::string p = tempPath("roundtrip.nemo");
  saveModel(p, m);
  const NemoModel r = loadModel(p);
  EXPECT_EQ(r.params, m.params);
  EXPECT_EQ(r.network.grid_width, 6);
  EXPECT_EQ(r.normalization.time_mode, TimeMode::kLinear);
  EXPECT_EQ(r.normalization.t_max, 500);
  EXPECT_EQ(r.info_json, m.info_json);
  fs::remove(p);
}

// Version 2 stores the full training config; version-1 files (written by the build before it,
// tests/data/nemo_v1_tiny.nemo: grid 2 × 2 × 2, J = 1, trained 1 epoch on atc_small.csv) still
// load.
TEST(NemoModelFile, Version2StoresTheTrainingConfigAndVersion1StillLoads) {
  const std::string v1 = std::string(LHMP_TEST_DATA_DIR) + "/nemo_v1_tiny.nemo";
  const NemoFile f1 = readNemoFile(v1);
  EXPECT_EQ(f1.version, 1u);
  EXPECT_TRUE(f1.training_config_yaml.empty());
  const NemoModel m1 = loadModel(v1);
  EXPECT_EQ(m1.network.grid_width, 2);
  EXPECT_EQ(m1.network.components, 1);
  EXPECT_EQ(m1.params.size(), ParamLayout(m1.network).total);
  EXPECT_TRUE(m1.training_config_yaml.empty());
  // Saved again it is a version-2 file with the same parameters.
  const std::string p = tempPath("v2.nemo");
  NemoModel m2 = m1;
  NemoConfig c;
  c.network = m1.network;
  c.training.epochs = 7;
  c.training.weight_decay = 0.25;
  m2.training_config_yaml = toYaml(c);
  saveModel(p, m2);
  EXPECT_EQ(readNemoFile(p).version, kNemoFormatVersion);
  const NemoModel r = loadModel(p);
  EXPECT_EQ(r.params, m1.params);
  ASSERT_EQ(r.training_config_yaml, m2.training_config_yaml);
  // The stored text is a config file lhmp train reads back to the same config.
  const std::string y = tempPath("v2.yaml");
  { std::ofstream(y) << r.training_config_yaml; }
  const NemoConfig back = loadNemoConfig(y);
  EXPECT_EQ(back.training.epochs, 7);
  EXPECT_EQ(back.training.weight_decay, 0.25);
  EXPECT_EQ(toYaml(back), m2.training_config_yaml);
  fs::remove(p);
  fs::remove(y);
}

TEST(NemoModelFile, TruncatedCorruptedAndWrongVersionFailClearly) {
  const NemoModel m = smallModel(2);
  const std::string p = tempPath("bad.nemo");
  saveModel(p, m);
  const std::string good = readBytes(p);

  writeBytes(p, good.substr(0, good.size() - 100));
  expectParseError(p, "truncated");
  writeBytes(p, good.substr(0, 20));
  expectParseError(p, "truncated");

  std::string bad = good;
  bad[good.size() / 2] ^= 0x40;  // a payload byte
  writeBytes(p, bad);
  expectParseError(p, "checksum");

  bad = good;
  bad[8] = 7;  // format version 7
  writeBytes(p, bad);
  expectParseError(p, "version 7; this build reads versions 1 to 4");

  bad = good;
  bad[0] = 'X';
  writeBytes(p, bad);
  expectParseError(p, "not a NeMo model file");

  writeBytes(p, good + "extra");
  expectParseError(p, "trailing");
  fs::remove(p);
  EXPECT_THROW(loadModel(p), IoError);
}

// Edited headers (the checksum recomputed): each refused naming the file and the field, before
// any array is allocated (before: std::bad_alloc, "cannot create std::vector larger than
// max_size()", 4 GB for a 12 KB file, nlohmann's text, or a model that quietly answered nothing).
TEST(NemoModelFile, EditedHeaderFieldsAreRefusedNamingTheField) {
  NemoModel m = smallModel(3);
  m.coverage = countCoverage(m.network, m.normalization, {});
  const std::string p = tempPath("edited.nemo");
  saveModel(p, m);
  const std::string good = readBytes(p);
  using Json = nlohmann::json;
  const auto expectEdit = [&](const std::function<void(Json&)>& edit, const std::string& needle) {
    writeBytes(p, good);
    testing::editNemoHeader(p, edit);
    expectParseError(p, needle);
  };
  expectEdit([](Json& h) { h["arrays"][0]["count"] = std::uint64_t{1} << 40; },
             "NeMo header field 'arrays[0].count' = 1099511627776; more floats than the");
  expectEdit([](Json& h) { h["arrays"][0]["count"] = -1; },
             "'arrays[0].count' = -1; must be an integer ≥ 0");
  expectEdit([](Json& h) { h["arrays"][0]["count"] = 924.5; },
             "'arrays[0].count' = 924.5; must be an integer ≥ 0");
  expectEdit([](Json& h) { h["arrays"][0]["count"] = 1000000000; }, "more floats than the");
  expectEdit([](Json& h) { h["normalization"]["x_max"] = "80"; },
             "NeMo header field 'normalization.x_max' = \"80\"; must be a finite number");
  expectEdit([](Json& h) { h["network"]["grid_height"] = 5.5; },
             "'network.grid_height' = 5.5; must be an integer");
  expectEdit([](Json& h) { h["network"].erase("components"); },
             "NeMo header has no field 'network.components'");
  expectEdit([](Json& h) { h["arrays"] = 3; }, "'arrays' = 3; must be an array");
  expectEdit([](Json& h) { h["normalization"]["x_max"] = -10 + 1e-13; },
             "each extent must be at least 1 mm");
  expectEdit([](Json& h) { h["network"]["siren_omega_first"] = 1e300; },
             "network.siren_omega_first");
  expectEdit([](Json& h) { h["normalization"]["utc_offset_s"] = 1e300; },
             "normalization.utc_offset_s");
  expectEdit(
      [](Json& h) {
        h["normalization"]["time_mode"] = "linear";
        h["normalization"]["t_min"] = -1e308;
        h["normalization"]["t_max"] = 1e308;
      },
      "linear time needs finite t_min < t_max, at least 1 ms apart");
  expectEdit(
      [](Json& h) {
        Json extra = h["extra"];
        extra["coverage"]["nx"] = (std::int64_t{1} << 33) + extra["coverage"]["nx"].get<int>();
        h["extra"] = extra;
      },
      "'extra.coverage.nx' = 8589934");
  // nx and nt swapped: the same number of counts, another grid (read before 2026-12-25).
  expectEdit(
      [](Json& h) {
        Json extra = h["extra"];
        std::swap(extra["coverage"]["nx"], extra["coverage"]["nt"]);
        h["extra"] = extra;
      },
      "coverage: a grid of nx × ny × nt = 24 × " + std::to_string(m.network.grid_height) + " × " +
          std::to_string(m.network.grid_width) + "; must be the feature grid's " +
          std::to_string(m.network.grid_width) + " × " + std::to_string(m.network.grid_height) +
          " cells × 24 time bin(s)");
  // The unedited file (the helper round trip) still loads.
  writeBytes(p, good);
  testing::editNemoHeader(p, [](Json&) {});
  EXPECT_EQ(loadModel(p).params, m.params);
  fs::remove(p);
}

TEST(NemoMapBackend, QueryDecodesTheHeadAndAgreesWithBatchAndLikelihood) {
  const NemoMap map(smallModel(3), 2);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> ux(-12, 12), uy(-6, 6), ut(0, 86400);
  std::vector<QueryPoint> pts;
  for (int i = 0; i < 3000; ++i) pts.push_back({ux(rng), uy(rng), i % 3 == 0 ? 3600.0 : ut(rng)});
  const auto batch = map.queryBatch(pts);
  std::vector<Velocity> vel;
  for (std::size_t i = 0; i < pts.size(); ++i) vel.push_back({0.3 + 0.001 * i, 0.002 * i});
  const auto ll = map.logLikelihoodBatch(pts, vel);
  int inside = 0, outside = 0;
  for (std::size_t i = 0; i < pts.size(); i += 37) {
    const auto q = map.query(pts[i].x_m, pts[i].y_m, pts[i].t_s);
    if (!map.inBounds(pts[i].x_m, pts[i].y_m)) {  // no information outside the bounds
      ++outside;
      EXPECT_FALSE(q);
      EXPECT_FALSE(batch[i]);
      EXPECT_DOUBLE_EQ(ll[i], -DensityFloors::kMaxNll);
      continue;
    }
    ++inside;
    ASSERT_TRUE(q && batch[i]);
    EXPECT_TRUE(q->isApprox(*batch[i], 1e-6)) << i;
    EXPECT_EQ(q->size(), 3u);
    const auto l = map.logLikelihood(pts[i].x_m, pts[i].y_m, pts[i].t_s, vel[i]);
    ASSERT_TRUE(l);
    EXPECT_NEAR(*l, q->logPdfFloored(vel[i].speed_mps, vel[i].heading_rad), 1e-12);
    EXPECT_NEAR(ll[i], *l, 1e-5) << i;
  }
  EXPECT_GT(inside, 0);
  EXPECT_GT(outside, 0);
}

TEST(NemoMapBackend, ConcurrentConstQueriesAgree) {
  const NemoMap map(smallModel(5), 1);
  std::vector<double> ref(200);
  for (int i = 0; i < 200; ++i)
    ref[i] = *map.logLikelihood(0.05 * i - 5, 0.02 * i - 2, 100.0 * i, {1.0, 1.0});
  std::vector<std::thread> th;
  std::vector<int> bad(4, 0);
  for (int t = 0; t < 4; ++t)
    th.emplace_back([&, t] {
      for (int rep = 0; rep < 5; ++rep)
        for (int i = 0; i < 200; ++i)
          if (*map.logLikelihood(0.05 * i - 5, 0.02 * i - 2, 100.0 * i, {1.0, 1.0}) != ref[i])
            ++bad[t];
    });
  for (auto& x : th) x.join();
  for (int b : bad) EXPECT_EQ(b, 0);
}

TEST(NemoMapBackend, RegisteredAsAMapFormat) {
  registerMapFormats();
  registerMapFormats();  // idempotent
  const std::string p = tempPath("registry.nemo");
  saveModel(p, smallModel(6));
  const auto map = io::loadMap(p);
  EXPECT_EQ(map->typeName(), "nemo");
  EXPECT_TRUE(map->query(1, 2, 3).has_value());
  EXPECT_EQ(io::loadMap(p, "nemo")->typeName(), "nemo");
  fs::remove(p);
}

// Version 4: the static network (time_encoding none) and the unit grid lookup survive the file;
// the map answers alike at every time; a static network with a time-of-day mode is refused.
TEST(NemoModelFile, StaticUnitLookupModelRoundTripsAndAnswersAlikeAtEveryTime) {
  NemoModel m;
  m.network.grid_height = 4;
  m.network.grid_width = 5;
  m.network.grid_features = 3;
  m.network.spatial_hidden = 8;
  m.network.spatial_out = 6;
  m.network.time_encoding = TimeEncoding::kNone;
  m.network.layer_norm = true;
  m.network.grid_index = GridIndex::kUnit;
  m.normalization.time_mode = TimeMode::kStatic;
  const Network<float> net(m.network);
  m.params.resize(net.numParams());
  std::mt19937_64 rng(11);
  net.initialise(m.params.data(), rng);
  const std::string p = tempPath("static_unit.nemo");
  saveModel(p, m);
  EXPECT_EQ(readNemoFile(p).version, 4u);
  EXPECT_NE(readBytes(p).find("\"grid_index\": \"unit\""), std::string::npos);
  const NemoModel r = loadModel(p);
  EXPECT_EQ(r.network.time_encoding, TimeEncoding::kNone);
  EXPECT_EQ(r.network.grid_index, GridIndex::kUnit);
  EXPECT_EQ(r.params, m.params);
  const NemoMap map(r, 1);
  const auto a = map.query(20.0, -10.0, 1351036800.0 + 3600.0);
  const auto b = map.query(20.0, -10.0, 1351036800.0 + 50000.0);
  ASSERT_TRUE(a && b);
  EXPECT_TRUE(a->isApprox(*b, 0.0));
  // The lookup matters: the same parameters read centred answer differently.
  NemoModel centred = r;
  centred.network.grid_index = GridIndex::kCentered;
  EXPECT_FALSE(NemoMap(centred, 1).query(20.0, -10.0, 0.0)->isApprox(*a, 1e-6));
  NemoModel day = r;
  day.normalization.time_mode = TimeMode::kDay;
  try {
    saveModel(p + ".day", day);
    FAIL() << "a static network with time_mode day was saved";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("normalization.time_mode = day; network.time_encoding = "
                                         "none has no time input"),
              std::string::npos)
        << e.what();
  }
  fs::remove(p);
}

TEST(NemoMapBackend, DayModeIsPeriodicInTheTimeOfDay) {
  const NemoMap map(smallModel(7), 1);
  const auto a = map.query(1.0, -2.0, 1351036800.0 + 5000.0);
  const auto b = map.query(1.0, -2.0, 1351036800.0 + 5000.0 + 86400.0);
  EXPECT_TRUE(a->isApprox(*b, 1e-6));
}

TEST(NemoConfigFiles, EveryShippedConfigLoadsAndValidates) {
  int n = 0;
  for (const char* dir : {"configs/atc", "configs/ethucy", "configs/demo"}) {
    for (const auto& e : fs::directory_iterator(fs::path(LHMP_SOURCE_DIR) / dir)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("nemo", 0) != 0 || e.path().extension() != ".yaml") continue;
      EXPECT_NO_THROW(loadNemoConfig(e.path().string())) << name;
      ++n;
    }
  }
  EXPECT_GE(n, 6);
  const NemoConfig atc = loadNemoConfig(std::string(LHMP_SOURCE_DIR) + "/configs/atc/nemo.yaml");
  EXPECT_EQ(atc.network.grid_width, 64);
  EXPECT_EQ(atc.network.components, 3);
  EXPECT_EQ(atc.normalization.x_min, -60);
  EXPECT_EQ(atc.normalization.y_max, 20);
  EXPECT_EQ(atc.training.batch_size, 256);
  EXPECT_EQ(atc.training.epochs, 100);
}

TEST(NemoConfigFiles, UnknownKeysAndBadValuesAreNamed) {
  try {
    parseNemoConfig("network:\n  grid_widht: 3\n", "cfg.yaml");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("network.grid_widht"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cfg.yaml:2"), std::string::npos) << e.what();
  }
  try {
    parseNemoConfig("training:\n  batch_size: 0\n", "cfg.yaml");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("training.batch_size = 0"), std::string::npos);
  }
  EXPECT_THROW(parseNemoConfig("network:\n  time_encoding: wavelet\n"), InvalidArgument);
  EXPECT_THROW(parseNemoConfig("nemo: 1\n"), ParseError);
  EXPECT_THROW(parseNemoConfig("training:\n  epochs: many\n"), ParseError);
  // The effective config written next to outputs reads back to the same values.
  NemoConfig c;
  c.network.components = 5;
  c.training.split = SplitMode::kRow;
  const NemoConfig r = parseNemoConfig(toYaml(c));
  EXPECT_EQ(r.network.components, 5);
  EXPECT_EQ(r.training.split, SplitMode::kRow);
}

std::string nemoMessage(const std::string& text) {
  try {
    parseNemoConfig(text, "cfg.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(NemoConfigFiles, MessagesNameLineKeyValueAndRule) {
  EXPECT_EQ(
      nemoMessage("training:\n  epochs: 5\n  dropout: 1\n"),
      "cfg.yaml:3: unknown key 'training.dropout'; known keys: epochs, batch_size, "
      "learning_rate, beta1, beta2, epsilon, validation_fraction, split, block_s, block_modulus, "
      "weight_decay, grid_smoothness, patience, lr_schedule, lr_min_fraction, ema_decay, seed, "
      "threads, data_parallel_workers, ensemble_members");
  EXPECT_EQ(nemoMessage("network:\n  dropout: 1\n"),
            "cfg.yaml:2: network.dropout = 1; must be in [0, 1)");
  EXPECT_EQ(nemoMessage("training:\n  epochs: 5\n  ema_decay: 1\n"),
            "cfg.yaml:3: training.ema_decay = 1; must be in [0, 1)");
  EXPECT_EQ(nemoMessage("training:\n  ema_decay: -0.5\n"),
            "cfg.yaml:2: training.ema_decay = -0.5; must be in [0, 1)");
  EXPECT_EQ(nemoMessage("training:\n  ema_decay: .nan\n"),
            "cfg.yaml:2: training.ema_decay = nan; must be in [0, 1)");
  EXPECT_EQ(nemoMessage("network:\n  components: 17\n"),
            "cfg.yaml:2: network.components = 17; must be in [1, 16]");
  EXPECT_EQ(nemoMessage("training:\n  learning_rate: .nan\n"),
            "cfg.yaml:2: training.learning_rate = nan; must be in (0, 1]");
  // Plausibility: values that only diverge or answer nothing (before: "model written", exit 0).
  EXPECT_EQ(nemoMessage("training:\n  learning_rate: 1.0e+300\n"),
            "cfg.yaml:2: training.learning_rate = 1e+300; must be in (0, 1]");
  EXPECT_EQ(nemoMessage("training:\n  block_s: 1.0e-9\n"),
            "cfg.yaml:2: training.block_s = 1e-09; must be in [0.001, 1000000000000]");
  EXPECT_EQ(nemoMessage("network:\n  siren_omega_first: 1.0e+300\n"),
            "cfg.yaml:2: network.siren_omega_first = 1e+300; must be in (0, 10000]");
  EXPECT_NE(
      nemoMessage("normalization:\n  bounds: [0, 1.0e-12, -40, 20]\n")
          .find("normalization.bounds = [0, 1e-12, -40, 20]; each extent must be at least 1 mm"),
      std::string::npos);
  EXPECT_EQ(nemoMessage("network:\n  time_encoding: wavelet\n"),
            "cfg.yaml:2: network.time_encoding = 'wavelet'; must be one of siren, grid, fourier, "
            "none");
  EXPECT_EQ(nemoMessage("normalization:\n  bounds: [0, 1, 2]\n"),
            "cfg.yaml:2: normalization.bounds = (a list); must be a list [x_min, x_max, y_min, "
            "y_max]");
  EXPECT_EQ(nemoMessage("normalization:\n  bounds: [5, 1, 0, 2]\n"),
            "cfg.yaml:2: normalization.bounds = [5, 1, 0, 2]; must be finite with x_max > x_min");
  EXPECT_EQ(nemoMessage("training: 3\n"),
            "cfg.yaml:1: training = '3'; must be a mapping of keys to values");
  EXPECT_EQ(nemoMessage("nemo: 1\n"),
            "cfg.yaml:1: unknown key 'nemo'; known keys: network, normalization, training");
}

// docs/nemo.md's key table is NemoConfig::fields().docs(): a key added to the field list shows up
// there (regenerate the rows from this test's failure message).
TEST(NemoConfigFiles, DocsTableIsTheFieldList) {
  const std::string doc = readBytes(std::string(LHMP_SOURCE_DIR) + "/docs/nemo.md");
  const std::string begin = "<!-- BEGIN generated by NemoConfig::fields().docs() -->\n";
  const std::string end = "<!-- END generated -->";
  const auto a = doc.find(begin);
  const auto b = doc.find(end);
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  const std::string table = "| key | type | default | rule | meaning |\n|---|---|---|---|---|\n" +
                            NemoConfig::fields().docs();
  EXPECT_EQ(doc.substr(a + begin.size(), b - a - begin.size()), table) << table;
}

TEST(NemoConfigFiles, EveryKeyRoundTripsThroughToYaml) {
  NemoConfig c;
  c.network.time_encoding = TimeEncoding::kFourier;
  c.network.dropout = 0.1;
  c.network.layer_norm = true;
  c.normalization.x_min = -12.5;
  c.normalization.time_mode = TimeMode::kLinear;
  c.normalization.utc_offset_s = 32400;
  c.training.learning_rate = 3e-4;
  c.training.seed = 18446744073709551615ull;
  const NemoConfig r = parseNemoConfig(toYaml(c));
  EXPECT_EQ(toYaml(r), toYaml(c));
  EXPECT_EQ(r.network.time_encoding, TimeEncoding::kFourier);
  EXPECT_TRUE(r.network.layer_norm);
  EXPECT_EQ(r.normalization.x_min, -12.5);
  EXPECT_EQ(r.normalization.time_mode, TimeMode::kLinear);
  EXPECT_EQ(r.training.learning_rate, 3e-4);
  EXPECT_EQ(r.training.seed, c.training.seed);
  EXPECT_NE(toYaml(c).find("normalization:\n  bounds: [-12.5, 80, -40, 20]\n"), std::string::npos)
      << toYaml(c);
  // training.ema_decay is written only when on (the stored config of older models is unchanged).
  EXPECT_EQ(toYaml(c).find("ema_decay"), std::string::npos) << toYaml(c);
  c.training.ema_decay = 0.999;
  EXPECT_NE(toYaml(c).find("  ema_decay: 0.999\n"), std::string::npos) << toYaml(c);
  EXPECT_EQ(parseNemoConfig(toYaml(c)).training.ema_decay, 0.999);
}

}  // namespace
}  // namespace lhmp::nemo
